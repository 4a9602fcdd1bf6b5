"""Single rooms cut out of a floor plan with its ground-truth segmentation image.

The IPA segmentation images (``gt_segmentation/<name>_gt_segmentation.png``) are the floor
plan with dark lines drawn across the doorways: they carry no room ids. So, as the IPA
benchmark does, a room is an 8-connected component of the pixels that are free (> 250) in
*both* the segmentation image and the map. Rooms are numbered 1..n in raster order of their
first (north-west-most) pixel; components smaller than ``MIN_ROOM_M2`` (specks) are dropped
before numbering. ``PATH#room=K`` loads room K as a :class:`Room` (cropped, conservatively
downsampled, default starts as for whole maps).

The segmentation image is looked up as ``<map dir>/gt_segmentation/<stem>_gt_segmentation.png``,
then ``<map dir>/<stem>_gt_segmentation.png`` (for a YAML map: beside its image).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from gpvac.errors import RoomError
from gpvac.paths import shared_maps_dir
from gpvac.sim._map_grid import read_grey_image, room_from_free_pixels
from gpvac.sim._map_label import label_components
from gpvac.sim.map_image import BARE_FREE_ABOVE, map_free_pixels
from gpvac.sim.room import DEFAULT_CELL_SIZE, Room

_IPA_NAME_RE = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")
#: Components of the segmentation smaller than this (m^2) are specks, not rooms.
MIN_ROOM_M2 = 1.0


def ipa_map_names() -> list[str]:
    """Stems of the floor plans in the shared IPA folder ([] if it is absent)."""
    folder = shared_maps_dir()
    if folder is None:
        return []
    return sorted(p.stem for p in folder.glob("*.png"))


def ipa_map_path(name: str) -> Path:
    """The shared IPA floor plan ``name`` (e.g. ``office_a``); RoomError if unavailable."""
    folder = shared_maps_dir()
    if folder is None:
        raise RoomError(f"ipa:{name}: the IPA maps folder is not available "
                        f"(expected ../shared/maps/ipa beside the project, or set GPVAC_IPA_MAPS)")
    if not _IPA_NAME_RE.fullmatch(name) or not (folder / f"{name}.png").resolve().is_relative_to(folder.resolve()):
        raise RoomError(f"ipa:{name}: an IPA map name is a file stem in the maps folder, letters, digits, "
                        f"'_', '-' and '.' only (maps: {', '.join(ipa_map_names())})")
    path = folder / f"{name}.png"
    if not path.is_file():
        names = ", ".join(ipa_map_names())
        raise RoomError(f"ipa:{name}: no such IPA map in {folder} (maps: {names})")
    return path


def segmentation_path(image: Path) -> Path:
    candidates = [image.parent / "gt_segmentation" / f"{image.stem}_gt_segmentation.png",
                  image.parent / f"{image.stem}_gt_segmentation.png"]
    for cand in candidates:
        if cand.is_file():
            return cand
    raise RoomError(f"{image}: no room segmentation image found to cut rooms out "
                    f"(looked for {candidates[0]} and {candidates[1]})")


def segment_rooms(path: str | Path, resolution: float | None = None) -> tuple[list[np.ndarray], float, str]:
    """Pixel masks of the rooms of map ``path`` (numbered from 1 in list order), m/pixel, source."""
    free, res, source, image = map_free_pixels(Path(path), resolution)
    seg_path = segmentation_path(image)
    seg = read_grey_image(seg_path)
    if seg.shape != free.shape:
        raise RoomError(f"{seg_path}: segmentation is {seg.shape[1]}x{seg.shape[0]} pixels but the map "
                        f"{image} is {free.shape[1]}x{free.shape[0]}; they must match")
    labels, n = label_components((seg > BARE_FREE_ABOVE) & free, eight=True)
    sizes = np.bincount(labels.ravel(), minlength=n + 1)
    keep = [k for k in range(1, n + 1) if sizes[k] * res * res >= MIN_ROOM_M2]
    # crop each room to its bounding box early: full-size masks of 50 rooms would be big
    rooms = []
    for k in keep:
        rows = np.flatnonzero((labels == k).any(axis=1))
        rows_sl = slice(rows[0], rows[-1] + 1)
        cols = np.flatnonzero((labels[rows_sl] == k).any(axis=0))
        rooms.append(labels[rows_sl, cols[0]:cols[-1] + 1] == k)
    return rooms, res, source


def load_map_room(path: str | Path, room: int, resolution: float | None = None,
                  cell_size: float = DEFAULT_CELL_SIZE, name: str | None = None) -> Room:
    """Room number ``room`` (1-based) of floor plan ``path``, cut out by its segmentation."""
    masks, res, source = segment_rooms(path, resolution)
    if not 1 <= room <= len(masks):
        raise RoomError(f"{path}#room={room}: the map has {len(masks)} rooms, numbered 1..{len(masks)}")
    label = name or f"{Path(path).stem}#room={room}"
    return room_from_free_pixels(masks[room - 1], name=label, source=f"{source} room {room}",
                                 resolution=res, cell_size=cell_size)


def ipa_rooms(map_name: str, cell_size: float = DEFAULT_CELL_SIZE) -> list[Room]:
    """Every room of shared IPA map ``map_name`` that has floor at ``cell_size``.

    Room names are ``ipa:<map>#room=K`` with the segmentation's numbering, so a room
    skipped for having no whole free cell leaves a gap in K.
    """
    path = ipa_map_path(map_name)
    masks, res, source = segment_rooms(path)
    out = []
    for k, mask in enumerate(masks, start=1):
        try:
            out.append(room_from_free_pixels(mask, name=f"ipa:{map_name}#room={k}",
                                             source=f"{source} room {k}", resolution=res,
                                             cell_size=cell_size))
        except RoomError:
            continue
    return out
