"""Scan matching for the localizer: sonar echoes laid on the map's distance field.

:func:`map_segments` cuts a room map's obstacle boundaries into straight segments (the
localizer's wall matching uses them too); :func:`distance_field` rasterizes the distance to
the nearest of them, capped at
``SCAN_CAP``; :func:`best_shift` searches the shift (and, on request, the small turn) that
puts a set of echo points best on those boundaries. Data passes one way: this module knows
nothing of the localizer; :class:`gpvac.robot.localize.Localizer` (option ``scan``) decides
when to look and how much of the shift to apply.
"""

from __future__ import annotations

import math

import numpy as np


#: Scan matching: the distance field's resolution (m), the truncation of a point's distance
#: (m), the pull toward no shift (per m^2), the least improvement of the mean truncated square
#: (m^2) and the least share of points on a boundary (within ``SCAN_ON`` m) to accept a shift.
SCAN_RES = 0.025
SCAN_CAP = 0.10
SCAN_PULL = 0.01
SCAN_GAIN = 4e-4
SCAN_ON = 0.04
SCAN_SHARE = 0.7
SCAN_MIN_POINTS = 20
#: Scan matching's heading search: step (rad) and pull toward no turn (per rad^2).
SCAN_TURN_STEP = 0.02
SCAN_TURN_PULL = 0.01
SCAN_MAX_POINTS = 160


def _runs(mask) -> list[tuple[int, int]]:
    """(first, one past the last) index of every run of True in a 1-d boolean array."""
    edges = np.flatnonzero(np.diff(np.concatenate(([False], mask, [False])).astype(np.int8)))
    return [(int(a), int(b)) for a, b in zip(edges[::2], edges[1::2])]


def map_segments(room) -> list[tuple[int, float, float, float, int]]:
    """Obstacle boundaries of ``room`` as (axis, position, lo, hi, free_side) in the room frame.

    ``axis`` 0: a horizontal segment at y = position spanning x in [lo, hi]; 1: a vertical one
    at x = position spanning y. ``free_side`` is +1 when the floor lies on the +y (+x) side.
    """
    grid = np.asarray(room.grid, dtype=bool)
    rows, cols = grid.shape
    cs = room.cell_size
    padded = np.ones((rows + 2, cols + 2), dtype=bool)
    padded[1:-1, 1:-1] = grid
    out = []
    # horizontal boundaries: between grid row r-1 (north) and r (south), r = 0..rows
    for r in range(rows + 1):
        north, south = padded[r, 1:-1], padded[r + 1, 1:-1]
        y = (rows - r) * cs
        for side, mask in ((+1, south & ~north), (-1, north & ~south)):  # +1: obstacle south, floor north
            out += [(0, y, c0 * cs, c1 * cs, side) for c0, c1 in _runs(mask)]
    for c in range(cols + 1):
        west, east = padded[1:-1, c], padded[1:-1, c + 1]
        x = c * cs
        for side, mask in ((+1, west & ~east), (-1, east & ~west)):
            out += [(1, x, (rows - r1) * cs, (rows - r0) * cs, side) for r0, r1 in _runs(mask)]
    return out


def distance_field(room, res: float):
    """(distance to the nearest obstacle boundary per fine cell (m), res), row 0 south."""
    rows, cols = room.rows, room.cols
    h, w = rows * room.cell_size, cols * room.cell_size
    ys = (np.arange(int(math.ceil(h / res))) + 0.5) * res
    xs = (np.arange(int(math.ceil(w / res))) + 0.5) * res
    field = np.full((len(ys), len(xs)), SCAN_CAP, dtype=np.float32)
    for axis, pos, lo, hi, _side in map_segments(room):
        # only the band within SCAN_CAP of the segment can be changed
        if axis == 0:
            i0, i1 = np.searchsorted(ys, [pos - SCAN_CAP, pos + SCAN_CAP])
            j0, j1 = np.searchsorted(xs, [lo - SCAN_CAP, hi + SCAN_CAP])
            dy = np.abs(ys[i0:i1, None] - pos)
            dx = np.maximum(0.0, np.maximum(lo - xs[None, j0:j1], xs[None, j0:j1] - hi))
        else:
            i0, i1 = np.searchsorted(ys, [lo - SCAN_CAP, hi + SCAN_CAP])
            j0, j1 = np.searchsorted(xs, [pos - SCAN_CAP, pos + SCAN_CAP])
            dx = np.abs(xs[None, j0:j1] - pos)
            dy = np.maximum(0.0, np.maximum(lo - ys[i0:i1, None], ys[i0:i1, None] - hi))
        block = field[i0:i1, j0:j1]
        np.minimum(block, np.hypot(dx, dy), out=block)
    return field, res


def _fit_cost(field, pts: np.ndarray, shifts: np.ndarray):
    """Mean truncated square distance of ``pts`` (n, 2) moved by each of ``shifts`` (m, 2), and
    the share of points on a boundary."""
    grid, res = field
    q = pts[None, :, :] + shifts[:, None, :]
    i = np.clip((q[..., 1] / res).astype(np.int64), 0, grid.shape[0] - 1)
    j = np.clip((q[..., 0] / res).astype(np.int64), 0, grid.shape[1] - 1)
    d = grid[i, j]
    return (d * d).mean(axis=1), (d < SCAN_ON).mean(axis=1)


def best_shift(field, pts: np.ndarray, search: float, centre=None, turn: float = 0.0):
    """The shift (2,) that lays ``pts`` on the map best (coarse grid; then, with ``turn``, the
    best rotation within +-``turn`` about ``centre``; then a fine grid) and that rotation, or
    None when that is not markedly better than neither (see the constants)."""
    zero = np.zeros((1, 2))
    c0, _ = _fit_cost(field, pts, zero)
    best, best_cost, angle = zero[0], c0[0], 0.0
    stages = [(0.04, search), "turn", (0.01, 0.04)] if turn > 0 else [(0.04, search), (0.01, 0.04)]
    for stage in stages:
        if stage == "turn":
            angles = np.linspace(-turn, turn, 2 * int(round(turn / SCAN_TURN_STEP)) + 1)
            costs = []
            for a in angles:
                c, s_ = math.cos(a), math.sin(a)
                rot = (pts - centre) @ np.array([[c, s_], [-s_, c]]) + centre
                cost, _ = _fit_cost(field, rot, best[None, :])
                costs.append(cost[0] + SCAN_TURN_PULL * a * a)
            k = int(np.argmin(costs))
            if costs[k] < best_cost:
                angle, best_cost = float(angles[k]), costs[k]
                c, s_ = math.cos(angle), math.sin(angle)
                pts = (pts - centre) @ np.array([[c, s_], [-s_, c]]) + centre
            continue
        step, span = stage
        k = np.arange(-round(span / step), round(span / step) + 1) * step
        shifts = best + np.stack(np.meshgrid(k, k), axis=-1).reshape(-1, 2)
        cost, _ = _fit_cost(field, pts, shifts)
        cost = cost + SCAN_PULL * (shifts * shifts).sum(axis=1) + SCAN_TURN_PULL * angle * angle
        m = int(np.argmin(cost))
        if cost[m] < best_cost:
            best, best_cost = shifts[m], cost[m]
    if best_cost > c0[0] - SCAN_GAIN:
        return None
    _, share = _fit_cost(field, pts, best[None, :])
    if share[0] < SCAN_SHARE:
        return None
    return best, angle
