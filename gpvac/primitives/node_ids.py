"""Node ids of DEAP trees, for encoding a tree without Python code per node.

On CPython an object's id is its address and a list keeps its items as an array of
addresses, so the ids of all nodes of a batch of trees are copied out in one step
(:func:`object_ids`); an open-addressing table of the primitives' ids (:func:`id_table`)
then turns them into opcodes, subtree ends and heights in one numba pass
(:func:`encode_ids`, :func:`height_from_ids`). Used by ``gpvac.evolve.gp.deap_types``.

Compiled, the ids are read straight from the lists' memory (:func:`tree_ids`,
:func:`list_height`: a list's length and item pointer, then its items), so a batch of trees
needs no Python list of all their nodes; the reader checks itself on a probe first, and
without it (or without the JIT) the ids are copied per list as above.
"""

from __future__ import annotations

import ctypes
import struct
import sys
import sysconfig

import numba
import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic


def _ids_by_iteration(items: list) -> np.ndarray:
    return np.fromiter(map(id, items), np.int64, len(items))


#: Where a list keeps its item pointers on 64-bit CPython with the GIL (``PyListObject.ob_item``),
#: and its length (``ob_size``).
OB_ITEM, OB_SIZE = 24, 16
_POINTERS_READABLE = (sys.implementation.name == "cpython" and struct.calcsize("P") == 8
                      and not sysconfig.get_config_var("Py_GIL_DISABLED"))


def _ids_by_pointer_copy(items: list) -> np.ndarray:
    n = len(items)
    address = ctypes.c_void_p.from_address(id(items) + OB_ITEM).value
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
    ctypes.memmove(address, ctypes.c_void_p.from_address(id(items) + OB_ITEM).value, 8 * n)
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


@njit(cache=True, nogil=True, inline="always")
def height_step(left, sp, best, a):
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


@njit(cache=True, nogil=True, inline="always")
def lookup(keys, values, missing, x):
    """The value of id ``x`` in an :func:`id_table` (``keys``, ``values``), ``missing`` when
    it is not there."""
    mask = keys.shape[0] - 1
    slot = (x >> _ID_SHIFT) & mask
    while keys[slot] != x and keys[slot] != -1:
        slot = (slot + 1) & mask
    return values[slot] if keys[slot] == x else missing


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
            c = lookup(keys, values, other, x)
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
    left = np.empty(ids.shape[0] + 1, dtype=np.int32)  # per open call: arguments still to finish
    sp = 0
    best = 0
    for i in range(ids.shape[0]):
        x = ids[i]
        sp, best = height_step(left, sp, best, lookup(keys, arities, 0, x))
    return best


@intrinsic
def word_at(typingctx, address):
    """The 8-byte integer at ``address`` (callers read only lists that they hold)."""
    if not isinstance(address, types.Integer):
        return None

    def codegen(context, builder, signature, args):
        return builder.load(builder.inttoptr(args[0], ir.IntType(64).as_pointer()))

    return types.int64(address), codegen


@njit(cache=True)  # not nogil: with the GIL held no Python code changes the lists meanwhile
def _gather_ids(addresses):
    """The items' ids of the lists at ``addresses``, back to back, and where each list starts."""
    n = addresses.shape[0]
    offsets = np.zeros(n + 1, dtype=np.int64)
    for k in range(n):
        offsets[k + 1] = offsets[k] + word_at(addresses[k] + OB_SIZE)
    ids = np.empty(offsets[n], dtype=np.int64)
    for k in range(n):
        items = word_at(addresses[k] + OB_ITEM)
        a = offsets[k]
        for i in range(offsets[k + 1] - a):
            ids[a + i] = word_at(items + 8 * i)
    return ids, offsets


@njit(cache=True)
def _list_height(address, keys, arities):
    """:func:`height_from_ids` of the list at ``address``, its ids read in place."""
    n = word_at(address + OB_SIZE)
    items = word_at(address + OB_ITEM)
    left = np.empty(n + 1, dtype=np.int32)
    sp = 0
    best = 0
    for i in range(n):
        x = word_at(items + 8 * i)
        sp, best = height_step(left, sp, best, lookup(keys, arities, 0, x))
    return best


_DIRECT: list = []  # [True/False] once probed


def direct() -> bool:
    if not _DIRECT:
        works = _FAST_IDS and not numba.config.DISABLE_JIT
        if works:
            probe = [[object() for _ in range(3)], [], [object()]]
            ids, offsets = _gather_ids(object_ids(probe))
            works = (offsets.tolist() == [0, 3, 3, 4]
                     and ids.tolist() == [id(x) for lst in probe for x in lst])
        _DIRECT.append(works)
    return _DIRECT[0]


def tree_ids(trees: list) -> tuple[np.ndarray, np.ndarray]:
    """The ids of all items of ``trees`` (a list of lists, e.g. DEAP trees) back to back, and
    the offsets (tree k is ``ids[offsets[k]:offsets[k+1]]``)."""
    if trees and direct():
        return _gather_ids(object_ids(trees))
    offsets = np.zeros(len(trees) + 1, dtype=np.int64)
    np.cumsum(np.fromiter(map(len, trees), np.int64, len(trees)), out=offsets[1:])
    flat: list = []
    for t in trees:
        flat += t
    return object_ids(flat), offsets


def list_height(tree: list, keys, arities) -> int:
    """:func:`height_from_ids` of ``tree``'s items (``keys``/``arities``: an :func:`id_table`)."""
    if direct():
        return int(_list_height(id(tree), keys, arities))
    return int(height_from_ids(scratch_ids(tree), keys, arities))
