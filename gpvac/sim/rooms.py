"""Finding rooms by name or path: the one entry point the CLI and configs use.

``load_room(spec)`` accepts a built-in room name (a file stem in ``experiments/rooms``),
or a path to an ASCII room (``.txt``), a ROS map_server YAML (``.yaml``/``.yml``) or an
occupancy image (``.png``/``.pgm``).
"""

from __future__ import annotations

from difflib import get_close_matches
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


def load_room_file(path: Path, resolution: float | None = None) -> Room:
    suffix = path.suffix.lower()
    if suffix == ".txt" or suffix == "":
        return load_ascii_room(path)
    if suffix in (".yaml", ".yml", ".png", ".pgm"):
        from gpvac.sim.map_image import load_map_file  # image support loads on demand

        return load_map_file(path, resolution=resolution)
    raise RoomError(f"{path}: unknown room file type {suffix!r} (expected one of {', '.join(ROOM_SUFFIXES)})")


def load_room(spec: str | Path, resolution: float | None = None) -> Room:
    """Load a room from a built-in name or a file path; a clear error otherwise."""
    spec_str = str(spec)
    builtin = builtin_room_path(spec_str) if "/" not in spec_str else None
    if builtin is not None:
        return load_room_file(builtin)
    path = Path(spec_str)
    if path.is_file():
        return load_room_file(path, resolution=resolution)
    names = builtin_room_names()
    near = get_close_matches(spec_str, names, n=3)
    hint = f"; did you mean {', '.join(near)}?" if near else ""
    raise RoomError(
        f"no room {spec_str!r}: not a built-in room name and no such file{hint} "
        f"(`gpvac rooms list` shows the built-in rooms)")
