"""DEAP's variation operators as gpvac uses them, without Python code per node.

Rules:
- :func:`cx_one_point`, :func:`cx_one_point_leaf_biased`, :func:`mut_uniform` and
  :func:`mut_shrink` are DEAP's ``gp.cxOnePoint``, ``gp.cxOnePointLeafBiased``,
  ``gp.mutUniform`` and ``gp.mutShrink`` on trees of an untyped primitive set (every gpvac
  set): the same draws from ``random`` in the same order (``random.choice(seq)`` is
  ``seq[_randbelow(len(seq))]``, so a choice among the k matching nodes is one
  ``_randbelow(k)``, and the choice of the one type is ``_randbelow(1)``), the same trees
  after, changed in place as DEAP changes them.
- :func:`limited_crossover` is one of those crossovers inside the toolbox's static limits
  (``limited``: height, then size), in one step: the children's heights come from
  the same pass that finds the crossover points, and a parent is copied only when a child
  over a limit is to be replaced by that copy (``limited`` copies both parents every time).
  The same draws, the same children and the same sharing: a copy chosen for both children is
  one object.
- DEAP finds crossover points and subtree ends by asking every node its arity in Python (a
  terminal's is a property); here one numba pass over the tree's node ids does it, with the
  id table of arities of every mirrored set (``_deap._ARITY_TABLE``; an id not in it is a
  leaf). Compiled on CPython the ids are read in place (as ``_node_ids.list_height`` does),
  otherwise they are copied out first.
- Trees are changed with ``list.__setitem__``: ``PrimitiveTree.__setitem__`` only re-checks
  arities that these operators keep right by construction. A cached height is dropped, or
  set where the pass computed it.
- :func:`untyped` says whether a DEAP set is one these operators serve (else the toolbox
  keeps DEAP's own).
"""

from __future__ import annotations

import random

import numpy as np
from numba import njit

from gpvac.evolve.gp import deap_types as _deap
from gpvac.primitives.node_ids import OB_ITEM, OB_SIZE, direct, height_step, lookup, word_at, object_ids

#: Which nodes a crossover point is drawn from (below the root): any, leaves, functions.
ANY, LEAF, FUNCTION = 0, 1, 2
#: The questions :func:`_ask` answers about one tree, and :func:`_ask2` about two.
COUNT, NTH, END, CHILD = 0, 1, 2, 3
COUNT2, CROSS = 0, 1


def untyped(pset) -> bool:
    """Whether every primitive and terminal of DEAP set ``pset`` has DEAP's one type."""
    prims = [p for ps in pset.primitives.values() for p in ps]
    terms = [t for ts in pset.terminals.values() for t in ts]
    return (pset.ret is object and all(p.ret is object and all(a is object for a in p.args) for p in prims)
            and all(t.ret is object for t in terms))


# -- one pass over a tree's node ids ---------------------------------------------------------
@njit(cache=True, inline="always")
def _arity(ids, keys, arities, i):
    return lookup(keys, arities, 0, ids[i])


@njit(cache=True, inline="always")
def _matches(a, want):
    return want == ANY or (want == LEAF) == (a == 0)


@njit(cache=True, inline="always")
def _count(ids, keys, arities, want):
    """How many nodes below the root are of kind ``want``."""
    if want == ANY:
        return max(ids.shape[0] - 1, 0)
    count = 0
    for i in range(1, ids.shape[0]):
        if _matches(_arity(ids, keys, arities, i), want):
            count += 1
    return count


@njit(cache=True, inline="always")
def _end(ids, keys, arities, begin):
    """``tree.searchSubtree(begin).stop``."""
    end = begin + 1
    total = _arity(ids, keys, arities, begin)
    while total > 0:
        total += _arity(ids, keys, arities, end) - 1
        end += 1
    return end


@njit(cache=True, inline="always")
def _nth(ids, keys, arities, want, k):
    """The index of the k-th (from 0) node of kind ``want`` below the root."""
    if want == ANY:
        return k + 1
    seen = 0
    for i in range(1, ids.shape[0]):
        if _matches(_arity(ids, keys, arities, i), want):
            if seen == k:
                return i
            seen += 1
    return -1


@njit(cache=True, inline="always")
def _depths(ids, keys, arities, begin, end):
    """For the subtree [begin, end): the deepest depth outside it, its root's depth, and its
    own height (the root of the tree is at depth 0; a tree's height is its deepest depth)."""
    left = np.empty(ids.shape[0] + 1, dtype=np.int32)  # per open call: arguments still to finish
    sp = 0
    outside = 0
    inside = 0
    root = 0
    for i in range(ids.shape[0]):
        if i == begin:
            root = sp
        if begin <= i < end:
            inside = max(inside, sp - root)
        else:
            outside = max(outside, sp)
        sp, _ = height_step(left, sp, 0, _arity(ids, keys, arities, i))
    return outside, root, inside


@njit(cache=True, inline="always")
def _ask(ids, keys, arities, question, x, y):
    """COUNT (want): (count, 0, 0); NTH (want, k): (index, arity, subtree end);
    END (begin): (subtree end, 0, 0); CHILD (index, arg): (start, stop, 0) of argument arg."""
    if question == COUNT:
        return _count(ids, keys, arities, x), 0, 0
    if question == NTH:
        index = _nth(ids, keys, arities, x, y)
        return index, _arity(ids, keys, arities, index), _end(ids, keys, arities, index)
    if question == END:
        return _end(ids, keys, arities, x), 0, 0
    start = x + 1
    stop = _end(ids, keys, arities, start)
    for _ in range(y):
        start = stop
        stop = _end(ids, keys, arities, start)
    return start, stop, 0


@njit(cache=True, inline="always")
def _ask2(ids1, ids2, keys, arities, question, want1, want2, k1, k2):
    """COUNT2: (count1, count2, 0, 0, 0, 0); CROSS: the crossover points (i1, e1, i2, e2) of
    the k-th nodes of their kinds, and the children's heights once the subtrees are swapped."""
    if question == COUNT2:
        return _count(ids1, keys, arities, want1), _count(ids2, keys, arities, want2), 0, 0, 0, 0
    i1 = _nth(ids1, keys, arities, want1, k1)
    i2 = _nth(ids2, keys, arities, want2, k2)
    e1 = _end(ids1, keys, arities, i1)
    e2 = _end(ids2, keys, arities, i2)
    out1, root1, in1 = _depths(ids1, keys, arities, i1, e1)
    out2, root2, in2 = _depths(ids2, keys, arities, i2, e2)
    return i1, e1, i2, e2, max(out1, root1 + in2), max(out2, root2 + in1)


@njit(cache=True, inline="always")
def _ids_at(address):
    """The node ids of the list at ``address`` (a list the caller holds, with the GIL)."""
    n = word_at(address + OB_SIZE)
    items = word_at(address + OB_ITEM)
    ids = np.empty(n, dtype=np.int64)
    for i in range(n):
        ids[i] = word_at(items + 8 * i)
    return ids


@njit(cache=True)
def _ask_at(address, keys, arities, question, x, y):
    return _ask(_ids_at(address), keys, arities, question, x, y)


@njit(cache=True)
def _ask2_at(a1, a2, keys, arities, question, want1, want2, k1, k2):
    return _ask2(_ids_at(a1), _ids_at(a2), keys, arities, question, want1, want2, k1, k2)


@njit(cache=True)
def _ask_ids(ids, keys, arities, question, x, y):
    return _ask(ids, keys, arities, question, x, y)


@njit(cache=True)
def _ask2_ids(ids1, ids2, keys, arities, question, want1, want2, k1, k2):
    return _ask2(ids1, ids2, keys, arities, question, want1, want2, k1, k2)


def ask(tree, question: int, x: int, y: int = 0) -> tuple[int, int, int]:
    """:func:`_ask` of ``tree`` (Python ints)."""
    keys, arities = _deap._ARITY_TABLE
    if direct():
        return _ask_at(id(tree), keys, arities, question, x, y)
    return tuple(int(v) for v in _ask_ids(object_ids(tree), keys, arities, question, x, y))


def ask2(t1, t2, question: int, want1: int, want2: int, k1: int = 0, k2: int = 0) -> tuple:
    """:func:`_ask2` of two trees (Python ints)."""
    keys, arities = _deap._ARITY_TABLE
    if direct():
        return _ask2_at(id(t1), id(t2), keys, arities, question, want1, want2, k1, k2)
    return tuple(int(v) for v in _ask2_ids(object_ids(t1), object_ids(t2), keys, arities, question,
                                           want1, want2, k1, k2))


def _replace(tree, start: int, stop: int, nodes) -> None:
    """``tree[start:stop] = nodes``, dropping the tree's cached height."""
    list.__setitem__(tree, slice(start, stop), nodes)
    tree.__dict__.pop(_deap.HEIGHT, None)


def _below():
    return random.choice.__self__._randbelow  # what random.choice draws with


# -- the operators ---------------------------------------------------------------------------
def _points(ind1, ind2, termpb):
    """The crossover's draws: None (no crossover), or the CROSS answer for the drawn points.
    ``termpb`` None is cxOnePoint, else cxOnePointLeafBiased's leaf probability."""
    if len(ind1) < 2 or len(ind2) < 2:
        return None
    if termpb is None:
        want1 = want2 = ANY
        n1, n2 = len(ind1) - 1, len(ind2) - 1
    else:
        uniform = random.random
        want1 = LEAF if uniform() < termpb else FUNCTION
        want2 = LEAF if uniform() < termpb else FUNCTION
        n1, n2 = ask2(ind1, ind2, COUNT2, want1, want2)[:2]
        if not (n1 and n2):  # DEAP: a common type exists only when both trees have such nodes
            return None
    below = _below()
    below(1)  # random.choice(list(common_types)): the one type
    k1 = below(n1)
    k2 = below(n2)
    return ask2(ind1, ind2, CROSS, want1, want2, k1, k2)


def _swap(ind1, ind2, i1: int, e1: int, i2: int, e2: int) -> None:
    sub2, sub1 = ind2[i2:e2], ind1[i1:e1]
    _replace(ind1, i1, e1, sub2)
    _replace(ind2, i2, e2, sub1)


def cx_one_point(ind1, ind2):
    """``gp.cxOnePoint(ind1, ind2)`` (untyped): the same draws and the same children."""
    found = _points(ind1, ind2, None)
    if found is not None:
        _swap(ind1, ind2, *found[:4])
    return ind1, ind2


def cx_one_point_leaf_biased(ind1, ind2, termpb):
    """``gp.cxOnePointLeafBiased(ind1, ind2, termpb)`` (untyped): the same draws and children."""
    found = _points(ind1, ind2, termpb)
    if found is not None:
        _swap(ind1, ind2, *found[:4])
    return ind1, ind2


def limited(op, max_height: int, max_size: int):
    """``gp.staticLimit(len, max_size)(gp.staticLimit(height, max_height)(op))``, with the same
    random draws and the same results, but each parent copied once before ``op`` (DEAP's two
    wrappers copy it twice, through ``copy.deepcopy``). A child over the size limit gets a
    copy of a parent's first copy, made then, as the outer wrapper's own copy would be."""

    def limited_op(*args):
        keep = [ind.__deepcopy__({}) for ind in args]
        new = list(op(*args))
        for i, ind in enumerate(new):
            if ind.height > max_height:
                new[i] = random.choice(keep)
        if max_size:
            spare = [None] * len(keep)  # the outer wrapper's copies
            for i, ind in enumerate(new):
                if len(ind) > max_size:
                    j = random.choice(range(len(keep)))  # = random.choice(its copies)
                    if spare[j] is None:
                        spare[j] = keep[j].__deepcopy__({})
                    new[i] = spare[j]
        return new

    limited_op.__name__ = getattr(op, "__name__", "limited")
    return limited_op


def limited_crossover(termpb, max_height: int, max_size: int):
    """``limited(crossover, max_height, max_size)`` of cxOnePoint (``termpb`` None) or
    cxOnePointLeafBiased(termpb), in one step (see the module rules)."""

    def mate(ind1, ind2):
        if ind1 is ind2:  # one tree crossed with itself: the plain way
            return _limited_plain(ind1, ind2)
        found = _points(ind1, ind2, termpb)
        parents = (ind1, ind2)
        if found is None:
            heights = (ind1.height, ind2.height)
            sizes = (len(ind1), len(ind2))
        else:
            i1, e1, i2, e2, h1, h2 = found
            heights = (h1, h2)
            sizes = (len(ind1) - (e1 - i1) + (e2 - i2), len(ind2) - (e2 - i2) + (e1 - i1))
        below = _below()
        source = [None, None]  # per child: the parent whose first copy replaces it
        for i in (0, 1):
            if heights[i] > max_height:
                source[i] = below(2)  # random.choice(keep)
        spare = [None, None]  # per child: the parent whose second copy replaces it
        if max_size:
            for i in (0, 1):
                size = sizes[i] if source[i] is None else len(parents[source[i]])
                if size > max_size:
                    spare[i] = below(2)  # random.choice(range(len(keep)))
        keep, spares = {}, {}
        for j in source:  # copies of the parents as they were before the crossover
            if j is not None and j not in keep:
                keep[j] = parents[j].__deepcopy__({})
        for j in spare:
            if j is not None and j not in spares:
                spares[j] = (keep[j] if j in keep else parents[j]).__deepcopy__({})
        if found is not None:
            _swap(ind1, ind2, i1, e1, i2, e2)
            for ind, h in ((ind1, h1), (ind2, h2)):
                if isinstance(ind, _deap.Individual):
                    ind.__dict__[_deap.HEIGHT] = h
        new = [spares[spare[i]] if spare[i] is not None else keep[source[i]] if source[i] is not None
               else parents[i] for i in (0, 1)]
        return new

    def _limited_plain(ind1, ind2):

        op = cx_one_point if termpb is None else lambda a, b: cx_one_point_leaf_biased(a, b, termpb)
        return limited(op, max_height, max_size)(ind1, ind2)

    mate.__name__ = "cx_one_point" if termpb is None else "cx_one_point_leaf_biased"
    return mate


def mut_uniform(individual, expr, pset):
    """``gp.mutUniform(individual, expr, pset)`` (untyped)."""
    index = random.randrange(len(individual))
    end = ask(individual, END, index)[0]
    new = expr(pset=pset, type_=individual[index].ret)
    _replace(individual, index, end, new)
    return individual,


def mut_shrink(individual):
    """``gp.mutShrink(individual)`` (untyped: every function's arguments are candidates)."""
    if len(individual) < 3 or individual.height <= 1:
        return individual,
    n = ask(individual, COUNT, FUNCTION)[0]
    if n:
        below = _below()
        index, arity, end = ask(individual, NTH, FUNCTION, below(n))
        start, stop, _ = ask(individual, CHILD, index, below(arity))
        _replace(individual, index, end, individual[start:stop])
    return individual,
