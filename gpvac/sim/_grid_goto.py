"""The moves on the grid, shared by both grid batch kernels (``_kernels.run_vacuum`` and
``_grid_table.run_table``): the straight walk of ``forward``, vacuum-2's
``forward_until_obstacle``, vacuum-4's ``lane_forward`` and vacuum-7's
``forward_to_opening``, and vacuum-3's
``goto_uncleaned``, whose plan is :func:`gpvac.primitives.goto_plan.plan_uncleaned` (the
robot's too).

They take three records, tuples that numba passes as flat arguments:

- the room ``(flat, seen, step, width)``: the padded grid flattened (1 = obstacle), the
  cleaned map of the same size, the four flat moves N, E, S, W and the grid's row length
  (which turns a flat cell into a path row);
- the walk ``(pos, h, actions, bumps, turns, n_clean, auc)``: the cell and heading, the
  counts so far and the area under the cleaned-count curve; a move returns the walk after it;
- the trace ``(record, path, curve)``: with ``record``, the path row and cleaned count
  after every action (:func:`no_trace` when nothing is recorded).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from gpvac.primitives.goto_plan import plan_uncleaned
from gpvac.primitives.vacuum import RUN_CELLS

#: Headings (0 north, 1 east, 2 south, 3 west) after a first move ahead, left, right, back.
_TURN = (0, 3, 1, 2)


@njit(cache=True, nogil=True, inline="always")
def _row(trace, width, actions, pos, n_clean):
    """With the trace's ``record``: the path row and coverage-curve entry of action ``actions``."""
    record, path, curve = trace
    if record:
        path[actions, 0] = pos // width
        path[actions, 1] = pos % width
        curve[actions] = n_clean


@njit(cache=True, nogil=True)
def goto_scratch(size):
    """``plan_uncleaned``'s scratch for a flat grid of ``size`` cells and the stamp counter."""
    return (np.zeros(size, dtype=np.int64), np.zeros(size, dtype=np.int8), np.zeros(size, dtype=np.int64),
            np.zeros(1, dtype=np.int64))


@njit(cache=True, nogil=True, inline="always")
def no_trace():
    """The trace of a run that records nothing (an empty path and curve)."""
    return False, np.zeros((1, 2), dtype=np.int32), np.zeros(1, dtype=np.int32)


#: Where a straight walk stops besides an obstacle ahead, the budget and its ``most`` cells
#: (:func:`grid_walk`'s ``stop``): nowhere else (forward, forward_until_obstacle, a goto leg),
#: before a cleaned cell (vacuum-4's lane_forward), beside an opening in a wall it passed
#: (vacuum-7's forward_to_opening).
STOP_OBSTACLE, STOP_CLEANED, STOP_OPENING = 0, 1, 2


@njit(cache=True, nogil=True)
def grid_walk(room, walk, budget, trace, most, stop):
    """Straight ahead, one action per cell: a forward (into an obstacle, a bump), then on
    while the cell ahead is free, at most ``most`` cells, none past the budget; with ``stop``
    ``STOP_CLEANED`` it also stops before a cleaned cell, with ``STOP_OPENING`` in the first
    cell with a free cell beside it on a side (left or right of the heading) that had an
    obstacle beside a cell the walk moved from. ``forward`` is ``most`` 1,
    ``forward_until_obstacle`` ``RUN_CELLS``, ``lane_forward`` ``RUN_CELLS`` with
    ``STOP_CLEANED``, ``forward_to_opening`` ``RUN_CELLS`` with ``STOP_OPENING``, a
    ``goto_uncleaned`` leg its length. Returns the walk after it."""
    flat, seen, step, width = room
    pos, h, actions, bumps, turns, n_clean, auc = walk
    step_h = step[h]
    left = step[(h + 3) & 3]
    right = step[(h + 1) & 3]
    wall_left = False
    wall_right = False
    moved = 0
    while True:
        actions += 1
        nxt = pos + step_h
        if flat[nxt]:
            bumps += 1
        else:
            if stop == STOP_OPENING:
                wall_left = wall_left or flat[pos + left] != 0
                wall_right = wall_right or flat[pos + right] != 0
            pos = nxt
            if seen[pos] == 0:
                seen[pos] = 1
                n_clean += 1
        moved += 1
        auc += n_clean
        _row(trace, width, actions, pos, n_clean)
        nxt = pos + step_h
        if actions >= budget or moved >= most or flat[nxt] or (stop == STOP_CLEANED and seen[nxt]):
            break
        if stop == STOP_OPENING and ((wall_left and not flat[pos + left]) or (wall_right and not flat[pos + right])):
            break
    return pos, h, actions, bumps, turns, n_clean, auc


@njit(cache=True, nogil=True)
def grid_goto(room, walk, budget, scratch, trace):
    """One ``goto_uncleaned`` (``scratch``: :func:`goto_scratch` of at least the grid's
    size): quarter turns to the first move's heading and the moves of its leg, one action
    each, none past the budget; with nothing left to clean, a forward. Returns the walk
    after it."""
    flat, seen, step, width = room
    pos, h, actions, bumps, turns, n_clean, auc = walk
    mark, came, queue, stamp = scratch
    order = np.empty(4, dtype=np.int64)
    for q in range(4):
        order[q] = step[(h + _TURN[q]) & 3]
    stamp[0] += 1
    q, n = plan_uncleaned(flat, seen, pos, order, RUN_CELLS, mark, stamp[0], came, queue)
    if q < 0:  # a forward (every cell it can reach is cleaned)
        return grid_walk(room, walk, budget, trace, 1, STOP_OBSTACLE)
    quarter = 2 if q == 3 else (0 if q == 0 else 1)
    dh = 3 if q == 1 else 1
    for _ in range(quarter):
        if actions >= budget:
            return pos, h, actions, bumps, turns, n_clean, auc
        h = (h + dh) & 3
        actions += 1
        turns += 1
        auc += n_clean
        _row(trace, width, actions, pos, n_clean)
    if actions >= budget:
        return pos, h, actions, bumps, turns, n_clean, auc
    # the leg: its n cells are free, so a walk of at most n cells moves along all of them
    return grid_walk(room, (pos, h, actions, bumps, turns, n_clean, auc), budget, trace, n, STOP_OBSTACLE)

