"""Saving a run of the continuous world: JSON numbers and a PNG picture."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

from gpvac.errors import SimError
from gpvac.sim.render import CLEANED, ESTIMATE_PATH, FLOOR, OBSTACLE, ODOM_PATH, TRUE_PATH, UNREACHABLE


def trace_dict(world, estimate=None) -> dict:
    b = world.body
    extra = {} if estimate is None else {"estimate_path": [list(map(float, p)) for p in estimate]}
    return {
        "room": world.room.name,
        "resolution_m": world.resolution,
        "seed": world.seed,
        "lighting": world.lighting,
        "body": {"radius": b.radius, "wheel_base": b.wheel_base, "max_speed": b.max_speed,
                 "max_rot_speed": b.max_rot_speed},
        "odometry_error": list(world.odometry_error),
        "odometry_bias": list(world.odometry_bias),
        "start_pose": list(world.start_pose),
        "time_s": world.time,
        "distance_m": world.distance,
        "collisions": world.collisions,
        "coverage": world.coverage,
        "reachable_floor_m2": float(world.reachable_floor.sum()) * world.resolution ** 2,
        "true_path": world.true_path.tolist(),
        "odom_path": world.odom_path.tolist(),
        "coverage_curve": [list(p) for p in world.coverage_curve],
        **extra,
    }


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".tmp")
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    except OSError as err:
        tmp.unlink(missing_ok=True)
        raise SimError(f"{path}: cannot write the trace: {err.strerror or err}; check the folder "
                       f"exists and is writable") from err


def render(world, scale: int | None = None, estimate=None):
    """A Pillow image: obstacles, reachable floor, vacuumed floor, the raw odometry path (blue),
    the corrected pose estimate (orange, when given: rows x, y[, theta]) and the true path (red)."""
    from PIL import Image, ImageDraw

    occ = world.obstacle_raster
    floor = world.reachable_floor
    cleaned = world.cleaned_raster & ~occ
    ny, nx = occ.shape
    if scale is None:
        scale = max(1, min(8, 1200 // max(ny, nx)))
    rgb = np.empty((ny, nx, 3), dtype=np.uint8)
    rgb[:] = UNREACHABLE
    rgb[floor] = FLOOR
    rgb[cleaned] = CLEANED
    rgb[occ] = OBSTACLE
    img = Image.fromarray(rgb, "RGB").resize((nx * scale, ny * scale), Image.NEAREST)
    draw = ImageDraw.Draw(img)
    res = world.resolution
    height = ny * res

    def pixels(path):
        pts = [world.start_pose] + [tuple(p) for p in path]
        return [(p[0] / res * scale, (height - p[1]) / res * scale) for p in pts]

    paths = [(world.odom_path, ODOM_PATH)]
    if estimate is not None:
        paths.append((estimate, ESTIMATE_PATH))
    for path, colour in paths + [(world.true_path, TRUE_PATH)]:
        pts = pixels(path)
        if len(pts) >= 2:
            draw.line(pts, fill=colour, width=max(1, scale // 3))
    return img


def save_trace(world, path_json, path_png=None, estimate=None) -> None:
    """Write the trace JSON to ``path_json`` (None: none) and the picture to ``path_png``;
    ``estimate`` (rows x, y, theta) is the robot's corrected pose estimate, drawn and saved too."""
    if path_json is not None:
        path_json = Path(path_json)
        text = json.dumps(trace_dict(world, estimate), indent=None, separators=(",", ":"))
        _write_atomic(path_json, text.encode("utf-8"))
    if path_png is not None:
        path_png = Path(path_png)
        img = render(world, estimate=estimate)
        tmp = path_png.with_name(path_png.name + ".tmp")
        try:
            img.save(tmp, format="PNG")
            os.replace(tmp, path_png)
        except OSError as err:
            tmp.unlink(missing_ok=True)
            raise SimError(f"{path_png}: cannot write the picture: {err.strerror or err}") from err
