"""The boustrophedon planner's geometry: where the robot's centre may be on a fine raster of
the map (the c-space), what a way through it costs, and its cells and their lanes.

Steps (Choset & Pignon's boustrophedon cellular decomposition, on a raster); the route through
the cells is :mod:`~gpvac.robot.strategies._boustrophedon_route`'s:

1. c-space (:class:`CSpace`): the fine cells (2.5 cm) where the robot's disc, with a small
   margin (``MARGIN``, 1 cm: the scan-matched estimate is 1-2 cm off, and the floor within a
   few centimetres of the walls counts too), fits without touching an obstacle, 4-connected
   to the start (:class:`gpvac.sim.continuous.FloorMap` with the planning radius). A way
   through it pays more near its boundary (:func:`route_cost`, up to ``EDGE_DEPTH`` fine cells
   in), so ways keep to the middle of doorways.
2. Sweep a vertical line west to east, one fine column at a time (:func:`decompose`); each
   column's c-space is a set of free intervals. An interval that overlaps exactly one interval
   of the previous column, which overlaps only it, continues that one's cell; any other
   interval (a split or a merge: the critical events of the decomposition), and one that
   narrows below ``NARROW`` lanes or widens from below it, starts a new cell.
3. Each cell is covered by north-south lanes (:func:`cell_lanes`) at most one lane
   (:data:`gpvac.body.LANE`, the robot's width) apart, the first and last at the cell's west
   and east edges, and one on the wide side of every step (an interval end that moves more
   than ``STEP`` lanes from one column to the next: evenly spaced lanes would leave the floor
   along the step's face, e.g. along a room's wall beside the door it is entered by). Lane
   ends are the column interval's ends, run on toward the wall ahead to ``END_MARGIN``
   (:func:`extend_interval`). A cell narrower than ``NARROW`` lanes gets one lane down its
   middle; a *passage* (:func:`is_passage`: such a cell longer than a lane, a doorway seen
   along the sweep) one lane along it.

Frame: the room frame (x east, y north, m); raster cells are (row, column), row 0 south.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.body import RADIUS
from gpvac.errors import GpvacError, SimError
from gpvac.sim.continuous import FloorMap

#: The c-space raster's resolution (m) and the margin the robot's disc keeps from obstacles (m).
RESOLUTION = 0.025
MARGIN = 0.01
#: Lane ends may run on toward the wall ahead until this margin (a head-on approach is guarded
#: by the front sonar and lights); equal to MARGIN, they do not.
END_MARGIN = MARGIN
#: A cell narrower than this many lanes (a doorway's c-space) gets one lane down its middle.
NARROW = 0.5
#: A column whose interval end moves more than this many lanes from its neighbour's (a door
#: opening into a room, the end of a piece of furniture) is a step; a lane sweeps its wide side.
STEP = 1.0
#: Routes pay one more per step for each fine cell a c-space cell lies closer than this many to
#: the c-space's boundary, so they keep to the middle of doorways and gaps.
EDGE_DEPTH = 3


class CSpace:
    """The planning c-space of ``room`` for a robot of ``radius`` starting at ``start_xy``.

    ``free``: where the centre may be with ``margin`` to spare, 4-connected to the start;
    ``tight``: the same with ``END_MARGIN`` (where lane ends may run on), joined with ``free``;
    ``floor``: the floor cells those discs sweep; ``res``: the raster's cell (m); ``here``: the
    start's raster cell (the nearest free one); ``cost``: :func:`route_cost` of ``free``.
    Raises :class:`GpvacError` when the robot fits nowhere near the start.
    """

    def __init__(self, room, start_xy, *, start: int = 0, radius: float = RADIUS, margin: float = MARGIN,
                 resolution: float = RESOLUTION):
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
        floor = fm.floor
        if tight_map is not None:
            floor = floor | tight_map.floor
        self.free, self.tight, self.floor, self.res, self.here = free, tight, floor, res, here
        self.margin = margin
        self.cost = route_cost(free)


def route_cost(free: np.ndarray) -> np.ndarray:
    """Per-cell cost of a route through the c-space ``free``: 1 at least ``EDGE_DEPTH`` fine
    cells inside it, one more per cell closer to its boundary; 0 outside."""
    depth = np.zeros(free.shape, dtype=np.int16)
    inner = free.copy()
    for _ in range(EDGE_DEPTH):
        depth += inner
        pad = np.pad(inner, 1, constant_values=False)
        inner = inner & pad[:-2, 1:-1] & pad[2:, 1:-1] & pad[1:-1, :-2] & pad[1:-1, 2:]
    return np.where(free, 1 + EDGE_DEPTH - depth, 0).astype(np.int16)


class Cell:
    """A boustrophedon cell: its fine columns, west to east, and each column's free interval."""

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


def decompose(free: np.ndarray, narrow: float = 0.0) -> list[Cell]:
    """Boustrophedon cells of the bool raster ``free`` (row 0 south), west to east; an interval
    that narrows below ``narrow`` fine cells (or widens from below it) starts a new cell."""
    cells: list[Cell] = []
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
                cells.append(Cell())
                cell = len(cells) - 1
            cells[cell].cols.append(j)
            cells[cell].intervals.append(iv)
            now.append((iv, cell))
        prev = now
    return cells


def cell_lanes(cell: Cell, lane_px: float) -> list[int]:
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


def is_passage(cell: Cell, lane_px: float) -> bool:
    """Whether ``cell`` is a passage: longer than a lane, but every column interval in it
    narrower than ``NARROW`` lanes (a doorway crossed along the sweep)."""
    return (len(cell.cols) > lane_px
            and max(hi - lo for lo, hi in cell.intervals) < NARROW * lane_px)


def middle_row(cell: Cell, k: int) -> int:
    lo, hi = cell.intervals[k]
    return (lo + hi) // 2


def extend_interval(column: np.ndarray, lo: int, hi: int, most: int) -> tuple[int, int]:
    """The interval lo..hi run on along ``column`` while it stays free, by at most ``most``
    cells each way (toward the wall ahead, not on along the side of an obstacle)."""
    a, b = lo, hi
    while lo > 0 and a - lo < most and column[lo - 1]:
        lo -= 1
    while hi < len(column) - 1 and hi - b < most and column[hi + 1]:
        hi += 1
    return lo, hi


