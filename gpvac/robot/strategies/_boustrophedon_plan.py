"""The boustrophedon coverage plan: cellular decomposition of the known map, lanes per cell.

Steps (Choset & Pignon's boustrophedon cellular decomposition, on a raster):

1. c-space: the fine cells (2.5 cm) where the robot's disc, with a small margin (``MARGIN``,
   1 cm: the scan-matched estimate is 1-2 cm off, and the floor within a few centimetres
   of the walls counts too), fits without touching an obstacle, 4-connected to the
   start (:class:`gpvac.sim.continuous._raster.FloorMap` with the planning radius).
2. Sweep a vertical line west to east, one fine column at a time; each column's c-space is a
   set of free intervals. An interval that overlaps exactly one interval of the previous column,
   which overlaps only it, continues that one's cell; any other interval (a split or a merge:
   the critical events of the decomposition), and one that narrows below ``NARROW`` lanes or
   widens from below it, starts a new cell.
3. Each cell is covered by north-south lanes at most one lane (0.40 m, the robot's width)
   apart, the first and last at the cell's west and east edges, and one on the wide side of
   every step (an interval end that moves more than ``STEP`` lanes from one column to the
   next: evenly spaced lanes would leave the floor along the step's face, e.g. along a
   room's wall beside the door it is entered by), swept back and forth (lane
   ends are the column interval's ends, run on toward the wall ahead to ``END_MARGIN``, by at
   most ``MARGIN - END_MARGIN``). Between two lanes the robot crosses ``CROSS_INSET`` inside
   the nearer of the lane ends that all columns between them share. A cell narrower than
   ``NARROW`` lanes gets one lane down its middle; a *passage* (such a cell longer than a
   lane: a doorway seen along the sweep) one lane along it.
4. Cells are visited nearest-first (from where the previous one ended, entering at whichever
   of the cell's four lane-end corners is nearest by the way there through the c-space, not
   as the crow flies: an office behind a wall is far); the way between two cells is a cheapest
   4-connected path through the c-space (a step near its boundary costs more, up to
   ``EDGE_DEPTH`` fine cells in (:mod:`~gpvac.robot.strategies._boustrophedon_route`), so ways keep to the middle of doorways), reduced to the points where it must turn (line of sight
   through the c-space's core).
5. The same on the transposed map gives east-west lanes; they are taken when the plan's
   duration (:func:`_duration`: length at cruise speed, turns, stops) is ``EAST_WEST_GAIN``
   shorter (a corridor is swept along its length, not across it).

Frame: the room frame (x east, y north, m). The result is a list of waypoints, and on
request a :class:`~gpvac.robot.strategies._boustrophedon_route.Router` for the robot's
detours and its pass over the leftovers.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.body import LANE, RADIUS
from gpvac.errors import GpvacError
from gpvac.robot.strategies._boustrophedon_route import Router, _path, route_cost
from gpvac.robot.strategies._grid_path import distance_field

RESOLUTION = 0.025
MARGIN = 0.01
#: Lane ends may run on toward the wall ahead until this margin (a head-on approach is guarded
#: by the front sonar and lights); equal to MARGIN, they do not.
END_MARGIN = MARGIN
#: The crossing from one lane to the next may run this far (m) inside the lane ends (clear of
#: obstacle corners there); 0: at the lane ends, so a lane change needs no turn back.
CROSS_INSET = 0.0
#: A cell narrower than this many lanes (a doorway's c-space) gets one lane down its middle.
NARROW = 0.5
#: East-west lanes are taken when the plan they give is this much shorter in time.
EAST_WEST_GAIN = 0.05
#: For a plan's duration: turn rate (rad/s) and the time a stop and start costs (s).
TURN_RATE = 1.0
STOP_TIME = 1.5
#: A column whose interval end moves more than this many lanes from its neighbour's (a door
#: opening into a room, the end of a piece of furniture) is a step; a lane sweeps its wide side.
STEP = 1.0


class _Cell:
    __slots__ = ("cols", "intervals")

    def __init__(self):
        self.cols: list[int] = []
        self.intervals: list[tuple[int, int]] = []  # per column: first and last free row


def _intervals(column: np.ndarray) -> list[tuple[int, int]]:
    idx = np.flatnonzero(column)
    if len(idx) == 0:
        return []
    breaks = np.flatnonzero(np.diff(idx) > 1)
    starts = np.concatenate(([idx[0]], idx[breaks + 1]))
    ends = np.concatenate((idx[breaks], [idx[-1]]))
    return list(zip(starts.tolist(), ends.tolist()))


def decompose(free: np.ndarray, narrow: float = 0.0) -> list[_Cell]:
    """Boustrophedon cells of the bool raster ``free`` (row 0 south), west to east; an interval
    that narrows below ``narrow`` fine cells (or widens from below it) starts a new cell."""
    cells: list[_Cell] = []
    prev: list[tuple[tuple[int, int], int]] = []  # (interval, cell index) of the last column
    for j in range(free.shape[1]):
        now = []
        ivs = _intervals(free[:, j])
        for iv in ivs:
            over = [k for k, (p, _) in enumerate(prev) if p[0] <= iv[1] and iv[0] <= p[1]]
            cell = None
            if len(over) == 1:
                p, c = prev[over[0]]
                back = [q for q in ivs if q[0] <= p[1] and p[0] <= q[1]]
                if len(back) == 1 and (p[1] - p[0] < narrow) == (iv[1] - iv[0] < narrow):
                    cell = c
            if cell is None:
                cells.append(_Cell())
                cell = len(cells) - 1
            cells[cell].cols.append(j)
            cells[cell].intervals.append(iv)
            now.append((iv, cell))
        prev = now
    return cells


def _lanes(cell: _Cell, lane_px: float) -> list[int]:
    """Indices into ``cell.cols`` of its lanes: both edges, the wide side of every step (a
    column whose interval end moves more than ``STEP`` lanes from its neighbour's: the lane
    there sweeps the floor along the step's face, which lanes on either side would leave),
    and evenly between them, <= lane apart; one lane down the middle of a cell narrower than
    ``NARROW`` lanes (a doorway)."""
    n = len(cell.cols)
    if n - 1 < NARROW * lane_px:
        return [n // 2]
    anchors = {0, n - 1}
    step = STEP * lane_px
    for i in range(1, n):
        (a0, b0), (a1, b1) = cell.intervals[i - 1], cell.intervals[i]
        if abs(a1 - a0) > step or abs(b1 - b0) > step:
            anchors.add(i if b1 - a1 > b0 - a0 else i - 1)
    anchors = sorted(anchors)
    out = set()
    for lo, hi in zip(anchors, anchors[1:]):
        width = hi - lo
        count = int(math.ceil(width / lane_px)) + 1
        out.update(lo + int(round(k * width / (count - 1))) for k in range(count))
    return sorted(out)


def _passage(cell: _Cell, lane_px: float) -> bool:
    """Whether ``cell`` is a passage: longer than a lane, but every column interval in it
    narrower than ``NARROW`` lanes (a doorway crossed along the sweep)."""
    return (len(cell.cols) > lane_px
            and max(hi - lo for lo, hi in cell.intervals) < NARROW * lane_px)


def _middle(cell: _Cell, k: int) -> int:
    lo, hi = cell.intervals[k]
    return (lo + hi) // 2


def _extend(column: np.ndarray, lo: int, hi: int, most: int) -> tuple[int, int]:
    """The interval lo..hi run on along ``column`` while it stays free, by at most ``most``
    cells each way (toward the wall ahead, not on along the side of an obstacle)."""
    a, b = lo, hi
    while lo > 0 and a - lo < most and column[lo - 1]:
        lo -= 1
    while hi < len(column) - 1 and hi - b < most and column[hi + 1]:
        hi += 1
    return lo, hi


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
            if _passage(cell, lane_px):
                ends = [(_middle(cell, 0), cell.cols[0]), (_middle(cell, -1), cell.cols[-1])]
                for n, (row, col) in enumerate(ends):
                    d = field[row, col]
                    if best is None or d < best[0]:
                        best = (d, c, n == 0, None)
                continue
            lanes = _lanes(cell, lane_px)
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
            sweep = [(_middle(cell, 0), cell.cols[0]), (_middle(cell, -1), cell.cols[-1])]
            if not west_first:
                sweep = sweep[::-1]
            raster_path += _path(cost, raster_path[-1], sweep[0])[1:]
            for p in _path(cost, sweep[0], sweep[1])[1:]:
                raster_path.append(p)
            here = raster_path[-1]
            continue
        lanes = _lanes(cell, lane_px)
        if not west_first:
            lanes = lanes[::-1]
        up = south_first
        sweep = []
        for n, k in enumerate(lanes):
            lo, hi = cell.intervals[k]
            col = cell.cols[k]
            lo, hi = _extend(tight[:, col], lo, hi, run_on)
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
        raster_path += _path(cost, raster_path[-1], entry)[1:]
        for p in sweep:
            if p != raster_path[-1]:
                raster_path.append(p)
        here = raster_path[-1]
    return raster_path


def _duration(path, res: float) -> float:
    """Seconds a robot takes along the raster ``path``: its length at cruise speed, every turn
    at the turn rate, and a stop and start at each turning point."""
    from gpvac.robot.behaviors import CRUISE

    pts = np.asarray(path, dtype=float) * res
    d = np.diff(pts, axis=0)
    d = d[np.hypot(d[:, 0], d[:, 1]) > 0] if len(d) else d.reshape(0, 2)
    if len(d) == 0:
        return 0.0
    length = float(np.hypot(d[:, 0], d[:, 1]).sum())
    ang = np.arctan2(d[:, 0], d[:, 1])
    turns = np.abs(np.angle(np.exp(1j * np.diff(ang))))
    return length / CRUISE + float(turns.sum()) / TURN_RATE + STOP_TIME * int((turns > 0.2).sum())


def plan(room, start_xy, *, start: int = 0, radius: float = RADIUS, lane: float = LANE,
         margin: float = MARGIN, resolution: float = RESOLUTION, router: bool = False):
    """Waypoints (room frame) that sweep ``room`` from ``start_xy``; see the module doc.
    With ``router``, returns (waypoints, :class:`Router`)."""
    from gpvac.errors import SimError
    from gpvac.sim.continuous import FloorMap

    where = f"boustrophedon in room {room.name!r} (start {start})"
    try:
        fm = FloorMap(room, radius + margin, resolution, start_xy, explicit=False, where=where)
    except SimError:
        raise GpvacError(f"{where}: the map has no reachable floor: the robot ({2 * radius:.2f} m wide) "
                         f"fits nowhere within one cell of the start; pick another room or start") from None
    free = fm.reach_centres
    res = fm.res
    try:
        tight_map = FloorMap(room, radius + END_MARGIN, resolution, start_xy, explicit=False, where=where)
        tight = tight_map.reach_centres
    except SimError:
        tight_map, tight = None, free
    tight = tight | free
    if int(free.sum()) < 4:
        raise GpvacError(f"{where}: the map has no reachable floor beyond the start itself; "
                         f"pick another room or start")
    here = (int(math.floor(fm.start_xy[1] / res)), int(math.floor(fm.start_xy[0] / res)))
    if not free[here]:
        ii, jj = np.nonzero(free)
        k = int(np.argmin((ii - here[0]) ** 2 + (jj - here[1]) ** 2))
        here = (int(ii[k]), int(jj[k]))
    lane_px = lane / res
    inset = int(round(CROSS_INSET / res))
    run_on = int(math.ceil((margin - END_MARGIN) / res))
    cost = route_cost(free)
    # north-south lanes, or east-west ones (the same sweep on the transposed map) when they
    # take markedly less time
    best = None
    for transpose in (False, True):
        if transpose:
            path = _sweep(free.T, tight.T, cost.T, here[::-1], lane_px, inset, run_on)
            path = [(j, i) for i, j in path]
        else:
            path = _sweep(free, tight, cost, here, lane_px, inset, run_on)
        t = _duration(path, res)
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
    floor = fm.floor
    if tight_map is not None:
        floor = floor | tight_map.floor
    return clean, Router(free, tight, floor, res)
