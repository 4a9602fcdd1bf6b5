"""PNG pictures of rooms, vacuumed cells and routes (Pillow only).

Every picture written to a file is framed (:mod:`gpvac.sim.picture`): a title naming the room
and its size (width x height, in metres), a legend for every colour and mark it uses, and a
scale bar; the same words are in the PNG's text chunks (Title, Legend, Scale, Units).

Colours: obstacle dark grey, reachable floor white, unreachable floor light red, vacuumed
cells light blue, the route a dark blue line through cell centres (a green dot where it
starts, a red dot where it ends), start poses as orange triangles pointing along their
heading (the chosen ``start`` outlined in black). ASCII pictures: :func:`ascii_picture`.

This is gpvac's one palette: the continuous world's pictures (``gpvac simulate --png``,
``emulate --trace-png``) colour floor, obstacles and vacuumed floor the same way, and add the
true path (red), the raw odometry (blue) and the corrected pose estimate (orange).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gpvac.errors import GpvacError
from gpvac.sim.ascii_room import format_ascii_room
from gpvac.sim.room import DCOL, DROW, Room

OBSTACLE = (60, 60, 60)
FLOOR = (255, 255, 255)
UNREACHABLE = (245, 190, 190)
CLEANED = (160, 205, 245)
ROUTE = (20, 50, 150)
START = (240, 140, 20)
ROUTE_START = (30, 160, 60)
ROUTE_END = (200, 30, 30)
GRID_LINE = (225, 225, 225)
TRUE_PATH = (200, 30, 30)
ODOM_PATH = (30, 60, 200)
ESTIMATE_PATH = (230, 140, 0)
#: Memory per picture pixel while drawing (the RGB array, its scaled copy, Pillow's image).
BYTES_PER_PIXEL = 12


def ascii_picture(room: Room, cleaned: np.ndarray | None = None) -> str:
    """The room as text (``#`` obstacle, ``.`` floor, ``o`` vacuumed, ``^ > v <`` starts)."""
    return format_ascii_room(room, cleaned)


def room_image(room: Room, *, cleaned=None, route=None, start: int = 0, scale: int = 12):
    """A Pillow RGB image of the room (see the module docstring for the colours)."""
    from PIL import Image, ImageDraw

    if scale < 2:
        raise ValueError(f"scale must be at least 2 pixels per cell, got {scale}")
    from gpvac.inputs import check_memory

    check_memory(float(room.rows) * room.cols * scale * scale * BYTES_PER_PIXEL,
                 f"the {room.cols * scale} x {room.rows * scale}-pixel picture of the {room.rows} x "
                 f"{room.cols}-cell room {room.name!r}", "draw it with a smaller --scale or skip --png",
                 GpvacError)
    rows, cols = room.rows, room.cols
    colours = np.empty((rows, cols, 3), dtype=np.uint8)
    reach = room.reachable_mask(start)
    colours[...] = UNREACHABLE
    colours[reach] = FLOOR
    if cleaned is not None:
        cleaned = np.asarray(cleaned, dtype=bool)
        if cleaned.shape != (rows, cols):
            raise ValueError(f"cleaned has shape {cleaned.shape}, the room is {rows}x{cols}")
        colours[cleaned & ~room.grid] = CLEANED
    colours[room.grid] = OBSTACLE
    big = np.repeat(np.repeat(colours, scale, axis=0), scale, axis=1)
    if scale >= 8:  # faint cell lines on floor make distances countable
        floor_big = np.repeat(np.repeat(~room.grid, scale, axis=0), scale, axis=1)
        lines = np.zeros_like(floor_big)
        lines[::scale, :] = True
        lines[:, ::scale] = True
        big[lines & floor_big & (big == FLOOR).all(axis=2)] = GRID_LINE
    img = Image.fromarray(big, "RGB")
    draw = ImageDraw.Draw(img)

    def centre(r, c):
        return (c + 0.5) * scale, (r + 0.5) * scale

    if route is not None:
        pts = np.asarray(route, dtype=np.int64).reshape(-1, 2)
        if len(pts):
            xy = [centre(int(r), int(c)) for r, c in pts]
            if len(xy) > 1:
                draw.line(xy, fill=ROUTE, width=max(1, scale // 6), joint="curve")
            dot = max(2, scale // 4)
            for (x, y), colour in ((xy[0], ROUTE_START), (xy[-1], ROUTE_END)):
                draw.ellipse([x - dot, y - dot, x + dot, y + dot], fill=colour)
    for k, pose in enumerate(room.starts):
        x, y = centre(pose.row, pose.col)
        h = scale * 0.42
        fx, fy = DCOL[pose.heading], DROW[pose.heading]  # forward, in image x/y
        tip = (x + fx * h, y + fy * h)
        left = (x - fx * h * 0.7 + fy * h * 0.8, y - fy * h * 0.7 - fx * h * 0.8)
        right = (x - fx * h * 0.7 - fy * h * 0.8, y - fy * h * 0.7 + fx * h * 0.8)
        draw.polygon([tip, left, right], fill=START, outline=(0, 0, 0) if k == start else None)
    return img


def room_legend(room: Room, *, cleaned=None, route=None, start: int = 0) -> list[tuple]:
    """The legend of :func:`room_image`'s picture: ``(shape, colour, label)`` for what it shows."""
    items = [("box", OBSTACLE, "obstacle"), ("box", FLOOR, f"floor reachable from start {start}")]
    if not room.reachable_mask(start).sum() == room.floor_cells:
        items.append(("box", UNREACHABLE, "floor not reachable"))
    if cleaned is not None:
        items.append(("box", CLEANED, "vacuumed cells"))
    if route is not None and len(np.asarray(route).reshape(-1, 2)):
        items += [("line", ROUTE, "route (cell centres)"), ("dot", ROUTE_START, "route start"),
                  ("dot", ROUTE_END, "route end")]
    items.append(("triangle", START, f"start poses 0-{len(room.starts) - 1} (pointing along the heading; "
                                     f"{start} outlined)"))
    return items


def inside_walls_m(room: Room) -> tuple[float, float]:
    """Width and height (m) of the room inside its outer walls (the whole grid when its border
    is not all wall): the size the built-in rooms' descriptions give."""
    g = room.grid
    walled = room.rows > 2 and room.cols > 2 and bool(g[0].all() and g[-1].all() and g[:, 0].all() and g[:, -1].all())
    k = 2 if walled else 0
    return (room.cols - k) * room.cell_size, (room.rows - k) * room.cell_size


def room_title(room: Room, start: int = 0, what: str = "") -> str:
    """``name: W m wide x H m high inside the walls (C x R cells of S m)``: width first, as
    everywhere in gpvac."""
    w, h = inside_walls_m(room)
    head = f"{room.name}{' - ' + what if what else ''}"
    return (f"{head}: {w:.1f} m wide x {h:.1f} m high inside the walls ({room.cols} x {room.rows} cells "
            f"of {room.cell_size:.2f} m)")


def render_room_png(room: Room, path: str | Path, *, cleaned=None, route=None,
                    start: int = 0, scale: int = 12, title: str | None = None) -> Path:
    """Write the room picture to ``path`` (PNG) under a title, with a legend and a scale bar
    (and the same words as PNG text: :mod:`gpvac.sim.picture`); ``cleaned`` is a bool (rows,
    cols) array, ``route`` an int (n, 2) array of (row, col) cells. Returns the path written."""
    from gpvac.sim.picture import framed, png_text, save_png

    path = Path(path)
    img = room_image(room, cleaned=cleaned, route=route, start=start, scale=scale)
    legend = room_legend(room, cleaned=cleaned, route=route, start=start)
    title = title or room_title(room, start)
    picture = framed(img, title, legend, metres_per_px=room.cell_size / scale)
    info = png_text(title, legend, scale=f"{scale / room.cell_size:.3f} px per m ({scale} px per "
                                          f"{room.cell_size:.2f} m cell)", units="m")
    return save_png(picture, path, info, "PNG picture", GpvacError)
