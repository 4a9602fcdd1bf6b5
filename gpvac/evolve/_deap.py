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
from itertools import chain
from typing import Sequence

import numpy as np
from deap import base, creator, gp

from gpvac.primitives import Node, Program, PrimitiveSet
from gpvac.primitives.encode import (EncodedBatch, ProgramBatch, batch_from_codes, batch_heights,
                                     code_table, codes_from_ids, program_texts)

FITNESS_CLASS = "GpvacFitnessMax"
INDIVIDUAL_CLASS = "GpvacIndividual"



def _copy_individual(self, memo=None):
    """A fast deep copy: nodes are immutable and shared, the fitness and cached facts copied.

    DEAP deep-copies every individual in ``clone`` and, in ``staticLimit``, every parent of
    every variation; the generic ``copy.deepcopy`` path was the largest cost of a generation.
    """
    cls = type(self)
    new = list.__new__(cls)
    list.extend(new, self)
    state = self.__dict__.copy()
    fit = state["fitness"]
    fit_copy = object.__new__(type(fit))
    fit_copy.wvalues = fit.wvalues
    state["fitness"] = fit_copy
    new.__dict__.update(state)
    return new


#: id(DEAP primitive object) -> arity, for every primitive of every mirrored set (they live forever).
_PRIMITIVE_ARITY: dict[int, int] = {}


def _fast_height(self) -> int:
    """``PrimitiveTree.height`` (depth of the deepest node), twice as fast: staticLimit asks it
    of every child of every variation."""
    arity = _PRIMITIVE_ARITY.get
    left: list[int] = []
    best = 0
    for node in self:
        a = arity(id(node))
        if a:
            left.append(a)
            if len(left) > best:
                best = len(left)
            continue
        while left:
            left[-1] -= 1
            if left[-1]:
                break
            left.pop()
    return best


#: id(DEAP node object, or an ephemeral constant's class) -> the DeapSet it belongs to.
_OWNER: dict[int, "DeapSet"] = {}


def tree_facts(tree) -> tuple:
    """(snapshot, opcodes, height, constant values or None) of a tree as it is now.

    Kept on the tree and reused while its nodes are the same objects as in the snapshot (one
    C-level list comparison): an elite, a reproduced or a hall-of-fame tree is encoded once,
    and so is a child whose height the static limit asked for. A variation that changes the
    tree changes its node list, and the next call encodes it afresh. Clones share the facts.
    """
    facts = tree.__dict__.get("_facts")
    if facts is not None and facts[0] == tree:
        return facts
    root = tree[0]
    ds = _OWNER.get(id(root)) or _OWNER[id(type(root))]
    codes, height, consts = ds._encode_one(tree)
    facts = tree.__dict__["_facts"] = (list(tree), codes, height, consts)
    return facts


def _cached_height(self) -> int:
    """``PrimitiveTree.height``, from the tree's cached encoding (staticLimit asks it of every
    child of every variation; the encoding it leaves is the one evaluation uses)."""
    return tree_facts(self)[2]


if not hasattr(creator, FITNESS_CLASS):
    creator.create(FITNESS_CLASS, base.Fitness, weights=(1.0,))
if not hasattr(creator, INDIVIDUAL_CLASS):
    creator.create(INDIVIDUAL_CLASS, gp.PrimitiveTree, fitness=getattr(creator, FITNESS_CLASS),
                   __deepcopy__=_copy_individual, height=property(_cached_height))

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
        for prim in pset.functions:
            _PRIMITIVE_ARITY[id(self.deap.mapping[prim.name])] = prim.arity
        self.constant_class = None
        if pset.constant is not None:
            c = pset.constant
            self.deap.addEphemeralConstant(c.name, _ConstantDrawer(c.dims, c.low, c.high))
            self.constant_class = self.deap.mapping[c.name]
        # opcodes by DEAP node object, for encoding a tree with one C-level pass
        self.table = code_table(pset)
        self._code_of = {id(self.deap.mapping[p.name]): p.opcode for p in pset.primitives}
        self._const_code = pset.constant.opcode if pset.constant is not None else -1
        ordered = sorted(self._code_of)  # node ids, sorted, and their opcodes: a vector lookup
        self._id_keys = np.array(ordered, dtype=np.int64)
        self._id_codes = np.array([self._code_of[k] for k in ordered], dtype=np.int16)
        for key in self._code_of:
            _OWNER[key] = self
        if self.constant_class is not None:
            _OWNER[id(self.constant_class)] = self
        # one shared gpvac Node per DEAP node object (constants are built per node)
        self._nodes = {id(self.deap.mapping[p.name]): Node(p.name, p.arity) for p in pset.primitives}
        # id(DEAP node) -> (Node, its text up to the first argument, arity)
        self._info = {k: (n, f"{n.name}(" if n.arity else n.name, n.arity) for k, n in self._nodes.items()}
        self._consts: dict[tuple, tuple[Node, str, int]] = {}

    def _constant(self, value) -> tuple[Node, str, int]:
        entry = self._consts[value] = (Node(self.pset.constant.name, 0, tuple(value)), repr(Vec(value)), 0)
        return entry

    def _encode_one(self, tree) -> tuple[np.ndarray, int, np.ndarray | None]:
        """A tree's opcodes (int16) by table lookup, its height, and its constants' values."""
        ids = np.fromiter(map(id, tree), np.int64, len(tree))  # the only per-node step, in C
        codes, height = codes_from_ids(ids, self._id_keys, self._id_codes, self._const_code, self.table.arities)
        if self._const_code < 0:
            return codes, int(height), None
        where = np.flatnonzero(codes == self._const_code)  # not a primitive: a constant
        if not len(where):
            return codes, int(height), None
        rows = np.zeros((len(tree), self.pset.constant.dims), dtype=np.int16)
        for i in where.tolist():
            rows[i] = tree[i].value
        return codes, int(height), rows

    def codes_of(self, tree) -> tuple[np.ndarray, np.ndarray | None]:
        """A tree's opcodes (int16) by table lookup, and its constants' values (sets with one)."""
        codes, _, consts = self._encode_one(tree)
        return codes, consts

    def _facts_of(self, trees) -> list[tuple]:
        """:func:`tree_facts` of every tree; the trees with no valid encoding are encoded in
        one pass over all their nodes (a new population: no per-tree numpy calls)."""
        stale = [t for t in trees if not ((f := t.__dict__.get("_facts")) is not None and f[0] == t)]
        if len(stale) > 8 and self._const_code < 0:
            lengths = np.fromiter(map(len, stale), np.int64, len(stale))
            offsets = np.zeros(len(stale) + 1, dtype=np.int64)
            np.cumsum(lengths, out=offsets[1:])
            ids = np.fromiter(map(id, chain.from_iterable(stale)), np.int64, int(offsets[-1]))
            codes, _ = codes_from_ids(ids, self._id_keys, self._id_codes, self._const_code, self.table.arities)
            heights = batch_heights(codes, self.table.arities, offsets).tolist()
            bounds = offsets.tolist()
            for k, t in enumerate(stale):
                t.__dict__["_facts"] = (list(t), codes[bounds[k]:bounds[k + 1]], heights[k], None)
        return [tree_facts(t) for t in trees]

    def encode(self, trees) -> EncodedBatch:
        """The trees' :class:`EncodedBatch`, from their cached encodings."""
        facts = self._facts_of(trees)
        return batch_from_codes(self.pset, [f[1] for f in facts],
                                [f[3] for f in facts] if self._const_code >= 0 else None)

    def describe_batch(self, trees) -> None:
        """Set ``text`` (= ``str(tree)``) and ``tree_height`` on every tree: one numba pass
        writes all the texts, heights come with the encodings."""
        if not trees:
            return
        facts = self._facts_of(trees)
        batch = batch_from_codes(self.pset, [f[1] for f in facts],
                                 [f[3] for f in facts] if self._const_code >= 0 else None)
        for tree, f, text in zip(trees, facts, program_texts(batch, self.pset)):
            tree.text = text
            tree.tree_height = f[2]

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


def tree_texts(trees: Sequence) -> list[str]:
    return [str(t) for t in trees]
