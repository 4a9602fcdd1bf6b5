"""Rooms from occupancy images: ROS map_server YAML + PGM/PNG, bare PNG/PGM, IPA floor plans.

Decisions (also in ``gpvac rooms --help``):

* **YAML** (ROS map_server): the keys ``image, resolution, origin, negate, occupied_thresh,
  free_thresh`` are all required, as map_server requires them; ``mode`` is ignored. A pixel
  with grey level ``x`` (channel mean, alpha dropped) has occupancy ``p = (255 - x) / 255``
  (``x / 255`` with ``negate: 1``); it is free if ``p < free_thresh``. Occupied *and unknown*
  pixels are obstacles. ``origin`` is checked but not used (rooms have no world frame).
* **Bare PNG/PGM**: free means grey level > 250, the IPA benchmark's rule (works for the
  ROS convention 254 = free, 205 = unknown, 0 = occupied too). The resolution is the
  caller's ``resolution`` (``--resolution`` on the CLI); without one we assume 0.05 m/pixel
  (the IPA maps' resolution, and a common ROS default) and say so in the room's ``source``
  and with a ``UserWarning`` (no warning for images inside the shared IPA maps folder).
* **Downsampling is conservative**: a 0.40 m cell is floor only if every pixel it touches is
  free. There is no extra erosion: a robot one cell wide standing in a floor cell touches
  only free pixels. The grid is cropped to the free pixels plus a one-cell obstacle border.
* **Not an occupancy map**: if the 4 most common grey levels cover under half the pixels
  (a photo, a gradient), the image is refused, naming one offending pixel.
* **Starts**: image maps have none, so three are chosen in the largest 4-connected floor
  component (which is therefore the reachable floor): its south-west corner facing north,
  north-east corner facing south, and the cell nearest its centre facing east.
* **Single rooms** (``PATH#room=K``, ``ipa:NAME#room=K``): see :mod:`gpvac.sim.floor_plans`.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np

from gpvac.errors import RoomError
from gpvac.paths import shared_maps_dir
from gpvac.sim._map_grid import check_occupancy_levels, read_grey_image, room_from_free_pixels
from gpvac.sim.room import DEFAULT_CELL_SIZE, Room

#: Assumed resolution of bare images (m/pixel) when the caller gives none.
DEFAULT_IMAGE_RESOLUTION = 0.05
#: Bare images: a pixel is free when its grey level is above this (the IPA benchmark rule).
BARE_FREE_ABOVE = 250
#: Accepted map resolutions, m/pixel: 1 mm (a very fine scan) .. 1 m (coarser than a cell).
RESOLUTION_RANGE = (0.001, 1.0)
YAML_KEYS = ("image", "resolution", "origin", "negate", "occupied_thresh", "free_thresh")


def load_map_file(path: str | Path, resolution: float | None = None,
                  cell_size: float = DEFAULT_CELL_SIZE) -> Room:
    """Load a ``.yaml``/``.yml`` map_server map or a bare ``.png``/``.pgm`` image as a Room."""
    path = Path(path)
    if path.suffix.lower() in (".yaml", ".yml"):
        free, kw = _yaml_free_pixels(path)
        return room_from_free_pixels(free, name=kw["name"], source=kw["source"],
                                     resolution=kw["resolution"], cell_size=cell_size)
    free, res, source = image_free_pixels(path, resolution)
    return room_from_free_pixels(free, name=path.stem, source=source, resolution=res,
                                 cell_size=cell_size)


def map_free_pixels(path: Path, resolution: float | None = None) -> tuple[np.ndarray, float, str, Path]:
    """(free pixel mask, m/pixel, source text, image path) of a YAML or bare image map."""
    path = Path(path)
    if path.suffix.lower() in (".yaml", ".yml"):
        free, kw = _yaml_free_pixels(path)
        return free, kw["resolution"], kw["source"], kw["image"]
    free, res, source = image_free_pixels(path, resolution)
    return free, res, source, path


def image_free_pixels(path: Path, resolution: float | None) -> tuple[np.ndarray, float, str]:
    """Free mask of a bare image (grey > 250), with the resolution used and a source note."""
    grey = read_grey_image(path)
    check_occupancy_levels(grey, path)
    if resolution is None:
        resolution = DEFAULT_IMAGE_RESOLUTION
        if _in_ipa_folder(path):
            source = f"{path} ({resolution} m/pixel, the IPA maps' resolution)"
        else:
            source = f"{path} (assumed {resolution} m/pixel; pass a resolution to change it)"
            warnings.warn(f"{path}: no resolution given; assuming {resolution} m/pixel "
                          f"(use --resolution M_PER_PIXEL)", UserWarning, stacklevel=3)
    else:
        check_resolution(resolution, str(path))
        source = f"{path} ({resolution} m/pixel)"
    return grey > BARE_FREE_ABOVE, float(resolution), source


def check_resolution(value, where: str) -> float:
    """``value`` as m/pixel if it lies in :data:`RESOLUTION_RANGE`; RoomError naming ``where``."""
    lo, hi = RESOLUTION_RANGE
    ok = (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
          and lo <= value <= hi)
    if not ok:
        raise RoomError(f"{where}: 'resolution' must be positive metres per pixel, from {lo:g} to {hi:g} "
                        f"(ROS maps are usually 0.05), got {value!r}")
    return float(value)


def _in_ipa_folder(path: Path) -> bool:
    ipa = shared_maps_dir()
    if ipa is None:
        return False
    try:
        path.resolve().relative_to(ipa.resolve())
    except ValueError:
        return False
    return True


def _strict_yaml_loader():
    """yaml.SafeLoader that refuses a mapping with a key twice (PyYAML keeps the last silently)."""
    import yaml

    class StrictLoader(yaml.SafeLoader):
        pass

    def mapping(loader, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            key = loader.construct_object(key_node, deep=deep)
            if isinstance(key, (str, int, float, bool)) and key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f"the key {key!r} is given twice (first on line {seen[key]}); keep one",
                    key_node.start_mark)
            if isinstance(key, (str, int, float, bool)):
                seen[key] = key_node.start_mark.line + 1
        return loader.construct_mapping(node, deep)

    StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
    return StrictLoader


def _yaml_free_pixels(path: Path) -> tuple[np.ndarray, dict]:
    import yaml

    from gpvac.inputs import read_text

    text = read_text(path, "map YAML", RoomError)
    try:
        meta = yaml.load(text, Loader=_strict_yaml_loader())  # noqa: S506 - a SafeLoader subclass
    except RecursionError:
        raise RoomError(f"{path}: the map YAML is nested too deeply") from None
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" line {mark.line + 1}, column {mark.column + 1}:" if mark else ""
        raise RoomError(f"{path}:{where} not valid YAML ({getattr(err, 'problem', err)})") from err
    if not isinstance(meta, dict):
        raise RoomError(f"{path}: expected a ROS map_server YAML mapping with keys {', '.join(YAML_KEYS)}")
    missing = [k for k in YAML_KEYS if k not in meta]
    if missing:
        raise RoomError(f"{path}: missing key{'s' if len(missing) > 1 else ''} {', '.join(map(repr, missing))} "
                        f"(a ROS map_server YAML needs {', '.join(YAML_KEYS)})")
    res = _number(meta, "resolution", path)
    occ = _number(meta, "occupied_thresh", path)
    free_t = _number(meta, "free_thresh", path)
    check_resolution(res, f"{path}: key")
    if not (0 <= free_t <= occ <= 1):
        raise RoomError(f"{path}: keys 'free_thresh' ({free_t}) and 'occupied_thresh' ({occ}) must "
                        f"satisfy 0 <= free_thresh <= occupied_thresh <= 1")
    negate = meta["negate"]
    if negate not in (0, 1, True, False):
        raise RoomError(f"{path}: key 'negate' must be 0 or 1, got {negate!r}")
    origin = meta["origin"]
    if not (isinstance(origin, list) and len(origin) == 3
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin)):
        raise RoomError(f"{path}: key 'origin' must be a list [x, y, yaw] of 3 numbers, got {origin!r}")
    image_name = meta["image"]
    if not isinstance(image_name, str) or not image_name:
        raise RoomError(f"{path}: key 'image' must be an image file name, got {image_name!r}")
    image = Path(image_name)
    if not image.is_absolute():
        image = path.parent / image
    if not image.is_file():
        raise RoomError(f"{path}: key 'image': image file {image_name!r} not found (looked for {image})")
    grey = read_grey_image(image).astype(np.float32)
    check_occupancy_levels(grey.astype(np.uint8), image)
    p = grey / 255.0 if negate else (255.0 - grey) / 255.0
    free = p < free_t
    return free, {"name": path.stem, "source": f"{path} ({res} m/pixel)", "resolution": res,
                  "image": image}


def _number(meta: dict, key: str, path: Path) -> float:
    value = meta[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise RoomError(f"{path}: key {key!r} must be a number, got {value!r}")
    return float(value)
