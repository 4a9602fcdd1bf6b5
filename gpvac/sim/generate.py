"""A seeded generator of furnished rooms (homes and offices, 4 x 4 m to 15 x 15 m).

``generate_room(seed, kind, size)`` returns a :class:`Room`; the same seed, kind and size give
the same grid. Kinds:

* ``room``   one furnished room, rectangular or L-shaped (a living room, bedroom or office);
* ``home``   a flat: rectangular or L-shaped outline split into 2-5 rooms by walls with
  0.8 m doorways, furnished as living room, bedroom(s), kitchen, study;
* ``office`` a corridor with offices (and maybe a meeting room) off it, one door each.

Furniture has realistic sizes rounded *up* to 0.40 m cells (a 0.5 m chair takes 2 x 2
cells): sofa 2.0 x 0.9 m, table 1.6 x 0.9 m, bed 2.0 x 1.6 m, shelf 1.2 x 0.4 m, desk
1.6 x 0.8 m, chair 0.5 x 0.5 m, ... A piece is placed only if all floor stays one 4-connected
region and doorways stay clear, so furniture never cuts floor off: every free cell is
reachable. Outer walls are one cell thick; starts as for image maps (south-west corner
facing north, north-east corner facing south, centre facing east).

Room spec (anywhere a ROOM is accepted): ``gen:KIND:SEED`` or ``gen:KIND:SEED:WxH`` with the
size in metres, e.g. ``gen:home:7`` or ``gen:office:3:12x9``.
"""

from __future__ import annotations

import math
import re

import numpy as np

from gpvac.errors import RoomError
from gpvac.sim._map_grid import default_starts
from gpvac.sim.room import DEFAULT_CELL_SIZE, Room, flood_fill

KINDS = ("room", "home", "office")
MIN_SIZE_M, MAX_SIZE_M = 4.0, 15.0
DEFAULT_SIZES = {"room": (4.0, 8.0), "home": (7.0, 15.0), "office": (8.0, 15.0)}
DOOR_M = 0.8

#: name: (long side m, short side m, placement) -- placement: "wall" (long side along a wall),
#: "head" (short side against a wall, like a bed's head), "free" (clear of everything),
#: "beside" (touching the last table/desk, like a chair).
FURNITURE = {
    "sofa": (2.0, 0.9, "wall"), "armchair": (0.9, 0.9, "free"), "coffee_table": (1.0, 0.5, "free"),
    "shelf": (1.2, 0.4, "wall"), "tv_bench": (1.6, 0.4, "wall"), "bed": (2.0, 1.6, "head"),
    "single_bed": (2.0, 0.9, "head"), "wardrobe": (1.2, 0.6, "wall"), "nightstand": (0.4, 0.4, "wall"),
    "counter": (2.4, 0.6, "wall"), "table": (1.6, 0.9, "free"), "chair": (0.5, 0.5, "beside"),
    "desk": (1.6, 0.8, "wall"), "cabinet": (0.8, 0.6, "wall"), "meeting_table": (2.4, 1.2, "free"),
    "plant": (0.4, 0.4, "wall"),
}
ROOM_FURNITURE = {
    "living": ["sofa", "coffee_table", "armchair", "tv_bench", "shelf", "plant", "table", "chair",
               "chair"],
    "bedroom": ["bed", "nightstand", "wardrobe", "shelf", "chair"],
    "kids": ["single_bed", "wardrobe", "desk", "chair", "shelf"],
    "kitchen": ["counter", "table", "chair", "chair", "chair", "cabinet"],
    "study": ["desk", "chair", "shelf", "shelf", "armchair"],
    "office": ["desk", "chair", "desk", "chair", "shelf", "cabinet", "plant"],
    "meeting": ["meeting_table", "chair", "chair", "chair", "chair", "shelf"],
    "corridor": ["plant"],
}
SPEC_RE = re.compile(r"^gen:(?P<kind>[a-z_]+):(?P<seed>\d+)(?::(?P<w>\d+(?:\.\d+)?)x(?P<h>\d+(?:\.\d+)?))?$")


def cells(metres: float, cell: float = DEFAULT_CELL_SIZE) -> int:
    """Metres to whole cells, rounded up (conservative: furniture never shrinks)."""
    return max(1, math.ceil(metres / cell - 1e-9))


def generate_room(seed: int, kind: str = "home", size: float | tuple[float, float] | None = None) -> Room:
    """A furnished room; ``size`` is (width, height) in metres, one number for a square, or
    None for a seeded random size suited to ``kind``."""
    if kind not in KINDS:
        raise ValueError(f"unknown room kind {kind!r}; expected one of {', '.join(KINDS)}")
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    rng = np.random.default_rng([int(seed), KINDS.index(kind)])
    if size is None:
        lo, hi = DEFAULT_SIZES[kind]
        width, height = (float(np.round(rng.uniform(lo, hi), 1)) for _ in range(2))
    else:
        width, height = (size, size) if isinstance(size, (int, float)) else size
    for v in (width, height):
        if not MIN_SIZE_M <= v <= MAX_SIZE_M:
            raise ValueError(f"room size must be {MIN_SIZE_M:g} to {MAX_SIZE_M:g} m a side, got {width} x {height}")
    name = f"gen:{kind}:{seed}" + ("" if size is None else f":{width:g}x{height:g}")
    builder = _Builder(rng, cells(width), cells(height))
    if kind == "office":
        builder.office()
    else:
        builder.home(single=(kind == "room"))
    floor = ~builder.grid
    return Room(name, builder.grid, default_starts(floor), DEFAULT_CELL_SIZE,
                f"{name} ({width:g} x {height:g} m generated)")


def parse_generated_spec(spec: str) -> Room:
    """Load a ``gen:KIND:SEED[:WxH]`` room spec."""
    m = SPEC_RE.match(spec)
    if not m:
        raise RoomError(f"{spec!r}: a generated-room spec is gen:KIND:SEED or gen:KIND:SEED:WxH "
                        f"(KIND one of {', '.join(KINDS)}; W, H in metres), e.g. gen:home:7:10x8")
    kind = m["kind"]
    if kind not in KINDS:
        raise RoomError(f"{spec!r}: unknown kind {kind!r} (expected one of {', '.join(KINDS)})")
    size = None if m["w"] is None else (float(m["w"]), float(m["h"]))
    try:
        return generate_room(int(m["seed"]), kind, size)
    except ValueError as err:
        raise RoomError(f"{spec!r}: {err}") from err


class _Builder:
    """Carves walls, doors and furniture into a grid (True = obstacle)."""

    def __init__(self, rng: np.random.Generator, w: int, h: int):
        self.rng = rng
        self.w, self.h = w, h
        self.grid = np.ones((h + 2, w + 2), dtype=bool)
        self.grid[1:-1, 1:-1] = False
        self.reserved = np.zeros_like(self.grid)
        self.reserved[h - 1:h + 1, 1:3] = True  # south-west start corner stays clear
        self.regions: list[tuple[int, int, int, int]] = []  # (r0, c0, r1, c1) grid coords, exclusive

    # ---- outline and walls -------------------------------------------------------------
    def outline(self, l_shape: bool) -> list[tuple[int, int, int, int]]:
        h, w = self.h, self.w
        full = (1, 1, h + 1, w + 1)
        if not l_shape or min(h, w) < 12:
            return [full]
        ch = int(self.rng.integers(h // 3, h // 2 + 1))
        cw = int(self.rng.integers(w // 3, w // 2 + 1))
        corner = self.rng.choice(["NE", "NW", "SE"])
        if corner == "NE":
            self.grid[1:1 + ch, w + 1 - cw:w + 1] = True
            return [(1, 1, h + 1, w + 1 - cw), (1 + ch, w + 1 - cw, h + 1, w + 1)]
        if corner == "NW":
            self.grid[1:1 + ch, 1:1 + cw] = True
            return [(1 + ch, 1, h + 1, 1 + cw), (1, 1 + cw, h + 1, w + 1)]
        self.grid[h + 1 - ch:h + 1, w + 1 - cw:w + 1] = True
        return [(1, 1, h + 1, w + 1 - cw), (1, w + 1 - cw, h + 1 - ch, w + 1)]

    def split(self, region, min_side: int = 6):
        """Split a region by a wall with a door; None if it is too small."""
        r0, c0, r1, c1 = region
        vertical = (c1 - c0) >= (r1 - r0)
        lo, hi = (c0, c1) if vertical else (r0, r1)
        if hi - lo < 2 * min_side + 1:
            return None
        at = int(self.rng.integers(lo + min_side, hi - min_side))
        span = (r0, r1) if vertical else (c0, c1)
        if vertical:
            self.grid[r0:r1, at] = True
        else:
            self.grid[at, c0:c1] = True
        self.door(at, span, vertical)
        if vertical:
            return (r0, c0, r1, at), (r0, at + 1, r1, c1)
        return (r0, c0, at, c1), (at + 1, c0, r1, c1)

    def door(self, at: int, span: tuple[int, int], vertical: bool):
        width = cells(DOOR_M)
        first = int(self.rng.integers(span[0] + 1, max(span[0] + 2, span[1] - width)))
        for k in range(first, min(first + width, span[1])):
            r, c = (k, at) if vertical else (at, k)
            self.grid[r, c] = False
            self.reserved[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2] = True

    # ---- layouts -----------------------------------------------------------------------
    def home(self, single: bool):
        parts = self.outline(l_shape=bool(self.rng.random() < 0.4))
        if single:
            kinds = [str(self.rng.choice(["living", "bedroom", "study", "office"]))]
            self.regions = parts
            self.furnish(self.regions, kinds * len(parts))
            return
        if len(parts) == 2 and self.rng.random() < 0.5:  # a wall with a door between the L's arms
            left, right = sorted(parts, key=lambda p: p[1])  # the arms meet along a column
            at = left[3] - 1
            span = (max(left[0], right[0]), min(left[2], right[2]))
            self.grid[span[0]:span[1], at] = True
            self.door(at, span, vertical=True)
            parts = [(left[0], left[1], left[2], at), right]
        regions = list(parts)
        area_m2 = self.w * self.h * DEFAULT_CELL_SIZE ** 2
        target = int(np.clip(round(area_m2 / 20) + self.rng.integers(-1, 2), 2, 6))
        while len(regions) < target:
            regions.sort(key=lambda r: (r[2] - r[0]) * (r[3] - r[1]), reverse=True)
            halves = self.split(regions[0])
            if halves is None:
                break
            regions = list(halves) + regions[1:]
        regions.sort(key=lambda r: (r[2] - r[0]) * (r[3] - r[1]), reverse=True)
        kinds = ["living", "bedroom", "kitchen", "kids", "study"]
        self.regions = regions
        self.furnish(regions, kinds[:len(regions)])

    def office(self):
        h, w = self.h, self.w
        horizontal = w >= h
        corridor = cells(1.6)
        length, depth = (w, h) if horizontal else (h, w)
        mid = int(self.rng.integers(max(1, depth // 2 - corridor), depth // 2 + 1)) + 1
        regions, kinds = [], []
        for side_lo, side_hi, wall in ((1, mid, mid), (mid + corridor + 1, depth + 1, mid + corridor)):
            if side_hi - side_lo < 5:
                continue  # too shallow for offices: the corridor widens into it
            self._wall(wall, 1, length + 1, horizontal)
            pos, first = 1, True
            while pos < length + 1:
                width = int(self.rng.integers(8, 13))
                end = min(pos + width, length + 1)
                if length + 1 - end < 6:
                    end = length + 1
                span = (pos, end)
                self.door(wall, span, not horizontal)
                if end < length + 1:
                    self._wall(end, side_lo, side_hi, not horizontal)
                region = (side_lo, pos, side_hi, end) if horizontal else (pos, side_lo, end, side_hi)
                regions.append(region)
                big = (end - pos) * (side_hi - side_lo) >= 80
                kinds.append("meeting" if big and first and self.rng.random() < 0.5 else "office")
                first = False
                pos = end + 1
        self.regions = regions
        self.furnish(regions, kinds)

    def _wall(self, at: int, lo: int, hi: int, horizontal: bool):
        if horizontal:
            self.grid[at, lo:hi] = True
        else:
            self.grid[lo:hi, at] = True

    # ---- furniture ---------------------------------------------------------------------
    def furnish(self, regions, kinds):
        for region, kind in zip(regions, kinds):
            area = (region[2] - region[0]) * (region[3] - region[1])
            used, anchor = 0, None
            rounds = 1 + area * DEFAULT_CELL_SIZE ** 2 // 25  # big rooms get more of everything
            for item in ROOM_FURNITURE[kind] * int(rounds):
                long_m, short_m, how = FURNITURE[item]
                if used > 0.25 * area:
                    break
                placed = self.place(region, cells(long_m), cells(short_m), how, anchor)
                if placed is not None:
                    used += (placed[2] - placed[0]) * (placed[3] - placed[1])
                    if item in ("table", "desk", "meeting_table"):
                        anchor = placed

    def place(self, region, a: int, b: int, how: str, anchor, tries: int = 40):
        r0, c0, r1, c1 = region
        for _ in range(tries):
            flip = bool(self.rng.random() < 0.5)
            hh, ww = (a, b) if flip else (b, a)
            if how == "beside":
                if anchor is None:
                    return None
                ar0, ac0, ar1, ac1 = anchor
                side = int(self.rng.integers(4))
                if side == 0:
                    r, c = ar0 - hh, int(self.rng.integers(ac0, max(ac0 + 1, ac1 - ww + 1)))
                elif side == 1:
                    r, c = ar1, int(self.rng.integers(ac0, max(ac0 + 1, ac1 - ww + 1)))
                elif side == 2:
                    r, c = int(self.rng.integers(ar0, max(ar0 + 1, ar1 - hh + 1))), ac0 - ww
                else:
                    r, c = int(self.rng.integers(ar0, max(ar0 + 1, ar1 - hh + 1))), ac1
            else:
                if r1 - r0 < hh + 2 or c1 - c0 < ww + 2:
                    continue
                r = int(self.rng.integers(r0, r1 - hh + 1))
                c = int(self.rng.integers(c0, c1 - ww + 1))
                if how in ("wall", "head"):
                    side = int(self.rng.integers(4))  # snap to one wall of the region
                    r, c = [(r0, c), (r, c1 - ww), (r1 - hh, c), (r, c0)][side]
                    along = ww if side in (0, 2) else hh
                    across = hh if side in (0, 2) else ww
                    if (how == "wall" and along < across) or (how == "head" and along > across):
                        continue
            if self.fits(r, c, hh, ww, region, clearance=(how == "free")):
                self.grid[r:r + hh, c:c + ww] = True
                if self.all_floor_connected():
                    return (r, c, r + hh, c + ww)
                self.grid[r:r + hh, c:c + ww] = False
        return None

    def fits(self, r, c, hh, ww, region, clearance: bool) -> bool:
        r0, c0, r1, c1 = region
        if r < r0 or c < c0 or r + hh > r1 or c + ww > c1:
            return False
        if self.grid[r:r + hh, c:c + ww].any() or self.reserved[r:r + hh, c:c + ww].any():
            return False
        if clearance:
            return not self.grid[r - 1:r + hh + 1, c - 1:c + ww + 1].any()
        return True

    def all_floor_connected(self) -> bool:
        free = np.argwhere(~self.grid)
        r, c = free[0]
        return int(flood_fill(self.grid, int(r), int(c)).sum()) == len(free)
