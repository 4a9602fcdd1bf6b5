"""The DEAP boundary: creator classes, DEAP primitive sets, and tree <-> Program conversion.

Rules:
- This package is the only place in gpvac that imports DEAP.
- ``creator.create`` runs once, at import time of this module, so worker processes that
  unpickle an individual find the classes (DEAP issues #57, #92).
- Trees are never compiled: ``gp.compile`` and ``PrimitiveTree.from_string`` would ``eval``
  text. A tree becomes a :class:`~gpvac.primitives.Program` by walking its nodes, and a
  Program (parsed by our own parser) becomes a tree through the DEAP set's ``mapping``.
- The lawnmower's random constant is a :class:`Vec`, whose ``repr`` is ``vec(i,j)``, so
  ``str(tree)`` is exactly the program text of :func:`gpvac.primitives.format_program`.
- Drawing a constant uses Python's ``random`` (as every DEAP operator does); building a tree
  from text never draws.
"""

from __future__ import annotations

import random

import numpy as np
from deap import base, creator, gp

from gpvac.primitives import Node, Program, PrimitiveSet, prefix_height
from gpvac.primitives.node_ids import encode_ids, id_table, list_height, tree_ids
from gpvac.primitives.encode import EncodedBatch, ProgramBatch, code_table

FITNESS_CLASS = "GpvacFitnessMax"
INDIVIDUAL_CLASS = "GpvacIndividual"



def _copy_individual(self, memo=None):
    """A fast deep copy: nodes are immutable and shared, the fitness copied, the cached
    height shared.

    DEAP deep-copies every individual in ``clone`` and, in ``staticLimit``, every parent of
    every variation; the generic ``copy.deepcopy`` path was the largest cost of a generation.
    """
    new = list.__new__(type(self))
    list.extend(new, self)
    state = self.__dict__.copy()
    fit = state["fitness"]
    fit_copy = object.__new__(type(fit))
    fit_copy.wvalues = fit.wvalues
    state["fitness"] = fit_copy
    new.__dict__ = state
    return new


#: id(DEAP primitive object) -> arity, for every primitive of every mirrored set (they live forever).
_PRIMITIVE_ARITY: dict[int, int] = {}
#: The same as an :func:`~gpvac.primitives.node_ids.id_table`, for :func:`~gpvac.primitives.node_ids.list_height`.
_ARITY_TABLE = id_table([], [])


def _register_arities(arities: dict[int, int]) -> None:
    global _ARITY_TABLE
    _PRIMITIVE_ARITY.update(arities)
    _ARITY_TABLE = id_table(list(_PRIMITIVE_ARITY), list(_PRIMITIVE_ARITY.values()))


def _fast_height(self) -> int:
    """``PrimitiveTree.height`` (depth of the deepest node), twice as fast: staticLimit asks it
    of every child of every variation."""
    return prefix_height(map(_PRIMITIVE_ARITY.get, map(id, self)))


#: The key of a tree's cached height in its ``__dict__``.
HEIGHT = "_height"


def _cached_height(self) -> int:
    """``PrimitiveTree.height``, kept on the tree until the tree changes.

    staticLimit asks it of every child of every variation, and clones (elites, reproduction,
    the hall of fame) share it. Every list method that changes a gpvac individual drops it
    (DEAP's operators change trees in place by item and slice assignment)."""
    h = self.__dict__.get(HEIGHT)
    if h is None:  # one numba pass over the node ids (a Python loop costs 7x more at size 170)
        h = self.__dict__[HEIGHT] = list_height(self, *_ARITY_TABLE)
    return h


def _forgetting(name: str):
    """``list.<name>`` that first drops the tree's cached height."""
    original = getattr(gp.PrimitiveTree, name)

    def method(self, *args):
        self.__dict__.pop(HEIGHT, None)
        return original(self, *args)

    method.__name__ = name
    return method


#: Every list method that changes the list.
_CHANGING = ("__setitem__", "__delitem__", "__iadd__", "__imul__", "append", "extend", "insert",
             "pop", "remove", "reverse", "sort", "clear")


def fitness_gt(self, other) -> bool:
    """``Fitness.__gt__`` in one step: DEAP's is ``not self.__le__(other)``, the same answer
    for finite values (the tournaments compare fitness with it thousands of times a generation)."""
    return self.wvalues > other.wvalues


if not hasattr(creator, FITNESS_CLASS):
    creator.create(FITNESS_CLASS, base.Fitness, weights=(1.0,), __gt__=fitness_gt)
if not hasattr(creator, INDIVIDUAL_CLASS):
    creator.create(INDIVIDUAL_CLASS, gp.PrimitiveTree, fitness=getattr(creator, FITNESS_CLASS),
                   __deepcopy__=_copy_individual, height=property(_cached_height),
                   **{name: _forgetting(name) for name in _CHANGING})

Individual = getattr(creator, INDIVIDUAL_CLASS)


class Vec(tuple):
    """A constant vector; its repr is the program text ``vec(i,j)``."""

    __slots__ = ()
    name = "vec"

    def __repr__(self) -> str:
        return f"{self.name}({','.join(str(v) for v in self)})"


class _ConstantDrawer:
    """Draws a random :class:`Vec` with Python's ``random`` (picklable, unlike a lambda)."""

    def __init__(self, dims: int, low: int, high: int):
        self.dims, self.low, self.high = dims, low, high

    def __call__(self) -> Vec:
        return Vec(random.randint(self.low, self.high) for _ in range(self.dims))


def _never_called(*_args):  # the DEAP context needs an object per name; trees are never compiled
    raise RuntimeError("gpvac trees are interpreted by the numba kernels, never compiled")


class DeapSet:
    """A DEAP ``PrimitiveSet`` mirroring a gpvac primitive set, with fast node conversion."""

    def __init__(self, pset: PrimitiveSet):
        self.pset = pset
        self.deap = gp.PrimitiveSet(pset.id.replace("-", "_"), 0)
        for prim in pset.primitives:
            if prim.arity:
                self.deap.addPrimitive(_never_called, prim.arity, name=prim.name)
            else:
                self.deap.addTerminal(_never_called, name=prim.name)
        _register_arities({id(self.deap.mapping[prim.name]): prim.arity for prim in pset.functions})
        self.constant_class = None
        if pset.constant is not None:
            c = pset.constant
            self.deap.addEphemeralConstant(c.name, _ConstantDrawer(c.dims, c.low, c.high))
            self.constant_class = self.deap.mapping[c.name]
        # opcodes by DEAP node object, for encoding a tree with one C-level pass
        self.table = code_table(pset)
        self._code_of = {id(self.deap.mapping[p.name]): p.opcode for p in pset.primitives}
        self._const_code = pset.constant.opcode if pset.constant is not None else -1
        self._id_keys, self._id_codes = id_table(list(self._code_of), list(self._code_of.values()))
        # one shared gpvac Node per DEAP node object (constants are built per node)
        self._nodes = {id(self.deap.mapping[p.name]): Node(p.name, p.arity) for p in pset.primitives}
        # id(DEAP node) -> (Node, its text up to the first argument, arity)
        self._info = {k: (n, f"{n.name}(" if n.arity else n.name, n.arity) for k, n in self._nodes.items()}
        self._consts: dict[tuple, tuple[Node, str, int]] = {}

    def _constant(self, value) -> tuple[Node, str, int]:
        entry = self._consts[value] = (Node(self.pset.constant.name, 0, tuple(value)), repr(Vec(value)), 0)
        return entry

    def lookup(self, ids: np.ndarray, offsets: np.ndarray):
        return encode_ids(ids, offsets, self._id_keys, self._id_codes, self._const_code,
                          self.table.arities)

    def _const_rows(self, trees, codes: np.ndarray) -> np.ndarray | None:
        """The constants' values, (len(codes), dims) int16, or None where there are none."""
        if self._const_code < 0:
            return None
        where = np.flatnonzero(codes == self._const_code)  # not a primitive: a constant
        if not len(where):
            return None
        nodes = [node for t in trees for node in t]
        rows = np.zeros((len(nodes), self.pset.constant.dims), dtype=np.int16)
        for i in where.tolist():
            rows[i] = nodes[i].value
        return rows

    def _encode_all(self, trees) -> tuple[EncodedBatch, np.ndarray]:
        """Encode trees in one pass over all their nodes: the batch and the heights."""
        ids, offsets = tree_ids(trees)
        codes, ends, heights = self.lookup(ids, offsets)
        consts = np.zeros((len(codes), 2), dtype=np.int16)
        rows = self._const_rows(trees, codes)
        if rows is not None:
            consts[:, :rows.shape[1]] = rows
        return EncodedBatch(codes, ends, offsets, consts), heights

    def encode_with_heights(self, trees) -> tuple[EncodedBatch, list[int]]:
        """The trees' :class:`EncodedBatch` and heights, in one pass over all their nodes."""
        trees = list(trees)
        if not trees:
            raise ValueError("a batch needs at least one program")
        batch, heights = self._encode_all(trees)
        return batch, heights.tolist()

    def encode(self, trees) -> EncodedBatch:
        """The trees' :class:`EncodedBatch`."""
        return self.encode_with_heights(trees)[0]

    def program_batch(self, trees) -> ProgramBatch:
        """The trees as a :class:`ProgramBatch` (their encoding, Programs built when read)."""
        return ProgramBatch(self.pset, self.encode(trees) if len(trees) else None)

    def to_program(self, tree) -> Program:
        nodes = self._nodes
        out = []
        for node in tree:
            n = nodes.get(id(node))
            if n is None:  # a constant
                n = (self._consts.get(node.value) or self._constant(node.value))[0]
            out.append(n)
        return Program(self.pset, tuple(out))

    def describe(self, tree) -> tuple[Program, str, int]:
        """One pass over a tree: its Program, its program text (``str(tree)``) and height."""
        info, consts = self._info, self._consts
        out, parts = [], []
        put, write = out.append, parts.append
        left: list[int] = []  # per open call: arguments still to finish
        height = 0
        for node in tree:
            entry = info.get(id(node))
            if entry is None:  # a constant: one shared Node and text per value
                entry = consts.get(node.value) or self._constant(node.value)
            n, text, arity = entry
            put(n)
            if len(left) > height:
                height = len(left)
            write(text)
            if arity:
                left.append(arity)
                continue
            while left:  # a leaf finishes an argument, maybe a whole call, and so on up
                left[-1] -= 1
                if left[-1]:
                    write(", ")
                    break
                write(")")
                left.pop()
        return Program(self.pset, tuple(out)), "".join(parts), height

    def to_tree(self, program: Program):
        """A DEAP individual for ``program`` (no random draws, no eval)."""
        if program.pset.id != self.pset.id:
            raise ValueError(f"program is for {program.pset.id}, this set is {self.pset.id}")
        mapping = self.deap.mapping
        nodes = []
        for node in program.nodes:
            if node.value is not None:
                term = self.constant_class.__new__(self.constant_class)
                term.value = Vec(node.value)
                nodes.append(term)
            else:
                nodes.append(mapping[node.name])
        return Individual(nodes)

    def key(self, tree) -> tuple:
        """A cheap hashable identity of a tree's structure (equal key <=> equal program)."""
        return tuple(node.value if node.arity == 0 and type(node) is self.constant_class else node.name
                     for node in tree)


_SETS: dict[str, DeapSet] = {}


def deap_set(pset: PrimitiveSet) -> DeapSet:
    """The (cached) DEAP mirror of ``pset``."""
    found = _SETS.get(pset.id)
    if found is None:
        found = _SETS[pset.id] = DeapSet(pset)
    return found

