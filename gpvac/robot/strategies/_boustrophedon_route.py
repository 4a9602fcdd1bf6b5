"""Ways through the boustrophedon planner's c-space: routes between its cells, the robot's
detours round what blocks it, and waypoints over the floor it believes it missed.

The c-space is a boolean raster of fine cells (row 0 south) where the robot's centre may be
(:mod:`gpvac.robot.strategies._boustrophedon_plan`); a way is a cheapest 4-connected path
through it that pays more near its boundary (:func:`route_cost`), so it keeps to the middle
of doorways, reduced to the points where it must turn.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.robot.strategies._grid_path import weighted_grid_path

#: Routes pay one more per step for each fine cell a c-space cell lies closer than this many to
#: the c-space's boundary, so they keep to the middle of doorways and gaps.
EDGE_DEPTH = 3


def _line_clear(free: np.ndarray, a, b) -> bool:
    (i0, j0), (i1, j1) = a, b
    n = int(max(abs(i1 - i0), abs(j1 - j0)) * 2) + 1
    for t in np.linspace(0.0, 1.0, n + 1):
        i = int(round(i0 + (i1 - i0) * t))
        j = int(round(j0 + (j1 - j0) * t))
        if not free[i, j]:
            return False
    return True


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


def _path(cost: np.ndarray, a, b) -> list[tuple[int, int]]:
    """Cheapest 4-connected raster path from a to b (inclusive) under ``cost``
    (:func:`route_cost`), reduced by line of sight through the c-space's core and the path."""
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
        while far > k + 1 and not _line_clear(sight, cells[k], cells[far]):
            far = (k + 1 + far) // 2 if far - k > 8 else far - 1
        out.append(cells[far])
        k = far
    return out


class Router:
    """Ways through the planning c-space, for a robot that had to give up a waypoint or must go
    round, and the leftovers of a swept map (the floor it believes it has not swept yet)."""

    def __init__(self, free: np.ndarray, tight: np.ndarray, floor: np.ndarray, res: float):
        self.free, self.tight, self.floor, self.res = free, tight, floor, res
        self.cost = route_cost(free)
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
        cells = _path(self.cost, start, self._cell(*b))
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
