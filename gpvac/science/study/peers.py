"""Peer methods in a study: another genome (a network evolved by CMA-ES) on the same footing.

A peer is an evolution config with ``[genome] kind = "network"``, named in the study's
``[peers.NAME]`` table. Each of its runs gets the study's overrides (``[study] set``: the
fitness world, its minutes, seeds, starts and penalty, and the population size and
generations, so that a peer run spends as many evaluations as a GP run may), then the peer's
own ``set``, then the study's own (seed, training rooms, validation rooms as held-out rooms).
Its runs live beside the GP runs (``runs/NAME-runKK``, normal network run folders, resumed
like them); each run's best genome is scored on the validation rooms with the run's own
fitness settings, the validation-best run is the peer's record, and every run's best goes to
the sealed test on SimRobot like a program of record. Peers change nothing the GP runs, the
controls or their test runs compute, so a study may gain a peer after it ran (its identity
leaves peers out; each peer run folder refuses a changed config by itself).
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from gpvac.errors import ConfigError, GpvacError
from gpvac.science.study.runs import RunPlan, run_overrides


@dataclass(frozen=True)
class Peer:
    name: str
    config: str            # the peer's evolution config (absolute path)
    set: tuple = ()        # its own overrides, after the study's
    runs: int = 0          # 0: as many as the study's [study] runs


def plan_peer_runs(study, folder: Path) -> list[RunPlan]:
    """Every run of every peer, configs checked (a bad override is refused here)."""
    from gpvac.evolve import load_config

    plans = []
    for peer in study.peers:
        n = peer.runs or study.study.runs
        width = max(2, len(str(n - 1)))
        for k in range(n):
            name = f"{peer.name}-run{k:0{width}d}"
            try:
                cfg = load_config(peer.config, run_overrides(study, peer.set, k, name))
            except GpvacError as err:
                raise ConfigError(f"{study.source}: [peers.{peer.name}] config {peer.config}: {err}") from None
            if cfg.genome.kind != "network":
                raise ConfigError(f"{study.source}: [peers.{peer.name}] config {peer.config}: a peer is a "
                                  f"network genome ([genome] kind = \"network\"); a GP config belongs in "
                                  f"[study] config or [study.variants]")
            if cfg.fitness.world != "robot":
                raise ConfigError(f"{study.source}: [peers.{peer.name}]: fitness.world must be \"robot\"")
            plans.append(RunPlan(peer.name, k, name, cfg, folder / "runs" / name))
    return plans


def _newest(folder: Path):
    from gpvac.evolve.neuro import list_checkpoints

    found = list_checkpoints(folder)
    return json.loads(found[0].read_text()) if found else None


def run_finished(plan: RunPlan) -> bool:
    """Whether the run's folder holds this very run, finished (a different run is refused)."""
    from gpvac.evolve.neuro import holds_run

    data = _newest(plan.folder)
    if not data:
        return False
    if not holds_run(plan.folder, plan.config):
        raise ConfigError(f"{plan.folder} holds a different run than [peers.{plan.variant}] asks for now; a study "
                          f"resumes only with the settings it started with: move {plan.folder} away or give "
                          f"the peer another name")
    return data["generation"] >= plan.config.run.generations and (plan.folder / "best.json").is_file()


def do_peer_run(plan: RunPlan, progress_bar: bool | None = None) -> str:
    """Run or resume one peer run; a line saying what happened."""
    from gpvac.evolve.neuro import evolve_network, list_checkpoints, resume_network

    if run_finished(plan):
        return f"{plan.name}: finished earlier"
    if list_checkpoints(plan.folder):
        out, how = resume_network(plan.folder, quiet=True, progress_bar=progress_bar), "resumed"
    else:
        out, how = evolve_network(plan.config, plan.folder, quiet=True, progress_bar=progress_bar), "ran"
    if out.interrupted:
        raise KeyboardInterrupt
    return f"{plan.name}: {how} to generation {out.generation}, best fitness {out.best['fitness']:.4f}"


def evaluations(plan: RunPlan) -> int:
    """Genomes scored by the run: population x generations told."""
    data = _newest(plan.folder)
    return sum(len(h) for h in data["history"]) if data else 0


def best_weights(plan: RunPlan) -> np.ndarray:
    data = _newest(plan.folder)
    return np.asarray(data["best"]["weights"], dtype=np.float64)


class NetworkScorer:
    """A peer's genomes on a room set other than training, robot world, the run's fitness
    settings: ``score(weights) -> (fitness, collisions per simulated minute)``."""

    def __init__(self, run_config, rooms, label: str):
        from gpvac.evolve import Problem
        from gpvac.evolve.neuro import NeuroSpec, shape_of
        from gpvac.science.study.scoring import room_set_config

        try:
            config = room_set_config(run_config, rooms)
            problem = Problem(config)
        except GpvacError as err:
            raise ConfigError(f"{label} rooms: {err}") from None
        self.robot = problem.spec.robot
        self.evaluator = NeuroSpec(problem.spec.rooms, problem.spec.robot, shape_of(config)).evaluator()

    def score(self, weights) -> tuple[np.ndarray, np.ndarray]:
        res = self.evaluator.evaluate(np.atleast_2d(weights))
        fit = np.asarray(res.fitness(self.robot.function, self.robot.bump_penalty), dtype=float)
        from gpvac.evolve.evaluation.problem import collisions_per_minute

        return fit, np.asarray(collisions_per_minute(res), dtype=float)


def pick_peer_records(study, plans: list[RunPlan]) -> tuple[dict, dict]:
    """({run name: record}, {peer name: its validation-best run's record}); a record is
    {"run", "variant", "best_json", "weights_sha", "validation_fitness",
    "validation_collisions_per_min", "evaluations", "training_fitness"}."""
    records, best = {}, {}
    scorers = {}
    for plan in plans:
        if plan.variant not in scorers:
            scorers[plan.variant] = NetworkScorer(plan.config, study.rooms.validation, "validation")
        w = best_weights(plan)
        fit, col = scorers[plan.variant].score(w)
        path = plan.folder / "best.json"
        records[plan.name] = {
            "run": plan.name, "variant": plan.variant, "best_json": str(path),
            "weights_sha": hashlib.sha256(w.tobytes()).hexdigest()[:16],
            "validation_fitness": float(fit[0]), "validation_collisions_per_min": float(col[0]),
            "evaluations": evaluations(plan), "training_fitness": float(_newest(plan.folder)["best"]["fitness"])}
    for peer in study.peers:
        mine = [r for r in records.values() if r["variant"] == peer.name]
        if mine:  # the validation-best, the first of equals
            best[peer.name] = max(mine, key=lambda r: (r["validation_fitness"], -r["validation_collisions_per_min"]))
    return records, best


def test_entries(records: dict) -> list[dict]:
    """Test entries for every peer run's best genome (its best.json; cached by its weights)."""
    return [{"label": name, "what": rec["best_json"], "text": f"network {rec['weights_sha']}"}
            for name, rec in records.items()]
