"""Goals for Concentric Squares, laid out from the room map.

Rules:
1. The room's *structure* is its grid without free-standing furniture: obstacle blobs
   (8-connected) that do not touch the grid's outer ring are islands the robot handles by
   behavior (Avoid / Wander), as in the paper; everything else (walls, furniture against a
   wall) is structure.
2. The structure's floor reachable from the start is cut into rectangles, largest first,
   each at least two cells (0.80 m, wider than the 0.44 m robot) on each side.
3. Each rectangle gets concentric rectangles one lane (``gpvac.body.LANE``, 0.40 m) apart, the outer one
   ``inset`` (robot radius plus a margin) inside the rectangle, joined into one inward spiral
   that starts at the corner nearest to where the robot will be. Successive goals are the
   spiral's corners, so the straight lines between them sweep the rectangle.
4. Rectangles follow each other nearest-first; between two of them the goals are the
   turning points of a shortest cell path through the rectangles.

Frame: the room frame (x east, y north, m, from the grid's south-west corner).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from gpvac.body import LANE, RADIUS
from gpvac.robot.strategies._grid_path import grid_path
from gpvac.sim.room import Room

#: The outer rectangle's inset: the robot's radius and a margin (0.25 m).
INSET_MARGIN = 0.03
INSET = RADIUS + INSET_MARGIN


def islands(grid: np.ndarray) -> np.ndarray:
    """Obstacle cells of blobs (8-connected) that do not touch the grid's border."""
    rows, cols = grid.shape
    seen = np.zeros_like(grid, dtype=bool)
    out = np.zeros_like(grid, dtype=bool)
    for r0 in range(rows):
        for c0 in range(cols):
            if not grid[r0, c0] or seen[r0, c0]:
                continue
            blob, border = [], False
            queue = deque([(r0, c0)])
            seen[r0, c0] = True
            while queue:
                r, c = queue.popleft()
                blob.append((r, c))
                border |= r in (0, rows - 1) or c in (0, cols - 1)
                for dr in (-1, 0, 1):
                    for dc in (-1, 0, 1):
                        rr, cc = r + dr, c + dc
                        if 0 <= rr < rows and 0 <= cc < cols and grid[rr, cc] and not seen[rr, cc]:
                            seen[rr, cc] = True
                            queue.append((rr, cc))
            if not border:
                for r, c in blob:
                    out[r, c] = True
    return out


def _largest_rectangle(free: np.ndarray, min_side: int):
    """(area, r0, c0, r1, c1) of the largest all-True rectangle with both sides >= min_side."""
    rows, cols = free.shape
    heights = np.zeros(cols, dtype=int)
    best = None
    for r in range(rows):
        heights = np.where(free[r], heights + 1, 0)
        for c0 in range(cols):
            h = heights[c0]
            if h < min_side:
                continue
            for c1 in range(c0, cols):
                h = min(h, heights[c1])
                if h < min_side:
                    break
                w = c1 - c0 + 1
                if w >= min_side and (best is None or h * w > best[0]):
                    best = (h * w, r - h + 1, c0, r, c1)
    return best


def rectangles(room: Room, start: int = 0, min_side: int = 2) -> list[tuple[int, int, int, int]]:
    """Cell rectangles (r0, c0, r1, c1), inclusive, covering the structure's reachable floor."""
    grid = np.asarray(room.grid, dtype=bool)
    structure = grid & ~islands(grid)
    p = room.starts[start]
    from gpvac.sim.room import flood_fill

    free = flood_fill(structure, p.row, p.col)
    out = []
    while True:
        best = _largest_rectangle(free, min_side)
        if best is None:
            break
        _, r0, c0, r1, c1 = best
        free[r0:r1 + 1, c0:c1 + 1] = False
        out.append((int(r0), int(c0), int(r1), int(c1)))
    return out


def rect_box(room: Room, rect) -> tuple[float, float, float, float]:
    """World box (x0, y0, x1, y1) of a cell rectangle."""
    r0, c0, r1, c1 = rect
    cs = room.cell_size
    return (float(c0 * cs), float((room.rows - 1 - r1) * cs), float((c1 + 1) * cs), float((room.rows - r0) * cs))


def spiral(box, corner: int = 0, lane: float = LANE, inset: float = INSET) -> list[tuple[float, float]]:
    """Corners of an inward spiral of concentric rectangles inside ``box``.

    ``corner``: 0 SW, 1 NW, 2 NE, 3 SE -- where it starts; the first leg runs along the
    box's west or east side (north or south), then the spiral turns inward.
    """
    x0, y0, x1, y1 = box
    # a spiral from the south-west corner going north, clockwise; mirrored for the others
    pts = []
    k = 0
    d = inset
    pts.append((x0 + d, y0 + d))
    while True:
        dk, dn = inset + k * lane, inset + (k + 1) * lane
        west, east, south, north = x0 + dk, x1 - dk, y0 + dk, y1 - dk
        if east < west - 1e-9 or north < south - 1e-9:
            break
        seq = [(west, north), (east, north), (east, south)]
        if x0 + dn <= east + 1e-9 and y1 - dn >= y0 + dk - 1e-9:
            seq.append((x0 + dn, south))
        for q in seq:
            if math.dist(q, pts[-1]) > 1e-6:
                pts.append(q)
        if len(seq) < 4:
            break
        k += 1
    mx = corner in (2, 3)
    my = corner in (1, 2)
    return [((x0 + x1 - x) if mx else x, (y0 + y1 - y) if my else y) for x, y in pts]


def _cell_of(room: Room, x: float, y: float) -> tuple[int, int]:
    cs = room.cell_size
    return room.rows - 1 - int(math.floor(y / cs)), int(math.floor(x / cs))


def _cell_centre(room: Room, r: int, c: int) -> tuple[float, float]:
    cs = room.cell_size
    return (c + 0.5) * cs, (room.rows - 1 - r + 0.5) * cs


def _path(allowed: np.ndarray, a: tuple[int, int], b: tuple[int, int]) -> list[tuple[int, int]]:
    return grid_path(allowed, a, b, ((-1, 0), (0, 1), (1, 0), (0, -1)))


def _turns(cells: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """The cells of a path where its direction changes (and its end)."""
    out = []
    for i in range(1, len(cells)):
        if i == len(cells) - 1:
            out.append(cells[i])
            break
        d0 = (cells[i][0] - cells[i - 1][0], cells[i][1] - cells[i - 1][1])
        d1 = (cells[i + 1][0] - cells[i][0], cells[i + 1][1] - cells[i][1])
        if d0 != d1:
            out.append(cells[i])
    return out


def concentric_goals(room: Room, start_xy: tuple[float, float], start: int = 0, lane: float = LANE,
                     inset: float = INSET) -> list[tuple[float, float]]:
    """The whole goal list for ``room``, starting near ``start_xy`` (see the module rules)."""
    rects = rectangles(room, start)
    allowed = np.zeros(room.grid.shape, dtype=bool)
    for r0, c0, r1, c1 in rects:
        allowed[r0:r1 + 1, c0:c1 + 1] = True
    goals: list[tuple[float, float]] = []
    here = start_xy
    todo = list(range(len(rects)))
    while todo:
        best = None
        for k in todo:
            box = rect_box(room, rects[k])
            for corner, (cx, cy) in enumerate(((box[0], box[1]), (box[0], box[3]),
                                               (box[2], box[3]), (box[2], box[1]))):
                d = math.dist(here, (cx, cy))
                if best is None or d < best[0] - 1e-9:
                    best = (d, k, corner)
        _, k, corner = best
        todo.remove(k)
        pts = spiral(rect_box(room, rects[k]), corner, lane, inset)
        if goals:
            a = _cell_of(room, *here)
            b = _cell_of(room, *pts[0])
            if allowed[a] if 0 <= a[0] < room.rows and 0 <= a[1] < room.cols else False:
                for cell in _turns(_path(allowed, a, b))[:-1]:
                    goals.append(_cell_centre(room, *cell))
        goals.extend(pts)
        here = pts[-1]
    return goals
