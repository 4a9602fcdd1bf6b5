"""ASCII rooms: ``#`` obstacle, ``.`` floor, ``^ > v <`` a start pose on floor, ``;`` a comment.

Start poses are numbered from the south-west: the southern-most row first, west to east
within a row (so start 0 of a room with a start in its south-west corner is that corner,
where the North/South strategy begins). Ragged lines are padded with obstacle on the east side. Blank lines (after comments are
removed) at the top and bottom are ignored; a blank line inside the map is an error.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from gpvac.errors import RoomError
from gpvac.sim.room import DEFAULT_CELL_SIZE, Pose, Room, check_room_size

START_CHARS = {"^": 0, ">": 1, "v": 2, "<": 3}
FLOOR = "."
OBSTACLE = "#"


def parse_ascii_room(text: str, name: str = "room", source: str = "<text>",
                     cell_size: float = DEFAULT_CELL_SIZE) -> Room:
    """Parse ASCII map text into a :class:`Room`; errors name ``source``, line and column."""
    lines = []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        body = raw.split(";", 1)[0].rstrip()
        lines.append((lineno, body))
    while lines and not lines[0][1]:
        lines.pop(0)
    while lines and not lines[-1][1]:
        lines.pop()
    if not lines:
        raise RoomError(f"{source}: no map found (expected lines of '#', '.', and a start '^ > v <')")
    width = max(len(body) for _, body in lines)
    check_room_size(len(lines), width, source)
    codes = np.full((len(lines), width), ord(OBSTACLE), dtype=np.uint32)
    for r, (lineno, body) in enumerate(lines):
        if not body:
            raise RoomError(f"{source}: line {lineno}: blank line inside the map")
        codes[r, :len(body)] = np.frombuffer(body.encode("utf-32-le"), dtype=np.uint32)
    known = np.array([ord(ch) for ch in FLOOR + OBSTACLE + " " + "".join(START_CHARS)], dtype=np.uint32)
    bad = ~np.isin(codes, known)
    if bad.any():
        r, c = (int(v) for v in np.argwhere(bad)[0])
        raise RoomError(
            f"{source}: line {lines[r][0]}, column {c + 1}: unknown character {chr(codes[r, c])!r} "
            f"(expected '#' obstacle, '.' floor, one of '^ > v <' a start pose, ';' a comment)")
    start_codes = np.array([ord(ch) for ch in START_CHARS], dtype=np.uint32)
    grid = ~((codes == ord(FLOOR)) | np.isin(codes, start_codes))
    starts = [Pose(int(r), int(c), START_CHARS[chr(codes[r, c])])
              for r, c in np.argwhere(np.isin(codes, start_codes))]
    if not starts:
        raise RoomError(f"{source}: no start pose (mark one floor cell with '^', '>', 'v' or '<')")
    starts.sort(key=lambda p: (-p.row, p.col))
    room = Room(name, grid, tuple(starts), cell_size, source)
    if room.reachable_cells(0) <= 1:
        raise RoomError(f"{source}: no reachable floor around the start {starts[0]}")
    return room


def load_ascii_room(path: str | Path, cell_size: float = DEFAULT_CELL_SIZE) -> Room:
    from gpvac.inputs import read_text

    path = Path(path)
    text = read_text(path, "room", RoomError)
    return parse_ascii_room(text, name=path.stem, source=str(path), cell_size=cell_size)


def format_ascii_room(room: Room, cleaned: np.ndarray | None = None, show_starts: bool = True) -> str:
    """Render a room as text; with ``cleaned``, vacuumed floor is drawn as ``o``."""
    rows = []
    chars = {0: "^", 1: ">", 2: "v", 3: "<"}
    marks = {(p.row, p.col): chars[p.heading] for p in room.starts} if show_starts else {}
    for r in range(room.rows):
        line = []
        for c in range(room.cols):
            if room.grid[r, c]:
                line.append(OBSTACLE)
            elif (r, c) in marks:
                line.append(marks[(r, c)])
            elif cleaned is not None and cleaned[r, c]:
                line.append("o")
            else:
                line.append(FLOOR)
        rows.append("".join(line))
    return "\n".join(rows)
