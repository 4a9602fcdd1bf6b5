"""Same seed, same run: for any worker count, and across an in-process checkpoint resume."""

import dataclasses
import json
import random

import numpy as np
import pytest

from gpvac.evolve import EvaluationPool, Evolver, Problem, evolve, resume
from gpvac.evolve.run.checkpoint import latest_checkpoint
from gpvac.primitives.random_programs import random_program

from _tiny import tiny_config


def tiny(tmp_path, *overrides):
    return tiny_config(tmp_path, "run.seed=5", "run.generations=6", "population.size=40",
                       "elitism.hall_of_fame=5", "elitism.elites=1",
                       'rooms.train=["empty_rectangle", "bedroom"]', "rooms.random_starts=1",
                       'rooms.held_out=["narrow_gap"]', *overrides)


def rows(run_dir):
    """logbook.csv without the timing column (the one column that is not reproducible)."""
    lines = (run_dir / "logbook.csv").read_text().splitlines()
    assert lines[0].endswith(",seconds")
    return [line.rsplit(",", 1)[0] for line in lines]


def timeless(state):
    """A run state without its timings."""
    return dataclasses.replace(state, logbook=tuple({k: v for k, v in r.items() if k != "seconds"}
                                                    for r in state.logbook))


def test_pool_gives_identical_fitness_for_any_worker_count(tmp_path):
    cfg = tiny(tmp_path, "fitness.sensor_noise=0.05")
    spec = Problem(cfg).spec
    rng = np.random.default_rng(0)
    programs = [random_program(cfg.primitive_set, rng, max_height=6) for _ in range(67)]
    with EvaluationPool(spec, 1) as one:
        ref = one.evaluate(programs, seed=11)
    for workers in (2, 3):
        with EvaluationPool(spec, workers) as pool:
            assert np.array_equal(pool.evaluate(programs, seed=11), ref)  # here, while workers start
            assert pool.workers_ready(wait=True)
            assert np.array_equal(pool.evaluate(programs, seed=11), ref)  # split among the workers
            assert not np.array_equal(pool.evaluate(programs, seed=12), ref)  # the seed drives the noise


def test_same_seed_same_run_and_other_seed_other_run(tmp_path):
    a = evolve(tiny(tmp_path), tmp_path / "a", quiet=True)
    b = evolve(tiny(tmp_path, "parallel.workers=2"), tmp_path / "b", quiet=True)
    c = evolve(tiny(tmp_path, "run.seed=6"), tmp_path / "c", quiet=True)
    assert rows(tmp_path / "a") == rows(tmp_path / "b")
    assert (tmp_path / "a" / "best.json").read_bytes() == (tmp_path / "b" / "best.json").read_bytes()
    assert rows(tmp_path / "a") != rows(tmp_path / "c")
    assert a.best == b.best and a.generation == 6


def test_other_users_of_random_do_not_change_a_run(tmp_path):
    cfg = tiny(tmp_path, "run.generations=3")
    problem = Problem(cfg)
    fit = problem.evaluator()
    from gpvac.primitives.encode import encode_programs

    def run(disturb):
        ev = Evolver(cfg)
        while not ev.done:
            progs = ev.ask()
            if disturb:
                random.random()
                np.random.random()
            ev.tell(fit.fitness(encode_programs(progs), ev.eval_seed))
        return ev.state

    assert timeless(run(False)) == timeless(run(True))


def test_interrupt_between_ask_and_tell_keeps_the_last_generation(tmp_path):
    cfg = tiny(tmp_path, "run.generations=3")
    ev = Evolver(cfg)
    fit = Problem(cfg).evaluator()
    from gpvac.primitives.encode import encode_programs

    ev.tell(fit.fitness(encode_programs(ev.ask())))
    before = ev.state
    ev.ask()  # a generation started but never told (Ctrl-C during evaluation)
    assert ev.state == before and before.generation == 0
    again = Evolver(cfg, before)
    assert [p for p in again.ask()] == [p for p in ev.ask()]


def test_resume_in_process_matches_the_uninterrupted_run(tmp_path):
    evolve(tiny(tmp_path), tmp_path / "whole", quiet=True)
    evolve(tiny(tmp_path, "run.generations=2", "parallel.workers=2"), tmp_path / "split", quiet=True)
    assert latest_checkpoint(tmp_path / "split").state.generation == 2
    out = resume(tmp_path / "split", generations=6, quiet=True)
    assert out.generation == 6
    assert rows(tmp_path / "whole") == rows(tmp_path / "split")
    whole = json.loads((tmp_path / "whole" / "best.json").read_text())
    split = json.loads((tmp_path / "split" / "best.json").read_text())
    assert whole == split
    assert timeless(latest_checkpoint(tmp_path / "whole").state) == timeless(latest_checkpoint(tmp_path / "split").state)


def test_sensor_noise_reevaluates_everyone_and_stays_reproducible(tmp_path):
    cfg = tiny(tmp_path, "fitness.sensor_noise=0.05", "run.generations=3")
    a = evolve(cfg, tmp_path / "n1", quiet=True)
    b = evolve(tiny(tmp_path, "fitness.sensor_noise=0.05", "run.generations=3", "parallel.workers=2"),
               tmp_path / "n2", quiet=True)
    assert rows(tmp_path / "n1") == rows(tmp_path / "n2")
    evals = [int(r.split(",")[1]) for r in rows(tmp_path / "n1")[1:]]
    assert evals == [40, 40, 40, 40]
    assert a.best == b.best


@pytest.mark.parametrize("method", ["double_tournament"])
def test_double_tournament_run_is_deterministic(tmp_path, method):
    a = evolve(tiny(tmp_path, f"selection.method={method}", "run.generations=3"), tmp_path / "d1", quiet=True)
    b = evolve(tiny(tmp_path, f"selection.method={method}", "run.generations=3"), tmp_path / "d2", quiet=True)
    assert rows(tmp_path / "d1") == rows(tmp_path / "d2") and a.best == b.best
