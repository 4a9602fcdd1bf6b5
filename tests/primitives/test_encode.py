"""Encoding: from DEAP trees by table lookup and from Programs give the same arrays; texts,
heights and the per-tree cache agree with DEAP; chunks split by cost, not count."""

import random

import numpy as np
import pytest
from deap import gp

from gpvac.evolve.gp.deap_types import HEIGHT, Individual, deap_set
from gpvac.evolve.evaluation.pool import balanced_chunks
from gpvac.primitives import LAWNMOWER, VACUUM, VACUUM2, format_program, parse_program
from gpvac.primitives.encode import (ProgramBatch, encode_programs, program_heights,
                                     program_texts)
from gpvac.primitives.random_programs import random_program
from gpvac.sim.room import flood_fill, flood_fill_py


def deap_trees(pset, n, seed):
    ds = deap_set(pset)
    random.seed(seed)
    return ds, [Individual(gp.genHalfAndHalf(ds.deap, 1, 7)) for _ in range(n)]


@pytest.mark.parametrize("pset", [VACUUM, VACUUM2, LAWNMOWER], ids=lambda p: p.id)
def test_trees_encode_like_their_programs_with_deaps_text_and_height(pset):
    ds, trees = deap_trees(pset, 300, 3)
    from_trees = ds.encode(trees)
    programs = [parse_program(str(t), pset) for t in trees]
    from_programs = encode_programs(programs)
    for field in ("codes", "ends", "offsets", "consts"):
        assert np.array_equal(getattr(from_trees, field), getattr(from_programs, field)), field
    assert program_texts(from_trees, pset) == [str(t) for t in trees]
    deap_heights = [gp.PrimitiveTree.height.fget(t) for t in trees]
    assert program_heights(from_trees, pset).tolist() == deap_heights
    assert [t.height for t in trees] == deap_heights
    batch = ds.program_batch(trees)
    assert isinstance(batch, ProgramBatch) and encode_programs(batch) is batch.encoded
    assert list(batch) == programs and batch[2:5] == programs[2:5]
    assert [format_program(p) for p in batch] == [str(t) for t in trees]


def test_program_texts_round_trip_random_programs():
    rng = np.random.default_rng(9)
    for pset in (VACUUM, VACUUM2, LAWNMOWER):
        programs = [random_program(pset, rng, max_height=8) for _ in range(200)]
        assert program_texts(encode_programs(programs), pset) == [format_program(p) for p in programs]


def test_a_trees_cached_height_follows_every_change_of_the_tree():
    ds, trees = deap_trees(VACUUM, 60, 11)
    random.seed(4)
    for tree in trees:
        before = tree.height
        clone = tree.__deepcopy__()
        assert clone.__dict__[HEIGHT] == before  # a clone shares the height while unchanged
        op = random.choice([gp.mutShrink, lambda t: gp.mutNodeReplacement(t, ds.deap),
                            lambda t: gp.mutUniform(t, lambda pset, type_: gp.genFull(pset, 0, 2), ds.deap)])
        op(clone)
        assert clone.height == gp.PrimitiveTree.height.fget(clone)
        assert np.array_equal(ds.encode([clone]).codes, encode_programs([parse_program(str(clone), VACUUM)]).codes)
        assert tree.height == before == gp.PrimitiveTree.height.fget(tree)  # the original kept its own
    a, b = trees[0].__deepcopy__(), trees[1].__deepcopy__()
    gp.cxOnePoint(a, b)
    for t in (a, b):
        assert t.height == gp.PrimitiveTree.height.fget(t)
        assert program_texts(ds.encode([t]), VACUUM) == [str(t)]
    grown = trees[2].__deepcopy__()
    grown.height
    grown[len(grown) - 1:] = gp.genFull(ds.deap, 3, 3)  # any list change: here a leaf becomes a subtree
    assert grown.height == gp.PrimitiveTree.height.fget(grown)


def test_a_selection_of_a_batch_is_the_batch_of_the_selection():
    ds, trees = deap_trees(LAWNMOWER, 40, 5)
    batch = ds.encode(trees)
    pick = [7, 0, 39, 3, 3, 12]
    sub, direct = batch.select(pick), ds.encode([trees[k] for k in pick])
    for field in ("codes", "ends", "offsets", "consts"):
        assert np.array_equal(getattr(sub, field), getattr(direct, field)), field


def test_chunks_are_contiguous_cover_everything_and_balance_cost():
    rng = np.random.default_rng(2)
    sizes = np.concatenate([rng.integers(1, 10, 300), rng.integers(200, 300, 100)])  # big ones last
    for n in (1, 2, 3, 5):
        chunks = balanced_chunks(sizes, n)
        assert chunks[0][0] == 0 and chunks[-1][1] == len(sizes) and len(chunks) == n
        assert all(a < b and b == c for (a, b), (c, _) in zip(chunks, chunks[1:]))
        costs = [int(sizes[a:b].sum()) for a, b in chunks]
        assert max(costs) - min(costs) <= 2 * sizes.max()
    # by count, the first half would hold a sixth of the cost
    (a, b), _ = balanced_chunks(sizes, 2)
    assert b > 300 and abs(int(sizes[:b].sum()) - int(sizes[b:].sum())) < 300
    assert balanced_chunks(np.ones(1), 4) == [(0, 1)]


def test_flood_fill_is_its_python_twin():
    rng = np.random.default_rng(1)
    for k in range(200):
        grid = rng.random((int(rng.integers(1, 30)), int(rng.integers(1, 30)))) < rng.random()
        grid = grid.astype(np.uint8) if k % 2 else grid
        r, c = int(rng.integers(0, grid.shape[0])), int(rng.integers(0, grid.shape[1]))
        assert np.array_equal(flood_fill(grid, r, c), flood_fill_py(grid, r, c))


@pytest.mark.parametrize("pset", [VACUUM, LAWNMOWER], ids=lambda p: p.id)
def test_a_parsed_program_keeps_its_opcode_arrays_and_a_batch_is_their_concatenation(pset):
    ds, trees = deap_trees(pset, 50, 11)
    programs = [parse_program(str(t), pset) for t in trees]
    prog = programs[0]
    assert "codes" in prog.__dict__ and "ends" in prog.__dict__  # kept from the parse
    with pytest.raises(ValueError):
        prog.codes[0] = 0  # read-only: the Program stays what its text says
    batch = encode_programs(programs)
    from_trees = ds.encode(trees)
    for field in ("codes", "ends", "offsets", "consts"):
        assert np.array_equal(getattr(batch, field), getattr(from_trees, field)), field
    k = 7
    a, b = int(batch.offsets[k]), int(batch.offsets[k + 1])
    assert np.array_equal(programs[k].ends, batch.ends[a:b] - a)
    # a Program built from nodes (not parsed) computes its arrays on first use, the same
    rebuilt = type(prog)(prog.pset, prog.nodes)
    assert "codes" not in rebuilt.__dict__
    assert np.array_equal(encode_programs([rebuilt]).codes, prog.codes)
