"""The lawnmower kernel runs programs with ADFs exactly as the reference interpreter does."""

import numpy as np

from gpvac.primitives import Program, get_primitive_set, parse_program
from gpvac.primitives.adf import branch_subset
from gpvac.primitives.random_programs import random_program
from gpvac.primitives.text import Node
from gpvac.sim.evaluate import LawnEvaluator
from gpvac.sim.reference import reference_lawnmower

SET = "lawnmower-1.adfs.0.1"


def random_adf_program(pset, rng, height=5):
    """A random ``branches(...)`` program: ADF k may use arg0..arg(a_k - 1) and call ADFs < k."""
    base = [p.name for p in pset.base.primitives] + [pset.constant.name]
    nodes = [Node("branches", pset.n_branches)]
    for b in range(pset.n_branches):
        is_rpb = b == pset.n_branches - 1
        arity = 0 if is_rpb else pset.arities[b]
        names = base + [f"arg{j}" for j in range(arity)] + [f"adf{k}" for k in range(b if not is_rpb else b)]
        sub = branch_subset(pset, b, names)
        nodes += random_program(sub, rng, max_height=height, min_height=1).nodes
    return Program(pset, tuple(nodes))


def test_adf_kernel_matches_the_reference_interpreter():
    rng = np.random.default_rng(11)
    for name in (SET, "lawnmower-1.adfs.2.0.1"):
        pset = get_primitive_set(name)
        progs = [random_adf_program(pset, rng, height=2 + k % 5) for k in range(200)]
        assert sum(any(n.name.startswith("adf") for n in p.nodes) for p in progs) > 150
        for rows, cols, moves, turns in ((8, 8, 100, 100), (8, 12, 150, 150), (5, 7, 9, 4)):
            got = LawnEvaluator(rows, cols, moves, turns).evaluate(progs)
            want = [reference_lawnmower(p, rows, cols, moves, turns) for p in progs]
            assert [tuple(r) for r in got.tolist()] == want


def test_adf_calls_pass_argument_values_in_order():
    # adf0 moves twice; adf1 frogs by its argument; the RPB calls adf1 with adf0's value (0,0)
    # after adf0 has run once, then frogs by (2,0): 1 + 2 mows + 1 frog(0,0) + frog(2,0)
    prog = parse_program("branches(progn2(mow, mow), frog(arg0), progn2(adf1(adf0), frog(vec(2,0))))", SET)
    mowed, moves, turns = LawnEvaluator().evaluate([prog])[0]
    assert (mowed, moves, turns) == (4, 4, 0) == reference_lawnmower(prog)
