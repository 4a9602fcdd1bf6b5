"""Tree -> flat prefix integer arrays, the input of the numba kernels.

A batch of programs becomes one ``codes`` array (opcodes in prefix order, all programs back
to back), ``offsets`` (program k is ``codes[offsets[k]:offsets[k+1]]``), ``ends`` (for every
node, the absolute index one past the end of its subtree) and ``consts`` (the constant vector
of each node, zeros elsewhere).

Strategy (encoding must cost next to nothing beside a millisecond kernel):
- DEAP trees (``gpvac.evolve.gp.deap_types``): the ids of all nodes of a batch are copied out of the
  trees' item arrays (:func:`object_ids`), and one numba pass (:func:`encode_ids`) looks
  each up in an id table (both in ``gpvac.primitives.node_ids``, re-exported here) and writes opcodes, subtree ends and heights: no Python code runs
  per node. Only the nodes of an ephemeral constant (the lawnmower's ``vec``) are visited in
  Python, for their values.
- Programs (:func:`encode_programs`): each Program keeps its own opcode arrays
  (``Program.codes``, ``.ends``, ``.consts``, computed once; a parsed program has them from
  the parser), so a batch is their concatenation: no Python code runs per node.
- Everything else per node (subtree ends, heights, the program text) is one numba pass over
  the whole batch.
- :class:`ProgramBatch` is a sequence of Programs that carries its encoding: the Programs
  themselves are built only when someone reads them, and ``encode_programs`` returns the
  carried batch as it is.
"""

from __future__ import annotations

from dataclasses import dataclass
from operator import attrgetter
from typing import Sequence

import numpy as np
from numba import njit

from gpvac.primitives.node_ids import (height_step, encode_ids, height_from_ids,  # noqa: F401
                                        id_table, object_ids, scratch_ids)
from gpvac.primitives.text import Node, Program

_CODES = attrgetter("codes")
_ENDS = attrgetter("ends")
_CONSTS = attrgetter("consts")


@dataclass(frozen=True)
class EncodedBatch:
    codes: np.ndarray    # int16 (total_nodes,)
    ends: np.ndarray     # int32 (total_nodes,)
    offsets: np.ndarray  # int64 (n_programs + 1,)
    consts: np.ndarray   # int16 (total_nodes, 2)

    @property
    def n_programs(self) -> int:
        return len(self.offsets) - 1

    @property
    def sizes(self) -> np.ndarray:
        """Nodes per program (int64)."""
        return np.diff(self.offsets)

    def select(self, indices) -> "EncodedBatch":
        """Programs ``indices`` (ascending or not) as a batch of their own, in that order."""
        idx = np.asarray(indices, dtype=np.int64)
        starts = self.offsets[idx]
        sizes = self.offsets[idx + 1] - starts
        offsets = _offsets(sizes)
        shift = np.repeat(starts - offsets[:-1], sizes)  # old index - new index, per node
        where = np.arange(int(offsets[-1]), dtype=np.int64) + shift
        return EncodedBatch(self.codes[where], (self.ends[where] - shift).astype(np.int32),
                            offsets, self.consts[where])

    def take(self, start: int, stop: int) -> "EncodedBatch":
        """Programs ``start..stop-1`` as a batch of their own (contiguous slices, shifted ends)."""
        a, b = int(self.offsets[start]), int(self.offsets[stop])
        return EncodedBatch(self.codes[a:b], self.ends[a:b] - np.int32(a),
                            self.offsets[start:stop + 1] - a, self.consts[a:b])


@njit(cache=True)
def subtree_ends(codes, arities, offsets):
    """One reverse pass per program: end[i] = one past the last node of the subtree at i."""
    n = codes.shape[0]
    ends = np.empty(n, dtype=np.int32)
    stack = np.empty(n + 1, dtype=np.int32)
    for k in range(offsets.shape[0] - 1):
        sp = 0
        for i in range(offsets[k + 1] - 1, offsets[k] - 1, -1):
            a = arities[codes[i]]
            if a == 0:
                ends[i] = i + 1
            else:
                # the last child's end is this node's end; children are on the stack in order
                last = stack[sp - a]
                ends[i] = last
                sp -= a
            stack[sp] = ends[i]
            sp += 1
    return ends


@njit(cache=True, nogil=True)
def tree_height(codes, arities):
    """Depth of the deepest node of one prefix program (the root is depth 0, as in DEAP)."""
    left = np.empty(codes.shape[0] + 1, dtype=np.int32)
    sp, best = 0, 0
    for i in range(codes.shape[0]):
        sp, best = height_step(left, sp, best, arities[codes[i]])
    return best


@njit(cache=True, nogil=True)
def batch_heights(codes, arities, offsets):
    out = np.empty(offsets.shape[0] - 1, dtype=np.int64)
    for k in range(out.shape[0]):
        out[k] = tree_height(codes[offsets[k]:offsets[k + 1]], arities)
    return out


@njit(cache=True)
def _write_int(buf, pos, v):
    if v < 0:
        buf[pos] = 45  # '-'
        pos += 1
        v = -v
    digits = 1
    t = v
    while t >= 10:
        t //= 10
        digits += 1
    for d in range(digits - 1, -1, -1):
        buf[pos + d] = 48 + v % 10
        v //= 10
    return pos + digits


@njit(cache=True)
def _format_batch(codes, consts, offsets, arities, names, name_starts, const_code, const_dims):
    """All programs' texts (DEAP's ``str(tree)``) in one ASCII buffer, and where each starts."""
    n = codes.shape[0]
    # a node writes its name, at most ", " before it and "(" or ")"s after: bound the buffer
    longest = 0
    for c in range(name_starts.shape[0] - 1):
        longest = max(longest, name_starts[c + 1] - name_starts[c])
    buf = np.empty(n * (longest + 4 + const_dims * 8) + 1, dtype=np.uint8)
    starts = np.empty(offsets.shape[0], dtype=np.int64)
    left = np.empty(n + 1, dtype=np.int32)
    pos = 0
    for k in range(offsets.shape[0] - 1):
        starts[k] = pos
        sp = 0
        for i in range(offsets[k], offsets[k + 1]):
            c = codes[i]
            for j in range(name_starts[c], name_starts[c + 1]):
                buf[pos] = names[j]
                pos += 1
            if c == const_code:
                buf[pos] = 40  # '('
                pos += 1
                for d in range(const_dims):
                    if d:
                        buf[pos] = 44  # ','
                        pos += 1
                    pos = _write_int(buf, pos, consts[i, d])
                buf[pos] = 41  # ')'
                pos += 1
            a = arities[c]
            if a > 0:
                buf[pos] = 40
                pos += 1
                left[sp] = a
                sp += 1
                continue
            while sp > 0:  # a leaf finishes an argument, maybe a whole call, and so on up
                left[sp - 1] -= 1
                if left[sp - 1] > 0:
                    buf[pos] = 44
                    buf[pos + 1] = 32
                    pos += 2
                    break
                buf[pos] = 41
                pos += 1
                sp -= 1
    starts[offsets.shape[0] - 1] = pos
    return buf[:pos], starts


class CodeTable:
    """A primitive set's lookup tables: opcode by name, arity and shared Node by opcode."""

    def __init__(self, pset):
        const = pset.constant
        size = max([p.opcode for p in pset.primitives] + ([const.opcode] if const else [])) + 1
        self.pset = pset
        self.arities = np.zeros(size, dtype=np.int16)
        self.lookup: dict[str, int] = {}
        self.nodes: list[Node | None] = [None] * size  # opcode -> the one shared Node
        for p in pset.primitives:
            self.arities[p.opcode] = p.arity
            self.lookup[p.name] = p.opcode
            self.nodes[p.opcode] = Node(p.name, p.arity)
        self.const_code = const.opcode if const is not None else -1
        self.const_dims = const.dims if const is not None else 0
        if const is not None:
            self.lookup[const.name] = const.opcode
        names = [b""] * size
        for name, code in self.lookup.items():
            names[code] = name.encode("ascii")
        self.names = np.frombuffer(b"".join(names) or b"\0", dtype=np.uint8)
        self.name_starts = np.zeros(size + 1, dtype=np.int64)
        self.name_starts[1:] = np.cumsum([len(x) for x in names])
        self._consts: dict[tuple, Node] = {}

    def node(self, code: int, value=None) -> Node:
        if code != self.const_code:
            return self.nodes[code]
        found = self._consts.get(value)
        if found is None:
            found = self._consts[value] = Node(self.pset.constant.name, 0, value)
        return found


_TABLES: dict[str, CodeTable] = {}


def code_table(pset) -> CodeTable:
    """The (cached) :class:`CodeTable` of ``pset``."""
    found = _TABLES.get(pset.id)
    if found is None:
        found = _TABLES[pset.id] = CodeTable(pset)
    return found


def _tables(pset):  # the former private API: (arities, name -> opcode)
    t = code_table(pset)
    return t.arities, t.lookup


def _offsets(lengths) -> np.ndarray:
    offsets = np.zeros(len(lengths) + 1, dtype=np.int64)
    np.cumsum(lengths, out=offsets[1:])
    return offsets


def encode_programs(programs: Sequence[Program]) -> EncodedBatch:
    """Encode programs of one primitive set into an :class:`EncodedBatch`."""
    carried = getattr(programs, "encoded", None)
    if carried is not None:  # a ProgramBatch knows its encoding
        return carried
    if not programs:
        raise ValueError("encode_programs needs at least one program")
    pset = programs[0].pset
    for k, prog in enumerate(programs):
        if prog.pset is not pset and prog.pset.id != pset.id:
            raise ValueError(f"program {k} is for {prog.pset.id}, the batch is {pset.id}")
    sizes = np.fromiter(map(len, programs), np.int64, len(programs))
    offsets = _offsets(sizes)
    # each Program keeps its arrays (computed once, at parse time for parsed ones)
    codes = np.concatenate(list(map(_CODES, programs)))
    ends = np.concatenate(list(map(_ENDS, programs)))
    ends += np.repeat(offsets[:-1], sizes).astype(np.int32)
    if pset.constant is not None:
        consts = np.concatenate(list(map(_CONSTS, programs)))
    else:
        consts = np.zeros((int(offsets[-1]), 2), dtype=np.int16)
    return EncodedBatch(codes, ends, offsets, consts)


def program_heights(batch: EncodedBatch, pset) -> np.ndarray:
    """Height of every program of ``batch`` (int64)."""
    return batch_heights(batch.codes, code_table(pset).arities, batch.offsets)


def program_texts(batch: EncodedBatch, pset) -> list[str]:
    """The canonical text (:func:`~gpvac.primitives.format_program`) of every program."""
    t = code_table(pset)
    buf, starts = _format_batch(batch.codes, batch.consts, batch.offsets, t.arities, t.names,
                                t.name_starts, t.const_code, t.const_dims)
    text = buf.tobytes().decode("ascii")
    bounds = starts.tolist()
    return [text[a:b] for a, b in zip(bounds, bounds[1:])]


def decode_program(batch: EncodedBatch, k: int, pset) -> Program:
    """Program ``k`` of ``batch`` (shared Node objects; constants read from ``consts``)."""
    t = code_table(pset)
    a, b = int(batch.offsets[k]), int(batch.offsets[k + 1])
    codes = batch.codes[a:b].tolist()
    if t.const_code < 0:
        return Program(pset, tuple(map(t.nodes.__getitem__, codes)))
    dims = t.const_dims
    rows = batch.consts[a:b, :dims].tolist()
    return Program(pset, tuple(t.node(c, tuple(r) if c == t.const_code else None) for c, r in zip(codes, rows)))


class ProgramBatch(Sequence):
    """A read-only sequence of Programs that carries their :class:`EncodedBatch`.

    A Program is built the first time it is read; encoding the batch costs nothing."""

    def __init__(self, pset, encoded: EncodedBatch | None):
        self.pset, self.encoded = pset, encoded  # None: no programs
        self._built: list[Program | None] = [None] * (encoded.n_programs if encoded is not None else 0)

    def __len__(self) -> int:
        return len(self._built)

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        prog = self._built[k]
        if prog is None:
            prog = self._built[k] = decode_program(self.encoded, range(len(self))[k], self.pset)
        return prog

    def __eq__(self, other) -> bool:
        return isinstance(other, Sequence) and len(self) == len(other) and all(
            a == b for a, b in zip(self, other))

    def __repr__(self) -> str:
        return f"ProgramBatch({len(self)} programs of {self.pset.id})"
