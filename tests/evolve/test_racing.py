"""[fitness] robot_racing: two rounds of robot fitness, exact for the programs that go on,
and a real run that is killed and resumed ends as if left alone."""

import json
import signal

import numpy as np
import pytest

from gpvac.errors import ConfigError
from gpvac.evolve import evolve, load_config
from gpvac.evolve.evaluation.pool import EvaluationPool
from gpvac.evolve.evaluation.problem import Problem
from gpvac.evolve.evaluation.racing import Racer, race_threshold
from gpvac.primitives import get_primitive_set
from gpvac.primitives.random_programs import random_program

from test_evolve_kill import gpvac, timeless_rows, wait_for_generation

RACED = """
[run]
name = "raced"
seed = 4
generations = {generations}

[population]
size = 24
init_max_height = 4

[variation]
max_height = 10

[elitism]
elites = 2

[checkpoint]
keep = 3

[fitness]
world = "robot"
primitive_set = "vacuum-3"
robot_minutes = 0.4
robot_seeds = 2
robot_racing = {racing}

[rooms]
train = ["empty_rectangle", "bedroom"]
held_out = ["narrow_gap"]

[parallel]
workers = 1
"""


def raced_config(tmp_path, generations=4, racing="true", extra=()):
    path = tmp_path / "raced.toml"
    path.write_text(RACED.format(generations=generations, racing=racing))
    return load_config(path, list(extra))


def test_a_race_gives_the_full_floats_to_those_that_go_on_and_the_first_half_mean_to_the_rest(tmp_path):
    cfg = raced_config(tmp_path)
    problem = Problem(cfg)
    pset = get_primitive_set("vacuum-3")
    rng = np.random.default_rng(3)
    programs = [random_program(pset, rng, max_height=4) for _ in range(12)]
    texts = [str(p) for p in programs]
    with EvaluationPool(problem.spec, 1) as pool:
        full = pool.evaluate(programs, 0, "robot")
        racer = Racer(problem.spec.robot.n_cases(problem.train_rooms))
        assert racer.n_cases == 4 and racer.first == (0, 2) and racer.second == (1, 3)
        first = pool.evaluate(programs, 0, "robot", cases=racer.first).mean(axis=1)
        threshold = float(np.median(full))
        raced = racer.fitness(pool, programs, texts, threshold)
        assert racer.fitness(pool, programs, texts, None).tolist() == full.tolist()  # in full: the same floats
    went_on = first >= threshold
    assert 0 < went_on.sum() < len(programs)
    assert raced[went_on].tolist() == full[went_on].tolist()
    assert raced[~went_on].tolist() == first[~went_on].tolist()
    assert racer.stopped == int((~went_on).sum())
    # round one on 12 programs x 2 cases, round two on those that went on x 2; the call in full
    # scores only the programs that stopped (on all 4 cases), the others' floats are kept
    stopped = int((~went_on).sum())
    assert racer.case_runs == 12 * 2 + (12 - stopped) * 2 + stopped * 4
    assert racer.case_runs_full == 12 * 4  # what a run without racing simulates: each program once, in full
    assert "saved" in racer.summary()


def test_the_threshold_is_a_quantile_of_the_last_generation():
    assert race_threshold(np.array([]), 0.5) is None
    assert race_threshold(np.array([0.1, 0.4, 0.2, 0.3]), 0.5) == 0.2
    assert race_threshold(np.array([0.1, 0.4, 0.2, 0.3]), 0.25) == 0.3


def test_a_raced_run_saves_case_runs_and_says_so(tmp_path, capsys):
    cfg = raced_config(tmp_path, generations=4)
    outcome = evolve(cfg, tmp_path / "run")
    err = capsys.readouterr()
    line = [x for x in (err.out + err.err).splitlines() if x.startswith("racing:")]
    assert line, err
    saved = int(line[0].split("(")[1].split("%")[0])
    assert saved > 10
    assert outcome.racing["case_runs"] < 0.9 * outcome.racing["case_runs_full"]
    assert 0 < outcome.racing["stopped"] < outcome.racing["raced"]
    best = json.loads((tmp_path / "run" / "best.json").read_text())
    assert best["fitness"] == pytest.approx(outcome.best["fitness"])


def test_a_raced_run_sigkilled_then_resumed_equals_the_run_left_alone(tmp_path):
    """The race's decisions come from pure scores and the checkpointed population, so a run
    whose scores are forgotten (killed, resumed) decides the same."""
    cfg_path = tmp_path / "raced.toml"
    cfg_path.write_text(RACED.format(generations=14, racing="true"))
    ref = tmp_path / "ref"
    evolve(load_config(cfg_path), ref, quiet=True)
    run = tmp_path / "run"
    proc = gpvac("evolve", str(cfg_path), "--out", str(run), "--quiet")
    killed_at = wait_for_generation(run, proc, 4, timeout=240)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    final = gpvac("resume", str(run), "--quiet")
    out, err = final.communicate(timeout=300)
    assert final.returncode == 0, err
    assert killed_at < 14, "the run finished before it could be killed"
    assert timeless_rows(run) == timeless_rows(ref)
    assert json.loads((run / "best.json").read_text()) == json.loads((ref / "best.json").read_text())


@pytest.mark.parametrize("extra, words", [
    (["fitness.world=grid"], "world = \"robot\""),
    (["fitness.robot_racing_keep=0"], "robot_racing_keep = 0"),
    (["selection.method=nsga2", "population.size=24"], "NSGA-II"),
])
def test_a_race_that_cannot_run_is_refused_naming_the_keys(tmp_path, extra, words):
    with pytest.raises(ConfigError, match="robot_racing") as err:
        raced_config(tmp_path, extra=extra)
    assert words in str(err.value)


def test_a_checkpoint_whose_hall_of_fame_holds_first_half_means_resumes(tmp_path):
    """Resuming re-scores the hall of fame; under racing a program that stopped early records its
    first-half mean, which the check accepts (without it the resume would skip every checkpoint)."""
    import warnings

    from gpvac.evolve import list_checkpoints, resume
    from gpvac.evolve.run.checkpoint import read_checkpoint
    from gpvac.primitives import parse_program

    cfg = raced_config(tmp_path, generations=3, extra=["elitism.hall_of_fame=60"])
    run = tmp_path / "run"
    evolve(cfg, run, quiet=True)
    ck = read_checkpoint(list_checkpoints(run)[0])
    problem = Problem(cfg)
    texts = [e[0] for e in ck.state.hall_of_fame]
    with EvaluationPool(problem.spec, 1) as pool:
        full = pool.evaluate([parse_program(t, cfg.primitive_set) for t in texts], 0, "robot")
    recorded = np.array([e[1] for e in ck.state.hall_of_fame])
    assert (recorded != full).any(), "no stopped program in the hall of fame: the test proves nothing"
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        outcome = resume(run, generations=4, quiet=True)
    assert outcome.generation == 4
