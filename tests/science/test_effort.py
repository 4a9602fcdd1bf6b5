"""Koza's computational effort, checked against hand-computed values."""

import math

import pytest

from gpvac.science import computational_effort, runs_needed


def test_runs_needed():
    assert runs_needed(1.0) == 1
    assert math.isinf(runs_needed(0.0))
    assert runs_needed(0.5) == 7          # ceil(ln 0.01 / ln 0.5) = ceil(6.64)
    assert runs_needed(0.9) == 2          # ceil(ln 0.01 / ln 0.1) = 2


def test_effort_by_hand():
    # 10 runs of M = 100: successes first at generations 2, 2, 3, 5; six runs never succeed.
    first = [2, 2, 3, 5, None, None, None, None, None, None]
    e = computational_effort(first, population_size=100, generations=6)
    # P: i=2 -> 0.2 (R=21, I=100*3*21=6300); i=3 -> 0.3 (R=13, I=5200); i=5 -> 0.4 (R=10, I=6000)
    curve = {i: (p, work) for i, p, work in e.curve}
    assert curve[2] == (0.2, 6300) and curve[3] == (0.3, 5200) and curve[5] == (0.4, 6000)
    assert math.isinf(curve[0][1]) and math.isinf(curve[1][1])
    assert (e.effort, e.generation, e.probability, e.runs_needed) == (5200, 3, 0.3, 13)
    assert (e.runs, e.successes) == (10, 4)


def test_all_runs_succeed_at_once():
    e = computational_effort([0, 0, 0], population_size=1000)
    assert (e.effort, e.generation, e.runs_needed) == (1000, 0, 1)


def test_no_success_is_infinite_and_bad_input_refused():
    e = computational_effort([None, None], population_size=50, generations=51)
    assert math.isinf(e.effort) and e.generation is None and e.successes == 0
    with pytest.raises(ValueError):
        computational_effort([], 10)
    with pytest.raises(ValueError):
        computational_effort([1], 10, z=1.0)


def test_first_success_reads_a_finished_run(tmp_path):
    import json

    from gpvac.science import first_success

    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "best.json").write_text(json.dumps({"program": "mow", "primitive_set": "lawnmower",
                                                                 "fitness": 64.0, "solved_generation": 17}))
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "best.json").write_text(json.dumps({"program": "mow", "primitive_set": "lawnmower",
                                                                 "fitness": 60.0}))
    runs = [first_success(tmp_path / "a"), first_success(tmp_path / "b")]
    assert runs == [17, None]
    assert computational_effort(runs, 1000, generations=51).effort == 1000 * 18 * runs_needed(0.5)
