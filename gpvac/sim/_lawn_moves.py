"""The mower itself, as the lawnmower kernel (``_lawn_kernels``) moves it: where it starts,
and what LEFT, MOW and FROG do.

The lawn is a torus of ``rows`` x ``cols`` squares; the mower starts in the middle square
(mown), facing north. Heading 0 = north (row - 1), 1 = east, 2 = south, 3 = west.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gpvac.primitives import lawnmower as L

LEFT, MOW = L.LEFT, L.MOW
DROW = np.array([-1, 0, 1, 0], dtype=np.int64)
DCOL = np.array([0, 1, 0, -1], dtype=np.int64)


@njit(cache=True, nogil=True, inline="always")
def mower_start(mowed, rows, cols):
    """Clear the lawn and put the mower on its middle square: its (row, col)."""
    mowed[:, :] = 0
    r = rows // 2
    c = cols // 2
    mowed[r, c] = 1
    return r, c


@njit(cache=True, nogil=True, inline="always")
def mower_act(op, h, r, c, x, y, rows, cols, mowed):
    """LEFT, MOW or FROG by (x to the mower's right, y ahead of it) from square (r, c) with
    heading ``h``: the new (heading, row, col) and 1 if a square was newly mown, else 0."""
    if op == LEFT:
        return (h + 3) & 3, r, c, 0
    if op == MOW:
        r = (r + DROW[h]) % rows
        c = (c + DCOL[h]) % cols
    else:  # FROG
        hr = (h + 1) & 3
        r = (r + y * DROW[h] + x * DROW[hr]) % rows
        c = (c + y * DCOL[h] + x * DCOL[hr]) % cols
    if mowed[r, c] == 0:
        mowed[r, c] = 1
        return h, r, c, 1
    return h, r, c, 0
