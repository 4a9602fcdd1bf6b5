"""What a network run leaves at its end: ``best.json`` (the genome and its per-room coverage)
and the table it prints."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from gpvac import __version__
from gpvac.evolve.run.checkpoint import write_atomic
from gpvac.evolve.neuro.evaluator import NetworkEvaluator
from gpvac.robot.network import genome_dict

BEST_FORMAT = "gpvac-best"
#: best.json's schema version for network genomes (a program's best.json has no "genome").
BEST_VERSION = 1


def _per_room(evaluator, weights, rooms) -> dict:
    res = evaluator.evaluate(weights)
    out = {}
    for room in rooms:
        cols = [j for j, c in enumerate(evaluator.cases) if c.room.name == room.name]
        cov = res.coverage[0, cols]
        out[room.name] = {"coverage": round(float(cov.mean()), 6), "starts": [round(float(v), 6) for v in cov],
                          "collisions": round(float(res.collisions[0, cols].mean()), 3)}
    return out


def best_record(state, config, problem, spec) -> dict:
    from gpvac.robot.situated import situated_cases

    r = spec.robot
    weights = np.asarray(state.best["weights"], dtype=np.float64)
    training = _per_room(spec.evaluator(), weights, problem.train_rooms)
    held = {}
    if problem.held_out_rooms:
        minutes = config.rooms.held_out_robot_minutes or r.minutes
        cases = situated_cases(problem.held_out_rooms, r.seeds, r.starts or None, base_seed=r.base_seed)
        held = _per_room(NetworkEvaluator(cases, spec.shape, minutes=minutes, noise=r.noise), weights,
                         problem.held_out_rooms)
    mean = (lambda d: round(float(np.mean([v["coverage"] for v in d.values()])), 6) if d else None)
    return {"format": BEST_FORMAT, "version": BEST_VERSION, "gpvac_version": __version__,
            "run": config.run.name, "seed": config.run.seed, "world": "robot",
            "fitness_function": r.function, "fitness": state.best["fitness"],
            "generation_found": state.best["generation"], "generations": state.generation,
            "evaluations": sum(len(h) for h in state.history), "network": spec.shape.label,
            "genome": genome_dict(spec.shape, weights),
            "training": training, "training_mean": mean(training), "held_out": held,
            "held_out_mean": mean(held), "robot_minutes": r.minutes,
            "held_out_robot_minutes": config.rooms.held_out_robot_minutes or r.minutes}


def write_best(run_dir: Path, state, config, problem, spec) -> str:
    """Write best.json; return the table of per-room coverage."""
    record = best_record(state, config, problem, spec)
    write_atomic(Path(run_dir) / "best.json", json.dumps(record, indent=1) + "\n")
    lines = [f"network {spec.shape.label}: best of {record['evaluations']} genomes "
             f"(generation {record['generation_found']})", f"{'room':<28} {'set':<9} coverage"]
    for part, key in (("training", "training"), ("held-out", "held_out")):
        for name, v in record[key].items():
            lines.append(f"{name:<28} {part:<9} {100 * v['coverage']:6.1f} %")
    return "\n".join(lines)
