"""The room at fine resolution, the robot's start, and the reachable floor.

Fine raster: ``k = round(cell_size / resolution)`` fine cells per room cell on each side, so
the effective resolution is ``cell_size / k`` (0.40 m / 16 = 0.025 m by default). Row 0 of the
fine raster is the SOUTH edge (y grows with the row); the room grid's row 0 is north.

Reachable floor (the denominator of coverage):

1. c-space: fine cells whose centre can hold the robot disc's centre without the disc
   overlapping an obstacle cell (touching is allowed);
2. the c-space cells 4-connected to the start cell (4, not 8, so the robot never needs to
   squeeze diagonally between two obstacle corners);
3. dilated by the robot radius: every free fine cell whose centre lies within one radius of the
   centre of a reachable c-space cell. That is exactly what the robot's disc can sweep.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.errors import SimError
from gpvac.sim.continuous import kernels as K
from gpvac.sim.room import Room

#: Fine-raster resolution of a world (m); 0.40 m cells are cut 16 x 16.
DEFAULT_RESOLUTION = 0.025
#: Grid heading code (0=N, 1=E, 2=S, 3=W) -> world theta (0 = east, counter-clockwise).
HEADING_THETA = (math.pi / 2, 0.0, -math.pi / 2, math.pi)


def fine_factor(cell_size: float, resolution: float) -> int:
    if not (math.isfinite(resolution) and resolution > 0):
        raise ValueError(f"resolution must be a positive number of metres, got {resolution!r}")
    k = max(1, int(round(cell_size / resolution)))
    return k


#: Memory per fine cell of a world: obstacle raster, c-space, reachable centres, swept floor,
#: cleaned map, their temporaries (bytes); the world's memory guard multiplies by it.
BYTES_PER_FINE_CELL = 12


def check_world_memory(room: Room, k: int, where: str = "") -> None:
    """Refuse a continuous world whose fine rasters would not fit the memory budget."""
    from gpvac.inputs import check_memory

    fine = float(room.rows) * room.cols * k * k
    check_memory(fine * BYTES_PER_FINE_CELL,
                 f"{where + ': ' if where else ''}the continuous world of the {room.rows} x {room.cols}-cell "
                 f"room {room.name!r} ({k} x {k} fine cells per cell)",
                 "use a smaller room (or a single room of a floor plan, PLAN#room=K)", SimError)


def fine_raster(room: Room, k: int) -> np.ndarray:
    """Obstacle raster (south row first) with ``k`` x ``k`` fine cells per room cell."""
    grid = np.asarray(room.grid, dtype=bool)[::-1]
    return np.ascontiguousarray(np.repeat(np.repeat(grid, k, axis=0), k, axis=1))


def cell_centre(room: Room, row: int, col: int) -> tuple[float, float]:
    cs = room.cell_size
    return (col + 0.5) * cs, (room.rows - 1 - row + 0.5) * cs


def nearest_free_cell(free: np.ndarray, res: float, x: float, y: float, max_dist: float):
    """The ``free`` fine cell whose centre is nearest (x, y), within ``max_dist``; or None."""
    ny, nx = free.shape
    n = int(math.ceil(max_dist / res)) + 1
    i0, j0 = int(math.floor(y / res)), int(math.floor(x / res))
    best, best_d = None, max_dist
    for i in range(max(0, i0 - n), min(ny, i0 + n + 1)):
        for j in range(max(0, j0 - n), min(nx, j0 + n + 1)):
            if free[i, j]:
                d = math.hypot((j + 0.5) * res - x, (i + 0.5) * res - y)
                if d <= best_d:
                    best, best_d = (i, j), d
    return best


class FloorMap:
    """Obstacle raster, c-space, reachable floor and start of one world."""

    def __init__(self, room: Room, radius: float, resolution: float, start_xy, *, explicit: bool,
                 where: str, start_theta: float = 0.0):
        self.room = room
        self.k = fine_factor(room.cell_size, resolution)
        self.res = room.cell_size / self.k
        check_world_memory(room, self.k, where)
        self.occ = fine_raster(room, self.k)
        self.cspace = K.cspace_free(self.occ, self.res, radius)
        x, y = start_xy
        seed = None
        if not K.disc_collides(self.occ, self.res, x, y, radius):
            seed = nearest_free_cell(self.cspace, self.res, x, y, 2 * self.res)
        elif not explicit:
            # a room start in a one-cell corridor or next to a wall: the disc (0.44 m) is wider
            # than a cell (0.40 m); move it to the nearest place it fits, within one cell
            seed = nearest_free_cell(self.cspace, self.res, x, y, room.cell_size)
            if seed is not None:
                x, y = (seed[1] + 0.5) * self.res, (seed[0] + 0.5) * self.res
        if seed is None:
            raise SimError(
                f"{where}: the robot disc (radius {radius:.3f} m) does not fit at ({x:.3f}, {y:.3f}) "
                f"m in room {room.name!r}; pick a start with at least {2 * radius:.2f} m of free "
                f"floor around it (corridors two cells wide) or pass start_pose=(x, y, theta)")
        self.start_xy = (x, y)
        self.start_theta = start_theta
        self.reach_centres = K.flood_fill4(self.cspace, seed[0], seed[1])
        self.floor = K.dilate_disc(self.reach_centres, self.occ, self.res, radius)
        self.floor_cells = int(self.floor.sum())

    def to_grid_rows(self, fine: np.ndarray) -> np.ndarray:
        """A fine raster with row 0 north, like the room grid."""
        return fine[::-1]

    @property
    def start_pose(self) -> tuple[float, float, float]:
        """Where the robot starts: (x, y) after any move to fit, and the heading in [-pi, pi]."""
        from gpvac.sim.continuous._body import wrap_angle

        return (self.start_xy[0], self.start_xy[1], wrap_angle(self.start_theta))


def room_floor(room: Room, radius: float, start: int = 0, resolution: float = DEFAULT_RESOLUTION,
               start_pose: tuple[float, float, float] | None = None) -> FloorMap:
    """The fine floor raster, reachable floor and start pose of a robot of ``radius`` at the
    room's start ``start`` (or at ``start_pose``), without building a world: what the deploy
    path needs for its coverage estimate and its start pose."""
    if start_pose is None:
        if not 0 <= start < len(room.starts):
            raise ValueError(f"start must index room {room.name!r}'s {len(room.starts)} start "
                             f"poses, got {start!r}")
        p = room.starts[start]
        x, y = cell_centre(room, p.row, p.col)
        theta = HEADING_THETA[p.heading]
        where = f"start {start} {p}"
    else:
        x, y, theta = (float(v) for v in start_pose)
        where = f"start_pose {start_pose}"
    return FloorMap(room, radius, resolution, (x, y), explicit=start_pose is not None, where=where,
                    start_theta=theta)
