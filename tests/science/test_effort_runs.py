"""gpvac effort on two tiny real lawnmower runs, checked against a hand computation."""

import csv
import json
import math
import shutil

import pytest

from gpvac.cli import main

# Koza's lawnmower shrunk so that both runs succeed in a few generations (about 2 s in all).
TINY = ["--set", "population.size=60", "--set", "run.generations=10", "--set", "lawn.rows=5",
        "--set", "lawn.cols=5", "--set", "run.target_fitness=25"]


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("effort") / "lawn"
    assert main(["effort", "--runs", "2", "experiments/lawnmower.toml", "--out", str(out), *TINY]) == 0
    return out, sorted(out.glob("run-*"))


def _first_success_from_logbook(run_dir, target=25.0):
    with (run_dir / "logbook.csv").open() as fh:
        for row in csv.DictReader(fh):
            if float(row["best"]) >= target:
                return int(row["gen"])
    return None


def _hand_effort(first, m, generations, z=0.99):
    best = (math.inf, None)
    for i in range(generations):
        p = sum(1 for g in first if g is not None and g <= i) / len(first)
        if p == 0:
            continue
        r = 1 if p == 1 else math.ceil(math.log(1 - z) / math.log(1 - p))
        if m * (i + 1) * r < best[0]:
            best = (m * (i + 1) * r, i)
    return best


def test_effort_matches_a_hand_computation_from_the_logbooks(runs, capsys):
    out, dirs = runs
    capsys.readouterr()
    assert [d.name for d in dirs] == ["run-00", "run-01"]
    first = [_first_success_from_logbook(d) for d in dirs]
    assert all(g is not None for g in first), "the tiny runs are meant to succeed"
    e_hand, i_hand = _hand_effort(first, 60, 11)
    assert main(["effort", *map(str, dirs), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert (data["effort"], data["generation"]) == (e_hand, i_hand)
    assert [r["first_success"] for r in data["runs"]] == first
    assert [r["seed"] for r in data["runs"]] == [1, 2]          # run.seed + k
    assert data["population"] == 60 and data["generations"] == 11 and data["successes"] == 2
    p = {c["generation"]: c["P"] for c in data["curve"]}
    assert p[min(first)] == 0.5 and p[max(first)] == 1.0
    # the text report: E, i*, the P/R/I table and the small-sample note
    assert main(["effort", *map(str, dirs)]) == 0
    text = capsys.readouterr().out
    assert f"E = {e_hand:,.0f} individuals  (i* = {i_hand}" in text
    assert "P(M,i)" in text and "I(M,i,z)" in text and "Christensen & Oppacher" in text


def test_target_from_the_logbook_agrees_and_a_batch_keeps_finished_runs(runs, capsys):
    out, dirs = runs
    capsys.readouterr()
    assert main(["effort", *map(str, dirs), "--target", "25", "--json"]) == 0
    by_logbook = json.loads(capsys.readouterr().out)
    assert main(["effort", *map(str, dirs), "--json"]) == 0
    assert by_logbook["effort"] == json.loads(capsys.readouterr().out)["effort"]
    assert main(["effort", "--runs", "2", "experiments/lawnmower.toml", "--out", str(out), *TINY]) == 0
    assert capsys.readouterr().out.count("already finished, kept") == 2


def test_refusals(runs, tmp_path, capsys):
    out, dirs = runs
    unfinished = tmp_path / "unfinished"
    shutil.copytree(dirs[0], unfinished)
    (unfinished / "best.json").unlink()
    assert main(["effort", str(dirs[1]), str(unfinished)]) == 2
    assert "gpvac resume" in capsys.readouterr().err
    assert main(["effort", str(dirs[0]), str(dirs[0])]) == 2
    assert "share seeds" in capsys.readouterr().err
    assert main(["effort", str(tmp_path)]) == 2
    assert "not a run folder" in capsys.readouterr().err
    assert main(["effort", "--runs", "2", str(dirs[0])]) == 2
    assert "exactly one run config" in capsys.readouterr().err


def test_bootstrap_resamples_give_koza_e_of_each_resample():
    import numpy as np

    from gpvac.science.effort import _resampled_efforts, computational_effort

    first = [None, None, 3, 7, 7, 12, None, 20, 4, None, 9]
    for seed in range(20):
        idx = np.random.default_rng(seed).integers(0, len(first), size=(1, len(first)))[0]
        want = computational_effort([first[i] for i in idx], 500, generations=25).effort
        got = _resampled_efforts(first, 500, 25, 0.99, 1, np.random.default_rng(seed))[0]
        assert got == want


def test_effort_prints_a_seeded_bootstrap_interval_and_a_ratio(runs, capsys):
    out, dirs = runs
    capsys.readouterr()
    assert main(["effort", *map(str, dirs), "--json", "--bootstrap", "300", "--bootstrap-seed", "4"]) == 0
    a = json.loads(capsys.readouterr().out)
    assert main(["effort", *map(str, dirs), "--json", "--bootstrap", "300", "--bootstrap-seed", "4"]) == 0
    assert json.loads(capsys.readouterr().out) == a  # same runs and seed, same interval
    ci = a["ci"]
    assert ci["resamples"] == 300 and ci["low"] <= a["effort"] <= ci["high"]
    assert main(["effort", str(dirs[0]), "--against", *map(str, dirs), "--bootstrap", "200"]) == 0
    text = capsys.readouterr().out
    assert "95% bootstrap interval" in text and "E / E_against = " in text
    assert "Christensen & Oppacher" in text
