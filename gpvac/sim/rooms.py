"""Finding rooms by name or path: the one entry point the CLI and configs use.

``load_room(spec)`` accepts a built-in room name (a file stem in ``experiments/rooms``),
or a path to an ASCII room (``.txt``), a ROS map_server YAML (``.yaml``/``.yml``) or an
occupancy image (``.png``/``.pgm``), and three more forms:

* ``PATH#room=K``        room K (1-based) of a floor plan, cut out with its segmentation
  image (see :mod:`gpvac.sim.floor_plans`), e.g. ``maps/office_a.png#room=3``;
* ``ipa:NAME[#room=K]``  a floor plan of the shared IPA maps folder, e.g. ``ipa:lab_ipa#room=2``;
* ``gen:KIND:SEED[:WxH]`` a generated room (:mod:`gpvac.sim.generate`), e.g. ``gen:home:7``.
"""

from __future__ import annotations

import re
from difflib import get_close_matches
import os
from pathlib import Path

from gpvac.errors import RoomError
from gpvac.paths import rooms_dir
from gpvac.sim.ascii_room import load_ascii_room
from gpvac.sim.room import Room

ROOM_SUFFIXES = (".txt", ".yaml", ".yml", ".png", ".pgm")


def builtin_room_names() -> list[str]:
    folder = rooms_dir()
    if not folder.is_dir():
        return []
    return sorted(p.stem for p in folder.iterdir() if p.suffix in (".txt", ".yaml", ".yml"))


def builtin_room_path(name: str) -> Path | None:
    folder = rooms_dir()
    for suffix in (".txt", ".yaml", ".yml"):
        path = folder / f"{name}{suffix}"
        if path.is_file():
            return path
    return None


def load_map_file_as(path: Path, name: str) -> Room:
    from gpvac.sim.map_image import load_map_file

    room = load_map_file(path)
    return Room(name, room.grid, room.starts, room.cell_size, room.source)


def load_room_file(path: Path, resolution: float | None = None) -> Room:
    suffix = path.suffix.lower()
    if suffix == ".txt" or suffix == "":
        return load_ascii_room(path)
    if suffix in (".yaml", ".yml", ".png", ".pgm"):
        from gpvac.sim.map_image import load_map_file  # image support loads on demand

        return load_map_file(path, resolution=resolution)
    raise RoomError(f"{path}: unknown room file type {suffix!r} (expected one of {', '.join(ROOM_SUFFIXES)})")


ROOM_CUT_RE = re.compile(r"^(?P<path>.+)#room=(?P<k>\d+)$")


def load_room(spec: str | Path, resolution: float | None = None) -> Room:
    """Load a room from a built-in name, a file path or a room spec; a clear error otherwise."""
    spec_str = str(spec)
    if spec_str.startswith("gen:"):
        from gpvac.sim.generate import parse_generated_spec

        return parse_generated_spec(spec_str)
    cut = ROOM_CUT_RE.match(spec_str)
    base = cut["path"] if cut else spec_str
    if "#" in base:
        raise RoomError(f"{spec_str!r}: to cut out one room write PATH#room=K with K a room number")
    if base.startswith("ipa:"):
        from gpvac.sim.floor_plans import ipa_map_path, load_map_room

        path = ipa_map_path(base[4:])
        if cut:
            return load_map_room(path, int(cut["k"]), name=spec_str)
        room = load_map_file_as(path, base)
        return room
    if cut:
        path = Path(base)
        if not path.is_file():
            raise RoomError(f"{spec_str!r}: no such map file {base!r}")
        from gpvac.sim.floor_plans import load_map_room

        return load_map_room(path, int(cut["k"]), resolution=resolution)
    builtin = builtin_room_path(spec_str) if "/" not in spec_str else None
    if builtin is not None:
        return load_room_file(builtin)
    path = Path(spec_str)
    if path.is_file():
        return load_room_file(path, resolution=resolution)
    if os.path.lexists(path):  # a folder, FIFO, device or dangling link: say what it is
        from gpvac.inputs import check_regular_file

        check_regular_file(path, "room", RoomError)
        raise RoomError(f"{path}: cannot be read as a room file")  # pragma: no cover - a race
    names = builtin_room_names()
    near = get_close_matches(spec_str, names, n=3)
    hint = f"; did you mean {', '.join(near)}?" if near else ""
    raise RoomError(
        f"no room {spec_str!r}: not a built-in room name and no such file{hint} "
        f"(`gpvac rooms list` shows the built-in rooms; `gpvac rooms --help` the other forms)")
