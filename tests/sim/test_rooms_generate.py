"""The seeded room generator: determinism, sizes, furniture, everything reachable."""

import numpy as np
import pytest

from gpvac.errors import RoomError
from gpvac.sim.generate import KINDS, cells, generate_room
from gpvac.sim.rooms import load_room


@pytest.mark.parametrize("kind", KINDS)
def test_same_seed_same_room_different_seeds_differ(kind):
    a, b = generate_room(5, kind), generate_room(5, kind)
    np.testing.assert_array_equal(a.grid, b.grid)
    assert a.starts == b.starts
    others = [generate_room(s, kind).grid for s in range(6, 10)]
    assert any(o.shape != a.grid.shape or not np.array_equal(o, a.grid) for o in others)


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("seed", range(8))
def test_generated_rooms_are_sane(kind, seed):
    room = generate_room(seed, kind)
    w, h = (room.cols - 2) * room.cell_size, (room.rows - 2) * room.cell_size
    assert 4.0 <= w <= 15.4 and 4.0 <= h <= 15.4
    assert room.reachable_cells(0) == room.floor_cells  # furniture never cuts floor off
    inside = room.grid[1:-1, 1:-1]
    assert 0.05 < inside.mean() < 0.6  # some walls and furniture, mostly floor
    assert room.starts[0].heading == 0


def test_explicit_size_and_spec():
    room = generate_room(3, "office", (12, 9))
    assert (room.cols - 2, room.rows - 2) == (30, 23)
    spec = load_room("gen:office:3:12x9")
    np.testing.assert_array_equal(spec.grid, room.grid)
    assert spec.name == "gen:office:3:12x9"
    assert load_room("gen:home:7").name == "gen:home:7"


def test_furniture_sizes_round_up_to_cells():
    assert cells(2.0) == 5 and cells(0.9) == 3 and cells(0.5) == 2 and cells(0.4) == 1 and cells(1.6) == 4


def test_multi_room_homes_have_doorways_and_small_rooms_fit():
    room = generate_room(1, "home", 15)
    assert room.reachable_cells() == room.floor_cells
    small = generate_room(0, "room", 4)
    assert small.reachable_cells() > 40


@pytest.mark.parametrize("spec", ["gen:castle:1", "gen:home:x", "gen:home:1:30x30", "gen:home:1:3x9"])
def test_bad_generated_specs_are_refused(spec):
    with pytest.raises(RoomError, match="gen:"):
        load_room(spec)
