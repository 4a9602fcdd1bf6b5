"""Tree -> flat prefix integer arrays, the input of the numba kernels.

A batch of programs becomes one ``codes`` array (opcodes in prefix order, all programs back
to back), ``offsets`` (program k is ``codes[offsets[k]:offsets[k+1]]``), ``ends`` (for every
node, the absolute index one past the end of its subtree) and ``consts`` (the constant vector
of each node, zeros elsewhere).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from numba import njit

from gpvac.primitives.text import Program


@dataclass(frozen=True)
class EncodedBatch:
    codes: np.ndarray    # int16 (total_nodes,)
    ends: np.ndarray     # int32 (total_nodes,)
    offsets: np.ndarray  # int64 (n_programs + 1,)
    consts: np.ndarray   # int16 (total_nodes, 2)

    @property
    def n_programs(self) -> int:
        return len(self.offsets) - 1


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


def _tables(pset):
    size = max([p.opcode for p in pset.primitives] + ([pset.constant.opcode] if pset.constant else [])) + 1
    arities = np.zeros(size, dtype=np.int16)
    lookup = {}
    for p in pset.primitives:
        arities[p.opcode] = p.arity
        lookup[p.name] = p.opcode
    if pset.constant is not None:
        lookup[pset.constant.name] = pset.constant.opcode
    return arities, lookup


_TABLE_CACHE: dict = {}


def encode_programs(programs: Sequence[Program]) -> EncodedBatch:
    """Encode programs of one primitive set into an :class:`EncodedBatch`."""
    if not programs:
        raise ValueError("encode_programs needs at least one program")
    pset = programs[0].pset
    if pset.id not in _TABLE_CACHE:
        _TABLE_CACHE[pset.id] = _tables(pset)
    arities, lookup = _TABLE_CACHE[pset.id]
    offsets = np.zeros(len(programs) + 1, dtype=np.int64)
    flat: list[int] = []
    const_rows: list[tuple[int, tuple]] = []
    for k, prog in enumerate(programs):
        if prog.pset.id != pset.id:
            raise ValueError(f"program {k} is for {prog.pset.id}, the batch is {pset.id}")
        base = len(flat)
        for j, node in enumerate(prog.nodes):
            flat.append(lookup[node.name])
            if node.value is not None:
                const_rows.append((base + j, node.value))
        offsets[k + 1] = len(flat)
    codes = np.asarray(flat, dtype=np.int16)
    consts = np.zeros((len(flat), 2), dtype=np.int16)
    for idx, value in const_rows:
        consts[idx, : len(value)] = value
    ends = subtree_ends(codes, arities, offsets)
    return EncodedBatch(codes, ends, offsets, consts)
