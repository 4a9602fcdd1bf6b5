"""DEAP's variation operators as gpvac uses them, without Python code per node.

Rules:
- :func:`cx_one_point`, :func:`cx_one_point_leaf_biased`, :func:`mut_uniform` and
  :func:`mut_shrink` are DEAP's ``gp.cxOnePoint``, ``gp.cxOnePointLeafBiased``,
  ``gp.mutUniform`` and ``gp.mutShrink`` on trees of an untyped primitive set (every gpvac
  set): the same draws from ``random`` in the same order (``random.choice(seq)`` is
  ``seq[_randbelow(len(seq))]``, so a choice among the k matching nodes is one
  ``_randbelow(k)``, and the choice of the one type is ``_randbelow(1)``), the same trees
  after, changed in place as DEAP changes them.
- DEAP finds crossover points and subtree ends by asking every node its arity in Python (a
  terminal's is a property); here one numba pass over the tree's node ids does it, with the
  id table of arities of every mirrored set (``_deap._ARITY_TABLE``; an id not in it is a
  leaf). Compiled on CPython the ids are read in place (as ``_node_ids.list_height`` does),
  otherwise they are copied out first.
- Trees are changed with ``list.__setitem__``: ``PrimitiveTree.__setitem__`` only re-checks
  arities that these operators keep right by construction. A cached height is dropped.
- :func:`untyped` says whether a DEAP set is one these operators serve (else the toolbox
  keeps DEAP's own).
"""

from __future__ import annotations

import random

from numba import njit
import numpy as np

from gpvac.evolve import _deap
from gpvac.primitives._node_ids import _OB_ITEM, _OB_SIZE, _direct, _lookup, _word_at, object_ids

#: Which nodes a crossover point is drawn from (below the root): any, leaves, functions.
ANY, LEAF, FUNCTION = 0, 1, 2


def untyped(pset) -> bool:
    """Whether every primitive and terminal of DEAP set ``pset`` has DEAP's one type."""
    prims = [p for ps in pset.primitives.values() for p in ps]
    terms = [t for ts in pset.terminals.values() for t in ts]
    return (pset.ret is object and all(p.ret is object and all(a is object for a in p.args) for p in prims)
            and all(t.ret is object for t in terms))


# -- one pass over a tree's node ids ---------------------------------------------------------
@njit(cache=True, inline="always")
def _matches(a, want):
    return want == ANY or (want == LEAF) == (a == 0)


@njit(cache=True)
def _count(ids, keys, arities, want):
    """How many nodes below the root are of kind ``want``."""
    if want == ANY:
        return max(ids.shape[0] - 1, 0)
    count = 0
    for i in range(1, ids.shape[0]):
        if _matches(_lookup(keys, arities, 0, ids[i]), want):
            count += 1
    return count


@njit(cache=True)
def _end(ids, keys, arities, begin):
    """``tree.searchSubtree(begin).stop``."""
    end = begin + 1
    total = _lookup(keys, arities, 0, ids[begin])
    while total > 0:
        total += _lookup(keys, arities, 0, ids[end]) - 1
        end += 1
    return end


@njit(cache=True)
def _nth(ids, keys, arities, want, k):
    """The k-th (from 0) node of kind ``want`` below the root: (its index, arity, subtree end)."""
    if want == ANY:
        index = k + 1
    else:
        index = -1
        seen = 0
        for i in range(1, ids.shape[0]):
            if _matches(_lookup(keys, arities, 0, ids[i]), want):
                if seen == k:
                    index = i
                    break
                seen += 1
    return index, _lookup(keys, arities, 0, ids[index]), _end(ids, keys, arities, index)


@njit(cache=True)
def _child(ids, keys, arities, index, arg):
    """(start, stop) of argument ``arg`` (from 0) of the node at ``index``."""
    start = index + 1
    stop = _end(ids, keys, arities, start)
    for _ in range(arg):
        start = stop
        stop = _end(ids, keys, arities, start)
    return start, stop


@njit(cache=True)
def _ids_at(address):
    """The node ids of the list at ``address`` (a list the caller holds, with the GIL)."""
    n = _word_at(address + _OB_SIZE)
    items = _word_at(address + _OB_ITEM)
    ids = np.empty(n, dtype=np.int64)
    for i in range(n):
        ids[i] = _word_at(items + 8 * i)
    return ids


@njit(cache=True)
def _count2_at(a1, a2, keys, arities, want1, want2):
    return _count(_ids_at(a1), keys, arities, want1), _count(_ids_at(a2), keys, arities, want2)


@njit(cache=True)
def _points2_at(a1, a2, keys, arities, want1, want2, k1, k2):
    i1, _, e1 = _nth(_ids_at(a1), keys, arities, want1, k1)
    i2, _, e2 = _nth(_ids_at(a2), keys, arities, want2, k2)
    return i1, e1, i2, e2


@njit(cache=True)
def _count_at(a, keys, arities, want):
    return _count(_ids_at(a), keys, arities, want)


@njit(cache=True)
def _end_at(a, keys, arities, begin):
    return _end(_ids_at(a), keys, arities, begin)


@njit(cache=True)
def _nth_at(a, keys, arities, want, k):
    return _nth(_ids_at(a), keys, arities, want, k)


@njit(cache=True)
def _child_at(a, keys, arities, index, arg):
    return _child(_ids_at(a), keys, arities, index, arg)


def _count2(t1, t2, want1, want2):
    keys, arities = _deap._ARITY_TABLE
    if _direct():
        return _count2_at(id(t1), id(t2), keys, arities, want1, want2)
    return int(_count(object_ids(t1), keys, arities, want1)), int(_count(object_ids(t2), keys, arities, want2))


def _points2(t1, t2, want1, want2, k1, k2):
    keys, arities = _deap._ARITY_TABLE
    if _direct():
        return _points2_at(id(t1), id(t2), keys, arities, want1, want2, k1, k2)
    i1, _, e1 = _nth(object_ids(t1), keys, arities, want1, k1)
    i2, _, e2 = _nth(object_ids(t2), keys, arities, want2, k2)
    return i1, e1, i2, e2


def _on_tree(direct, portable, tree, *args):
    keys, arities = _deap._ARITY_TABLE
    if _direct():
        return direct(id(tree), keys, arities, *args)
    return portable(object_ids(tree), keys, arities, *args)


def _replace(tree, start: int, stop: int, nodes) -> None:
    """``tree[start:stop] = nodes``, dropping the tree's cached height."""
    list.__setitem__(tree, slice(start, stop), nodes)
    tree.__dict__.pop(_deap.HEIGHT, None)


def _below():
    return random.choice.__self__._randbelow  # what random.choice draws with


# -- the operators ---------------------------------------------------------------------------
def _swap(ind1, ind2, want1: int, want2: int, n1: int, n2: int):
    """Exchange the subtrees at one point of kind ``want`` in each tree, drawn among n1 / n2."""
    below = _below()
    below(1)  # random.choice(list(common_types)): the one type
    k1 = below(n1)
    k2 = below(n2)
    i1, e1, i2, e2 = _points2(ind1, ind2, want1, want2, k1, k2)
    sub2, sub1 = ind2[i2:e2], ind1[i1:e1]
    _replace(ind1, i1, e1, sub2)
    _replace(ind2, i2, e2, sub1)
    return ind1, ind2


def cx_one_point(ind1, ind2):
    """``gp.cxOnePoint(ind1, ind2)`` (untyped): the same draws and the same children."""
    if len(ind1) < 2 or len(ind2) < 2:
        return ind1, ind2
    return _swap(ind1, ind2, ANY, ANY, len(ind1) - 1, len(ind2) - 1)


def cx_one_point_leaf_biased(ind1, ind2, termpb):
    """``gp.cxOnePointLeafBiased(ind1, ind2, termpb)`` (untyped): the same draws and children."""
    if len(ind1) < 2 or len(ind2) < 2:
        return ind1, ind2
    uniform = random.random
    want1 = LEAF if uniform() < termpb else FUNCTION
    want2 = LEAF if uniform() < termpb else FUNCTION
    n1, n2 = _count2(ind1, ind2, want1, want2)
    if n1 and n2:  # DEAP: a common type exists only when both trees have such nodes
        _swap(ind1, ind2, want1, want2, n1, n2)
    return ind1, ind2


def mut_uniform(individual, expr, pset):
    """``gp.mutUniform(individual, expr, pset)`` (untyped)."""
    index = random.randrange(len(individual))
    end = _on_tree(_end_at, _end, individual, index)
    new = expr(pset=pset, type_=individual[index].ret)
    _replace(individual, index, end, new)
    return individual,


def mut_shrink(individual):
    """``gp.mutShrink(individual)`` (untyped: every function's arguments are candidates)."""
    if len(individual) < 3 or individual.height <= 1:
        return individual,
    n = int(_on_tree(_count_at, _count, individual, FUNCTION))
    if n:
        below = _below()
        index, arity, end = _on_tree(_nth_at, _nth, individual, FUNCTION, below(n))
        start, stop = _on_tree(_child_at, _child, individual, index, below(int(arity)))
        _replace(individual, index, end, individual[start:stop])
    return individual,
