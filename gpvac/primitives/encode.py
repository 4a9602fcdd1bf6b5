"""Tree -> flat prefix integer arrays, the input of the numba kernels.

A batch of programs becomes one ``codes`` array (opcodes in prefix order, all programs back
to back), ``offsets`` (program k is ``codes[offsets[k]:offsets[k+1]]``), ``ends`` (for every
node, the absolute index one past the end of its subtree) and ``consts`` (the constant vector
of each node, zeros elsewhere).

Strategy (encoding must cost next to nothing beside a millisecond kernel):
- DEAP trees (``gpvac.evolve._deap``): the ids of all nodes of a batch are copied out of the
  trees' item arrays (:func:`object_ids`), and one numba pass (:func:`encode_ids`) looks
  each up in an id table and writes opcodes, subtree ends and heights: no Python code runs
  per node. Only the nodes of an ephemeral constant (the lawnmower's ``vec``) are visited in
  Python, for their values.
- Programs (:func:`encode_programs`): a node becomes its opcode by one table lookup, done for
  a whole batch by ``np.fromiter`` over C-level ``map`` calls.
- Everything else per node (subtree ends, heights, the program text) is one numba pass over
  the whole batch.
- :class:`ProgramBatch` is a sequence of Programs that carries its encoding: the Programs
  themselves are built only when someone reads them, and ``encode_programs`` returns the
  carried batch as it is.
"""

from __future__ import annotations

import ctypes
import struct
import sys
import sysconfig
from dataclasses import dataclass
from itertools import chain
from operator import attrgetter
from typing import Sequence

import numpy as np
from numba import njit

from gpvac.primitives.text import Node, Program

_NAME = attrgetter("name")
_NODES = attrgetter("nodes")


def _ids_by_iteration(items: list) -> np.ndarray:
    return np.fromiter(map(id, items), np.int64, len(items))


#: Where a list keeps its item pointers on 64-bit CPython with the GIL (``PyListObject.ob_item``).
_OB_ITEM = 24
_POINTERS_READABLE = (sys.implementation.name == "cpython" and struct.calcsize("P") == 8
                      and not sysconfig.get_config_var("Py_GIL_DISABLED"))


def _ids_by_pointer_copy(items: list) -> np.ndarray:
    n = len(items)
    address = ctypes.c_void_p.from_address(id(items) + _OB_ITEM).value
    return np.frombuffer(ctypes.string_at(address, 8 * n), dtype=np.int64)


def _pointer_copy_works() -> bool:
    if not _POINTERS_READABLE:
        return False
    probe = [object() for _ in range(5)]
    try:
        return _ids_by_pointer_copy(probe).tolist() == [id(x) for x in probe]
    except (ValueError, OSError):
        return False


_FAST_IDS = _pointer_copy_works()


def _scratch(n: int) -> tuple[np.ndarray, int]:
    buf = np.zeros(n, dtype=np.int64)
    return buf, buf.ctypes.data


_SCRATCH = [_scratch(1024)]


def scratch_ids(items: list) -> np.ndarray:
    """:func:`object_ids` into a buffer that the next call overwrites (for a caller that is
    done with the ids before it calls again: one copy, no allocation)."""
    n = len(items)
    if not (_FAST_IDS and n):
        return object_ids(items)
    buf, address = _SCRATCH[0]
    if len(buf) < n:
        buf, address = _SCRATCH[0] = _scratch(2 * n)
    ctypes.memmove(address, ctypes.c_void_p.from_address(id(items) + _OB_ITEM).value, 8 * n)
    ids = buf[:n]
    if ids[0] == id(items[0]) and ids[-1] == id(items[-1]):
        return ids
    return object_ids(items)


def object_ids(items: list) -> np.ndarray:
    """``id()`` of every item of a list (a ``list`` or a list subclass such as a DEAP tree),
    as int64, read-only.

    On CPython an object's id is its address and a list holds its items as an array of
    addresses, so the array is copied in one step (no Python code per item); the first and
    last ids are checked against ``id()``, and anywhere else (or if that check ever fails)
    the ids are collected item by item."""
    global _FAST_IDS
    if not items:
        return np.zeros(0, dtype=np.int64)
    if _FAST_IDS:
        ids = _ids_by_pointer_copy(items)
        if ids[0] == id(items[0]) and ids[-1] == id(items[-1]):
            return ids
        _FAST_IDS = False
    return _ids_by_iteration(items)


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


@njit(cache=True, nogil=True, inline="always")
def _height_step(left, sp, best, a):
    """One node of a prefix walk for the height: ``left`` holds, per open call, the arguments
    still to finish; a node of arity ``a`` opens a call or finishes arguments up the stack.
    Returns the new (sp, best) (best = the deepest open depth so far)."""
    if a > 0:
        left[sp] = a
        sp += 1
        if sp > best:
            best = sp
    else:
        while sp > 0:
            left[sp - 1] -= 1
            if left[sp - 1] > 0:
                break
            sp -= 1
    return sp, best


@njit(cache=True, nogil=True)
def tree_height(codes, arities):
    """Depth of the deepest node of one prefix program (the root is depth 0, as in DEAP)."""
    left = np.empty(codes.shape[0] + 1, dtype=np.int32)
    sp, best = 0, 0
    for i in range(codes.shape[0]):
        sp, best = _height_step(left, sp, best, arities[codes[i]])
    return best


#: Bits of an id below the slot of :func:`id_table` (objects are 16-byte aligned).
_ID_SHIFT = 4


def id_table(ids, codes) -> tuple[np.ndarray, np.ndarray]:
    """An open-addressing table (keys, values) mapping object ids to opcodes, for
    :func:`encode_ids`: the slot of an id is ``(id >> 4) & (size - 1)``, then the next free
    slot; empty slots hold key -1."""
    size = 16
    while size < 4 * len(ids):
        size *= 2
    keys = np.full(size, -1, dtype=np.int64)
    values = np.zeros(size, dtype=np.int16)
    for x, c in zip(ids, codes):
        slot = (int(x) >> _ID_SHIFT) & (size - 1)
        while keys[slot] != -1:
            slot = (slot + 1) & (size - 1)
        keys[slot], values[slot] = int(x), int(c)
    return keys, values


@njit(cache=True, nogil=True)
def encode_ids(ids, offsets, keys, values, other, arities):
    """Opcodes, subtree ends and heights of trees given their nodes' ids, in one pass.

    ``ids`` (int64) holds every node of every tree back to back (tree k is
    ``ids[offsets[k]:offsets[k+1]]``); ``keys``/``values`` are an :func:`id_table` of the
    primitives; an id not in it gets ``other`` (the constant's opcode). Each tree is walked
    backwards with a stack of finished subtrees (their end and height), so a node's end is
    its last child's end and its height one more than its children's highest.
    Returns (codes int16, ends int32, heights int64 per tree)."""
    n = ids.shape[0]
    mask = keys.shape[0] - 1
    codes = np.empty(n, dtype=np.int16)
    ends = np.empty(n, dtype=np.int32)
    n_trees = offsets.shape[0] - 1
    heights = np.zeros(n_trees, dtype=np.int64)
    stack_end = np.empty(n + 1, dtype=np.int32)
    stack_height = np.empty(n + 1, dtype=np.int32)
    for k in range(n_trees):
        sp = 0
        for i in range(offsets[k + 1] - 1, offsets[k] - 1, -1):
            x = ids[i]
            slot = (x >> _ID_SHIFT) & mask
            while keys[slot] != x and keys[slot] != -1:
                slot = (slot + 1) & mask
            c = values[slot] if keys[slot] == x else other
            codes[i] = c
            a = arities[c]
            if a == 0:
                end = i + 1
                h = 0
            else:  # the children are on the stack, the first on top
                end = stack_end[sp - a]
                h = stack_height[sp - 1]
                for j in range(sp - a, sp - 1):
                    h = max(h, stack_height[j])
                h += 1
                sp -= a
            ends[i] = end
            stack_end[sp] = end
            stack_height[sp] = h
            sp += 1
        heights[k] = stack_height[0]
    return codes, ends, heights


@njit(cache=True, nogil=True)
def height_from_ids(ids, keys, arities):
    """Height of one tree (the root is depth 0, as in DEAP) from its nodes' ids, by an
    :func:`id_table` of arities; an id not in it is a leaf (a constant)."""
    mask = keys.shape[0] - 1
    left = np.empty(ids.shape[0] + 1, dtype=np.int32)  # per open call: arguments still to finish
    sp = 0
    best = 0
    for i in range(ids.shape[0]):
        x = ids[i]
        slot = (x >> _ID_SHIFT) & mask
        while keys[slot] != x and keys[slot] != -1:
            slot = (slot + 1) & mask
        sp, best = _height_step(left, sp, best, arities[slot] if keys[slot] == x else 0)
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
        if prog.pset.id != pset.id:
            raise ValueError(f"program {k} is for {prog.pset.id}, the batch is {pset.id}")
    table = code_table(pset)
    offsets = _offsets(np.fromiter(map(len, programs), np.int64, len(programs)))
    total = int(offsets[-1])
    nodes = chain.from_iterable(map(_NODES, programs))
    codes = np.fromiter(map(table.lookup.__getitem__, map(_NAME, nodes)), np.int16, total)
    consts = np.zeros((total, 2), dtype=np.int16)
    if table.const_code >= 0:
        where = np.flatnonzero(codes == table.const_code)
        if len(where):
            flat = list(chain.from_iterable(map(_NODES, programs)))
            for i in where.tolist():
                value = flat[i].value
                consts[i, :len(value)] = value
    ends = subtree_ends(codes, table.arities, offsets)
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
