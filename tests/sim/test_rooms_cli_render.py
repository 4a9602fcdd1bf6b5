"""`gpvac rooms list/show` through the real CLI, and the PNG renderer."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from gpvac.cli import main
from gpvac.paths import PROJECT_ROOT
from gpvac.sim import render
from gpvac.sim.rooms import load_room


def test_rooms_list_shows_every_builtin(capsys):
    assert main(["rooms", "list"]) == 0
    out = capsys.readouterr().out
    assert "empty_rectangle" in out and "4.8 x 4.0" in out and "unreachable_closet" in out
    assert "an empty 4.8 x 4.0 m room" in out


def test_rooms_list_json(capsys):
    assert main(["rooms", "list", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    by_name = {r["room"]: r for r in rows}
    assert by_name["empty_rectangle"]["reachable_cells"] == 120
    assert len(rows) >= 10


def test_rooms_show_png(tmp_path, capsys):
    png = tmp_path / "gap.png"
    assert main(["rooms", "show", "narrow_gap", "--png", str(png), "--scale", "10"]) == 0
    out = capsys.readouterr().out
    assert "reachable from start 0: 126" in out and "starts       3" in out
    img = Image.open(png)
    room = load_room("narrow_gap")
    assert img.width >= room.cols * 10 and img.height > room.rows * 10  # the room, framed
    assert img.text["Title"].startswith("narrow_gap: 6.0 m wide x 4.0 m high inside the walls (17 x 12 cells")
    assert img.text["Scale"].startswith("25.000 px per m")
    assert "start poses" in img.text["Legend"]


def test_rooms_show_generated_and_unreachable(capsys):
    assert main(["rooms", "show", "unreachable_closet", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["unreachable_cells"] == 16
    assert main(["rooms", "show", "gen:home:7", "--no-picture"]) == 0
    assert "gen:home:7" in capsys.readouterr().out


def test_rooms_show_refuses_unknown_room(capsys):
    assert main(["rooms", "show", "livng_room"]) == 2
    err = capsys.readouterr().err
    assert "no room 'livng_room'" in err and "living_room" in err


def test_rooms_show_bad_start(capsys):
    assert main(["rooms", "show", "empty_rectangle", "--start", "9"]) == 2
    assert "has 3 start poses" in capsys.readouterr().err


def test_rooms_list_in_a_real_subprocess():
    env = dict(os.environ, PYTHONPATH=str(PROJECT_ROOT))
    proc = subprocess.run([sys.executable, "-m", "gpvac", "rooms", "list"], capture_output=True,
                          text=True, env=env, timeout=120, cwd=PROJECT_ROOT)
    assert proc.returncode == 0, proc.stderr
    assert "living_room" in proc.stdout


def test_rooms_help_teaches_the_specs(capsys):
    try:
        main(["rooms", "--help"])
    except SystemExit:
        pass
    out = capsys.readouterr().out
    for form in ("gen:home:7", "#room=3", "ipa:", ".yaml", "--resolution"):
        assert form in out


def test_render_colours_cleaned_route_and_unreachable(tmp_path):
    room = load_room("unreachable_closet")
    cleaned = np.zeros(room.grid.shape, bool)
    cleaned[10, 1:6] = True
    route = np.array([[11, 1], [10, 1], [10, 5]])
    path = render.render_room_png(room, tmp_path / "r.png", cleaned=cleaned, route=route, scale=12)
    framed = Image.open(path)
    legend = framed.text["Legend"]  # the file says what its colours mean
    for words in ("obstacle", "floor not reachable", "vacuumed cells", "route", "start poses"):
        assert words in legend, legend
    assert framed.text["Software"].startswith("gpvac") and "px per m" in framed.text["Scale"]
    assert framed.width >= room.cols * 12 and framed.height > room.rows * 12  # title, legend, scale bar
    img = np.asarray(render.room_image(room, cleaned=cleaned, route=route, scale=12).convert("RGB"))

    def pixel(r, c, dy=3, dx=3):  # near a cell's corner, away from the route line and grid lines
        return tuple(img[r * 12 + dy, c * 12 + dx])

    assert pixel(0, 0) == render.OBSTACLE
    assert pixel(2, 11) == render.UNREACHABLE  # inside the closet
    assert pixel(10, 3) == render.CLEANED
    assert pixel(5, 5) == render.FLOOR
    assert pixel(10, 3, 6, 6) == render.ROUTE   # the route runs through cell centres
    assert render.ascii_picture(room, cleaned).splitlines()[10][1:6] == "ooooo"
