"""Programs picked out of an encoded batch in one numba pass.

``EncodedBatch.select`` does the same with numpy (an index per node, then three gathers);
the evolver picks a generation's distinct programs out of its encoded offspring every
generation, and this is several times faster there. The result is the same batch.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gpvac.primitives.encode import EncodedBatch


@njit(cache=True)
def _gather(codes, ends, consts, offsets, picks):
    n = picks.shape[0]
    new_offsets = np.zeros(n + 1, dtype=np.int64)
    for k in range(n):
        new_offsets[k + 1] = new_offsets[k] + offsets[picks[k] + 1] - offsets[picks[k]]
    total = new_offsets[n]
    new_codes = np.empty(total, dtype=codes.dtype)
    new_ends = np.empty(total, dtype=np.int32)
    new_consts = np.empty((total, consts.shape[1]), dtype=consts.dtype)
    for k in range(n):
        a = offsets[picks[k]]
        o = new_offsets[k]
        for i in range(new_offsets[k + 1] - o):
            new_codes[o + i] = codes[a + i]
            new_ends[o + i] = ends[a + i] - a + o
            for d in range(consts.shape[1]):
                new_consts[o + i, d] = consts[a + i, d]
    return new_codes, new_ends, new_offsets, new_consts


def select(batch: EncodedBatch, picks) -> EncodedBatch:
    """``batch.select(picks)``: programs ``picks`` as a batch of their own, in that order."""
    picks = np.asarray(picks, dtype=np.int64)
    return EncodedBatch(*_gather(batch.codes, batch.ends, batch.consts, batch.offsets, picks))
