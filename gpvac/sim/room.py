"""The room model shared by the grid simulator, the continuous world and the robot side.

A :class:`Room` is an occupancy grid of square cells, one robot width each (0.40 m by
default, the Pioneer 1's width). Row 0 is the north edge, column 0 the west edge.
``grid[r, c]`` is True where the cell is an obstacle (wall or furniture).

Coverage is always measured against the *reachable* floor: the free cells 4-connected to
the start cell.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from gpvac.body import CELL
from gpvac.errors import RoomError

#: Headings, clockwise from north. Index = heading code used everywhere (kernels too).
HEADINGS = ("N", "E", "S", "W")
#: Row and column step for each heading code.
DROW = (-1, 0, 1, 0)
DCOL = (0, 1, 0, -1)
#: A room's cell size unless its file says otherwise: one robot width (:data:`gpvac.body.CELL`).
DEFAULT_CELL_SIZE = CELL
#: Memory per cell of grid work on a room (the grid, the reachable-floor flood fill, the grid
#: simulator's cleaned and visit maps): the room-size guard multiplies the cell count by it.
BYTES_PER_CELL = 64


def check_room_size(rows: int, cols: int, where: str) -> None:
    """Refuse a room of ``rows`` x ``cols`` cells whose grid work would not fit in memory."""
    from gpvac.inputs import check_memory

    check_memory(float(rows) * cols * BYTES_PER_CELL, f"{where}: a {rows} x {cols}-cell room",
                 "gpvac rooms are buildings, a few hundred cells a side; check the file (or its resolution)",
                 RoomError)


@dataclass(frozen=True)
class Pose:
    """A start pose on the grid: a cell and one of the four headings (0=N, 1=E, 2=S, 3=W)."""

    row: int
    col: int
    heading: int

    def __post_init__(self):
        if self.heading not in (0, 1, 2, 3):
            raise ValueError(f"heading must be 0..3 (N, E, S, W), got {self.heading!r}")

    def __str__(self) -> str:
        return f"({self.row}, {self.col}) facing {HEADINGS[self.heading]}"


@dataclass(frozen=True, eq=False)
class Room:
    """An occupancy grid with a name and one or more start poses."""

    name: str
    grid: np.ndarray
    starts: tuple[Pose, ...]
    cell_size: float = DEFAULT_CELL_SIZE
    source: str = ""
    _reach_cache: dict = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self):
        grid = np.ascontiguousarray(self.grid, dtype=bool)
        grid.setflags(write=False)
        object.__setattr__(self, "grid", grid)
        object.__setattr__(self, "starts", tuple(self.starts))
        where = self.source or self.name
        if grid.ndim != 2 or grid.size == 0:
            raise RoomError(f"{where}: a room grid must be a non-empty 2-D array")
        if not self.starts:
            raise RoomError(f"{where}: the room has no start pose")
        for k, p in enumerate(self.starts):
            if not (0 <= p.row < self.rows and 0 <= p.col < self.cols):
                raise RoomError(f"{where}: start {k} {p} lies outside the {self.rows}x{self.cols} grid")
            if grid[p.row, p.col]:
                raise RoomError(f"{where}: start {k} {p} is inside an obstacle")
        if self.cell_size <= 0:
            raise RoomError(f"{where}: cell size must be positive, got {self.cell_size}")

    @property
    def rows(self) -> int:
        return self.grid.shape[0]

    @property
    def cols(self) -> int:
        return self.grid.shape[1]

    @property
    def floor_cells(self) -> int:
        return int((~self.grid).sum())

    def start_pose(self, k, option: str = "--start") -> Pose:
        """Start pose ``k``; RoomError naming ``option`` and the valid numbers otherwise."""
        n = len(self.starts)
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 0 <= k < n:
            raise RoomError(f"{option} {k}: start {k} does not exist; room {self.name!r} has {n} start "
                            f"pose{'s' if n > 1 else ''}, numbered 0..{n - 1} (`gpvac rooms show {self.name}` "
                            f"draws them)")
        return self.starts[int(k)]

    def reachable_mask(self, start: int = 0) -> np.ndarray:
        """Free cells 4-connected to start pose ``start`` (a read-only bool array)."""
        if start not in self._reach_cache:
            p = self.starts[start]
            mask = flood_fill(self.grid, p.row, p.col)
            mask.setflags(write=False)
            self._reach_cache[start] = mask
        return self._reach_cache[start]

    def reachable_cells(self, start: int = 0) -> int:
        return int(self.reachable_mask(start).sum())

    def with_starts(self, starts) -> "Room":
        return Room(self.name, self.grid, tuple(starts), self.cell_size, self.source)

    def random_starts(self, n: int, rng: np.random.Generator) -> tuple[Pose, ...]:
        """``n`` seeded random poses on the floor reachable from the room's first start."""
        cells = np.argwhere(self.reachable_mask(0))
        picks = rng.integers(0, len(cells), size=n)
        heads = rng.integers(0, 4, size=n)
        return tuple(Pose(int(cells[i][0]), int(cells[i][1]), int(h)) for i, h in zip(picks, heads))

    def summary(self) -> dict:
        return {
            "room": self.name,
            "rows": self.rows,
            "cols": self.cols,
            "cell_size_m": self.cell_size,
            "size_m": [round(self.cols * self.cell_size, 2), round(self.rows * self.cell_size, 2)],
            "floor_cells": self.floor_cells,
            "reachable_cells": self.reachable_cells(0),
            "starts": len(self.starts),
        }


#: Rooms with more cells than this are flood-filled by the numba labeller.
BIG_GRID_CELLS = 200_000


def flood_fill(grid: np.ndarray, row: int, col: int) -> np.ndarray:
    """Bool mask of free cells 4-connected to (row, col) (the numba component labeller; the
    room generator asks this hundreds of times per run config)."""
    from gpvac.sim._map_label import label_components

    free = np.asarray(grid) == 0
    if not free[row, col]:
        return np.zeros(free.shape, dtype=bool)
    labels, _ = label_components(free)
    return labels == labels[row, col]


def flood_fill_py(grid: np.ndarray, row: int, col: int) -> np.ndarray:
    """Plain-Python twin of :func:`flood_fill` (breadth first; for tests)."""
    rows, cols = grid.shape
    if rows * cols > BIG_GRID_CELLS and not grid[row, col]:
        from gpvac.sim._map_label import label_components  # numba: big rooms in a blink

        labels, _ = label_components(~grid)
        return labels == labels[row, col]
    mask = np.zeros_like(grid, dtype=bool)
    if grid[row, col]:
        return mask
    mask[row, col] = True
    queue = deque([(row, col)])
    while queue:
        r, c = queue.popleft()
        for dr, dc in ((-1, 0), (0, 1), (1, 0), (0, -1)):
            rr, cc = r + dr, c + dc
            if 0 <= rr < rows and 0 <= cc < cols and not grid[rr, cc] and not mask[rr, cc]:
                mask[rr, cc] = True
                queue.append((rr, cc))
    return mask
