"""Shortest 4-connected paths on a boolean raster (breadth-first search), for the planners.

One search for both map-based strategies: Concentric Squares joins its rectangles with it
(room cells, row 0 north) and boustrophedon joins its cells and routes detours (fine cells,
row 0 south). Each passes its own neighbour order, which picks one path among equally short
ones, so each keeps the paths (and results) it had.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from numba import njit


def _walk_back(prev: dict, b: tuple[int, int]) -> list[tuple[int, int]]:
    """The path to ``b`` through the search's ``prev`` links, from its start; ``[]`` when the
    search never reached ``b``."""
    if b not in prev:
        return []
    out = [b]
    while prev[out[-1]] is not None:
        out.append(prev[out[-1]])
    return out[::-1]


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
    return _walk_back(prev, b)


def weighted_grid_path(cost: np.ndarray, a: tuple[int, int], b: tuple[int, int],
                       steps: tuple[tuple[int, int], ...]) -> list[tuple[int, int]]:
    """The cells of a cheapest path from ``a`` to ``b`` (both included), where entering a cell
    costs ``cost[cell]`` (a small positive integer; 0 = not allowed; ``b`` is always allowed),
    trying neighbours in the order ``steps``; ``[]`` when there is none. Dial's bucket queue."""
    rows, cols = cost.shape
    best = {a: 0}
    prev = {a: None}
    buckets = [deque([a])]
    d = 0
    while d < len(buckets):
        queue = buckets[d]
        if not queue:
            d += 1
            continue
        cur = queue.popleft()
        if best[cur] != d:
            continue
        if cur == b:
            break
        for dr, dc in steps:
            n = (cur[0] + dr, cur[1] + dc)
            if not (0 <= n[0] < rows and 0 <= n[1] < cols):
                continue
            c = int(cost[n]) if n != b else 1
            if c <= 0:
                continue
            nd = d + c
            if nd < best.get(n, 1 << 60):
                best[n] = nd
                prev[n] = cur
                while len(buckets) <= nd:
                    buckets.append(deque())
                buckets[nd].append(n)
    return _walk_back(prev, b)


def distance_field_reference(allowed: np.ndarray, start_row: int, start_col: int) -> np.ndarray:
    """The plain-Python twin of :func:`distance_field` (the same steps, -1 where unreachable)."""
    rows, cols = allowed.shape
    dist = np.full((rows, cols), -1, dtype=np.int32)
    dist[start_row, start_col] = 0
    queue = deque([(start_row, start_col)])
    while queue:
        r, c = queue.popleft()
        for nr, nc in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if 0 <= nr < rows and 0 <= nc < cols and allowed[nr, nc] and dist[nr, nc] < 0:
                dist[nr, nc] = dist[r, c] + 1
                queue.append((nr, nc))
    return dist


@njit(cache=True, nogil=True)
def distance_field(allowed: np.ndarray, start_row: int, start_col: int) -> np.ndarray:
    """Steps of a shortest 4-connected path from (start_row, start_col) to every cell of the
    boolean raster ``allowed`` (-1 where there is none)."""
    rows, cols = allowed.shape
    dist = np.full((rows, cols), -1, dtype=np.int32)
    queue = np.empty(rows * cols, dtype=np.int64)
    dist[start_row, start_col] = 0
    queue[0] = start_row * cols + start_col
    head, tail = 0, 1
    while head < tail:
        cur = queue[head]
        head += 1
        r, c = cur // cols, cur % cols
        d = dist[r, c] + 1
        for k in range(4):
            nr = r + (1 if k == 0 else -1 if k == 1 else 0)
            nc = c + (1 if k == 2 else -1 if k == 3 else 0)
            if 0 <= nr < rows and 0 <= nc < cols and allowed[nr, nc] and dist[nr, nc] < 0:
                dist[nr, nc] = d
                queue[tail] = nr * cols + nc
                tail += 1
    return dist
