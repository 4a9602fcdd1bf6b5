"""The env's ``rgb_array`` frame: the room, the swept floor, the true path and the robot, in
gpvac's palette (``gpvac.sim.render``), one pixel per fine raster cell, north up."""

from __future__ import annotations

import math

import numpy as np

from gpvac.sim.render import CLEANED, FLOOR, OBSTACLE, ROUTE, START, UNREACHABLE


def world_picture(world) -> np.ndarray:
    """(H, W, 3) uint8 of ``world`` (a ContinuousWorld) now."""
    occ = world.obstacle_raster
    img = np.empty(occ.shape + (3,), dtype=np.uint8)
    img[:] = UNREACHABLE
    img[world.reachable_floor] = FLOOR
    img[world.cleaned_raster & ~occ] = CLEANED
    img[occ] = OBSTACLE
    res = world.resolution
    ny, nx = occ.shape
    path = world.true_path
    if len(path):
        rows = np.clip(ny - 1 - np.floor(path[:, 1] / res).astype(int), 0, ny - 1)
        cols = np.clip(np.floor(path[:, 0] / res).astype(int), 0, nx - 1)
        img[rows, cols] = ROUTE
    x, y, _ = world.true_pose
    r = max(1, int(math.ceil(world.body.radius / res / 3)))
    i, j = ny - 1 - int(math.floor(y / res)), int(math.floor(x / res))
    img[max(i - r, 0):i + r + 1, max(j - r, 0):j + r + 1] = START
    return img
