"""A room grid extruded to boxes: obstacle cells merged into rectangles, plus the outer walls.

Strategy: greedy rectangle cover. Scanning the grid row by row (north first), each obstacle
cell not yet covered starts a box that grows east along the row while the cells are obstacle
and uncovered, then south while every cell of that span is. Every obstacle cell ends up in
exactly one box, so the boxes tile the obstacles without overlap; a room of walls and
furniture needs a few dozen boxes instead of hundreds of cells. Four boxes one cell thick
stand outside the grid, because the continuous world counts everything beyond the grid as
obstacle and the MuJoCo world must agree.

Frame: the room frame of gpvac.sim.continuous (x east, y north, origin at the grid's
south-west corner; cell (r, c) spans x in [c*cs, (c+1)*cs], y in [(rows-1-r)*cs, (rows-r)*cs]).
Pure numpy: no MuJoCo import, so the geometry's checks run without the extra.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.errors import SimError

#: The smallest box side MuJoCo is given (m); a grid cell smaller than this is degenerate.
MIN_BOX_SIDE = 0.01


def merge_cells(grid: np.ndarray) -> list[tuple[int, int, int, int]]:
    """Rectangles (row, col, height, width) in cells that tile the True cells of ``grid``."""
    occ = np.asarray(grid, dtype=bool)
    rows, cols = occ.shape
    free = occ.copy()  # obstacle cells not yet in a box
    out = []
    for r in range(rows):
        c = 0
        while c < cols:
            if not free[r, c]:
                c += 1
                continue
            w = 1
            while c + w < cols and free[r, c + w]:
                w += 1
            h = 1
            while r + h < rows and free[r + h, c:c + w].all():
                h += 1
            free[r:r + h, c:c + w] = False
            out.append((r, c, h, w))
            c += w
    return out


def room_boxes(grid: np.ndarray, cell_size: float, where: str = "the room") -> np.ndarray:
    """Boxes (x centre, y centre, half x, half y) in metres for the obstacles of ``grid`` (row
    0 north) and four walls around it; SimError for geometry MuJoCo cannot be given."""
    occ = np.asarray(grid, dtype=bool)
    if occ.ndim != 2 or occ.size == 0:
        raise SimError(f"{where}: the map is empty; a MuJoCo world needs a 2-D grid with floor in it")
    cs = float(cell_size)
    if not (math.isfinite(cs) and cs >= MIN_BOX_SIDE):
        raise SimError(f"{where}: cell size {cell_size!r} m would extrude to degenerate boxes (under "
                       f"{MIN_BOX_SIDE * 100:g} cm a side); use the room's real cell size (0.40 m by default)")
    if occ.all():
        raise SimError(f"{where}: the map has no floor (every one of its {occ.size} cells is an obstacle); "
                       f"a MuJoCo world needs free cells to put the robot on")
    rows, cols = occ.shape
    boxes = []
    for r, c, h, w in merge_cells(occ):
        x0, x1 = c * cs, (c + w) * cs
        y1 = (rows - r) * cs
        y0 = y1 - h * cs
        boxes.append(((x0 + x1) / 2, (y0 + y1) / 2, (x1 - x0) / 2, (y1 - y0) / 2))
    width, height = cols * cs, rows * cs
    half = cs / 2
    boxes += [(width / 2, -half, width / 2 + cs, half), (width / 2, height + half, width / 2 + cs, half),
              (-half, height / 2, half, height / 2), (width + half, height / 2, half, height / 2)]
    out = np.array(boxes, dtype=np.float64)
    check_boxes(out, where)
    return out


def check_boxes(boxes: np.ndarray, where: str = "the room") -> None:
    """SimError when a box (x, y, half x, half y) is not finite or has a side under MIN_BOX_SIDE."""
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    bad = ~np.isfinite(b).all(axis=1) | (b[:, 2] * 2 < MIN_BOX_SIDE) | (b[:, 3] * 2 < MIN_BOX_SIDE)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        x, y, hx, hy = b[k]
        raise SimError(f"{where}: box {k} at ({x:g}, {y:g}) m is {2 * hx:g} x {2 * hy:g} m, a degenerate "
                       f"(zero-area) box MuJoCo cannot collide with; every side must be at least "
                       f"{MIN_BOX_SIDE * 100:g} cm")
