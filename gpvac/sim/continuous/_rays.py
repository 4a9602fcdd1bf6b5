"""Numba kernels of the continuous world's sensors: rays through the fine obstacle raster.

Same raster convention as :mod:`gpvac.sim.continuous.kernels` (row 0 is the south edge,
everything outside the raster is obstacle), made explicit by a one-cell obstacle border
(:func:`pad_raster`) so that a ray needs no bounds test. Plain-Python twins (by the slab
method): ``_reference.cast_ray`` and ``_reference.sense``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def pad_raster(occ):
    """``occ`` with a one-cell obstacle border: index (i + 1, j + 1) for cell (i, j), so a ray
    needs no bounds test (everything outside the raster is obstacle anyway)."""
    out = np.ones((occ.shape[0] + 2, occ.shape[1] + 2), dtype=np.bool_)
    out[1:-1, 1:-1] = occ
    return out


@njit(cache=True)
def _first_crossing(origin, direction, cell, res):
    """Along one axis of a ray from ``origin`` in ``cell``: the cell step, the distance to the
    first cell boundary and the distance between boundaries (1e300 for a ray along the other axis)."""
    if direction > 0:
        return 1, ((cell + 1) * res - origin) / direction, res / direction
    if direction < 0:
        return -1, (cell * res - origin) / direction, -res / direction
    return 0, 1e300, 1e300


@njit(cache=True)
def cast_ray_padded(occp, res, ox, oy, angle, max_range):
    """Distance from (ox, oy) along ``angle`` to the first obstacle cell of the
    :func:`pad_raster` raster ``occp``, at most ``max_range``; 0 when the origin itself is in an
    obstacle or outside the raster.

    Grid traversal (one cell at a time, in the order the ray enters them); the border makes
    the bounds tests unnecessary."""
    j = int(math.floor(ox / res))
    i = int(math.floor(oy / res))
    if i < -1 or j < -1 or i >= occp.shape[0] - 1 or j >= occp.shape[1] - 1:
        return 0.0
    if occp[i + 1, j + 1]:
        return 0.0
    step_j, t_max_x, t_dx = _first_crossing(ox, math.cos(angle), j, res)
    step_i, t_max_y, t_dy = _first_crossing(oy, math.sin(angle), i, res)
    i += 1
    j += 1
    while True:
        if t_max_x < t_max_y:
            t = t_max_x
            j += step_j
            t_max_x += t_dx
        else:
            t = t_max_y
            i += step_i
            t_max_y += t_dy
        if t >= max_range:
            return max_range
        if occp[i, j]:
            return max(t, 0.0)


@njit(cache=True)
def sense_padded(occp, res, x, y, th, poses, max_range, out):
    """Ray-cast every sensor pose (robot frame rows x, y, theta) from robot pose (x, y, th) on a
    :func:`pad_raster` raster; ``out[k]`` is pose k's range."""
    c = math.cos(th)
    s = math.sin(th)
    for k in range(poses.shape[0]):
        px = x + c * poses[k, 0] - s * poses[k, 1]
        py = y + s * poses[k, 0] + c * poses[k, 1]
        out[k] = cast_ray_padded(occp, res, px, py, th + poses[k, 2], max_range)
