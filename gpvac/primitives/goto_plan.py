"""``goto_uncleaned``'s plan: a breadth-first search to the nearest cell not yet cleaned.

One numba function serves both worlds, on a flat cell array whose border cells are all
obstacles (so a step never leaves it):

- the grid simulator (``gpvac.sim._kernels``, ``gpvac.sim._grid_table``): the padded room grid
  and the cleaned cells, the robot's true cell and heading;
- the robot (``ProgramBehavior`` and its numba twin ``gpvac.robot.situated``): its own cell maps,
  kept from the pose estimate, with ``ROBOT_CELL`` cells -- the room map's free cells less the
  cells where a drive of this primitive was blocked, and the cleaned-cell map.

``steps`` holds the four flat offsets in the order ties are broken: ahead, left, right, back
(relative to the heading when the plan is made). The search finds a nearest reachable cell
that is not cleaned (4-connected, through free cells, cleaned or not), and returns the first
move of the shortest path to it: which of the four directions (its index in ``steps``) and
how many cells to drive that way -- the path's straight first leg, and, when the whole path
is that one leg, on past its end through free cells that are not cleaned (a lane), at most
``run_cells`` in all. ``(-1, 0)`` means no reachable cell is left uncleaned.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True, nogil=True)
def plan_uncleaned(obstacle, cleaned, start, steps, run_cells, mark, stamp, came, queue):
    """The first leg toward the nearest uncleaned cell: (direction index, cells), or (-1, 0).

    ``obstacle`` and ``cleaned`` are flat (nonzero: obstacle / cleaned); ``mark`` (int64),
    ``came`` (int8) and ``queue`` (int64) are scratch arrays of the same length, and a cell is
    visited in this search when ``mark[c] == stamp`` (a new stamp per call: no clearing)."""
    head = 0
    tail = 1
    queue[0] = start
    mark[start] = stamp
    target = -1
    while head < tail and target < 0:
        c = queue[head]
        head += 1
        for q in range(4):
            n = c + steps[q]
            if mark[n] == stamp or obstacle[n]:
                continue
            mark[n] = stamp
            came[n] = q
            if not cleaned[n]:
                target = n
                break
            queue[tail] = n
            tail += 1
    if target < 0:
        return -1, 0
    # walk back to the start: the first leg is the last run of equal directions met
    first = -1
    leg = 0
    whole = True
    c = target
    while c != start:
        q = came[c]
        if q == first:
            leg += 1
        else:
            if first >= 0:
                whole = False
            first = q
            leg = 1
        c -= steps[q]
    if whole:  # the path is one straight leg: run on through uncleaned free cells (a lane)
        n = target + steps[first]
        while leg < run_cells and not obstacle[n] and not cleaned[n]:
            leg += 1
            n += steps[first]
    return first, min(leg, run_cells)


def scratch(size: int):
    """Scratch arrays for :func:`plan_uncleaned` on a flat map of ``size`` cells."""
    return (np.zeros(size, dtype=np.int64), np.zeros(size, dtype=np.int8), np.zeros(size, dtype=np.int64))


#: Cells of the robot's own maps kept outside the room on each side (the maps are arrays).
MAP_MARGIN = 16


def robot_map_shape(room, cell: float, margin: int = MAP_MARGIN) -> tuple[int, int]:
    """(nx, ny): the robot's cell maps cover the room and ``margin`` cells around it; cell
    (kx, ky) (``floor(x / cell)``, ``floor(y / cell)``) is element (kx + margin, ky + margin)."""
    nx = int(np.ceil(room.cols * room.cell_size / cell)) + 1 + 2 * margin
    ny = int(np.ceil(room.rows * room.cell_size / cell)) + 1 + 2 * margin
    return nx, ny


def robot_free_map(room, cell: float, margin: int = MAP_MARGIN) -> np.ndarray:
    """The room map as the robot's cells: True where the room cell under the cell's centre is
    floor (room row 0 is the north wall, y grows north). Outside the room nothing is free."""
    nx, ny = robot_map_shape(room, cell, margin)
    free = np.zeros((nx, ny), dtype=np.bool_)
    grid = np.asarray(room.grid, dtype=bool)
    cs = room.cell_size
    for i in range(nx):
        col = int(np.floor((i - margin + 0.5) * cell / cs))
        if not 0 <= col < room.cols:
            continue
        for j in range(ny):
            row = room.rows - 1 - int(np.floor((j - margin + 0.5) * cell / cs))
            if 0 <= row < room.rows:
                free[i, j] = not grid[row, col]
    # the border is never free, so a step of the search never leaves the array
    free[0, :] = free[-1, :] = free[:, 0] = free[:, -1] = False
    return free


def robot_steps(axis: int, ny: int) -> np.ndarray:
    """Flat offsets ahead, left, right, back for room axis ``axis`` (0 +x east, 1 +y north,
    2 -x, 3 -y) on a (nx, ny) map."""
    unit = (ny, 1, -ny, -1)
    return np.array([unit[axis % 4], unit[(axis + 1) % 4], unit[(axis + 3) % 4], unit[(axis + 2) % 4]],
                    dtype=np.int64)


@njit(cache=True, nogil=True)
def goto_point(obstacle, start, unit, n, ny, margin, cell, offset, door=0.0):
    """Where the robot drives for the leg of ``n`` cells from map element ``start`` (``i * ny
    + j``) by flat step ``unit``: the last cell's centre, moved ``offset`` sideways away from
    the side where the map has an obstacle beside some cell of the leg (its start included),
    when the other side has none -- so that the body (wider than a cell) clears the wall,
    furniture or door frame that it passes. With ``door`` (> 0), where some cell of the leg
    also has an obstacle two cells over on the free side (a passage two cells wide, as a door
    is), the move is ``door`` instead: towards the passage's middle. The lane of the drive is
    the line through this point along the leg."""
    side = 1 if unit == ny or unit == -ny else ny  # the flat step across the leg
    plus = False
    minus = False
    plus_door = False  # a two-cell passage whose free side is +side
    minus_door = False
    for k in range(n + 1):
        el = start + k * unit
        p1 = obstacle[el + side] != 0
        m1 = obstacle[el - side] != 0
        plus = plus or p1
        minus = minus or m1
        if door > 0.0:  # the free neighbour is inside the map's margin ring, so two over is in it
            if p1 and not m1 and obstacle[el - 2 * side] != 0:
                minus_door = True
            if m1 and not p1 and obstacle[el + 2 * side] != 0:
                plus_door = True
    el = start + n * unit
    x = (el // ny - margin + 0.5) * cell
    y = (el % ny - margin + 0.5) * cell
    shift = 0.0
    if plus and not minus:
        shift = -(door if minus_door else offset)
    elif minus and not plus:
        shift = door if plus_door else offset
    if side == 1:
        y += shift
    else:
        x += shift
    return x, y
