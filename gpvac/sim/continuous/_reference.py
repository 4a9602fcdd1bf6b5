"""Plain-Python twins of ``_kernels.py``, written by other methods where one exists.

Slow (they look at every cell); for tests on small rasters only. Same raster convention as
the kernels: row 0 is the south edge, everything outside the raster is obstacle.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.sim.room import flood_fill


def _obstacle_boxes(occ, res):
    """Every obstacle as an axis-aligned box, the outside as four big boxes around the raster."""
    ny, nx = occ.shape
    boxes = [(j * res, i * res, (j + 1) * res, (i + 1) * res) for i, j in zip(*np.nonzero(occ))]
    w, h, big = nx * res, ny * res, 1e6
    boxes += [(-big, -big, 0.0, big), (w, -big, big, big), (-big, -big, big, 0.0), (-big, h, big, big)]
    return boxes


def disc_collides(occ, res, x, y, r):
    """Closest point of every obstacle box to the centre, compared with the radius."""
    for x0, y0, x1, y1 in _obstacle_boxes(occ, res):
        cx = min(max(x, x0), x1)
        cy = min(max(y, y0), y1)
        if (x - cx) ** 2 + (y - cy) ** 2 < r * r:
            return True
    return False


def _ray_box(ox, oy, dx, dy, box):
    """Entry distance of the ray into a box (slab method), or None."""
    t_lo, t_hi = -math.inf, math.inf
    for o, d, lo, hi in ((ox, dx, box[0], box[2]), (oy, dy, box[1], box[3])):
        if d == 0.0:
            if not lo <= o <= hi:
                return None
            continue
        a, b = (lo - o) / d, (hi - o) / d
        t_lo, t_hi = max(t_lo, min(a, b)), min(t_hi, max(a, b))
    if t_hi < max(t_lo, 0.0):
        return None
    return max(t_lo, 0.0)


def cast_ray(occ, res, ox, oy, angle, max_range):
    """Nearest entry into any obstacle box along the ray, capped at ``max_range``."""
    dx, dy = math.cos(angle), math.sin(angle)
    best = max_range
    for box in _obstacle_boxes(occ, res):
        t = _ray_box(ox, oy, dx, dy, box)
        if t is not None and t < best:
            best = t
    return best


def sense(occ, res, x, y, th, poses, max_range, out):
    for k, (sx, sy, sth) in enumerate(poses):
        px = x + math.cos(th) * sx - math.sin(th) * sy
        py = y + math.sin(th) * sx + math.cos(th) * sy
        out[k] = cast_ray(occ, res, px, py, th + sth, max_range)


def _segment_distance(px, py, x0, y0, x1, y1):
    sx, sy = x1 - x0, y1 - y0
    ss = sx * sx + sy * sy
    u = 0.0 if ss == 0 else min(max(((px - x0) * sx + (py - y0) * sy) / ss, 0.0), 1.0)
    return math.hypot(px - (x0 + u * sx), py - (y0 + u * sy))


def mark_capsule(cleaned, reach, res, x0, y0, x1, y1, r):
    new = 0
    ny, nx = cleaned.shape
    for i in range(ny):
        for j in range(nx):
            if cleaned[i, j]:
                continue
            if _segment_distance((j + 0.5) * res, (i + 0.5) * res, x0, y0, x1, y1) ** 2 <= r * r:
                cleaned[i, j] = True
                new += bool(reach[i, j])
    return new


def cspace_free(occ, res, r):
    ny, nx = occ.shape
    free = np.zeros((ny, nx), dtype=bool)
    for i in range(ny):
        for j in range(nx):
            free[i, j] = not occ[i, j] and not disc_collides(occ, res, (j + 0.5) * res, (i + 0.5) * res, r)
    return free


def flood_fill4(free, i0, j0):
    """The room model's own breadth-first fill, on the inverted mask."""
    return flood_fill(~np.asarray(free, dtype=bool), i0, j0)


def dilate_disc(mask, occ, res, r):
    """Every free cell within ``r`` of any mask cell, by looking at all pairs."""
    ny, nx = mask.shape
    out = np.zeros_like(mask, dtype=bool)
    centres = [((j + 0.5) * res, (i + 0.5) * res) for i, j in zip(*np.nonzero(mask))]
    for i in range(ny):
        for j in range(nx):
            if occ[i, j]:
                continue
            px, py = (j + 0.5) * res, (i + 0.5) * res
            out[i, j] = any((px - cx) ** 2 + (py - cy) ** 2 <= r * r for cx, cy in centres)
    return out


def advance(occ, reach, cleaned, res, state, body, odo, cmd_v, cmd_w, dt, noise):
    """The same physics as the kernel, step by step in Python, with the reference collision."""
    radius, base, _, _, acc, racc = (float(b) for b in body)
    kl, kr, sd = (float(o) for o in odo)
    x, y, th, v, w, ox, oy, oth, stall_l, stall_r, dist, coll = (float(s) for s in state[:12])
    h = dt / len(noise)
    new = 0
    for nl, nr in noise:
        v1 = v + min(max(cmd_v - v, -acc * h), acc * h)
        w1 = w + min(max(cmd_w - w, -racc * h), racc * h)
        va, wa = (v + v1) / 2, (w + w1) / 2
        dth, ds = wa * h, va * h
        # straight-line displacement of a constant-curvature arc
        chord = ds if abs(dth) <= 2e-9 else 2 * ds * math.sin(dth / 2) / dth
        dx, dy = chord * math.cos(th + dth / 2), chord * math.sin(th + dth / 2)
        frac, blocked = 1.0, False
        if ds != 0.0 and disc_collides(occ, res, x + dx, y + dy, radius):
            blocked, lo, hi = True, 0.0, 1.0
            for _ in range(14):
                mid = (lo + hi) / 2
                if disc_collides(occ, res, x + mid * dx, y + mid * dy, radius):
                    hi = mid
                else:
                    lo = mid
            frac = lo
        x_new, y_new = x + frac * dx, y + frac * dy
        was = stall_l or stall_r
        if blocked:
            v = 0.0
            stall_l = float((va - wa * base / 2) * va > 0)
            stall_r = float((va + wa * base / 2) * va > 0)
            coll += 0.0 if was else 1.0
        else:
            v, stall_l, stall_r = v1, 0.0, 0.0
        w = w1
        trans = frac * ds
        dl, dr = trans - dth * base / 2, trans + dth * base / 2
        ml = kl * dl + sd * math.sqrt(abs(dl)) * nl
        mr = kr * dr + sd * math.sqrt(abs(dr)) * nr
        dto, dd = (mr - ml) / base, (ml + mr) / 2
        dc = dd if abs(dto) <= 2e-9 else 2 * dd * math.sin(dto / 2) / dto
        ox += dc * math.cos(oth + dto / 2)
        oy += dc * math.sin(oth + dto / 2)
        oth += dto
        dist += abs(trans)
        new += mark_capsule(cleaned, reach, res, x, y, x_new, y_new, radius)
        x, y, th = x_new, y_new, th + dth
    state[:12] = (x, y, th, v, w, ox, oy, oth, stall_l, stall_r, dist, coll)  # S_STILL: a kernel shortcut only
    return new
