"""The evaluation spec is the only carrier of evaluation parameters: training fitness, the
per-room report (best.json, the closing table) and the route pictures all follow it."""

import dataclasses

import numpy as np
import pytest

from gpvac.evolve import Problem, load_config
from gpvac.paths import experiments_dir
from gpvac.primitives import load_program_file
from gpvac.primitives.encode import encode_programs


@pytest.fixture(scope="module")
def problem():
    cfg = load_config(experiments_dir() / "quickstart.toml",
                      ["fitness.budget_factor=1.0", "fitness.sensor_noise=0.05", "rooms.held_out=[]",
                       "rooms.held_out_robot_minutes=0"])
    return Problem(cfg)


def test_the_report_scores_under_the_spec_training_used(problem):
    program = load_program_file(experiments_dir() / "programs" / "north_south.txt")
    assert (problem.spec.budget_factor, problem.spec.noise) == (1.0, 0.05)
    seed = problem.config.run.seed
    trained = problem.evaluator().fitness(encode_programs([program]), seed=seed)[0]
    per_room = problem.room_coverage(program, problem.train_rooms, seed)
    starts = np.concatenate([v["starts"] for v in per_room.values()])
    assert starts.mean() == pytest.approx(trained, abs=1e-5)
    # a spec with another budget changes the report, not a copy of the config's number
    problem.spec = dataclasses.replace(problem.spec, budget_factor=3.0)
    longer = problem.room_coverage(program, problem.train_rooms, seed)
    assert np.mean([v["coverage"] for v in longer.values()]) > np.mean([v["coverage"] for v in per_room.values()])


def test_the_pictures_runs_are_the_runs_best_json_reports():
    # under sensor noise each case has its own random stream: the runs the route pictures draw
    # (one per start, with paths) must be the cases the batch evaluator scores, number for number
    from gpvac.evolve.evaluation.problem import runs_coverage

    cfg = load_config(experiments_dir() / "quickstart.toml",
                      ["fitness.sensor_noise=0.05", "rooms.held_out=[]", "rooms.held_out_robot_minutes=0"])
    noisy = Problem(cfg)
    program = load_program_file(experiments_dir() / "programs" / "north_south.txt")
    seed = cfg.run.seed
    runs = noisy.room_runs(program, noisy.train_rooms, seed)
    assert sum(len(v) for v in runs.values()) == noisy.n_train_cases > len(noisy.train_rooms)
    assert runs_coverage(runs) == noisy.room_coverage(program, noisy.train_rooms, seed)
    report = noisy.report(program, seed, held_out_runs=runs)
    assert report["held_out"] == report["training"]
