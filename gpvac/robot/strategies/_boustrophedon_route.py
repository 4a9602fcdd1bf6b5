"""The boustrophedon route: the way through the planner's c-space that sweeps every cell, and
the ways the robot asks for while it drives.

Steps (after :mod:`~gpvac.robot.strategies._boustrophedon_space`'s c-space, cells and lanes):

4. Each cell's lanes are swept back and forth (:func:`plan`). Between two lanes the robot
   crosses ``CROSS_INSET`` inside the nearer of the lane ends that all columns between them
   share. Cells are visited nearest-first (from where the previous one ended, entering at
   whichever of the cell's four lane-end corners is nearest by the way there through the
   c-space, not as the crow flies: an office behind a wall is far); the way between two cells
   is a cheapest 4-connected path through the c-space (:func:`way`, under
   :func:`~gpvac.robot.strategies._boustrophedon_space.route_cost`), reduced to the points
   where it must turn (line of sight through the c-space's core).
5. The same on the transposed map gives east-west lanes; they are taken when the plan's
   duration (:func:`duration`: length at cruise speed, turns, stops) is ``EAST_WEST_GAIN``
   shorter (a corridor is swept along its length, not across it).

The result is a list of waypoints (room frame: x east, y north, m), and on request a
:class:`Router` for the robot's detours and its pass over the floor it believes it missed.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.body import CRUISE, LANE, RADIUS
from gpvac.robot.strategies._boustrophedon_space import (END_MARGIN, MARGIN, NARROW, RESOLUTION, CSpace,
                                                          cell_lanes, decompose, extend_interval, is_passage,
                                                          middle_row)
from gpvac.robot.strategies._grid_path import distance_field, weighted_grid_path

#: The crossing from one lane to the next may run this far (m) inside the lane ends (clear of
#: obstacle corners there); 0: at the lane ends, so a lane change needs no turn back.
CROSS_INSET = 0.0
#: East-west lanes are taken when the plan they give is this much shorter in time.
EAST_WEST_GAIN = 0.05
#: For comparing plans by duration: the turn rate a plan assumes (rad/s) and the time a stop and
#: start costs (s). A weight of the estimate, not the robot's limit (:data:`gpvac.body.TURN_RATE`,
#: 1.2 rad/s): with ``turn_rate_for``'s braking a quarter turn in place averages about 0.65 rad/s.
PLAN_TURN_RATE = 1.0
STOP_TIME = 1.5


def line_clear(free: np.ndarray, a, b) -> bool:
    (i0, j0), (i1, j1) = a, b
    n = int(max(abs(i1 - i0), abs(j1 - j0)) * 2) + 1
    for t in np.linspace(0.0, 1.0, n + 1):
        i = int(round(i0 + (i1 - i0) * t))
        j = int(round(j0 + (j1 - j0) * t))
        if not free[i, j]:
            return False
    return True


def way(cost: np.ndarray, a, b) -> list[tuple[int, int]]:
    """Cheapest 4-connected raster path from a to b (inclusive) under ``cost``
    (:func:`~gpvac.robot.strategies._boustrophedon_space.route_cost`), reduced by line of sight through the c-space's core and the path."""
    if a == b:
        return [a]
    cells = weighted_grid_path(cost, a, b, ((1, 0), (-1, 0), (0, 1), (0, -1)))
    if not cells:
        return [a, b]
    sight = cost == 1
    for c in cells:
        sight[c] = True
    out = [cells[0]]
    k = 0
    while k < len(cells) - 1:
        far = len(cells) - 1
        while far > k + 1 and not line_clear(sight, cells[k], cells[far]):
            far = (k + 1 + far) // 2 if far - k > 8 else far - 1
        out.append(cells[far])
        k = far
    return out


def _sweep(free, tight, cost, here, lane_px, inset, run_on) -> list[tuple[int, int]]:
    """The raster path (row, column) that sweeps every cell of ``free`` with north-south
    lanes from ``here`` (steps 2-4 of the module doc)."""
    cells = decompose(free, NARROW * lane_px)
    raster_path = [here]
    todo = list(range(len(cells)))
    while todo:
        best = None
        # nearest by the way there (round walls), not as the crow flies: a cell behind a
        # wall is far
        field = distance_field(tight, here[0], here[1]).astype(np.float64)
        field[field < 0] = np.inf
        for c in todo:
            cell = cells[c]
            if is_passage(cell, lane_px):
                ends = [(middle_row(cell, 0), cell.cols[0]), (middle_row(cell, -1), cell.cols[-1])]
                for n, (row, col) in enumerate(ends):
                    d = field[row, col]
                    if best is None or d < best[0]:
                        best = (d, c, n == 0, None)
                continue
            lanes = cell_lanes(cell, lane_px)
            for first in (lanes[0], lanes[-1]):
                lo, hi = cell.intervals[first]
                for row in (lo, hi):
                    d = field[row, cell.cols[first]]
                    if best is None or d < best[0]:
                        best = (d, c, first == lanes[0], row == lo)
        _, c, west_first, south_first = best
        todo.remove(c)
        cell = cells[c]
        if south_first is None:
            # a passage (a doorway or a gap as narrow as a lane): one lane along its middle
            sweep = [(middle_row(cell, 0), cell.cols[0]), (middle_row(cell, -1), cell.cols[-1])]
            if not west_first:
                sweep = sweep[::-1]
            raster_path += way(cost, raster_path[-1], sweep[0])[1:]
            for p in way(cost, sweep[0], sweep[1])[1:]:
                raster_path.append(p)
            here = raster_path[-1]
            continue
        lanes = cell_lanes(cell, lane_px)
        if not west_first:
            lanes = lanes[::-1]
        up = south_first
        sweep = []
        for n, k in enumerate(lanes):
            lo, hi = cell.intervals[k]
            col = cell.cols[k]
            lo, hi = extend_interval(tight[:, col], lo, hi, run_on)
            a, b = ((lo, col), (hi, col)) if up else ((hi, col), (lo, col))
            if n:
                # cross from the previous lane end at a row every column between them shares
                k0 = lanes[n - 1]
                span = cell.intervals[min(k0, k):max(k0, k) + 1]
                row = min(hi for _, hi in span) if not up else max(lo for lo, _ in span)
                lo_k, hi_k = cell.intervals[k]
                row = min(row, hi_k - inset) if not up else max(row, lo_k + inset)
                prev_col = cell.cols[k0]
                sweep += [(row, prev_col), (row, col)]
            sweep += [a, b]
            up = not up
        entry = sweep[0]
        step = 1 if sweep[1][0] > entry[0] else -1
        while not free[entry] and entry[0] != sweep[1][0]:
            entry = (entry[0] + step, entry[1])  # a lane end run on past the c-space
        raster_path += way(cost, raster_path[-1], entry)[1:]
        for p in sweep:
            if p != raster_path[-1]:
                raster_path.append(p)
        here = raster_path[-1]
    return raster_path


def duration(path, res: float) -> float:
    """Seconds a robot takes along the raster ``path``: its length at cruise speed, every turn
    at the turn rate, and a stop and start at each turning point."""
    pts = np.asarray(path, dtype=float) * res
    d = np.diff(pts, axis=0)
    d = d[np.hypot(d[:, 0], d[:, 1]) > 0] if len(d) else d.reshape(0, 2)
    if len(d) == 0:
        return 0.0
    length = float(np.hypot(d[:, 0], d[:, 1]).sum())
    ang = np.arctan2(d[:, 0], d[:, 1])
    turns = np.abs(np.angle(np.exp(1j * np.diff(ang))))
    return length / CRUISE + float(turns.sum()) / PLAN_TURN_RATE + STOP_TIME * int((turns > 0.2).sum())


def plan(room, start_xy, *, start: int = 0, radius: float = RADIUS, lane: float = LANE,
         margin: float = MARGIN, resolution: float = RESOLUTION, router: bool = False):
    """Waypoints (room frame) that sweep ``room`` from ``start_xy``; see the module doc.
    With ``router``, returns (waypoints, :class:`Router`). Raises
    :class:`gpvac.errors.GpvacError` when the map has no floor the robot can reach."""
    space = CSpace(room, start_xy, start=start, radius=radius, margin=margin, resolution=resolution)
    free, tight, cost, here, res = space.free, space.tight, space.cost, space.here, space.res
    lane_px = lane / res
    inset = int(round(CROSS_INSET / res))
    run_on = int(math.ceil((margin - END_MARGIN) / res))
    # north-south lanes, or east-west ones (the same sweep on the transposed map) when they
    # take markedly less time
    best = None
    for transpose in (False, True):
        if transpose:
            path = _sweep(free.T, tight.T, cost.T, here[::-1], lane_px, inset, run_on)
            path = [(j, i) for i, j in path]
        else:
            path = _sweep(free, tight, cost, here, lane_px, inset, run_on)
        t = duration(path, res)
        if best is None or t < (1 - EAST_WEST_GAIN) * best[0]:
            best = (t, path)
    raster_path = best[1]

    def xy(i, j):
        return ((j + 0.5) * res, (i + 0.5) * res)

    out = [xy(i, j) for i, j in raster_path]
    clean = [out[0]]
    for p in out[1:]:
        if math.dist(p, clean[-1]) > 1e-6:
            clean.append(p)
    if not router:
        return clean
    return clean, Router(space)


class Router:
    """Ways through the planning c-space, for a robot that had to give up a waypoint or must go
    round, and the leftovers of a swept map (the floor it believes it has not swept yet)."""

    def __init__(self, space: CSpace):
        self.free, self.tight, self.floor, self.res = space.free, space.tight, space.floor, space.res
        self.cost = space.cost
        self._ii, self._jj = np.nonzero(self.free)
        self._ti, self._tj = np.nonzero(self.tight)

    def _cell(self, x: float, y: float) -> tuple[int, int]:
        k = int(np.argmin((self._ii - y / self.res + 0.5) ** 2 + (self._jj - x / self.res + 0.5) ** 2))
        return int(self._ii[k]), int(self._jj[k])

    def _xy(self, i, j) -> tuple[float, float]:
        return (float((j + 0.5) * self.res), float((i + 0.5) * self.res))

    def clear(self, a, b) -> bool:
        """Whether the straight way from ``a`` to ``b`` (m) stays in the (tight) c-space."""
        ij = [(int(p[1] / self.res), int(p[0] / self.res)) for p in (a, b)]
        rows, cols = self.tight.shape
        if not all(0 <= i < rows and 0 <= j < cols for i, j in ij):
            return False
        return line_clear(self.tight, *ij)

    def route(self, a, b) -> list[tuple[float, float]]:
        """Waypoints from near ``a`` to ``b`` (the turning points of a shortest raster path; the
        nearest c-space cell first when ``a`` is off it)."""
        start = self._cell(*a)
        cells = way(self.cost, start, self._cell(*b))
        head = [self._xy(*start)] if math.dist(a, self._xy(*start)) > 2 * self.res else []
        return head + [self._xy(i, j) for i, j in cells[1:-1]] + [tuple(b)]

    def leftovers(self, swept: np.ndarray, here, reach: float = 0.20, least: int = 6,
                  most: int = 400) -> list[tuple[float, float]]:
        """Waypoints over the floor not in ``swept``, nearest first from ``here``: each the
        c-space cell nearest the nearest leftover, kept when its disc of ``reach`` sweeps at
        least ``least`` leftover cells; collinear points in a clear line merged."""
        ii, jj = np.nonzero(self.floor & ~swept)
        alive = np.ones(len(ii), dtype=bool)
        r2 = (reach / self.res) ** 2
        ci, cj = self._ti, self._tj
        cur = (here[1] / self.res, here[0] / self.res)
        out = []
        while alive.any() and len(out) < most:
            idx = np.flatnonzero(alive)
            k = idx[int(np.argmin((ii[idx] - cur[0]) ** 2 + (jj[idx] - cur[1]) ** 2))]
            d = (ci - ii[k]) ** 2 + (cj - jj[k]) ** 2
            m = int(np.argmin(d))
            if d[m] > r2:
                alive[k] = False  # no centre sweeps it
                continue
            near = alive & ((ii - ci[m]) ** 2 + (jj - cj[m]) ** 2 <= r2)
            alive &= ~near
            if near.sum() >= least:
                out.append(self._xy(ci[m], cj[m]))
                cur = (ci[m], cj[m])
        merged = out[:2]
        for p in out[2:]:
            a, b = merged[-2], merged[-1]
            if _off_line(a, b, p) < 0.03 and self.clear(a, p):
                merged[-1] = p
            else:
                merged.append(p)
        return merged


def _off_line(a, b, p) -> float:
    """How far ``b`` lies off the straight line from ``a`` to ``p``, or inf when not between."""
    sx, sy = p[0] - a[0], p[1] - a[1]
    seg = math.hypot(sx, sy)
    if seg < 1e-9:
        return math.inf
    t = ((b[0] - a[0]) * sx + (b[1] - a[1]) * sy) / seg
    if not 0 < t < seg:
        return math.inf
    return abs((b[0] - a[0]) * sy - (b[1] - a[1]) * sx) / seg
