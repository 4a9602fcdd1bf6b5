"""Pixel masks to robot-width cells: reading occupancy images, downsampling, default starts.

Rules (documented in :mod:`gpvac.sim.map_image`):

* grey level of a pixel = mean of its colour channels (alpha ignored), as ROS map_server does;
* a cell is floor only if *every* pixel it touches is free (partly covered edge pixels count,
  pixels outside the image count as occupied), so the robot can stand anywhere on floor;
* the grid is cropped to the free pixels plus a one-cell obstacle border;
* default starts lie in the largest 4-connected floor component (the room's reachable floor).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from gpvac.errors import RoomError
from gpvac.sim._map_label import largest_component
from gpvac.sim.room import Pose, Room

#: An occupancy image has a few dominant grey levels (free, occupied, unknown, maybe a
#: second wall shade). A photo spreads over many. We demand that the 4 most common levels
#: cover at least this share of the pixels.
MIN_TOP4_SHARE = 0.5
#: Largest map image file read (bytes); a larger file is refused before it is opened.
IMAGE_FILE_LIMIT = 512 << 20
#: Memory per pixel while an image becomes a free mask and a room (RGBA decode, the float
#: grey levels, the masks): what the memory guard multiplies the pixel count by.
BYTES_PER_PIXEL = 32


def read_grey_image(path: Path) -> np.ndarray:
    """The image's grey levels (uint8, rows x cols): channel mean, alpha dropped."""
    from PIL import Image, UnidentifiedImageError

    from gpvac.inputs import check_memory, check_regular_file

    check_regular_file(path, "map image", RoomError, IMAGE_FILE_LIMIT)
    import warnings

    try:
        with warnings.catch_warnings():  # the memory guard below is the size check
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            im = Image.open(path)
        with im:
            # the header's size, before a pixel is decoded: an image too big is refused here
            w, h = im.size
            check_memory(float(w) * h * BYTES_PER_PIXEL, f"{path}: the {w}x{h}-pixel map image",
                         "use a smaller image or a coarser scan of the map", RoomError)
            im.load()
            mode = im.mode
            if mode in ("I", "I;16", "I;16B", "I;16L", "F"):
                raise RoomError(f"{path}: {mode} ({'16/32-bit'}) images are not supported as "
                                f"occupancy maps; save it as an 8-bit greyscale PNG/PGM")
            if mode == "P":
                im = im.convert("RGBA" if "transparency" in im.info else "RGB")
            elif mode == "1":
                im = im.convert("L")
            arr = np.asarray(im)
    except FileNotFoundError as err:
        raise RoomError(f"{path}: no such image file") from err
    except Image.DecompressionBombError as err:
        raise RoomError(f"{path}: too many pixels to be a map ({err})") from None
    except (UnidentifiedImageError, OSError, SyntaxError, ValueError) as err:
        raise RoomError(f"{path}: cannot read it as an image ({err}); expected a PNG or PGM "
                        f"occupancy map") from err
    if arr.ndim == 2:
        return arr.astype(np.uint8, copy=False)
    channels = arr.shape[2]
    colour = arr[..., :3] if channels >= 3 else arr[..., :1]
    return np.rint(colour.astype(np.float32).mean(axis=2)).astype(np.uint8)


def check_occupancy_levels(grey: np.ndarray, path: Path) -> None:
    """Refuse images that do not look like occupancy maps (too many grey levels)."""
    hist = np.bincount(grey.ravel(), minlength=256)
    top = np.argsort(hist)[::-1][:4]
    share = hist[top].sum() / grey.size
    if share < MIN_TOP4_SHARE:
        odd = np.argwhere(~np.isin(grey, top))[0]
        raise RoomError(
            f"{path}: not an occupancy map: its 4 most common grey levels cover only "
            f"{share:.0%} of the pixels (need {MIN_TOP4_SHARE:.0%}); e.g. pixel "
            f"(x={odd[1]}, y={odd[0]}) has grey level {grey[odd[0], odd[1]]}. Expected a map image "
            f"with white (free), black (occupied) and maybe one grey (unknown), like ROS map_server's")


def downsample_free(free: np.ndarray, px_per_cell: float) -> np.ndarray:
    """Bool (rows, cols) of cells whose every touched pixel is free (True = floor)."""
    h, w = free.shape
    k = float(px_per_cell)
    rows, cols = math.ceil(h / k - 1e-9), math.ceil(w / k - 1e-9)

    def bounds(i: int, n: int) -> tuple[int, int]:
        lo = math.floor(i * k + 1e-9)
        hi = math.ceil((i + 1) * k - 1e-9)
        return lo, hi if hi <= n else -1  # -1: the cell sticks out of the image

    if abs(k - round(k)) < 1e-9:
        kk = round(k)
        padded = np.zeros((rows * kk, cols * kk), dtype=bool)
        padded[:h, :w] = free
        return padded.reshape(rows, kk, cols, kk).all(axis=(1, 3))
    by_row = np.zeros((rows, w), dtype=bool)
    for i in range(rows):
        lo, hi = bounds(i, h)
        if hi > lo:
            by_row[i] = free[lo:hi].all(axis=0)
    out = np.zeros((rows, cols), dtype=bool)
    for j in range(cols):
        lo, hi = bounds(j, w)
        if hi > lo:
            out[:, j] = by_row[:, lo:hi].all(axis=1)
    return out


def default_starts(floor: np.ndarray) -> tuple[Pose, ...]:
    """Starts in the largest 4-connected floor component: south-west corner facing north,
    north-east corner facing south, and the cell nearest its centre facing east."""
    comp = largest_component(floor)
    cells = np.argwhere(comp)
    r, c = cells[:, 0], cells[:, 1]
    sw = cells[np.lexsort((-r, -(r - c)))[0]]
    ne = cells[np.lexsort((r, -(c - r)))[0]]
    centre = cells[np.argmin((r - r.mean()) ** 2 + (c - c.mean()) ** 2)]
    poses, seen = [], set()
    for cell, heading in ((sw, 0), (ne, 2), (centre, 1)):
        key = (int(cell[0]), int(cell[1]))
        if key not in seen:
            seen.add(key)
            poses.append(Pose(key[0], key[1], heading))
    return tuple(poses)


def room_from_free_pixels(free: np.ndarray, *, name: str, source: str, resolution: float,
                          cell_size: float, crop: bool = True) -> Room:
    """A :class:`Room` from a bool pixel mask (True = free) at ``resolution`` m/pixel."""
    if resolution <= 0:
        raise RoomError(f"{source}: resolution must be positive, got {resolution}")
    h, w = free.shape
    from gpvac.sim.room import check_room_size

    check_room_size(math.ceil(h * resolution / cell_size) + 2, math.ceil(w * resolution / cell_size) + 2,
                    source)
    if not free.any():
        raise RoomError(f"{source}: no free pixel at all (check 'negate' and the thresholds, "
                        f"or that this is the right image)")
    if crop:
        rows_any = np.flatnonzero(free.any(axis=1))
        cols_any = np.flatnonzero(free.any(axis=0))
        free = free[rows_any[0]:rows_any[-1] + 1, cols_any[0]:cols_any[-1] + 1]
    floor = downsample_free(free, cell_size / resolution)
    if not floor.any():
        raise RoomError(
            f"{source}: no reachable floor: no {cell_size:.2f} m cell is entirely free at "
            f"{resolution} m/pixel ({int(free.sum())} free pixels; is the resolution right?)")
    floor = np.pad(floor, 1, constant_values=False)
    return Room(name, ~floor, default_starts(floor), cell_size, source)
