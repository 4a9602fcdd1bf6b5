"""Shortest 4-connected paths on a boolean raster (breadth-first search), for the planners.

One search for both map-based strategies: Concentric Squares joins its rectangles with it
(room cells, row 0 north) and boustrophedon joins its cells and routes detours (fine cells,
row 0 south). Each passes its own neighbour order, which picks one path among equally short
ones, so each keeps the paths (and results) it had.
"""

from __future__ import annotations

from collections import deque

import numpy as np


def grid_path(allowed: np.ndarray, a: tuple[int, int], b: tuple[int, int],
              steps: tuple[tuple[int, int], ...]) -> list[tuple[int, int]]:
    """The cells of a shortest path from ``a`` to ``b`` (both included) through ``allowed``,
    trying neighbours in the order ``steps`` (row, column offsets); ``[]`` when there is none."""
    rows, cols = allowed.shape
    prev = {a: None}
    queue = deque([a])
    while queue:
        cur = queue.popleft()
        if cur == b:
            break
        for dr, dc in steps:
            n = (cur[0] + dr, cur[1] + dc)
            if 0 <= n[0] < rows and 0 <= n[1] < cols and allowed[n] and n not in prev:
                prev[n] = cur
                queue.append(n)
    if b not in prev:
        return []
    out = [b]
    while prev[out[-1]] is not None:
        out.append(prev[out[-1]])
    return out[::-1]
