"""Run metrics beyond coverage, computed from a finished run's true and estimated paths.

Named as the IPA coverage-planning benchmark names them (``room_exploration_evaluation``):
``path_length_m`` (the true path), ``rotation_rad`` ("rotation values": the total heading change)
and ``rotations`` ("number of rotations": turns of more than 30 degrees, 0.52 rad, counted once
each). Besides those:

- ``minutes_to_90``: the first robot time at which 90 % of the reachable floor was vacuumed,
  or None when it never was;
- ``overlap``: the fraction of the vacuumed floor that was swept more than once -- a floor
  point (on a 5 cm grid) under the robot's disc in two separate passes (out from under it
  for more than 2 s in between);
- ``pose_error_m`` and ``pose_error_mean_m``: the distance between the true position and the
  robot's corrected estimate (what its behaviors saw), at the end and averaged over the cycles.
"""

from __future__ import annotations

import math

import numpy as np

#: A turn counts as one of the IPA "rotations" when it adds up to more than this (rad).
ROTATION_THRESHOLD = 0.52
#: Heading change per cycle (rad) above which the robot is turning (0.2 rad/s at 100 ms).
TURNING = 0.02
#: Grid pitch (m) of the overlap count.
OVERLAP_GRID = 0.05
#: Cycles (100 ms) a point must be out from under the disc before it can be swept again.
GAP = 20


def minutes_to(curve, fraction: float = 0.9):
    """The first time (minutes) at which ``curve`` ([(seconds, coverage), ...]) reaches
    ``fraction``; None when it never does."""
    for t, c in curve:
        if c >= fraction - 1e-12:
            return round(t / 60.0, 3)
    return None


def rotation_metrics(headings: np.ndarray) -> tuple[float, int]:
    """(total rotation in rad, number of turns above ROTATION_THRESHOLD) of a heading series."""
    th = np.asarray(headings, dtype=float)
    if len(th) < 2:
        return 0.0, 0
    d = np.angle(np.exp(1j * np.diff(th)))
    total = float(np.abs(d).sum())
    turning = np.abs(d) > TURNING
    count = 0
    acc = 0.0
    for step, on in zip(d, turning):
        if on:
            acc += step
        else:
            if abs(acc) > ROTATION_THRESHOLD:
                count += 1
            acc = 0.0
    if abs(acc) > ROTATION_THRESHOLD:
        count += 1
    return total, count


def overlap_fraction(xy: np.ndarray, radius: float, pitch: float = OVERLAP_GRID, gap: int = GAP) -> float:
    """Fraction of the grid points ever under the disc (centre ``xy`` per cycle) that were under
    it in more than one pass; a pass ends when the point is out from under the disc for more
    than ``gap`` cycles (so the heading servo's wobble at the disc's rim is no second pass)."""
    xy = np.asarray(xy, dtype=float).reshape(-1, 2)
    if len(xy) == 0:
        return 0.0
    r = int(math.ceil(radius / pitch)) + 1
    oy, ox = np.mgrid[-r:r + 1, -r:r + 1]
    ox, oy = ox.ravel(), oy.ravel()
    cx = np.round(xy[:, 0] / pitch).astype(np.int64)
    cy = np.round(xy[:, 1] / pitch).astype(np.int64)
    gx = cx[:, None] + ox[None, :]
    gy = cy[:, None] + oy[None, :]
    inside = (gx * pitch - xy[:, :1]) ** 2 + (gy * pitch - xy[:, 1:]) ** 2 <= radius * radius
    x0, y0 = gx.min(), gy.min()
    width = int(gx.max() - x0 + 1)
    cells = ((gy - y0) * width + (gx - x0))[inside]
    times = np.broadcast_to(np.arange(len(xy), dtype=np.int64)[:, None], inside.shape)[inside]
    order = np.lexsort((times, cells))
    c, t = cells[order], times[order]
    new_pass = np.ones(len(c), dtype=bool)
    new_pass[1:] = (c[1:] != c[:-1]) | (t[1:] - t[:-1] > gap)
    passes = np.bincount(c[new_pass])
    seen = passes > 0
    return float((passes[seen] > 1).sum() / max(int(seen.sum()), 1))


def run_metrics(world, estimate_xy=None) -> dict:
    """The metrics of a finished ContinuousWorld run; ``estimate_xy`` (cycles, 2) is the
    corrected pose estimate the behaviors used, one row per cycle, aligned with the world's
    true path (pose errors are None without it)."""
    true = world.true_path
    out = {"minutes_to_90": minutes_to(world.coverage_curve, 0.9),
           "overlap": round(overlap_fraction(true[:, :2], world.body.radius), 4) if len(true) else 0.0,
           "path_length_m": round(world.distance, 2)}
    total, count = rotation_metrics(np.concatenate(([world.start_pose[2]], true[:, 2])))
    out["rotation_rad"] = round(total, 2)
    out["rotations"] = count
    if estimate_xy is not None and len(estimate_xy) and len(true):
        est = np.asarray(estimate_xy, dtype=float).reshape(-1, 2)
        n = min(len(est), len(true))
        err = np.hypot(est[:n, 0] - true[:n, 0], est[:n, 1] - true[:n, 1])
        out["pose_error_m"] = round(float(err[-1]), 3)
        out["pose_error_mean_m"] = round(float(err.mean()), 3)
    else:
        out["pose_error_m"] = out["pose_error_mean_m"] = None
    return out


def estimate_metrics(poses, radius: float, curve=()) -> dict:
    """The same metrics from the robot's own pose estimate alone (``gpvac deploy``: no truth on
    a robot): ``poses`` rows (x, y, theta) per cycle, ``curve`` [(seconds, estimated coverage)].
    The pose errors are None: only a simulator knows the true pose."""
    p = np.asarray(poses, dtype=float).reshape(-1, 3)
    length = float(np.hypot(*np.diff(p[:, :2], axis=0).T).sum()) if len(p) > 1 else 0.0
    total, count = rotation_metrics(p[:, 2])
    return {"minutes_to_90": minutes_to(curve, 0.9) if len(curve) else None,
            "overlap": round(overlap_fraction(p[:, :2], radius), 4) if len(p) else 0.0,
            "path_length_m": round(length, 2), "rotation_rad": round(total, 2), "rotations": count,
            "pose_error_m": None, "pose_error_mean_m": None}
