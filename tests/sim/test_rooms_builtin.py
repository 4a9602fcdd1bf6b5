"""The 10 built-in rooms load, are believable and keep their promises."""

import numpy as np
import pytest

from gpvac.sim.room import flood_fill
from gpvac.sim.rooms import builtin_room_names, builtin_room_path, load_room

EXPECTED = ["bedroom", "cluttered_office", "corridor_offices", "empty_rectangle", "kitchen_island",
            "l_shaped", "living_room", "narrow_gap", "two_rooms_door", "unreachable_closet"]


def test_all_ten_builtins_exist():
    assert set(EXPECTED) <= set(builtin_room_names())


@pytest.mark.parametrize("name", EXPECTED)
def test_builtin_loads_with_reachable_floor_and_sw_start(name):
    room = load_room(name)
    assert room.reachable_cells(0) >= 60
    assert len(room.starts) >= 2
    first = room.starts[0]
    assert first.heading == 0  # facing north
    free = np.argwhere(~room.grid)
    assert first.row == free[:, 0].max() and first.col == free[:, 1].min()  # south-west corner
    header = builtin_room_path(name).read_text().splitlines()[0]
    assert header.startswith(f"; {name}:") and " m " in header


def test_empty_rectangle_is_4_8_by_4_0_m():
    room = load_room("empty_rectangle")
    assert (room.cols - 2) * room.cell_size == pytest.approx(4.8)
    assert (room.rows - 2) * room.cell_size == pytest.approx(4.0)
    assert room.reachable_cells() == room.floor_cells == 120


def test_unreachable_closet_has_unreachable_floor():
    room = load_room("unreachable_closet")
    for k in range(len(room.starts)):
        assert room.floor_cells - room.reachable_cells(k) == 16


def test_narrow_gap_passes_through_one_cell():
    room = load_room("narrow_gap")
    east = room.starts[-1]
    assert room.reachable_mask(0)[east.row, east.col]  # the east part is reachable from the west
    gaps = []
    for r, c in np.argwhere(~room.grid):
        walls = room.grid[r - 1, c] and room.grid[r + 1, c] and not room.grid[r, c - 1] and not room.grid[r, c + 1]
        if walls:
            blocked = room.grid.copy()
            blocked[r, c] = True
            if not flood_fill(blocked, room.starts[0].row, room.starts[0].col)[east.row, east.col]:
                gaps.append((r, c))
    assert len(gaps) == 1  # exactly one cell, one robot wide, joins the two parts


def test_two_rooms_door_joins_both_rooms():
    room = load_room("two_rooms_door")
    assert room.reachable_cells(0) == room.reachable_cells(1) == room.floor_cells
