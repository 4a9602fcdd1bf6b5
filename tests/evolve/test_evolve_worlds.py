"""[fitness] world = grid | robot | staged: config refusals, staged ranking, exact resume."""

import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from gpvac.cli import main
from gpvac.evolve import evolve, list_checkpoints, load_config
from gpvac.evolve.run.checkpoint import read_checkpoint
from gpvac.primitives import parse_program

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "experiments" / "quickstart.toml"
LAWN = ROOT / "experiments" / "lawnmower.toml"

TINY = """
[run]
name = "tiny"
seed = 5
generations = {generations}

[population]
size = {size}
init_max_height = 4

[variation]
max_height = 10

[elitism]
elites = 2

[checkpoint]
keep = 10

[fitness]
world = "{world}"
staged_k = 4
robot_minutes = 0.3
robot_seeds = 1

[rooms]
train = ["empty_rectangle", "bedroom"]
held_out = ["narrow_gap"]

[parallel]
workers = {workers}
"""


def tiny(tmp_path, world, generations=3, workers=1, name="tiny.toml"):
    path = tmp_path / name
    size = 16 if world == "robot" else 30  # everyone on the robot: keep it small
    path.write_text(TINY.format(world=world, generations=generations, workers=workers, size=size))
    return path


def logbook_rows(run_dir):
    """logbook.csv without the seconds column (the only one that is not reproducible)."""
    return [line.rsplit(",", 1)[0] for line in (run_dir / "logbook.csv").read_text().splitlines()]


@pytest.mark.parametrize("args, words", [
    ([str(LAWN), "--set", "fitness.world=robot"], ["[fitness] world = 'robot'", "vacuum", "lawnmower-1"]),
    ([str(QUICKSTART), "--set", "fitness.world=staged", "--set", "fitness.staged_k=301"],
     ["staged_k = 301", "[population] size = 300"]),
    ([str(QUICKSTART), "--set", "fitness.robot_minutes=0"], ["robot_minutes = 0", "at least"]),
    ([str(QUICKSTART), "--set", "fitness.robot_minutes=-3"], ["robot_minutes = -3", "at least"]),
    ([str(QUICKSTART), "--set", "fitness.robot_minutes=100000"], ["robot_minutes = 100000", "at most 60"]),
    ([str(QUICKSTART), "--set", "fitness.robot_seeds=0"], ["robot_seeds = 0", "at least 1"]),
    ([str(QUICKSTART), "--set", "fitness.world=moon"], ["world = \"moon\"", "grid, robot, staged"]),
    ([str(QUICKSTART), "--set", "fitness.world=robot", "--set", "fitness.robot_early_stop=window",
      "--set", "fitness.robot_early_stop_window=0"], ["robot_early_stop_window = 0 s", "more than 0"]),
    ([str(QUICKSTART), "--set", "fitness.world=robot", "--set", "fitness.robot_early_stop=window",
      "--set", "fitness.robot_minutes=1", "--set", "fitness.robot_early_stop_window=90"],
     ["robot_early_stop_window = 90 s", "robot_minutes x 60 = 60 s"]),
    ([str(QUICKSTART), "--set", "fitness.world=robot", "--set", "fitness.robot_early_stop=soon"],
     ["robot_early_stop", "off, saturated, window"]),
], ids=["lawnmower-robot", "k-above-population", "minutes-0", "minutes-negative", "minutes-huge",
        "seeds-0", "unknown-world", "stop-window-0", "stop-window-too-long", "stop-unknown"])
def test_world_refusals_are_located_and_exit_2(args, words, capsys, tmp_path):
    assert main(["evolve", *args, "--out", str(tmp_path / "run")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gpvac: error: ") and len(err.strip().splitlines()) == 1, err
    for w in words:
        assert w in err, (w, err)
    assert not (tmp_path / "run").exists()  # nothing was started, nothing written


def test_list_keys_documents_the_world_keys(capsys):
    assert main(["evolve", "--list-keys"]) == 0
    out = capsys.readouterr().out
    for k in ("world = \"grid\"", "robot_minutes", "robot_seeds", "robot_starts", "robot_noise",
              "staged_k", "held_out_robot_minutes"):
        assert k in out, k


def test_staged_ranks_every_robot_scored_program_above_grid_only_ones(tmp_path):
    from gpvac.robot.situated import SituatedEvaluator, situated_cases

    cfg = load_config(tiny(tmp_path, "staged", generations=3))
    run = tmp_path / "run"
    evolve(cfg, run, quiet=True)
    states = {g: read_checkpoint(p).state for p in list_checkpoints(run) for g in [int(p.stem[-6:])]}
    for g in range(1, 4):
        before, after = states[g - 1], states[g]
        scored = [e for e in before.population if e[2] is not None]
        assert 1 <= len({e[0] for e in scored}) <= len(before.population)
        # the elites of generation g are the best robot-scored programs of g - 1, by robot fitness,
        # even where a grid-only program has a higher grid fitness
        best_robot = sorted(scored, key=lambda e: e[2], reverse=True)
        assert [e[0] for e in after.population[:2]] == [e[0] for e in best_robot[:2]]
        assert all(e[2] is not None for e in after.population[:2])
        rows = after.logbook[g]
        assert rows["world"] == "staged" and rows["robot_evals"] <= 4
    # the hall of fame: every robot-scored entry before every grid-only one
    tiers = [e[2] is not None for e in states[3].hall_of_fame]
    assert tiers == sorted(tiers, reverse=True)
    best = json.loads((run / "best.json").read_text())
    assert best["world"] == "robot" and best["robot_fitness"]["staged_k"] == 4
    # best.json's fitness is the program's robot fitness: the situated evaluator says so
    room_cases = situated_cases(load_rooms(cfg), 1, 1, base_seed=cfg.rooms.seed)
    res = SituatedEvaluator(room_cases, minutes=0.3).evaluate([parse_program(best["program"], "vacuum")])
    assert res.fitness("coverage")[0] == pytest.approx(best["fitness"], abs=1e-12)
    header = (run / "logbook.csv").read_text().splitlines()[0].split(",")
    assert header[-5:] == ["robot_evals", "robot_best", "robot_mean", "world", "seconds"]


def load_rooms(cfg):
    from gpvac.evolve.evaluation.problem import Problem

    return Problem(cfg).train_rooms


@pytest.mark.parametrize("world", ["robot", "staged"])
def test_robot_and_staged_runs_resume_exactly_with_any_worker_count(tmp_path, world):
    ref = tmp_path / "ref"
    evolve(load_config(tiny(tmp_path, world, generations=3, workers=2)), ref, quiet=True)
    best = json.loads((ref / "best.json").read_text())
    assert best["world"] == "robot"
    assert all(r.endswith(f",{world}") for r in logbook_rows(ref)[1:])
    # a copy of the run folder cut back to generation 1, resumed in one process, ends the same
    cut = tmp_path / "cut"
    shutil.copytree(ref, cut)
    for p in list_checkpoints(cut):
        if int(p.stem[-6:]) > 1:
            p.unlink()
    (cut / "best.json").unlink()
    assert main(["resume", str(cut), "--workers", "1", "--quiet"]) == 0
    assert logbook_rows(cut) == logbook_rows(ref)
    assert json.loads((cut / "best.json").read_text()) == best


def test_resuming_a_grid_run_as_robot_is_refused_and_loses_nothing(tmp_path, capsys):
    cfg_path = tiny(tmp_path, "grid", generations=1)
    run = tmp_path / "run"
    evolve(load_config(cfg_path), run, quiet=True)
    before = {p.name: p.read_bytes() for p in run.iterdir()}
    assert main(["resume", str(run), "--set", "fitness.world=robot"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gpvac: error: --set fitness.world=robot") and "fitness.world" in err
    assert "'grid'" in err and "gpvac evolve" in err
    assert main(["evolve", str(cfg_path), "--out", str(run), "--set", "fitness.world=robot"]) == 2
    err = capsys.readouterr().err
    assert "holds a different run" in err and "fitness.world" in err
    assert {p.name: p.read_bytes() for p in run.iterdir()} == before
    # a key that does not change results may change on resume
    assert main(["resume", str(run), "--generations", "2", "--set", "parallel.workers=1", "--quiet"]) == 0
    assert len(logbook_rows(run)) == 4


def test_closing_table_has_a_robot_column_for_held_out_rooms(tmp_path):
    cfg = load_config(tiny(tmp_path, "grid", generations=1), ["rooms.held_out_robot_minutes=0.5"])
    out = evolve(cfg, tmp_path / "run", quiet=True)
    lines = out.table.splitlines()
    assert "robot, held-out (0.5 min)" in lines[0]
    rows = [re.split(r"\s{2,}", line.strip()) for line in lines[1:] if "%" in line]
    kinds = {r[0]: r[1] for r in rows}
    for name in ("evolved best", "north_south"):  # the table says which rows are programs ...
        assert kinds[name] == "grid program", (name, out.table)
    for name in ("North/South (robot)", "Concentric Squares", "random bounce"):  # ... and strategies
        assert kinds[name] == "robot strategy", (name, out.table)
    assert "grid program:" in lines[-1] and "robot strategy:" in lines[-1]
    cells = {r[0]: r[-1].split()[0] for r in rows}
    for v in cells.values():
        assert 0.0 < float(v) <= 100.0
    assert np.isfinite(float(cells["Concentric Squares"]))


def _run_in_process(cfg, memo: bool):
    """(timeless logbook, best, programs scored, memo hits) of ``cfg`` run by ask/tell here."""
    from gpvac.evolve.evaluation.problem import Problem
    from gpvac.evolve.run.evolver import Evolver

    scorer = Problem(cfg).evaluator()
    ev = Evolver(cfg, memo=memo)
    scored = 0
    while not ev.done:
        programs = ev.ask()
        scored += len(programs)
        ev.tell(scorer.fitness(programs.encoded, ev.eval_seed, "robot") if len(programs) else [])
    rows = [{k: v for k, v in r.items() if k != "seconds"} for r in ev.logbook]
    return rows, ev.best, scored, ev.memo_hits


def test_robot_runs_score_a_program_once_and_give_the_run_without_the_memo(tmp_path):
    """A child identical to a program scored earlier in the run is not simulated again: the run
    simulates fewer programs and its logbook (evaluation counts included) and best are those
    of the run that simulates every one."""
    path = tmp_path / "memo.toml"
    path.write_text(TINY.format(world="robot", generations=6, workers=1, size=30))
    cfg = load_config(path, ["fitness.primitive_set=vacuum-4", "fitness.robot_minutes=1"])
    with_memo = _run_in_process(cfg, memo=True)
    without = _run_in_process(cfg, memo=False)
    assert with_memo[0] == without[0] and with_memo[1] == without[1]
    assert without[3] == 0 and with_memo[3] > 0
    assert with_memo[2] + with_memo[3] == without[2]
