"""Koza's computational effort over finished run folders, and batches of seeded runs.

A run's success predicate is its config's ``run.target_fitness`` (the lawnmower: 64 squares
mowed); the run's first successful generation is ``best.json``'s ``solved_generation``.
``target`` overrides that with a threshold on ``logbook.csv``'s ``best_so_far`` column (for
vacuum runs evolved without a target). :func:`run_batch` launches K runs of one config with
seeds ``run.seed + k`` through :func:`gpvac.evolve.evolve`, skipping runs already finished.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

from gpvac.errors import ConfigError, ProgramError

BIAS_NOTE = ("Small-sample bias: with few runs P(M,i) is a noisy estimate, and Christensen & Oppacher "
             "(EuroGP 2002) show that the minimum over i of I(M,i,z) then tends to underestimate the "
             "true effort (by 25 % or more at usual run counts) and to report i* too early. Read E "
             "with the number of runs, and use 50-100 runs before comparing with published values.")


@dataclass(frozen=True)
class RunInfo:
    run_dir: Path
    seed: int
    population: int
    generations: int        # the config's run.generations (the run may have stopped earlier)
    last_generation: int    # the last generation the run reached
    first_success: int | None


@dataclass(frozen=True)
class RunsEffort:
    runs: tuple[RunInfo, ...]
    effort: object          # gpvac.science.effort.Effort
    population: int
    generations: int        # generations considered, 0 .. generations - 1
    z: float
    predicate: str
    interval: object = None  # gpvac.science.effort.EffortInterval, or None without a bootstrap

    @property
    def first_successes(self) -> list:
        return [r.first_success for r in self.runs]

    def as_dict(self) -> dict:
        e = self.effort
        return {"predicate": self.predicate, "population": self.population, "generations": self.generations,
                "z": self.z, **{k: (None if isinstance(v, float) and math.isinf(v) else v)
                                for k, v in e.as_dict().items()},
                "ci": self.interval.as_dict() if self.interval is not None else None,
                "curve": [{"generation": i, "P": p, "R": _r(p, self.z), "I": None if math.isinf(w) else w}
                          for i, p, w in e.curve],
                "runs": [{"run_dir": str(r.run_dir), "seed": r.seed, "first_success": r.first_success,
                          "last_generation": r.last_generation} for r in self.runs]}


def _r(p: float, z: float):
    from gpvac.science.effort import runs_needed

    r = runs_needed(p, z)
    return None if math.isinf(r) else int(r)


def _logbook_first(run_dir: Path, target: float) -> tuple[int | None, int]:
    path = run_dir / "logbook.csv"
    try:
        with path.open(encoding="utf-8", newline="") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as err:
        raise ConfigError(f"{path}: cannot read the logbook: {err.strerror or err}") from None
    if not rows or "best_so_far" not in rows[0]:
        raise ConfigError(f"{path}: not a gpvac logbook (no best_so_far column)")
    first = next((int(r["gen"]) for r in rows if float(r["best_so_far"]) >= target), None)
    return first, int(rows[-1]["gen"])


def read_run(run_dir, target: float | None = None) -> RunInfo:
    """Seed, population, generations and first success of one finished run folder."""
    from gpvac.evolve.config.run_config import load_config
    from gpvac.science.effort import first_success

    run_dir = Path(run_dir)
    if not (run_dir / "config.toml").is_file():
        raise ConfigError(f"{run_dir}: not a run folder (no config.toml); give folders written by gpvac evolve")
    if not (run_dir / "best.json").is_file():
        raise ConfigError(f"{run_dir}: the run has not finished (no best.json); finish it with "
                          f"`gpvac resume {run_dir}` or leave it out")
    try:
        cfg = load_config(run_dir / "config.toml")
    except ProgramError as err:
        raise ConfigError(f"{run_dir / 'config.toml'}: {err}") from None
    if target is None:
        if cfg.run.target_fitness is None:
            raise ConfigError(f"{run_dir}: the run has no success predicate (run.target_fitness is unset); "
                              f"give --target FITNESS to count a run as successful once its best reaches it")
        success = first_success(run_dir)
        _, last = _logbook_first(run_dir, math.inf)
    else:
        success, last = _logbook_first(run_dir, target)
    _check_against_checkpoint(run_dir, cfg, target, success, last)
    return RunInfo(run_dir, cfg.run.seed, cfg.population.size, cfg.run.generations, last, success)


def _check_against_checkpoint(run_dir: Path, cfg, target, success, last) -> None:
    """best.json and logbook.csv are plain files anyone can edit: the run's newest checkpoint
    (every field checked against its digest, its logbook against its counts) must tell the
    same first success and last generation, or the run is refused, never counted."""
    from gpvac.errors import CheckpointError
    from gpvac.evolve.run.checkpoint import list_checkpoints, read_checkpoint

    found = list_checkpoints(run_dir)
    if not found:
        raise ConfigError(f"{run_dir}: no checkpoint-*.json to check best.json and logbook.csv against; "
                          f"give run folders as gpvac evolve leaves them")
    try:
        state = read_checkpoint(found[0]).state
    except CheckpointError as err:
        raise ConfigError(f"{run_dir}: its newest checkpoint does not verify ({err})") from None
    goal = cfg.run.target_fitness if target is None else target
    truth = next((int(r["gen"]) for r in state.logbook if float(r["best_so_far"]) >= goal), None)
    if target is None:
        truth = state.solved_generation
    if (success, last) != (truth, state.generation):
        raise ConfigError(f"{run_dir}: best.json / logbook.csv say first success {success}, last generation "
                          f"{last}, but its checkpoint {found[0].name} says {truth}, {state.generation}; a "
                          f"file was edited: run it again (gpvac resume or evolve) or leave it out")


def effort_of_runs(run_dirs: Sequence, target: float | None = None, z: float = 0.99,
                   bootstrap: int = 2000, bootstrap_seed: int = 0) -> RunsEffort:
    """P(M,i), R(z), I(M,i,z) and Koza's E over finished runs of one population size, with a
    95 % bootstrap interval over ``bootstrap`` resamples of the runs (0: none)."""
    from gpvac.science.effort import bootstrap_effort, computational_effort

    if not run_dirs:
        raise ConfigError("computational effort needs at least one run folder")
    runs = tuple(read_run(d, target) for d in run_dirs)
    sizes = sorted({r.population for r in runs})
    if len(sizes) > 1:
        raise ConfigError("the runs have different population sizes "
                          f"({', '.join(f'{r.run_dir}: {r.population}' for r in runs)}); "
                          f"E compares runs of one M only")
    seeds = [r.seed for r in runs]
    if len(set(seeds)) != len(seeds):
        dup = sorted({s for s in seeds if seeds.count(s) > 1})
        raise ConfigError(f"runs share seeds {dup}: they are the same run, not independent ones")
    generations = max(r.generations for r in runs) + 1
    eff = computational_effort([r.first_success for r in runs], sizes[0], generations=generations, z=z)
    predicate = (f"best_so_far >= {target:g} (--target)" if target is not None
                 else "the run's target_fitness (best.json solved_generation)")
    interval = (bootstrap_effort([r.first_success for r in runs], sizes[0], generations, z, bootstrap,
                                 bootstrap_seed) if bootstrap > 0 else None)
    return RunsEffort(runs, eff, sizes[0], generations, z, predicate, interval)


def format_interval(ci) -> str:
    return (f"{ci.level:.0%} bootstrap interval [{_num(ci.low)}, {_num(ci.high)}] ({ci.resamples} "
            f"resamples of the runs, seed {ci.seed}"
            + (f"; {ci.no_success:.1%} of them without a success" if ci.no_success else "") + ")")


def format_ratio_interval(ci) -> str:
    def num(x):
        return "inf" if math.isinf(x) else f"{x:.2f}"
    return (f"{ci.level:.0%} bootstrap interval [{num(ci.low)}, {num(ci.high)}] ({ci.resamples} resamples "
            f"of each side's runs, seed {ci.seed})")


def effort_ratio(a: RunsEffort, b: RunsEffort, resamples: int = 2000, seed: int = 0) -> dict:
    """E_a / E_b with a bootstrap interval (each side's runs resampled); runs of one M and G."""
    from gpvac.science.effort import bootstrap_ratio

    if a.population != b.population or a.generations != b.generations:
        raise ConfigError(f"--against: the two sets of runs differ in M or G ({a.population}/{a.generations} "
                          f"vs {b.population}/{b.generations}); E ratios compare like with like")
    ea, eb = a.effort.effort, b.effort.effort
    ratio = ea / eb if not (math.isinf(ea) and math.isinf(eb)) else math.inf
    ci = bootstrap_ratio(a.first_successes, b.first_successes, a.population, a.generations, a.z,
                         resamples, seed) if resamples > 0 else None
    return {"ratio": ratio, "ci": ci}


def _num(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:,.0f}"


def format_effort(re: RunsEffort, every: bool = False) -> str:
    """The runs, the P/R/I table (rows where P changes, unless ``every``) and E with i*."""
    e = re.effort
    lines = [f"{len(re.runs)} runs, M = {re.population}, generations 0..{re.generations - 1}, "
             f"z = {re.z:g}; success: {re.predicate}", ""]
    lines.append("  run                              seed  first success  last gen")
    for r in re.runs:
        fs = "-" if r.first_success is None else str(r.first_success)
        lines.append(f"  {str(r.run_dir)[-32:]:<32} {r.seed:>5}  {fs:>13}  {r.last_generation:>8}")
    lines += ["", "     i   P(M,i)      R(z)     I(M,i,z)"]
    last_p = None
    for i, p, work in e.curve:
        if every or p != last_p or i == e.generation or i == len(e.curve) - 1:
            r = _r(p, re.z)
            mark = "  <- i*" if i == e.generation else ""
            lines.append(f"  {i:>4}   {p:6.3f}  {('inf' if r is None else r):>8}  {_num(work):>11}{mark}")
        last_p = p
    lines.append("")
    if e.generation is None:
        lines.append(f"E = inf: no run succeeded ({e.successes} of {e.runs})")
    else:
        lines.append(f"E = {_num(e.effort)} individuals  (i* = {e.generation}, P(M,i*) = {e.probability:.3f}, "
                     f"R = {int(e.runs_needed)}; {e.successes} of {e.runs} runs succeeded)")
    if re.interval is not None:
        lines.append(f"    {format_interval(re.interval)}")
    lines += ["", BIAS_NOTE]
    return "\n".join(lines)


def _one_run(config_path: str, overrides: list[str], run_dir: str, quiet: bool) -> str:
    from gpvac.evolve import evolve, load_config
    from gpvac.evolve.run.driver import config_differences

    cfg = load_config(config_path, overrides)
    run_dir_p = Path(run_dir)
    saved = run_dir_p / "config.toml"
    if (run_dir_p / "best.json").is_file() and saved.is_file():
        try:
            if not config_differences(load_config(saved), cfg):
                return f"{run_dir}: already finished, kept"
        except (ConfigError, ProgramError):
            pass
    outcome = evolve(cfg, run_dir_p, quiet=True, overrides=overrides, progress_bar=False)
    best = outcome.best or {}
    return f"{run_dir}: best fitness {best.get('fitness', float('nan')):.6g} at generation {outcome.generation}"


def run_batch(config_path, runs: int, out_dir, *, overrides: Iterable[str] = (), jobs: int = 1,
              echo=print) -> list[Path]:
    """Run ``runs`` seeded runs of one config into ``out_dir/run-KK`` (seed = run.seed + k).

    ``jobs`` runs go at once (each with one evaluation worker when jobs > 1). A folder that
    already holds the same finished run is kept, so an interrupted batch continues."""
    from gpvac.evolve import load_config

    if runs < 1:
        raise ConfigError(f"--runs {runs}: must be at least 1")
    overrides = list(overrides)
    base = load_config(config_path, overrides)
    out = Path(out_dir)
    width = max(2, len(str(runs - 1)))
    tasks = []
    for k in range(runs):
        name = f"run-{k:0{width}d}"
        ov = overrides + [f"run.seed={base.run.seed + k}", f"run.name={name}"]
        if jobs > 1:
            ov.append("parallel.workers=1")
        tasks.append((str(config_path), ov, str(out / name)))
    from gpvac.outputs import make_folder

    make_folder(out, "--out folder of the runs")
    if jobs <= 1:
        for t in tasks:
            echo(_one_run(*t, True))
    else:
        from joblib import Parallel, delayed

        from gpvac.evolve.evaluation.worker_processes import loky_backend

        for line in Parallel(n_jobs=min(jobs, runs), backend=loky_backend(), return_as="generator")(
                delayed(_one_run)(*t, True) for t in tasks):
            echo(line)
    return [Path(t[2]) for t in tasks]
