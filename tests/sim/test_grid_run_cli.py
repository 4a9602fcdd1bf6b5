"""`gpvac run` as a user runs it, and the North/South baseline's coverage."""

import json

from gpvac.cli import main
from gpvac.paths import programs_dir
from gpvac.primitives import load_program_file
from gpvac.sim.evaluate import run_program
from gpvac.sim.rooms import load_room

NS = programs_dir() / "north_south.txt"


def test_north_south_vacuums_at_least_95_percent_of_the_empty_rectangle():
    result = run_program(load_program_file(NS), load_room("empty_rectangle"))
    assert result.coverage >= 0.95


def test_north_south_beats_random_walk_in_every_builtin_room():
    from gpvac.sim.rooms import builtin_room_names

    ns = load_program_file(NS)
    rw = load_program_file(programs_dir() / "random_walk.txt")
    for name in builtin_room_names():
        room = load_room(name)
        assert run_program(ns, room).coverage > run_program(rw, room).coverage, name


def test_run_json_for_scripts(capsys):
    assert main(["run", str(NS), "--room", "empty_rectangle", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"room", "reachable_cells", "cells_cleaned", "coverage", "actions", "bumps", "turns"}
    assert data["room"] == "empty_rectangle" and data["coverage"] >= 0.95
    assert data["cells_cleaned"] <= data["reachable_cells"]


def test_run_text_and_png_through_a_real_process(run_cli, tmp_path):
    png = tmp_path / "ns.png"
    proc = run_cli("run", NS, "--room", "living_room", "--png", png, check=True)
    assert "coverage" in proc.stdout and "bumps" in proc.stdout
    assert "o" in proc.stdout.split("\n\n")[1]  # the ASCII map shows vacuumed cells
    assert png.stat().st_size > 0 and png.read_bytes()[:4] == b"\x89PNG"


def test_run_refuses_bad_input_clearly(run_cli, tmp_path):
    bad = tmp_path / "bad.txt"
    bad.write_text("prog2(forward, fly)\n")
    proc = run_cli("run", bad, "--room", "empty_rectangle")
    assert proc.returncode == 2 and "unknown primitive 'fly'" in proc.stderr and "bad.txt" in proc.stderr
    proc = run_cli("run", NS, "--room", "no_such_room")
    assert proc.returncode == 2 and "no room 'no_such_room'" in proc.stderr
    proc = run_cli("run", NS, "--room", "empty_rectangle", "--start", "9")
    assert proc.returncode == 2 and "start 9 does not exist" in proc.stderr
    assert "Traceback" not in proc.stderr
