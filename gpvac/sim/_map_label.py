"""Connected-component labelling of big pixel masks (floor plans are up to ~5 Mpx).

``label_components`` is a numba kernel (iterative flood fill with an explicit stack);
``label_components_py`` is its plain-Python twin, used by the tests to check the kernel.
Labels are 1..n in raster order of each component's first pixel; 0 is background.
"""

from __future__ import annotations

from collections import deque

import numpy as np
from numba import njit


@njit(cache=True)
def _label_kernel(mask, eight):
    rows, cols = mask.shape
    labels = np.zeros((rows, cols), dtype=np.int32)
    stack = np.empty(rows * cols, dtype=np.int64)
    n = 0
    for r0 in range(rows):
        for c0 in range(cols):
            if not mask[r0, c0] or labels[r0, c0] != 0:
                continue
            n += 1
            labels[r0, c0] = n
            top = 0
            stack[top] = r0 * cols + c0
            top += 1
            while top > 0:
                top -= 1
                r = stack[top] // cols
                c = stack[top] % cols
                for dr in range(-1, 2):
                    for dc in range(-1, 2):
                        if dr == 0 and dc == 0:
                            continue
                        if not eight and dr != 0 and dc != 0:
                            continue
                        rr = r + dr
                        cc = c + dc
                        if 0 <= rr < rows and 0 <= cc < cols and mask[rr, cc] and labels[rr, cc] == 0:
                            labels[rr, cc] = n
                            stack[top] = rr * cols + cc
                            top += 1
    return labels, n


def label_components(mask: np.ndarray, eight: bool = False) -> tuple[np.ndarray, int]:
    """Label the True pixels of ``mask``; 4-connected, or 8-connected with ``eight``."""
    return _label_kernel(np.ascontiguousarray(mask, dtype=np.bool_), bool(eight))


def label_components_py(mask: np.ndarray, eight: bool = False) -> tuple[np.ndarray, int]:
    """Plain-Python twin of :func:`label_components` (slow; for tests)."""
    mask = np.asarray(mask, dtype=bool)
    rows, cols = mask.shape
    labels = np.zeros((rows, cols), dtype=np.int32)
    steps = [(dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1)
             if (dr or dc) and (eight or not (dr and dc))]
    n = 0
    for r0 in range(rows):
        for c0 in range(cols):
            if not mask[r0, c0] or labels[r0, c0]:
                continue
            n += 1
            labels[r0, c0] = n
            queue = deque([(r0, c0)])
            while queue:
                r, c = queue.popleft()
                for dr, dc in steps:
                    rr, cc = r + dr, c + dc
                    if 0 <= rr < rows and 0 <= cc < cols and mask[rr, cc] and not labels[rr, cc]:
                        labels[rr, cc] = n
                        queue.append((rr, cc))
    return labels, n


def largest_component(mask: np.ndarray) -> np.ndarray:
    """Bool mask of the largest 4-connected True component (ties: the first in raster order)."""
    labels, n = label_components(mask)
    if n == 0:
        return np.zeros(mask.shape, dtype=bool)
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    sizes[0] = 0
    return labels == int(np.argmax(sizes))
