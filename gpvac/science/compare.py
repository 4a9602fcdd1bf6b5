"""Compare vacuuming strategies across rooms: the mission's science table.

:func:`run_comparison` runs every (strategy, room, seed) of a :class:`CompareConfig` on
SimRobot through :func:`gpvac.robot.simulation.simulate` -- the very run ``gpvac simulate``
makes -- in joblib loky processes, and returns a :class:`Comparison`: one record per run and a
summary per (strategy, room) with the mean coverage, its spread over seeds, the coverage at the
time marks, collisions and distance. :func:`run_grid_comparison` does the same for grid
programs with :func:`gpvac.sim.evaluate.run_program`, over every start pose of each room.

IPA floor-plan rooms (``ipa:MAP#room=K``) need the shared maps folder; without it they are
skipped with a note in the result, not an error.
"""

from __future__ import annotations

import functools
import statistics
import sys
from dataclasses import dataclass, field
from pathlib import Path

from gpvac.errors import ConfigError, GpvacError
from gpvac.science._compare_config import CompareConfig
from gpvac.sim.continuous import ODOMETRY_ERROR


@dataclass
class Comparison:
    """Runs and their summary. ``mode`` is "sim" (SimRobot, seeds) or "grid" (programs, starts)."""

    mode: str
    config: CompareConfig
    strategies: list[str]                      # labels, in config order
    rooms: list[dict]                          # {"room", "spec", "area_m2"} for the rooms run
    runs: list[dict] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def mark_names(self) -> list[str]:
        if self.mode == "grid":
            return [f"{f:g}x" for f in GRID_MARKS if f < self.config.grid_budget]
        return [f"{m:g}min" for m in self.config.marks if m < self.config.minutes]

    @property
    def count_names(self) -> tuple[str, str]:
        return ("bumps", "actions") if self.mode == "grid" else ("collisions", "distance_m")

    def summary(self) -> list[dict]:
        """One row per (strategy, room), in room then strategy order."""
        rows = []
        a, b = self.count_names
        for room in self.rooms:
            for strategy in self.strategies:
                cell = [r for r in self.runs if r["strategy"] == strategy and r["room"] == room["room"]]
                if not cell:
                    continue
                cov = [r["coverage"] for r in cell]
                row = {"strategy": strategy, "room": room["room"], "area_m2": room["area_m2"],
                       "runs": len(cell), "coverage_mean": round(statistics.fmean(cov), 4),
                       "coverage_sd": round(statistics.stdev(cov), 4) if len(cov) > 1 else 0.0,
                       "coverage_min": min(cov), "coverage_max": max(cov)}
                for m in self.mark_names:
                    row[f"coverage_at_{m}"] = round(statistics.fmean(r["marks"][m] for r in cell), 4)
                row[f"{a}_mean"] = round(statistics.fmean(r[a] for r in cell), 2)
                row[f"{b}_mean"] = round(statistics.fmean(r[b] for r in cell), 2)
                if self.mode == "sim":
                    row.update(_metric_means(cell))
                rows.append(row)
        return rows

    def overall(self) -> list[dict]:
        """Per strategy: mean coverage over rooms, in how many rooms it was best, and a paired
        test of its final coverage against the best strategy's with the ROOM as the unit
        (mean over seeds and starts first; :func:`paired_vs`), Holm-adjusted over the
        strategies compared (``vs_best_p_holm``; None for the best itself)."""
        from gpvac.science.stats import holm

        rows = self.summary()
        out = []
        for strategy in self.strategies:
            mine = [r for r in rows if r["strategy"] == strategy]
            if not mine:
                continue
            wins = 0
            for room in self.rooms:
                cell = [r for r in rows if r["room"] == room["room"]]
                if cell and max(cell, key=lambda r: r["coverage_mean"])["strategy"] == strategy:
                    wins += 1
            out.append({"strategy": strategy, "rooms": len(mine),
                        "coverage_mean": round(statistics.fmean(r["coverage_mean"] for r in mine), 4),
                        "best_in": wins})
        if out:
            best = max(out, key=lambda o: o["coverage_mean"])["strategy"]
            for o in out:
                o.update(paired_vs(self.runs, o["strategy"], best))
            adjusted = holm([o["vs_best_p"] for o in out])
            for o, p in zip(out, adjusted):
                o["vs_best_p_holm"] = None if p is None else round(p, 4)
        return out

    def as_dict(self) -> dict:
        cfg = self.config
        settings = {"mode": self.mode, "start": cfg.start, "marks": self.mark_names}
        if self.mode == "grid":
            settings["budget"] = cfg.grid_budget
        else:
            settings.update(minutes=cfg.minutes, seeds=cfg.seeds, first_seed=cfg.first_seed, starts=cfg.starts,
                            odometry_error=list(cfg.odometry_error), lighting=list(cfg.lighting), world=cfg.world)
        return {"settings": settings, "strategies": self.strategies, "rooms": self.rooms,
                "runs": self.runs, "summary": self.summary(), "overall": self.overall(),
                "notes": self.notes}


def _metric_means(cell: list[dict]) -> dict:
    """Means of the per-run metrics over a summary cell; minutes_to_90 over the runs that got
    there (``reached_90`` says how many; None when none did)."""
    out = {}
    t90 = [r["minutes_to_90"] for r in cell if r.get("minutes_to_90") is not None]
    out["reached_90"] = len(t90)
    out["minutes_to_90_mean"] = round(statistics.fmean(t90), 2) if t90 else None
    for k in METRICS[1:]:
        vals = [r[k] for r in cell if r.get(k) is not None]
        out[f"{k}_mean"] = round(statistics.fmean(vals), 4) if vals else None
    return out


def paired_vs(runs: list[dict], strategy: str, best: str, key: str = "coverage") -> dict:
    """``strategy``'s ``key`` against ``best``'s with the room as the unit: each room's mean
    over its seeds and starts, paired by room (:func:`gpvac.science.stats.compare_paired`).
    {"vs_best", "pairs" (rooms), "vs_best_diff" (mean difference over rooms), "vs_best_p"
    (two-sided Wilcoxon signed-rank, SciPy), "vs_best_a12", "vs_best_tost_p" (equivalence
    within +-1 point); p-values None for the best itself or without common rooms}."""
    from gpvac.science.stats import compare_paired, room_means

    mine, theirs = room_means(runs, strategy, key), room_means(runs, best, key)
    row = compare_paired(mine, theirs)
    same = strategy == best or not row["rooms"]
    return {"vs_best": best, "pairs": row["rooms"],
            "vs_best_diff": None if row["mean_diff"] is None else round(row["mean_diff"], 4),
            "vs_best_p": None if same else round(row["p"], 4),
            "vs_best_a12": None if same else round(row["a12"], 3),
            "vs_best_tost_p": None if same else round(row["tost_p"], 4)}


GRID_MARKS = (0.5, 1.0)  # grid coverage also reported after 0.5x and 1x the reachable cells


def strategy_label(what: str) -> str:
    """A short column name: the strategy name, a program's file name, RUN/best.json."""
    from gpvac.robot.strategies import STRATEGY_NAMES

    key = str(what).strip().lower().replace("_", "-")
    if key in STRATEGY_NAMES:
        return key
    path = Path(what)
    if path.name == "best.json" and path.parent.name:
        return f"{path.parent.name}/best.json"
    return path.name


def room_label(spec: str) -> str:
    if spec.startswith(("gen:", "ipa:")) or "/" not in spec:
        return spec
    path, sep, cut = spec.partition("#")
    return Path(path).stem + sep + cut


@functools.lru_cache(maxsize=64)
def _room(spec: str):
    from gpvac.sim.rooms import load_room

    return load_room(spec)


def _rooms_to_run(config: CompareConfig, notes: list[str]) -> list[dict]:
    from gpvac.paths import shared_maps_dir

    rooms, seen = [], set()
    for spec in config.rooms:
        if spec.startswith("ipa:") and shared_maps_dir() is None:
            notes.append(f"skipped {spec}: the IPA floor plans are not here (expected ../shared/maps/ipa "
                         f"beside the project, or set GPVAC_IPA_MAPS)")
            continue
        label = room_label(spec)
        if label in seen:
            raise ConfigError(f"{config.source}: room {spec!r} is listed twice")
        seen.add(label)
        room = _room(spec)
        if not 0 <= config.start < len(room.starts):
            raise ConfigError(f"{config.source}: start = {config.start}: room {spec} has only "
                              f"{len(room.starts)} start poses (0..{len(room.starts) - 1})")
        if config.start + config.starts > len(room.starts):
            raise ConfigError(f"{config.source}: starts = {config.starts} (from start {config.start}): room "
                              f"{spec} has only {len(room.starts)} start poses (0..{len(room.starts) - 1}); "
                              f"use starts <= {len(room.starts) - config.start}")
        area = room.reachable_cells(config.start) * room.cell_size ** 2
        rooms.append({"room": label, "spec": spec, "area_m2": round(area, 1)})
    if not rooms:
        raise ConfigError(f"{config.source}: no room to run ({'; '.join(notes) or 'rooms is empty'})")
    return rooms


def _check_strategies(config: CompareConfig, room) -> list[str]:
    from gpvac.robot.strategies import build_strategy

    labels = []
    for what in config.strategies:
        try:
            build_strategy(what, room=room, start=config.start, seed=0)
        except GpvacError as err:
            raise ConfigError(f"{config.source}: strategy {what!r}: {err}") from None
        label = strategy_label(what)
        if label in labels:
            raise ConfigError(f"{config.source}: two strategies share the name {label!r}; rename a file")
        labels.append(label)
    return labels


def coverage_at(curve, minute: float) -> float:
    """Coverage of the last curve point at or before ``minute``."""
    value = curve[0][1]
    for t, c in curve:
        if t > minute + 1e-6:
            break
        value = c
    return value


#: Per-run metrics carried from ``simulate`` into every record (gpvac.robot.metrics).
METRICS = ("minutes_to_90", "overlap", "path_length_m", "rotation_rad", "rotations", "pose_error_m",
           "pose_error_mean_m")


def _sim_job(index: int, what: str, spec: str, seed: int, minutes: float, start: int,
             marks: tuple[float, ...], odometry: float = 1.0, lighting: str = "standard",
             world: str = "continuous") -> tuple[int, dict]:
    from gpvac.robot.simulation import simulate

    odo = None if odometry == 1.0 else tuple(e * odometry for e in ODOMETRY_ERROR)  # a sweep multiplies the default
    result, _robot, _plan, _stats = simulate(what, _room(spec), minutes=minutes, seed=seed, start=start,
                                             lighting=lighting, odometry_error=odo, world=world)
    record = {k: result[k] for k in ("coverage", "minutes", "distance_m", "collisions") + METRICS}
    record["marks"] = {f"{m:g}min": coverage_at(result["coverage_curve"], m) for m in marks}
    record["curve"] = result["coverage_curve"]
    return index, record


def conditions(config: CompareConfig) -> list[tuple[float, str, str]]:
    """(odometry multiple, lighting, label suffix) of every sweep condition of ``config``."""
    odo, light = config.odometry_error, config.lighting
    out = []
    for f in odo:
        for li in light:
            parts = []
            if len(odo) > 1 or f != 1.0:
                parts.append(f"odometry x{f:g}")
            if len(light) > 1 or li != "standard":
                parts.append(f"{li} light")
            out.append((f, li, f" [{', '.join(parts)}]" if parts else ""))
    return out


def _run_jobs(jobs: list[tuple], workers: int, progress: bool | None):
    """Run ``_sim_job(*job)`` for every job; yield results as they finish (the order differs
    between runs, never the results)."""
    show = sys.stderr.isatty() if progress is None else progress
    bar = None
    if show:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs), unit="run", desc="compare", file=sys.stderr, leave=False)
    try:
        if workers <= 1 or len(jobs) == 1:
            results = (_sim_job(*job) for job in jobs)
        else:
            from joblib import Parallel, delayed

            from gpvac.evolve.evaluation.worker_processes import loky_backend

            results = Parallel(n_jobs=min(workers, len(jobs)), backend=loky_backend(),
                               return_as="generator_unordered")(delayed(_sim_job)(*job) for job in jobs)
        for item in results:
            if bar is not None:
                bar.update(1)
            yield item
    finally:
        if bar is not None:
            bar.close()


def run_comparison(config: CompareConfig, progress: bool | None = None) -> Comparison:
    """Every strategy x room x seed of ``config`` on SimRobot (in ``config.workers`` processes)."""
    notes: list[str] = []
    if config.world == "mujoco":
        _check_mujoco(config, notes)
    rooms = _rooms_to_run(config, notes)
    names = _check_strategies(config, _room(rooms[0]["spec"]))
    marks = tuple(m for m in config.marks if m < config.minutes)
    conds = conditions(config)
    labels = [name + suffix for name in names for _, _, suffix in conds]
    meta, jobs = [], []
    for room in rooms:
        for what, name in zip(config.strategies, names):
            for odo, light, suffix in conds:
                for start in range(config.start, config.start + config.starts):
                    for seed in range(config.first_seed, config.first_seed + config.seeds):
                        meta.append({"strategy": name + suffix, "room": room["room"], "seed": seed,
                                     "start": start, "odometry_error": odo, "lighting": light,
                                     "world": config.world})
                        jobs.append((len(jobs), what, room["spec"], seed, config.minutes, start, marks,
                                     odo, light, config.world))
    records = [None] * len(jobs)
    for index, record in _run_jobs(jobs, config.workers, progress):
        records[index] = {**meta[index], **record}
    return Comparison("sim", config, labels, rooms, records, notes)


def _check_mujoco(config: CompareConfig, notes: list[str]) -> None:
    """world = "mujoco": the extra must be installed, and there is no odometry-error model to sweep."""
    from gpvac.robot.mujoco import import_mujoco

    import_mujoco()
    if config.odometry_error != (1.0,):
        raise ConfigError(f"{config.source}: world = \"mujoco\" has no odometry-error model (its odometry drifts "
                          f"from wheel slip and contact): drop odometry_error, or run the sweep in the "
                          f"continuous world")
    notes.append("world: mujoco -- every run is the Pioneer in MuJoCo (MujocoRobot), not SimRobot")


def default_grid_programs() -> tuple[str, ...]:
    from gpvac.paths import programs_dir

    return tuple(str(p) for p in sorted(programs_dir().glob("*.txt")))


def run_grid_comparison(config: CompareConfig, programs=None) -> Comparison:
    """Grid programs (files / best.json) on every room, from every start pose of each room.

    The spread is over start poses (the grid world is deterministic without sensor noise)."""
    from gpvac.primitives.files import load_any_program
    from gpvac.sim.evaluate import run_program

    programs = tuple(programs or config.grid_programs or default_grid_programs())
    notes: list[str] = []
    rooms = _rooms_to_run(config.replace(start=0), notes)
    loaded, labels = [], []
    for path in programs:
        try:
            program = load_any_program(path)
        except GpvacError as err:
            raise ConfigError(f"{config.source}: grid program {path!r}: {err}") from None
        if program.pset.name != "vacuum":
            raise ConfigError(f"{config.source}: grid program {path}: is a {program.pset.id} program, "
                              f"not a vacuum program")
        loaded.append(program)
        labels.append(strategy_label(path))
    if len(set(labels)) != len(labels):
        raise ConfigError(f"{config.source}: two grid programs share a file name; rename one")
    runs = []
    for room in rooms:
        r = _room(room["spec"])
        for program, label in zip(loaded, labels):
            for start in range(len(r.starts)):
                res = run_program(program, r, start=start, budget_factor=config.grid_budget)
                marks = {}
                for f in GRID_MARKS:
                    if f < config.grid_budget:
                        at = min(len(res.curve) - 1, int(round(f * res.reachable_cells)))
                        marks[f"{f:g}x"] = round(float(res.curve[at]) / res.reachable_cells, 4)
                runs.append({"strategy": label, "room": room["room"], "start": start,
                             "coverage": round(res.coverage, 4), "actions": res.actions,
                             "bumps": res.bumps, "marks": marks})
    return Comparison("grid", config, labels, rooms, runs, notes)
