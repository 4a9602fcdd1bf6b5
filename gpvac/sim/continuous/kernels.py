"""Numba kernels of the continuous world: pure functions over the fine rasters.

Raster convention (all kernels): ``occ[i, j]`` is the fine cell spanning
x in [j*res, (j+1)*res], y in [i*res, (i+1)*res] -- row 0 is the SOUTH edge here, unlike the
room grid. Everything outside the raster counts as obstacle. Each kernel has a plain-Python
twin in ``_reference.py`` (by a different method where one exists) and tests that they agree.
The sensors' ray kernels live in ``_rays.py`` and are imported here, so ``_kernels`` stays
the one name for all of them.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from gpvac._borrow import borrow
from gpvac.sim.continuous._rays import cast_ray_padded, pad_raster, sense_padded  # noqa: F401 (one import path)

# state vector of :func:`advance` (float64)
# S_STILL: 1 when the last sub-step stood still and swept the disc at (S_X, S_Y)
S_X, S_Y, S_TH, S_V, S_W, S_OX, S_OY, S_OTH, S_STALL_L, S_STALL_R, S_DIST, S_COLL, S_STILL = range(13)
STATE_SIZE = 13
# body vector: radius, wheel base, max v, max w, accel, rot accel
# odometry vector: left scale, right scale, random sd per sqrt(metre) of wheel travel
CONTACT_BISECTIONS = 14

#: The rasters of one world, as the kernels take them (frozen; :meth:`ContinuousWorld.arrays`):
#: ``occ`` obstacles, ``occp`` the same with a one-cell obstacle border (the rays'), ``safe``
#: and ``rows`` the collision shortcuts (:func:`safe_raster`, :func:`row_counts`; 0 x 0 for
#: none), ``floor`` the reachable floor, ``res`` the fine cell (m), ``floor_cells`` its count.
#: ``light_free`` (0 x 0 for none) marks the fine cells from anywhere in which no light ray
#: can reach an obstacle (:func:`light_free_raster`): there every module reads its range.
WorldArrays = namedtuple("WorldArrays", "occ occp safe rows floor res floor_cells light_free")
#: The body and its sensors (frozen; :meth:`ContinuousWorld.sensors`): the body vector above,
#: sonar and light mountings (rows x, y, theta), the sonar's range, its unreliable range and
#: relative noise, the light modules' range under the world's lighting.
SensorParams = namedtuple("SensorParams", "body sonar_poses light_poses sonar_max sonar_min_rel sonar_noise "
                                          "light_range")


@njit(cache=True)
def borrowed_world(world):
    """``world`` (:data:`WorldArrays`) with its arrays borrowed (:mod:`gpvac._borrow`: no
    reference counting in a drive loop); the caller must hold ``world`` while it uses them."""
    B = borrow
    return WorldArrays(B(world.occ), B(world.occp), B(world.safe), B(world.rows), B(world.floor), world.res,
                       world.floor_cells, B(world.light_free))


@njit(cache=True)
def borrowed_sensors(sensors):
    """``sensors`` (:data:`SensorParams`) with its arrays borrowed, as :func:`borrowed_world`."""
    B = borrow
    return SensorParams(B(sensors.body), B(sensors.sonar_poses), B(sensors.light_poses), sensors.sonar_max,
                        sensors.sonar_min_rel, sensors.sonar_noise, sensors.light_range)


@njit(cache=True)
def _occupied(occ, i, j):
    return i < 0 or j < 0 or i >= occ.shape[0] or j >= occ.shape[1] or occ[i, j]


@njit(cache=True)
def disc_collides(occ, res, x, y, r):
    """True when the open disc (centre x, y; radius r) overlaps an obstacle cell."""
    return disc_collides_rows(occ, np.zeros((0, 0), dtype=np.int32), res, x, y, r)


@njit(cache=True)
def mark_capsule(cleaned, reach, res, x0, y0, x1, y1, r):
    """Mark cells whose centre is within ``r`` of segment (x0,y0)-(x1,y1).

    Returns how many of the newly marked cells lie on the reachable floor ``reach``.
    """
    ny, nx = cleaned.shape
    i0 = max(int(math.floor((min(y0, y1) - r) / res)), 0)
    i1 = min(int(math.floor((max(y0, y1) + r) / res)), ny - 1)
    j0 = max(int(math.floor((min(x0, x1) - r) / res)), 0)
    j1 = min(int(math.floor((max(x0, x1) + r) / res)), nx - 1)
    sx = x1 - x0
    sy = y1 - y0
    ss = sx * sx + sy * sy
    r2 = r * r
    # A cell farther than r from the segment's bounding box is farther than r from the segment,
    # so the test below would reject it: it is passed over without the test (and its division).
    # far2 is r^2 grown far beyond any rounding, so that no cell the test keeps is passed over.
    far2 = r2 * (1.0 + 1e-9) + 1e-18
    x_lo = min(x0, x1)
    x_hi = max(x0, x1)
    y_lo = min(y0, y1)
    y_hi = max(y0, y1)
    new = 0
    for i in range(i0, i1 + 1):
        cy = (i + 0.5) * res
        by = max(y_lo - cy, 0.0, cy - y_hi)
        by2 = by * by
        if by2 > far2:
            continue
        for j in range(j0, j1 + 1):
            if cleaned[i, j]:
                continue
            cx = (j + 0.5) * res
            bx = max(x_lo - cx, 0.0, cx - x_hi)
            if bx * bx + by2 > far2:
                continue
            u = 0.0
            if ss > 0.0:
                u = ((cx - x0) * sx + (cy - y0) * sy) / ss
                u = min(max(u, 0.0), 1.0)
            ex = cx - (x0 + u * sx)
            ey = cy - (y0 + u * sy)
            if ex * ex + ey * ey <= r2:
                cleaned[i, j] = True
                if reach[i, j]:
                    new += 1
    return new


@njit(cache=True)
def cspace_free(occ, res, r):
    """Fine cells whose centre can hold the robot disc's centre without overlapping obstacles."""
    ny, nx = occ.shape
    free = np.zeros((ny, nx), dtype=np.bool_)
    every_row = np.zeros((0, 0), dtype=np.int32)
    for i in range(ny):
        for j in range(nx):
            if not occ[i, j]:
                free[i, j] = not disc_collides_rows(occ, every_row, res, (j + 0.5) * res, (i + 0.5) * res, r)
    return free


@njit(cache=True)
def flood_fill4(free, i0, j0):
    """Cells of ``free`` 4-connected to (i0, j0)."""
    ny, nx = free.shape
    mask = np.zeros((ny, nx), dtype=np.bool_)
    if not free[i0, j0]:
        return mask
    stack = np.empty((ny * nx, 2), dtype=np.int64)
    stack[0, 0] = i0
    stack[0, 1] = j0
    mask[i0, j0] = True
    n = 1
    while n > 0:
        n -= 1
        i = stack[n, 0]
        j = stack[n, 1]
        for d in range(4):
            ii = i + (d == 0) - (d == 1)
            jj = j + (d == 2) - (d == 3)
            if 0 <= ii < ny and 0 <= jj < nx and free[ii, jj] and not mask[ii, jj]:
                mask[ii, jj] = True
                stack[n, 0] = ii
                stack[n, 1] = jj
                n += 1
    return mask


@njit(cache=True)
def dilate_disc(mask, occ, res, r):
    """Free cells whose centre lies within ``r`` of the centre of some ``mask`` cell."""
    ny, nx = mask.shape
    out = mask.copy()
    dummy = np.ones((ny, nx), dtype=np.bool_)
    for i in range(ny):
        for j in range(nx):
            if not mask[i, j]:
                continue
            edge = (i == 0 or j == 0 or i == ny - 1 or j == nx - 1 or not mask[i - 1, j]
                    or not mask[i + 1, j] or not mask[i, j - 1] or not mask[i, j + 1])
            if edge:
                cx = (j + 0.5) * res
                cy = (i + 0.5) * res
                mark_capsule(out, dummy, res, cx, cy, cx, cy, r)
    for i in range(ny):
        for j in range(nx):
            if occ[i, j]:
                out[i, j] = False
    return out


@njit(cache=True)
def _clip(value, lo, hi):
    return min(max(value, lo), hi)


@njit(cache=True)
def safe_raster(occ, res, r):
    """Fine cells where a disc of radius ``r`` centred *anywhere* in the cell overlaps no
    obstacle (its centre's disc, grown by the half-diagonal and a rounding margin, is free):
    a shortcut for :func:`disc_collides` that never changes its answer."""
    return cspace_free(occ, res, r + 0.5 * math.sqrt(2.0) * res + 1e-6)


def light_free_raster(occ, res, poses, max_range):
    """Fine cells where a robot centred anywhere in the cell has no obstacle cell within reach
    of any light ray (mount distance from the centre + ``max_range``, grown by the cell's
    half-diagonal and a rounding margin): from there every ray of :func:`sense_lights` returns
    exactly ``max_range``, so none need be cast."""
    reach = float(np.hypot(poses[:, 0], poses[:, 1]).max()) + max_range
    return cspace_free(occ, res, reach + 0.5 * math.sqrt(2.0) * res + 1e-6)


@njit(cache=True)
def sense_lights(world, x, y, th, poses, max_range, out):
    """:func:`sense_padded` for the light modules on ``world``'s rasters, skipping the rays
    where ``world.light_free`` says none can reach an obstacle (the same ranges)."""
    free = world.light_free
    if free.shape[0] > 0:
        i = int(math.floor(y / world.res))
        j = int(math.floor(x / world.res))
        if 0 <= i < free.shape[0] and 0 <= j < free.shape[1] and free[i, j]:
            out[:] = max_range
            return
    sense_padded(world.occp, world.res, x, y, th, poses, max_range, out)


@njit(cache=True, inline="always")
def sonar_readings(true_s, rng, sonar_max, min_rel, noise, gauss, out):
    """:func:`~gpvac.sim.continuous.world.sonar_echoes` in numba, into ``out``: the readings for
    the noise-free ranges ``true_s`` under relative noise ``noise``, ``sonar_max`` for no echo,
    and the dropouts below ``min_rel``. The same draws from ``rng`` in the same order (one
    normal per sonar into the scratch ``gauss``, then one uniform per sonar); ``gauss`` may be
    ``out`` itself."""
    n = true_s.shape[0]
    for k in range(n):
        gauss[k] = rng.standard_normal()
    for k in range(n):
        u = rng.random()
        t = true_s[k]
        r = sonar_max
        if t < sonar_max:
            r = min(max(t * (1 + noise * gauss[k]), 0.0), sonar_max)
            if min_rel > 0 and t < min_rel and u < 1 - t / min_rel:
                r = sonar_max
        out[k] = r


@njit(cache=True)
def cycle_scratch(nsub, sensors):
    """The arrays one control cycle of a drive-loop kernel writes into:
    the wheel noise of :func:`advance_drawn` (``nsub`` x 2), and per sonar and light module of
    ``sensors`` (a :data:`SensorParams`) the true sonar ranges, the sonar readings and the
    light ranges."""
    n_s = sensors.sonar_poses.shape[0]
    return np.empty((nsub, 2)), np.empty(n_s), np.empty(n_s), np.empty(sensors.light_poses.shape[0])


def row_counts(occ):
    """Per row, the running count of obstacle cells: ``out[i, j]`` = obstacles in
    ``occ[i, :j]`` (for :func:`disc_collides_rows`)."""
    out = np.zeros((occ.shape[0], occ.shape[1] + 1), dtype=np.int32)
    np.cumsum(occ, axis=1, out=out[:, 1:])
    return out


@njit(cache=True)
def disc_collides_rows(occ, rows, res, x, y, r):
    """:func:`disc_collides`, skipping raster rows with no obstacle in the disc's span
    (``rows`` from :func:`row_counts`, or a 0 x 0 array to look at every row); the same answer."""
    i0 = int(math.floor((y - r) / res))
    i1 = int(math.floor((y + r) / res))
    j0 = int(math.floor((x - r) / res))
    j1 = int(math.floor((x + r) / res))
    ny, nx = occ.shape
    r2 = r * r
    for i in range(i0, i1 + 1):
        lo = i * res
        cy = min(max(y, lo), lo + res)
        dy2 = (y - cy) * (y - cy)
        if dy2 >= r2:
            continue
        if rows.shape[0] > 0 and 0 <= i < ny and 0 <= j0 and j1 < nx and rows[i, j1 + 1] == rows[i, j0]:
            continue  # no obstacle cell in this row's span
        for j in range(j0, j1 + 1):
            if not _occupied(occ, i, j):
                continue
            lx = j * res
            cx = min(max(x, lx), lx + res)
            if (x - cx) * (x - cx) + dy2 < r2:
                return True
    return False


@njit(cache=True)
def _collides(occ, safe, rows, res, x, y, r):
    if safe.shape[0] > 0:
        i = int(math.floor(y / res))
        j = int(math.floor(x / res))
        if 0 <= i < safe.shape[0] and 0 <= j < safe.shape[1] and safe[i, j]:
            return False
    return disc_collides_rows(occ, rows, res, x, y, r)


@njit(cache=True)
def advance(occ, reach, cleaned, res, state, body, odo, cmd_v, cmd_w, dt, noise):
    """Integrate ``noise.shape[0]`` equal sub-steps of total length ``dt``; mutate ``state``
    (see :func:`advance_safe`, which this is without the shortcut rasters)."""
    none = np.zeros((0, 0), dtype=np.bool_)
    return advance_safe(WorldArrays(occ, occ, none, np.zeros((0, 0), dtype=np.int32), reach, res, 0, none),
                        cleaned, state, body, odo, cmd_v, cmd_w, dt, noise)


@njit(cache=True, inline="always")
def advance_drawn(world, cleaned, state, body, odo, cmd_v, cmd_w, dt, noise, rng):
    """:func:`advance_safe` with its wheel noise drawn from ``rng`` into ``noise`` first, row by
    row: the draws of ``rng.standard_normal(noise.shape)``, as ``ContinuousWorld.step`` makes
    them. Returns the number of newly vacuumed reachable fine cells."""
    for k in range(noise.shape[0]):
        noise[k, 0] = rng.standard_normal()
        noise[k, 1] = rng.standard_normal()
    return advance_safe(world, cleaned, state, body, odo, cmd_v, cmd_w, dt, noise)


@njit(cache=True)
def advance_safe(world, cleaned, state, body, odo, cmd_v, cmd_w, dt, noise):
    """Integrate ``noise.shape[0]`` equal sub-steps of total length ``dt``; mutate ``state``.

    Per sub-step: velocities move toward the (already clipped) command under the
    acceleration limits; the pose follows the arc of the mean velocities; a translation
    that would overlap an obstacle is cut at contact (bisection), the translational speed
    drops to 0 and the wheels pushing that way stall (rotation is always free for a disc);
    odometry integrates the wheel travel seen through scale errors and noise
    (``noise[k, 0..1]`` standard normals for the left/right wheel); the swept capsule is
    vacuumed. Returns the number of newly vacuumed reachable fine cells.

    ``world`` is a :data:`WorldArrays` (``occp`` unused here). Shortcuts that give the same
    floats: ``world.safe`` (from :func:`safe_raster`, or a 0 x 0 array for none) skips collision
    tests where the disc is certainly free, ``world.rows`` (from :func:`row_counts`, or 0 x 0)
    skips obstacle-free rows inside one; a sub-step standing on the very point the previous one
    already swept standing still (``S_STILL``) sweeps nothing new.
    """
    occ = world.occ
    safe = world.safe
    rows = world.rows
    reach = world.floor
    res = world.res
    radius = body[0]
    base = body[1]
    acc = body[4]
    racc = body[5]
    kl = odo[0]
    kr = odo[1]
    sd = odo[2]
    nsub = noise.shape[0]
    h = dt / nsub
    new = 0
    for k in range(nsub):
        v0 = state[S_V]
        w0 = state[S_W]
        v1 = v0 + _clip(cmd_v - v0, -acc * h, acc * h)
        w1 = w0 + _clip(cmd_w - w0, -racc * h, racc * h)
        va = 0.5 * (v0 + v1)
        wa = 0.5 * (w0 + w1)
        x0 = state[S_X]
        y0 = state[S_Y]
        th0 = state[S_TH]
        dth = wa * h
        ds = va * h
        half = 0.5 * dth
        chord = ds * (math.sin(half) / half if abs(half) > 1e-9 else 1.0)
        dx = chord * math.cos(th0 + half)
        dy = chord * math.sin(th0 + half)
        frac = 1.0
        blocked = False
        if ds != 0.0 and _collides(occ, safe, rows, res, x0 + dx, y0 + dy, radius):
            blocked = True
            lo = 0.0
            hi = 1.0
            for _ in range(CONTACT_BISECTIONS):
                mid = 0.5 * (lo + hi)
                if _collides(occ, safe, rows, res, x0 + mid * dx, y0 + mid * dy, radius):
                    hi = mid
                else:
                    lo = mid
            frac = lo
        x1 = x0 + frac * dx
        y1 = y0 + frac * dy
        state[S_X] = x1
        state[S_Y] = y1
        state[S_TH] = th0 + dth
        state[S_W] = w1
        was_stalled = state[S_STALL_L] > 0.5 or state[S_STALL_R] > 0.5
        if blocked:
            state[S_V] = 0.0
            left = va - wa * base * 0.5
            right = va + wa * base * 0.5
            state[S_STALL_L] = 1.0 if left * va > 0.0 else 0.0
            state[S_STALL_R] = 1.0 if right * va > 0.0 else 0.0
            if not was_stalled:
                state[S_COLL] += 1.0
        else:
            state[S_V] = v1
            state[S_STALL_L] = 0.0
            state[S_STALL_R] = 0.0
        trans = frac * ds
        dl = trans - dth * base * 0.5
        dr = trans + dth * base * 0.5
        ml = kl * dl + sd * math.sqrt(abs(dl)) * noise[k, 0]
        mr = kr * dr + sd * math.sqrt(abs(dr)) * noise[k, 1]
        dto = (mr - ml) / base
        dd = 0.5 * (ml + mr)
        oth = state[S_OTH]
        ohalf = 0.5 * dto
        dc = dd * (math.sin(ohalf) / ohalf if abs(ohalf) > 1e-9 else 1.0)
        state[S_OX] += dc * math.cos(oth + ohalf)
        state[S_OY] += dc * math.sin(oth + ohalf)
        state[S_OTH] = oth + dto
        state[S_DIST] += abs(trans)
        if x1 == x0 and y1 == y0:
            if state[S_STILL] == 0.0:
                new += mark_capsule(cleaned, reach, res, x0, y0, x1, y1, radius)
                state[S_STILL] = 1.0
        else:
            new += mark_capsule(cleaned, reach, res, x0, y0, x1, y1, radius)
            state[S_STILL] = 0.0
    return new
