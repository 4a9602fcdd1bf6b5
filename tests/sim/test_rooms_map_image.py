"""Occupancy-image rooms: ROS map_server YAML, bare PNG/PGM, room cut-outs, IPA maps, refusals."""

import numpy as np
import pytest
from PIL import Image

from gpvac.errors import RoomError
from gpvac.paths import shared_maps_dir
from gpvac.sim.floor_plans import ipa_rooms
from gpvac.sim.map_image import load_map_file
from gpvac.sim.rooms import load_room

YAML = """image: {image}
resolution: {res}
origin: [-1.0, -2.0, 0.0]
negate: {negate}
occupied_thresh: 0.65
free_thresh: 0.196
"""


def floor_plan(h=80, w=120, grey=254):
    """A ROS-style map: unknown 205 outside, a 1-pixel black wall, free 254 inside."""
    img = np.full((h, w), 205, np.uint8)
    img[4:h - 4, 4:w - 4] = 0
    img[5:h - 5, 5:w - 5] = grey
    return img


def save(tmp_path, name, arr, mode=None):
    path = tmp_path / name
    Image.fromarray(arr, mode).save(path)
    return path


def write_yaml(tmp_path, image, res=0.05, negate=0, text=None):
    path = tmp_path / "map.yaml"
    path.write_text(text if text is not None else YAML.format(image=image, res=res, negate=negate))
    return path


def test_yaml_with_pgm_loads_conservatively(tmp_path):
    save(tmp_path, "map.pgm", floor_plan())
    room = load_room(write_yaml(tmp_path, "map.pgm"))
    # free pixels 5..74 x 5..114 -> 70 x 110 px; 8 px per cell, only whole cells count
    assert (room.rows - 2, room.cols - 2) == (9, 14)  # crop: ceil(70/8), ceil(110/8)
    assert room.floor_cells == (70 // 8) * (110 // 8)
    assert room.reachable_cells() == room.floor_cells
    assert room.name == "map" and "0.05 m/pixel" in room.source


def test_one_occupied_pixel_blocks_its_cell(tmp_path):
    img = floor_plan()
    img[5 + 8 * 3 + 5, 5 + 8 * 4 + 2] = 0  # one black pixel in cell (3, 4)
    save(tmp_path, "map.png", img)
    room = load_map_file(write_yaml(tmp_path, "map.png"))
    assert room.grid[1 + 3, 1 + 4]
    assert room.floor_cells == (70 // 8) * (110 // 8) - 1


def test_negate_flips_the_meaning(tmp_path):
    save(tmp_path, "inv.png", 255 - floor_plan())
    room = load_map_file(write_yaml(tmp_path, "inv.png", negate=1))
    assert room.floor_cells == (70 // 8) * (110 // 8)


def test_bare_png_with_resolution_and_non_integer_cells(tmp_path):
    path = save(tmp_path, "scan.png", floor_plan())
    coarse = load_room(path, resolution=0.1)  # 4 px per cell
    assert coarse.floor_cells == (70 // 4) * (110 // 4)
    odd = load_map_file(path, resolution=0.03)  # 13.33 px per cell: partly covered pixels count
    assert 0 < odd.floor_cells <= (70 // 13) * (110 // 13)
    assert "0.1 m/pixel" in coarse.source


def test_bare_png_without_resolution_assumes_005_and_says_so(tmp_path):
    path = save(tmp_path, "scan.png", floor_plan())
    with pytest.warns(UserWarning, match="assuming 0.05 m/pixel"):
        room = load_room(path)
    assert "assumed 0.05 m/pixel" in room.source


def test_rgba_and_colour_images_load(tmp_path):
    grey = floor_plan(grey=255)
    rgba = np.dstack([grey, grey, grey, np.full_like(grey, 255)])
    room = load_map_file(save(tmp_path, "rgba.png", rgba, "RGBA"), resolution=0.05)
    assert room.floor_cells == (70 // 8) * (110 // 8)


def test_default_start_is_south_west_of_largest_component(tmp_path):
    img = floor_plan(120, 120)
    img[5:115, 60:62] = 0     # wall splitting it into a west part ...
    img[5:40, 5:60] = 0       # ... made smaller than the east part
    room = load_map_file(save(tmp_path, "two.png", img), resolution=0.05)
    sw = room.starts[0]
    assert sw.heading == 0
    reach = room.reachable_mask(0)
    assert room.floor_cells > room.reachable_cells()  # the west part is floor, but unreachable
    cells = np.argwhere(reach)
    assert sw.col == cells[:, 1].min() and sw.row == cells[cells[:, 1] == sw.col][:, 0].max()
    assert all(reach[p.row, p.col] for p in room.starts)


def test_room_cut_with_segmentation(tmp_path):
    img = floor_plan(80, 160)
    img[5:75, 80] = 0
    img[30:50, 80] = 254                 # a doorway joining two rooms
    save(tmp_path, "flat.png", img)
    seg = img.copy()
    seg[30:50, 80] = 0                   # the segmentation closes the doorway
    (tmp_path / "gt_segmentation").mkdir()
    save(tmp_path / "gt_segmentation", "flat_gt_segmentation.png", seg)
    whole = load_room(tmp_path / "flat.png", resolution=0.05)
    west = load_room(f"{tmp_path / 'flat.png'}#room=1", resolution=0.05)
    east = load_room(f"{tmp_path / 'flat.png'}#room=2", resolution=0.05)
    assert 50 < west.reachable_cells() < 0.6 * whole.reachable_cells()
    assert 50 < east.reachable_cells() < 0.6 * whole.reachable_cells()
    assert west.cols < whole.cols and east.cols < whole.cols  # each is cropped to its room
    with pytest.raises(RoomError, match=r"has 2 rooms, numbered 1\.\.2"):
        load_room(f"{tmp_path / 'flat.png'}#room=3", resolution=0.05)


# ---- refusals -------------------------------------------------------------------------

def test_yaml_whose_image_is_missing(tmp_path):
    path = write_yaml(tmp_path, "nowhere.pgm")
    with pytest.raises(RoomError, match=r"map\.yaml: key 'image'.*'nowhere\.pgm' not found"):
        load_room(path)


def test_yaml_missing_keys(tmp_path):
    path = write_yaml(tmp_path, "", text="image: map.pgm\nresolution: 0.05\n")
    with pytest.raises(RoomError, match=r"map\.yaml: missing keys 'origin', 'negate', 'occupied_thresh', 'free_thresh'"):
        load_room(path)


def test_yaml_bad_values_and_syntax(tmp_path):
    save(tmp_path, "map.pgm", floor_plan())
    with pytest.raises(RoomError, match="'resolution' must be positive"):
        load_room(write_yaml(tmp_path, "map.pgm", res=-1))
    with pytest.raises(RoomError, match="'negate' must be 0 or 1"):
        load_room(write_yaml(tmp_path, "map.pgm", negate=7))
    with pytest.raises(RoomError, match=r"map\.yaml: line \d+, column \d+: not valid YAML"):
        load_room(write_yaml(tmp_path, "", text="image: map.pgm\nresolution: [0.05\n"))


def test_photo_is_not_an_occupancy_map(tmp_path):
    rng = np.random.default_rng(0)
    photo = rng.integers(0, 256, size=(60, 80, 3), dtype=np.uint8)
    path = save(tmp_path, "photo.png", photo)
    with pytest.raises(RoomError, match=r"photo\.png: not an occupancy map.*pixel \(x=\d+, y=\d+\)"):
        load_room(path, resolution=0.05)


def test_not_an_image_at_all(tmp_path):
    path = tmp_path / "fake.png"
    path.write_text("hello")
    with pytest.raises(RoomError, match=r"fake\.png: cannot read it as an image"):
        load_room(path, resolution=0.05)


def test_no_reachable_floor(tmp_path):
    img = np.zeros((40, 40), np.uint8)
    with pytest.raises(RoomError, match="no free pixel"):
        load_room(save(tmp_path, "black.png", img), resolution=0.05)
    img[10:15, 10:30] = 255  # a 0.25 m wide strip: no whole 0.40 m cell
    with pytest.raises(RoomError, match=r"strip\.png.*no reachable floor"):
        load_room(save(tmp_path, "strip.png", img), resolution=0.05)


def test_room_cut_without_segmentation(tmp_path):
    save(tmp_path, "flat.png", floor_plan())
    with pytest.raises(RoomError, match="no room segmentation image"):
        load_room(f"{tmp_path / 'flat.png'}#room=1", resolution=0.05)


# ---- the real IPA floor plans ---------------------------------------------------------

needs_ipa = pytest.mark.skipif(shared_maps_dir() is None, reason="shared IPA maps folder absent")


@needs_ipa
def test_ipa_whole_floor_loads():
    room = load_room(shared_maps_dir() / "lab_ipa.png")
    assert room.reachable_cells() > 1000
    assert "IPA maps' resolution" in room.source
    rgba = load_room("ipa:office_a")  # an RGBA map
    assert rgba.reachable_cells() > 5000


@needs_ipa
def test_ipa_rooms_cut_out():
    rooms = ipa_rooms("Freiburg52_scan")
    assert len(rooms) == 10
    assert all(r.reachable_cells() > 20 for r in rooms)
    one = load_room("ipa:lab_ipa#room=2")
    assert one.name == "ipa:lab_ipa#room=2" and 50 < one.reachable_cells() < 1000
    with pytest.raises(RoomError, match="no such IPA map"):
        load_room("ipa:no_such_map")
