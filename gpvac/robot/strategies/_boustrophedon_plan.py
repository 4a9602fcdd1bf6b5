"""The boustrophedon coverage plan: cellular decomposition of the known map, lanes per cell.

Steps (Choset & Pignon's boustrophedon cellular decomposition, on a raster):

1. c-space: the fine cells (5 cm) where the robot's disc, with a small margin, fits without
   touching an obstacle, 4-connected to the start (:class:`gpvac.sim.continuous._raster.FloorMap`
   with the planning radius).
2. Sweep a vertical line west to east, one fine column at a time; each column's c-space is a
   set of free intervals. An interval that overlaps exactly one interval of the previous column,
   which overlaps only it, continues that one's cell; any other interval (a split or a merge:
   the critical events of the decomposition) starts a new cell.
3. Each cell is covered by north-south lanes at most one lane (0.40 m, the robot's width)
   apart, the first and last at the cell's west and east edges, swept back and forth (lane
   ends are the column interval's ends, run on to ``END_MARGIN`` of the wall ahead, so a
   lane reaches the walls north and south of it; by at most ``MARGIN - END_MARGIN``, so a
   lane never runs on along the side of an obstacle closer than the margin).
   Between two lanes the robot crosses ``CROSS_INSET`` inside the nearer of the lane ends that
   all columns between them share.
4. Cells are visited nearest-first (from where the previous one ended, entering at whichever
   of the cell's four lane-end corners is nearest); the way between two cells is a shortest
   4-connected path through the c-space, reduced to the points where it must turn (line of
   sight on the raster).

Frame: the room frame (x east, y north, m). The result is a list of waypoints, and on
request a :class:`Router` for the robot's detours and its pass over the leftovers.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.errors import GpvacError
from gpvac.robot.strategies._grid_path import grid_path

LANE = 0.40
RESOLUTION = 0.05
MARGIN = 0.10
#: Lane ends run on toward the wall ahead until this margin (the front sonar and lights
#: guard a head-on approach; the wider MARGIN guards the sides, where the estimate's error is
#: felt as a graze).
END_MARGIN = 0.03
#: The crossing from one lane to the next runs this far (m) inside the lane ends, clear of
#: the obstacle corners there (the pose estimate is off by a few centimetres or more).
CROSS_INSET = 0.10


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


def decompose(free: np.ndarray) -> list[_Cell]:
    """Boustrophedon cells of the bool raster ``free`` (row 0 south), west to east."""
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
                if len(back) == 1:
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
    """Indices into ``cell.cols`` of its lanes: both edges and evenly between, <= lane apart."""
    n = len(cell.cols)
    if n <= 2:
        return [n // 2]
    width = n - 1
    count = int(math.ceil(width / lane_px)) + 1
    return sorted({int(round(k * width / (count - 1))) for k in range(count)})


def _extend(column: np.ndarray, lo: int, hi: int, most: int) -> tuple[int, int]:
    """The interval lo..hi run on along ``column`` while it stays free, by at most ``most``
    cells each way (toward the wall ahead, not on along the side of an obstacle)."""
    a, b = lo, hi
    while lo > 0 and a - lo < most and column[lo - 1]:
        lo -= 1
    while hi < len(column) - 1 and hi - b < most and column[hi + 1]:
        hi += 1
    return lo, hi


def _line_clear(free: np.ndarray, a, b) -> bool:
    (i0, j0), (i1, j1) = a, b
    n = int(max(abs(i1 - i0), abs(j1 - j0)) * 2) + 1
    for t in np.linspace(0.0, 1.0, n + 1):
        i = int(round(i0 + (i1 - i0) * t))
        j = int(round(j0 + (j1 - j0) * t))
        if not free[i, j]:
            return False
    return True


def _path(free: np.ndarray, a, b) -> list[tuple[int, int]]:
    """Shortest 4-connected raster path from a to b (inclusive), reduced by line of sight."""
    if a == b:
        return [a]
    cells = grid_path(free, a, b, ((1, 0), (-1, 0), (0, 1), (0, -1)))
    if not cells:
        return [a, b]
    out = [cells[0]]
    k = 0
    while k < len(cells) - 1:
        far = len(cells) - 1
        while far > k + 1 and not _line_clear(free, cells[k], cells[far]):
            far = (k + 1 + far) // 2 if far - k > 8 else far - 1
        out.append(cells[far])
        k = far
    return out


class Router:
    """Ways through the planning c-space, for a robot that had to give up a waypoint or must go
    round, and the leftovers of a swept map (the floor it believes it has not swept yet)."""

    def __init__(self, free: np.ndarray, tight: np.ndarray, floor: np.ndarray, res: float):
        self.free, self.tight, self.floor, self.res = free, tight, floor, res
        self._ii, self._jj = np.nonzero(free)
        self._ti, self._tj = np.nonzero(tight)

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
        return _line_clear(self.tight, *ij)

    def route(self, a, b) -> list[tuple[float, float]]:
        """Waypoints from near ``a`` to ``b`` (the turning points of a shortest raster path; the
        nearest c-space cell first when ``a`` is off it)."""
        start = self._cell(*a)
        cells = _path(self.free, start, self._cell(*b))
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


def plan(room, start_xy, *, start: int = 0, radius: float = 0.22, lane: float = LANE,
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
    cells = decompose(free)
    lane_px = lane / res
    inset = int(round(CROSS_INSET / res))
    run_on = int(math.ceil((margin - END_MARGIN) / res))

    def xy(i, j):
        return ((j + 0.5) * res, (i + 0.5) * res)

    here = (int(math.floor(fm.start_xy[1] / res)), int(math.floor(fm.start_xy[0] / res)))
    if not free[here]:
        ii, jj = np.nonzero(free)
        k = int(np.argmin((ii - here[0]) ** 2 + (jj - here[1]) ** 2))
        here = (int(ii[k]), int(jj[k]))
    raster_path = [here]
    todo = list(range(len(cells)))
    while todo:
        best = None
        for c in todo:
            cell = cells[c]
            lanes = _lanes(cell, lane_px)
            for first in (lanes[0], lanes[-1]):
                lo, hi = cell.intervals[first]
                for row in (lo, hi):
                    d = (row - here[0]) ** 2 + (cell.cols[first] - here[1]) ** 2
                    if best is None or d < best[0]:
                        best = (d, c, first == lanes[0], row == lo)
        _, c, west_first, south_first = best
        todo.remove(c)
        cell = cells[c]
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
        raster_path += _path(free, raster_path[-1], sweep[0])[1:]
        for p in sweep:
            if p != raster_path[-1]:
                raster_path.append(p)
        here = raster_path[-1]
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
