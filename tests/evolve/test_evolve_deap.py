"""The DEAP boundary: trees <-> programs without eval, limits, the toolbox, the hall of fame."""

import copy
import operator
import random

import numpy as np
import pytest
from deap import gp, tools

from gpvac.errors import ProgramError
from gpvac.evolve import config_from_dict
from gpvac.evolve.gp.deap_types import Individual, deap_set
from gpvac.evolve.gp.toolbox import build_toolbox
from gpvac.primitives import LAWNMOWER, VACUUM, VACUUM2, format_program, parse_program
from gpvac.primitives.random_programs import random_program


@pytest.mark.parametrize("pset", [VACUUM, VACUUM2, LAWNMOWER], ids=lambda p: p.id)
def test_tree_text_is_program_text_and_round_trips_without_draws(pset):
    ds = deap_set(pset)
    rng = np.random.default_rng(5)
    for _ in range(200):
        prog = random_program(pset, rng, max_height=7)
        before = random.getstate()
        tree = ds.to_tree(prog)
        assert random.getstate() == before  # building a tree from text never draws
        assert str(tree) == format_program(prog)
        assert ds.to_program(tree) == prog
        back, text, height = ds.describe(tree)
        assert (back, text, height) == (prog, str(tree), tree.height)
        assert tree.height == gp.PrimitiveTree.height.fget(tree) == prog.height  # the fast height is DEAP's


def test_parsed_checkpoint_text_never_reaches_eval():
    ds = deap_set(VACUUM)
    with pytest.raises(ProgramError, match="unknown primitive '__import__'"):
        ds.to_tree(parse_program("prog2(forward, __import__)", VACUUM))


def test_lawnmower_constants_are_vec_and_copy_cheaply():
    ds = deap_set(LAWNMOWER)
    tree = ds.to_tree(parse_program("frog(v8a(vec(1,2), vec(7,0)))", LAWNMOWER))
    assert str(tree) == "frog(v8a(vec(1,2), vec(7,0)))"
    tree.fitness.values = (3.0,)
    twin = copy.deepcopy(tree)
    assert twin == tree and twin.fitness.values == (3.0,) and twin.fitness is not tree.fitness
    del twin.fitness.values
    assert tree.fitness.valid


def _config(**sections):
    data = {"run": {"name": "t", "seed": 1}, "population": {"size": 40},
            "rooms": {"train": ["empty_rectangle"]}}
    for k, v in sections.items():
        data.setdefault(k, {}).update(v)
    return config_from_dict(data)


def test_static_height_limit_holds_for_every_child():
    cfg = _config(variation={"max_height": 6, "mutation": ["uniform", "insert", "node_replacement", "shrink"]},
                  population={"init_max_height": 6})
    tb, _ = build_toolbox(cfg)
    random.seed(3)
    pop = tb.population(n=60)
    for _ in range(30):
        a, b = random.sample(pop, 2)
        for child in tb.mate(copy.deepcopy(a), copy.deepcopy(b)) + tb.mutate(copy.deepcopy(a)):
            assert child.height <= 6


def test_size_limit_and_leaf_biased_crossover():
    cfg = _config(variation={"max_size": 25, "crossover": "leaf_biased"}, population={"init_max_height": 3})
    tb, _ = build_toolbox(cfg)
    random.seed(4)
    pop = tb.population(n=40)
    for _ in range(50):
        a, b = random.sample(pop, 2)
        for child in tb.mate(copy.deepcopy(a), copy.deepcopy(b)):
            assert len(child) <= max(25, len(a), len(b))


def test_double_tournament_prefers_small_programs():
    cfg = _config(selection={"method": "double_tournament", "parsimony_size": 2.0, "tournament_size": 1})
    tb, ds = build_toolbox(cfg)
    small = ds.to_tree(parse_program("forward", VACUUM))
    big = ds.to_tree(parse_program("prog3(forward, forward, prog2(turn_left, forward))", VACUUM))
    for ind in (small, big):
        ind.fitness.values = (1.0,)
    random.seed(0)
    picked = tb.select([small, big] * 10, 200)
    assert sum(len(p) == 1 for p in picked) > 150


def test_hall_of_fame_rebuilds_in_the_same_order():
    ds = deap_set(VACUUM)
    rng = np.random.default_rng(2)
    hof = tools.HallOfFame(6, similar=operator.eq)
    pop = []
    for k in range(30):
        ind = ds.to_tree(random_program(VACUUM, rng, max_height=4))
        ind.fitness.values = (float(k % 4),)  # many ties
        pop.append(ind)
    hof.update(pop)
    again = tools.HallOfFame(6, similar=operator.eq)
    for ind in reversed([copy.deepcopy(i) for i in hof]):
        again.insert(ind)
    assert [str(i) for i in again] == [str(i) for i in hof]
    assert isinstance(hof[0], Individual) and isinstance(again[0], gp.PrimitiveTree)


@pytest.mark.parametrize("direct", [True, False], ids=["read-in-place", "copied"])
def test_encoding_and_heights_of_trees_agree_with_deap(direct, monkeypatch):
    import gpvac.primitives.node_ids as node_ids
    from gpvac.primitives.encode import encode_programs, program_heights

    if not direct:
        monkeypatch.setattr(node_ids, "_DIRECT", [False])
    random.seed(11)
    for pset in (VACUUM, LAWNMOWER):
        ds = deap_set(pset)
        trees = [Individual(gp.genHalfAndHalf(ds.deap, 0, 7)) for _ in range(60)]
        ids, offsets = node_ids.tree_ids(trees)
        assert ids.tolist() == [id(node) for t in trees for node in t]
        assert offsets.tolist() == [0] + np.cumsum([len(t) for t in trees]).tolist()
        stock = [gp.PrimitiveTree.height.fget(t) for t in trees]
        assert [t.height for t in trees] == stock
        batch, heights = ds.encode_with_heights(trees)
        assert heights == stock
        programs = [ds.to_program(t) for t in trees]
        expected = encode_programs(programs)
        for name in ("codes", "ends", "offsets", "consts"):
            assert np.array_equal(getattr(batch, name), getattr(expected, name)), name
        assert program_heights(batch, pset).tolist() == stock
