"""The map moves on the grid, shared by both grid batch kernels (``_kernels.run_vacuum`` and
``_grid_table.run_table``): vacuum-3's ``goto_uncleaned``, whose plan is
:func:`gpvac.primitives.goto_plan.plan_uncleaned` (the robot's too), and vacuum-4's
``lane_forward``."""

from __future__ import annotations

import numpy as np
from numba import njit

from gpvac.primitives.goto_plan import plan_uncleaned
from gpvac.primitives.vacuum import RUN_CELLS

#: Headings (0 north, 1 east, 2 south, 3 west) after a first move ahead, left, right, back.
_TURN = (0, 3, 1, 2)


@njit(cache=True, nogil=True, inline="always")
def _row(record, path, curve, actions, pos, width, n_clean):
    """With ``record``: the path row and coverage-curve entry of action ``actions``."""
    if record:
        path[actions, 0] = pos // width
        path[actions, 1] = pos % width
        curve[actions] = n_clean


@njit(cache=True, nogil=True)
def goto_scratch(size):
    """``plan_uncleaned``'s scratch for a flat grid of ``size`` cells, the stamp counter, and
    an empty path and curve (for runs that record nothing)."""
    return (np.zeros(size, dtype=np.int64), np.zeros(size, dtype=np.int8), np.zeros(size, dtype=np.int64),
            np.zeros(1, dtype=np.int64), np.zeros((1, 2), dtype=np.int32), np.zeros(1, dtype=np.int32))


@njit(cache=True, nogil=True)
def grid_goto(flat, seen, pos, h, step, budget, actions, bumps, turns, n_clean, auc, mark, came, queue,
              stamp, record, path, curve, width):
    """One ``goto_uncleaned`` from cell ``pos`` facing ``h`` (``step``: the four moves N, E,
    S, W): quarter turns to the first move's heading and the moves of its leg, one action
    each, none past the budget; with nothing left to clean, a forward. Returns (pos, h,
    actions, bumps, turns, n_clean, auc)."""
    order = np.empty(4, dtype=np.int64)
    for q in range(4):
        order[q] = step[(h + _TURN[q]) & 3]
    stamp[0] += 1
    q, n = plan_uncleaned(flat, seen, pos, order, RUN_CELLS, mark, stamp[0], came, queue)
    if q < 0:  # a forward
        actions += 1
        if flat[pos + step[h]]:
            bumps += 1
        else:
            pos += step[h]
        auc += n_clean
        _row(record, path, curve, actions, pos, width, n_clean)
        return pos, h, actions, bumps, turns, n_clean, auc
    quarter = 2 if q == 3 else (0 if q == 0 else 1)
    dh = 3 if q == 1 else 1
    for _ in range(quarter):
        if actions >= budget:
            return pos, h, actions, bumps, turns, n_clean, auc
        h = (h + dh) & 3
        actions += 1
        turns += 1
        auc += n_clean
        _row(record, path, curve, actions, pos, width, n_clean)
    for _ in range(n):
        if actions >= budget:
            break
        pos += step[h]
        if seen[pos] == 0:
            seen[pos] = 1
            n_clean += 1
        actions += 1
        auc += n_clean
        _row(record, path, curve, actions, pos, width, n_clean)
    return pos, h, actions, bumps, turns, n_clean, auc


@njit(cache=True, nogil=True)
def grid_lane(flat, seen, pos, step_h, budget, actions, bumps, n_clean, auc, record, path, curve, width):
    """One ``lane_forward`` from cell ``pos`` by flat step ``step_h``: a forward (into an
    obstacle, a bump), then on while the cell ahead is free and not cleaned, at most
    ``RUN_CELLS`` cells, one action each, none past the budget. Returns (pos, actions, bumps,
    n_clean, auc)."""
    moved = 0
    while True:
        actions += 1
        nxt = pos + step_h
        if flat[nxt]:
            bumps += 1
        else:
            pos = nxt
            if seen[pos] == 0:
                seen[pos] = 1
                n_clean += 1
        moved += 1
        auc += n_clean
        _row(record, path, curve, actions, pos, width, n_clean)
        nxt = pos + step_h
        if actions >= budget or moved >= RUN_CELLS or flat[nxt] or seen[nxt]:
            break
    return pos, actions, bumps, n_clean, auc
