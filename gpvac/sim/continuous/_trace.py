"""Saving a run of the continuous world: JSON numbers and a PNG picture."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from gpvac.errors import SimError
from gpvac.outputs import write_bytes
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
    write_bytes(path, data, "trace", SimError)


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
        save_png_picture(world, path_png, estimate)


def trace_legend(world, estimate=None) -> list[tuple]:
    """The trace picture's legend: ``(shape, colour, label)`` of every colour it uses."""
    items = [("box", OBSTACLE, "obstacle"), ("box", FLOOR, "reachable floor, not swept"),
             ("box", UNREACHABLE, "floor the robot cannot reach"), ("box", CLEANED, "swept floor (vacuumed)"),
             ("line", TRUE_PATH, "true path"), ("line", ODOM_PATH, "odometry (what the wheels report)")]
    if estimate is not None:
        items.append(("line", ESTIMATE_PATH, "corrected pose estimate"))
    return items


def save_png_picture(world, path_png, estimate=None, scale: int | None = None) -> Path:
    """The trace picture with its title, legend and scale bar (and the same as PNG text)."""
    from gpvac.sim.picture import framed, png_text, save_png

    img = render(world, scale=scale, estimate=estimate)
    px_per_m = img.width / (world.obstacle_raster.shape[1] * world.resolution)
    ny, nx = world.obstacle_raster.shape
    title = (f"{getattr(getattr(world, 'room', None), 'name', 'room')}: "
             f"{nx * world.resolution:.1f} m wide x {ny * world.resolution:.1f} m high, "
             f"{world.time / 60:.1f} simulated min")
    legend = trace_legend(world, estimate)
    picture = framed(img, title, legend, metres_per_px=1 / px_per_m)
    info = png_text(title, legend, scale=f"{px_per_m:.2f} px per m", units="m")
    return save_png(picture, Path(path_png), info, "trace picture", SimError)
