"""What a vacuum program needs on the robot beyond its sensors: its own cell maps (cleaned
cells, sonar evidence, and for vacuum-3's ``goto_uncleaned`` the room map's plan arrays),
the lane drive ``goto_uncleaned`` steers along, and vacuum-7's drive that ends beside an
opening (:class:`~gpvac.robot.strategies.evolved.ProgramBehavior` uses them).
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.primitives.goto_plan import MAP_MARGIN, goto_point, plan_uncleaned, robot_steps, scratch
from gpvac.primitives.vacuum import (GOTO_OFFSET, LANE_GAIN, LANE_MAX, OPENING_FOR, OPENING_GAP, OPENING_WALL,
                                     OPENING_WALL_FOR, ROBOT_CELL, RUN_CELLS)
from gpvac.robot.behaviors import Desire, DriveDistance, clearance_side, echo_points_world, snap_heading

CELL = ROBOT_CELL


class GridMaps:
    """The robot's own cell maps, kept from the pose estimate: cleaned cells and cells where
    sonar echoes landed (obstacle evidence)."""

    def __init__(self, cell: float = CELL, evidence_range: float = 1.2, free: np.ndarray | None = None,
                 door: float = 0.0, retries: int = 0):
        self.cell = cell
        self.door = door  # goto_point's shift through two-cell passages (0: none)
        # vacuum-6: cells blocked fewer than this many times since the last new pass are tried
        # again before a new pass (0: never)
        self.retries = retries
        self.blocked: dict[tuple[int, int], int] = {}  # map index -> drives blocked there
        self.evidence_range = evidence_range
        self.cleaned: set[tuple[int, int]] = set()
        self.evidence: dict[tuple[int, int], int] = {}
        # goto_uncleaned's plan: the cleaned map again as an array over the room map (``free``,
        # MAP_MARGIN cells around the room), and the cells the plan may not enter
        self.free = free
        if free is not None:
            self.cleaned_grid = np.zeros(free.shape, dtype=np.bool_)
            self.obstacle = (~free).astype(np.uint8)
            self._scratch = scratch(free.size)
            self._stamp = 0

    def _index(self, key: tuple[int, int]) -> tuple[int, int] | None:
        i, j = key[0] + MAP_MARGIN, key[1] + MAP_MARGIN
        nx, ny = self.free.shape
        return (i, j) if 0 <= i < nx and 0 <= j < ny else None

    def clear_cleaned(self, pose) -> None:
        """A new pass: forget which cells were cleaned, but the one under ``pose``, and which
        were blocked."""
        self.cleaned.clear()
        self.cleaned_grid[:] = False
        self.obstacle[:] = ~self.free
        self.blocked.clear()
        k = self.key(pose[0], pose[1])
        self.cleaned.add(k)
        ij = self._index(k)
        if ij is not None:
            self.cleaned_grid[ij] = True

    def block(self, x: float, y: float) -> None:
        """The plan may not enter the cell at (x, y) again (a drive into it was blocked)."""
        ij = self._index(self.key(x, y))
        if ij is not None:
            self.obstacle[ij] = 1
            self.blocked[ij] = self.blocked.get(ij, 0) + 1

    def retry_blocked(self) -> bool:
        """vacuum-6: free the cells blocked fewer than ``retries`` times since the last new pass
        (those the room map has as floor) for the plan again; True if any was freed."""
        freed = False
        for ij, times in self.blocked.items():
            if times < self.retries and self.obstacle[ij] and self.free[ij]:
                self.obstacle[ij] = 0
                freed = True
        return freed

    def plan(self, pose) -> tuple[int, int, int]:
        """goto_uncleaned's first leg from the cell of ``pose``: (room axis, cells, start
        element as i * ny + j), or (-1, 0, -1) when no reachable cell is uncleaned."""
        ij = self._index(self.key(pose[0], pose[1]))
        nx, ny = self.free.shape
        if ij is None or not (0 < ij[0] < nx - 1 and 0 < ij[1] < ny - 1):
            return -1, 0, -1
        axis = int(round(snap_heading(pose[2]) / (math.pi / 2))) % 4
        start = ij[0] * ny + ij[1]
        self._stamp += 1
        mark, came, queue = self._scratch
        q, n = plan_uncleaned(self.obstacle.ravel(), self.cleaned_grid.ravel(), start, robot_steps(axis, ny),
                              RUN_CELLS, mark, self._stamp, came, queue)
        if q < 0:
            return -1, 0, -1
        return (axis + (0, 1, 3, 2)[q]) % 4, n, start

    def target(self, start: int, axis: int, n: int) -> tuple[float, float]:
        """Where goto_uncleaned drives for the leg of ``n`` cells from map element ``start``
        (``i * ny + j``) along room axis ``axis`` (``goto_point``)."""
        ny = self.free.shape[1]
        return goto_point(self.obstacle.ravel(), start, (ny, 1, -ny, -1)[axis], n, ny, MAP_MARGIN, self.cell,
                          GOTO_OFFSET, self.door)

    def key(self, x: float, y: float) -> tuple[int, int]:
        return (int(math.floor(x / self.cell)), int(math.floor(y / self.cell)))

    def observe(self, state) -> None:
        x, y, th = state.pose
        k = self.key(x, y)
        self.cleaned.add(k)
        if self.free is not None:
            ij = self._index(k)
            if ij is not None:
                self.cleaned_grid[ij] = True
        pts = echo_points_world(state)
        for px, py in pts:
            d = math.hypot(px - x, py - y)
            if d > self.evidence_range or d < 1e-6:
                continue
            k = 0.02 / d  # a little past the echo, inside the obstacle
            cell = self.key(px + (px - x) * k, py + (py - y) * k)
            self.evidence[cell] = self.evidence.get(cell, 0) + 1

    def lane_target(self, pose) -> tuple[float, float]:
        """vacuum-4's ``lane_forward`` from ``pose``: the centre of the lane's last cell along
        the nearest room axis -- from the robot's cell, one cell, and one more for each next
        cell not in the cleaned map, at most ``RUN_CELLS`` (``situated._vacuum4.lane_target``
        is its twin)."""
        h = snap_heading(pose[2])
        dx, dy = int(round(math.cos(h))), int(round(math.sin(h)))
        kx, ky = self.key(pose[0], pose[1])
        n = 1
        while n < RUN_CELLS and (kx + (n + 1) * dx, ky + (n + 1) * dy) not in self.cleaned:
            n += 1
        return (kx + n * dx + 0.5) * self.cell, (ky + n * dy + 0.5) * self.cell

    def offset(self, pose, forward: float, left: float) -> tuple[int, int]:
        """The cell ``forward`` cells ahead and ``left`` cells to the left (room axes) of
        ``pose`` (x, y, theta)."""
        x, y, th = pose
        h = snap_heading(th)
        c, s = math.cos(h), math.sin(h)
        return self.key(x + self.cell * (forward * c - left * s), y + self.cell * (forward * s + left * c))


class LaneDrive(DriveDistance):
    """goto_uncleaned's drive (and vacuum-4's lane_forward): ``distance`` along room axis ``heading``, steering onto the lane
    through ``point`` along it (``LANE_GAIN`` rad per metre off the lane, at most ``LANE_MAX``)."""

    def __init__(self, distance: float, heading: float, point: tuple[float, float], speed: float):
        super().__init__(distance, heading, speed)
        self.point = point

    def steer(self, state) -> float:
        x, y, _ = state.pose
        off = (y - self.point[1]) * math.cos(self.heading) - (x - self.point[0]) * math.sin(self.heading)
        return max(-LANE_MAX, min(LANE_MAX, -LANE_GAIN * off))


class OpeningDrive(DriveDistance):
    """vacuum-7's ``forward_to_opening``: a run's drive that also ends beside an opening. Each
    side's gap (``clearance_side``) under ``OPENING_WALL`` is wall, and adds the cycle's travel
    to that side's wall count; once the wall count is ``OPENING_WALL_FOR``, a gap beyond
    ``OPENING_GAP`` adds to its open count (a gap between the two resets it), and an open count
    of ``OPENING_FOR`` ends the drive (``opened``). Travel is the pose estimate's step."""

    def initialize(self, state) -> None:
        super().initialize(state)
        self._last = (state.pose[0], state.pose[1])
        self._wall = [0.0, 0.0]
        self._open = [0.0, 0.0]
        self.opened = False

    def update(self, state) -> Desire:
        x, y, _ = state.pose
        step = math.hypot(x - self._last[0], y - self._last[1])
        self._last = (x, y)
        for k, side in enumerate((1, -1)):
            gap = clearance_side(state, side)
            if gap < OPENING_WALL:
                self._wall[k] += step
                self._open[k] = 0.0
            elif gap > OPENING_GAP and self._wall[k] >= OPENING_WALL_FOR:
                self._open[k] += step
                self.opened = self.opened or self._open[k] >= OPENING_FOR
            else:
                self._open[k] = 0.0
        desire = super().update(state)  # the drive (and its travelled) as DriveDistance runs it
        if not self.opened:
            return desire
        self._done = True
        return Desire(speed=0.0, turn=0.0)
