"""Programs with ADFs: text, config, branch-typed crossover, the kernel against the reference,
exact resume, Koza's selection, and the refusals a user meets."""

import json
import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gpvac.errors import ConfigError, ProgramError
from gpvac.evolve import Evolver, evolve, load_config, resume
from gpvac.evolve.run.checkpoint import latest_checkpoint
from gpvac.primitives import format_program, parse_program

ROOT = Path(__file__).resolve().parents[2]
ADF_TOML = ROOT / "experiments" / "lawnmower_adf.toml"
SET = "lawnmower-1.adfs.0.1"


def adf_config(tmp_path, *overrides, text=None):
    path = tmp_path / "adf.toml"
    path.write_text(text if text is not None else ADF_TOML.read_text())
    return load_config(path, list(overrides))


# -- program text -----------------------------------------------------------------------------

def test_adf_text_round_trips_and_the_header_names_the_set(tmp_path):
    text = "branches(progn2(mow, left), frog(v8a(arg0, vec(1,2))), progn2(adf0, adf1(vec(3,4))))"
    prog = parse_program(text, SET)
    assert format_program(prog) == text
    path = tmp_path / "p.txt"
    path.write_text(f"; primitive-set: {SET}\n{text}\n")
    from gpvac.primitives.files import load_any_program

    assert load_any_program(path) == prog


@pytest.mark.parametrize("text, says", [
    ("branches(adf1(mow), mow, mow)", "later branch"),
    ("branches(mow, adf1(mow), mow)", "calls itself"),
    ("branches(arg0, mow, mow)", "adf0 takes 0 argument"),
    ("branches(mow, mow, arg0)", "takes no arguments"),
    ("branches(mow, mow)", "takes 3 arguments"),
    ("branches(mow, mow, branches(mow, mow, mow))", "only be the program's root"),
])
def test_parser_refuses_programs_no_reader_could_run(text, says):
    with pytest.raises(ProgramError, match=says):
        parse_program(text, SET)


# -- config --------------------------------------------------------------------------------------

def _edited(old, new):
    text = ADF_TOML.read_text()
    assert old in text
    return text.replace(old, new)


@pytest.mark.parametrize("old, new, says", [
    ('calls = ["adf0"]', 'calls = ["adf1"]', r"\[branches.adf1\]: calls: adf1 calls itself"),
    ('calls = []', 'calls = ["adf1"]', r"\[branches.adf0\]: calls: 'adf1' is a later branch"),
    ('terminals = ["left", "mow", "vec"]\ncalls = []', 'terminals = ["left", "mow", "vec", "arg0"]\ncalls = []',
     r"\[branches.adf0\]: terminals: 'arg0', but adf0 has arguments = 0"),
    ('terminals = ["left", "mow", "vec"]\ncalls = []', 'terminals = []\ncalls = []',
     r"\[branches.adf0\]: terminals is empty"),
    ('[branches.rpb]', '[branches.rbp]', r"\[branches.rbp\]: ADFs are named adf0, adf1"),
    ('functions = ["v8a", "progn2"]', 'functions = ["v8a", "progn3"]', r"'progn3' is not a function"),
])
def test_config_refuses_bad_architectures_with_the_branch_and_key(tmp_path, old, new, says):
    with pytest.raises(ConfigError, match=says) as err:
        adf_config(tmp_path, text=_edited(old, new))
    assert "adf.toml" in str(err.value)


def test_vacuum_config_with_adfs_is_refused_clearly(tmp_path):
    text = _edited('primitive_set = "lawnmower"\nfunction = "mowed"', 'primitive_set = "vacuum"')
    text = text.replace("target_fitness = 64.0", "").replace("[lawn]", "[rooms]\ntrain = [\"bedroom\"]\n\n[lawn]")
    with pytest.raises(ConfigError, match="ADFs run only with primitive_set = 'lawnmower'"):
        adf_config(tmp_path, text=text)


def test_cli_bad_branch_is_one_located_line_and_exit_2(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text(_edited('calls = []', 'calls = ["adf0"]'))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    res = subprocess.run([sys.executable, "-m", "gpvac", "evolve", str(path), "--out", str(tmp_path / "r")],
                         capture_output=True, text=True, env=env, timeout=120)
    assert res.returncode == 2
    assert res.stderr.strip().splitlines() == [
        f"gpvac: error: {path}: [branches.adf0]: calls: adf0 calls itself; ADFs may not recurse"]
    assert not (tmp_path / "r").exists()


def test_vacuum_program_with_adfs_is_refused_before_the_robot_moves(tmp_path):
    prog = tmp_path / "vac_adf.txt"
    prog.write_text("; primitive-set: vacuum-1.adfs.0\nbranches(forward, prog2(adf0, turn_left))\n")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    for args in (["simulate", str(prog), "--room", "bedroom"],
                 ["deploy", str(prog), "--port", str(tmp_path / "no-such-port"), "--room", "bedroom"],
                 ["run", str(prog), "--room", "bedroom"]):
        res = subprocess.run([sys.executable, "-m", "gpvac", *args], capture_output=True, text=True,
                             env=env, timeout=120)
        assert res.returncode == 2, (args, res.stderr)
        assert "ADFs run only on the lawnmower set" in res.stderr, (args, res.stderr)
        assert "no-such-port" not in res.stderr  # refused before any connection


# -- evolution -----------------------------------------------------------------------------------

def test_crossover_is_branch_typed_and_respects_the_height_limit(tmp_path):
    cfg = adf_config(tmp_path, "population.size=60", "variation.max_height=8",
                     "variation.mutation_probability=0.3", "variation.mutation=[\"uniform\", \"shrink\"]")
    ev = Evolver(cfg)
    tb, ads = ev.toolbox, ev.deap_set
    random.seed(3)
    pop = tb.population(n=60)
    owners = [{id(o) for o in ds.deap.mapping.values()} for ds in ads.branch_sets]
    for _ in range(300):
        a, b = (tb.clone(x) for x in random.sample(pop, 2))
        a, b = tb.mate(a, b)
        (a,) = tb.mutate(a)
        for child in (a, b):
            for k, tree in enumerate(child.branches):
                assert tree.height <= 8
                foreign = [n.name for n in tree if n.arity and id(n) not in owners[k]]
                assert not foreign, (k, foreign)  # every function node comes from branch k's own set
                assert not (k == 0 and any(n.name in ("frog", "arg0", "adf0", "adf1") for n in tree))
        pop[random.randrange(60)] = a


def test_adf_run_resumes_exactly_and_checkpoints_all_branches(tmp_path):
    over = ["population.size=60", "run.generations=5", "run.target_fitness=none", "lawn.cols=12",
            "lawn.max_moves=150", "lawn.max_turns=150"]
    evolve(adf_config(tmp_path, *over), tmp_path / "whole", quiet=True)
    evolve(adf_config(tmp_path, *over[:1], "run.generations=2", *over[2:]), tmp_path / "split", quiet=True)
    resume(tmp_path / "split", generations=5, quiet=True)
    whole = json.loads((tmp_path / "whole" / "best.json").read_text())
    assert whole == json.loads((tmp_path / "split" / "best.json").read_text())
    assert whole["primitive_set"]["id"] == SET and whole["program"].startswith("branches(")
    state = latest_checkpoint(tmp_path / "whole").state
    assert all(text.startswith("branches(") for text, _ in state.population)
    again = Evolver(adf_config(tmp_path, *over), state)
    assert [format_program(p) for p, _ in again.hall_of_fame()] == [t for t, _ in state.hall_of_fame]


def test_koza_overselection_draws_80_percent_from_the_best_320():
    from gpvac.evolve.gp.koza_selection import select_fitness_proportionate

    class Ind:
        def __init__(self, f):
            self.fitness = type("F", (), {"values": (f,)})()

    rng = random.Random(1)
    pop = [Ind(float(rng.randint(0, 63))) for _ in range(1000)]
    rank = {id(x): r for r, x in enumerate(sorted(pop, key=lambda i: -i.fitness.values[0]))}
    random.seed(7)
    chosen = select_fitness_proportionate(pop, 20000, target=64.0, top=320, share=0.8)
    top_share = np.mean([rank[id(x)] < 320 for x in chosen])
    assert 0.79 < top_share < 0.81
    # without over-selection the top group gets its share of adjusted fitness 1 / (1 + 64 - f)
    adjusted = {id(x): 1.0 / (1.0 + 64.0 - x.fitness.values[0]) for x in pop}
    mass = sum(a for i, a in adjusted.items() if rank[i] < 320) / sum(adjusted.values())
    flat = select_fitness_proportionate(pop, 20000, target=64.0, top=0)
    assert abs(np.mean([rank[id(x)] < 320 for x in flat]) - mass) < 0.015
    assert abs(mass - 0.8) > 0.05


def test_koza_selection_run_is_deterministic(tmp_path):
    over = ["population.size=50", "run.generations=3", "selection.method=fitness_proportionate",
            "selection.over_selection=on", "selection.over_selection_top=16"]
    a = evolve(adf_config(tmp_path, *over), tmp_path / "k1", quiet=True)
    b = evolve(adf_config(tmp_path, *over), tmp_path / "k2", quiet=True)
    assert a.best == b.best
    assert (tmp_path / "k1" / "logbook.csv").read_text().count("\n") == (tmp_path / "k2" / "logbook.csv").read_text().count("\n")


def test_a_lawn_target_above_its_squares_is_refused(tmp_path):
    with pytest.raises(ConfigError, match=r"target_fitness = 64 is above the lawn's 32 squares.*"
                                          r"set run.target_fitness = 32"):
        adf_config(tmp_path, "lawn.cols=4")
    assert adf_config(tmp_path, "lawn.cols=4", "run.target_fitness=32").lawn.cols == 4
