"""selection.method = "nsga2": DEAP's NSGA-II on (fitness, collisions per minute) in the robot world."""

import json

import numpy as np
import pytest

from gpvac.cli import main
from gpvac.evolve import EvaluationPool, Problem, evolve, latest_checkpoint, resume
from gpvac.primitives import parse_program
from tests.evolve._tiny import tiny_config

ROBOT = ("fitness.primitive_set=vacuum-2", "fitness.world=robot", "fitness.robot_minutes=0.3",
         "fitness.robot_seeds=2", "fitness.function=auc", "selection.method=nsga2", "population.size=8",
         "selection.tournament_size=3", "elitism.hall_of_fame=4", "run.generations=2")


@pytest.mark.parametrize("overrides, words", [
    (["selection.objectives=[\"fitness\"]"], ["one objective", "tournament"]),
    (["fitness.world=grid"], ["world = \"robot\"", "grid"]),
    (["population.size=10"], ["multiple of 4", "size = 12"]),
], ids=["one-objective", "grid-world", "size-not-multiple-of-4"])
def test_nsga2_refusals(tmp_path, capsys, overrides, words):
    path = tmp_path / "c.toml"
    path.write_text("[run]\nname = \"n\"\n[rooms]\ntrain = [\"empty_rectangle\"]\n")
    sets = [x for o in ROBOT + tuple(overrides) for x in ("--set", o)]
    assert main(["evolve", str(path), "--out", str(tmp_path / "r"), *sets]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gpvac: error: ") and err.count("\n") == 1
    for w in words:
        assert w in err
    assert not (tmp_path / "r").exists()


def _dominates(a, b):
    return a[0] >= b[0] and a[1] <= b[1] and (a[0] > b[0] or a[1] < b[1])


def test_nsga2_run_keeps_the_front_and_counts_collisions(tmp_path):
    cfg = tiny_config(tmp_path, *ROBOT)
    out = evolve(cfg, tmp_path / "run", quiet=True, progress_bar=False)
    state = latest_checkpoint(out.run_dir).state
    assert len(state.population) == 8 and all(len(e) == 3 for e in state.population)
    front = json.loads((out.run_dir / "front.json").read_text())["front"]
    assert (out.run_dir / "front.png").read_bytes().startswith(b"\x89PNG")
    pop = [(e[1], e[2]) for e in state.population]
    for f in front:  # nothing in the last population dominates a front member
        assert not any(_dominates(p, (f["fitness"], f["collisions_per_min"])) for p in pop)
    for e in state.population:  # and every non-dominated program is on the front
        if not any(_dominates(p, (e[1], e[2])) for p in pop):
            assert e[0] in {f["program"] for f in front}
    # the objectives are the robot's: re-scored, fitness and collisions per minute agree
    problem = Problem(cfg)
    texts = [f["program"] for f in front]
    with EvaluationPool(problem.spec, 1) as pool:
        got = pool.evaluate([parse_program(t, cfg.primitive_set) for t in texts], 0, "robot")
    assert got.shape == (len(texts), 2)
    np.testing.assert_array_equal(got, [[f["fitness"], f["collisions_per_min"]] for f in front])
    from gpvac.robot.situated import SituatedEvaluator

    res = SituatedEvaluator(problem.spec.robot.cases(problem.train_rooms), minutes=0.3).evaluate(
        [parse_program(texts[0], cfg.primitive_set)])
    assert got[0, 1] == pytest.approx(res.collisions[0].mean() / 0.3)


def test_nsga2_resume_is_the_uninterrupted_run(tmp_path):
    cfg = tiny_config(tmp_path, *ROBOT, "run.generations=3")
    straight = evolve(cfg, tmp_path / "a", quiet=True, progress_bar=False)
    evolve(cfg.replace("run", generations=1), tmp_path / "b", quiet=True, progress_bar=False)
    resumed = resume(tmp_path / "b", generations=3, quiet=True, progress_bar=False)
    a, b = latest_checkpoint(straight.run_dir).state, latest_checkpoint(resumed.run_dir).state
    assert a.generation == b.generation == 3
    assert a.population == b.population and a.hall_of_fame == b.hall_of_fame and a.best == b.best


def test_nsga2_resume_refuses_an_edited_objective(tmp_path):
    import warnings

    from tests.evolve._tiny import edit_newest

    cfg = tiny_config(tmp_path, *ROBOT)
    out = evolve(cfg, tmp_path / "run", quiet=True, progress_bar=False)

    def change(data):  # the best program's collisions per minute, wherever it is recorded
        text = data["hall_of_fame"][0][0]
        for e in data["hall_of_fame"] + data["population"]:
            if e[0] == text:
                e[2] += 0.5

    edit_newest(out.run_dir, change)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        resumed = resume(out.run_dir, generations=3, quiet=True, progress_bar=False)
    assert any("records objectives" in str(w.message) for w in caught)  # skipped for the older one
    assert resumed.generation == 3


def test_robot_seeds_and_starts_with_noise_on_are_separate_cases(tmp_path):
    # 2 world seeds x 2 start poses per training room, noise on: four cases a room, and a
    # program's fitness is their mean (the collisions column too)
    cfg = tiny_config(tmp_path, *ROBOT, "fitness.robot_starts=2", "fitness.robot_noise=true")
    problem = Problem(cfg)
    cases = problem.spec.robot.cases(problem.train_rooms)
    assert len(cases) == 4
    assert len({(c.seed, c.start) for c in cases}) == 4 and len({c.seed for c in cases}) >= 2
    from gpvac.robot.situated import SituatedEvaluator

    prog = parse_program("if_obstacle_ahead(turn_random, forward)", cfg.primitive_set)
    res = SituatedEvaluator(cases, minutes=0.3, noise=True).evaluate([prog])
    assert len(set(res.auc[0].tolist())) > 1  # the cases differ
    with EvaluationPool(problem.spec, 1) as pool:
        got = pool.evaluate([prog], 0, "robot")
    assert got[0, 0] == pytest.approx(res.auc[0].mean()) and got[0, 1] == pytest.approx(res.collisions[0].mean() / 0.3)
