"""Seeded random program trees (Koza's grow and full methods) without DEAP.

Used by the tests (kernel-against-reference twins, text round trips) and the benchmarks
(bench_grid, bench_situated), which need many programs from a numpy seed; evolution itself
draws its trees with DEAP's generators (``gpvac.evolve``), never with this module.
"""

from __future__ import annotations

import numpy as np

from gpvac.primitives.text import Node, Program
from gpvac.primitives._table import PrimitiveSet


def random_program(pset: PrimitiveSet, rng: np.random.Generator, max_height: int = 6,
                   min_height: int = 1, method: str = "grow") -> Program:
    """A random tree of height in [min_height, max_height] (grow) or exactly max_height (full)."""
    terms = list(pset.terminals)
    funcs = list(pset.functions)
    n_leaf_kinds = len(terms) + (1 if pset.constant is not None else 0)
    leaf_ratio = n_leaf_kinds / (n_leaf_kinds + len(funcs))
    target = max_height if method == "full" else int(rng.integers(min_height, max_height + 1))
    nodes: list[Node] = []

    def leaf():
        k = int(rng.integers(0, n_leaf_kinds))
        if k == len(terms):
            c = pset.constant
            nodes.append(Node(c.name, 0, tuple(int(v) for v in rng.integers(c.low, c.high + 1, size=c.dims))))
        else:
            nodes.append(Node(terms[k].name, 0))

    def grow(depth: int):
        if depth >= target or (method == "grow" and depth >= min_height and rng.random() < leaf_ratio):
            leaf()
            return
        f = funcs[int(rng.integers(0, len(funcs)))]
        nodes.append(Node(f.name, f.arity))
        for _ in range(f.arity):
            grow(depth + 1)

    grow(0)
    return Program(pset, tuple(nodes))
