"""gpvac compare through the CLI: the table, CSV and JSON equal gpvac simulate's numbers."""

import csv
import json

import pytest

from gpvac.cli import main

ROOMS = "empty_rectangle,gen:room:2"


def _simulate_json(capsys, what, room, seed, minutes):
    assert main(["simulate", what, "--room", room, "--seed", str(seed), "--minutes", str(minutes), "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """2 strategies x 2 rooms x 1 seed x 1 minute, in-process (--workers 1)."""
    folder = tmp_path_factory.mktemp("compare")
    csv_path, md_path = folder / "runs.csv", folder / "table.md"
    import io
    from contextlib import redirect_stdout

    buf = io.StringIO()
    with redirect_stdout(buf):
        rc = main(["compare", "north-south", "random-bounce", "--rooms", ROOMS, "--seeds", "1",
                   "--minutes", "1", "--marks", "0.5", "--workers", "1", "--no-progress",
                   "--csv", str(csv_path), "--markdown", str(md_path)])
    assert rc == 0
    return buf.getvalue(), csv_path, md_path


def test_table_names_every_strategy_and_room(tiny):
    text, _, md_path = tiny
    for word in ("north-south", "random-bounce", "empty_rectangle", "gen:room:2", "coverage 1 min",
                 "@0.5min", "collisions", "overall"):
        assert word in text
    md = md_path.read_text()
    assert md.count("| north-south |") + md.count("| north-south | ") >= 1
    assert "|---|" in md.replace(":", "")


def test_csv_rows_equal_gpvac_simulate_json(tiny, capsys):
    _, csv_path, _ = tiny
    rows = list(csv.DictReader(csv_path.open()))
    assert len(rows) == 4
    assert {(r["strategy"], r["room"]) for r in rows} == {
        (s, r) for s in ("north-south", "random-bounce") for r in ROOMS.split(",")}
    for r in rows:
        ref = _simulate_json(capsys, r["strategy"], r["room"], int(r["seed"]), 1)
        assert float(r["coverage"]) == ref["coverage"]
        assert float(r["distance_m"]) == ref["distance_m"]
        assert int(r["collisions"]) == ref["collisions"]
        half = [c for t, c in ref["coverage_curve"] if t <= 0.5][-1]
        assert float(r["coverage_at_0.5min"]) == half


def test_json_from_two_workers_matches_the_csv(tiny, capsys):
    _, csv_path, _ = tiny
    assert main(["compare", "north-south", "random-bounce", "--rooms", ROOMS, "--seeds", "1",
                 "--minutes", "1", "--marks", "0.5", "--workers", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    by_key = {(r["strategy"], r["room"]): r for r in csv.DictReader(csv_path.open())}
    assert len(data["runs"]) == 4
    for run in data["runs"]:
        row = by_key[(run["strategy"], run["room"])]
        assert run["coverage"] == float(row["coverage"]) and run["collisions"] == int(row["collisions"])
    for cell in data["summary"]:
        assert cell["runs"] == 1 and cell["coverage_sd"] == 0.0
        assert cell["coverage_mean"] == float(by_key[(cell["strategy"], cell["room"])]["coverage"])
    assert {o["strategy"] for o in data["overall"]} == {"north-south", "random-bounce"}


def test_ipa_rooms_are_skipped_with_a_note_when_the_maps_are_absent(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("GPVAC_IPA_MAPS", str(tmp_path / "no-maps-here"))
    assert main(["compare", "random-bounce", "--rooms", "empty_rectangle,ipa:office_a#room=2",
                 "--seeds", "1", "--minutes", "0.2", "--workers", "1", "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "skipped ipa:office_a#room=2" in out and "empty_rectangle" in out


def test_grid_comparison_equals_gpvac_run(capsys):
    prog = "experiments/programs/north_south.txt"
    assert main(["compare", "--grid", prog, "--rooms", "living_room", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    runs = data["runs"]
    assert runs and all(r["strategy"] == "north_south.txt" for r in runs)
    for r in runs:
        assert main(["run", prog, "--room", "living_room", "--start", str(r["start"]), "--json"]) == 0
        ref = json.loads(capsys.readouterr().out)
        assert r["coverage"] == round(ref["coverage"], 4) and r["bumps"] == ref["bumps"]


def test_png_starts_and_the_paired_test(tmp_path, capsys):
    png = tmp_path / "cmp.png"
    args = ["compare", "north-south", "random-bounce", "--rooms", "empty_rectangle", "--seeds", "1",
            "--starts", "2", "--minutes", "0.3", "--workers", "1", "--no-progress"]
    assert main(args + ["--png", str(png), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {r["start"] for r in data["runs"]} == {0, 1} and data["settings"]["starts"] == 2
    assert all(k in data["runs"][0] for k in ("minutes_to_90", "overlap", "pose_error_mean_m", "rotations"))
    best = max(data["overall"], key=lambda o: o["coverage_mean"])
    other = [o for o in data["overall"] if o is not best][0]
    assert best["vs_best_p"] is None and 0 < other["vs_best_p"] <= 1
    assert other["pairs"] == 1  # the room is the unit: its two starts are averaged first
    assert png.read_bytes().startswith(b"\x89PNG")
    assert main(args + ["--png", str(png)]) == 0  # its own picture may be replaced
    capsys.readouterr()
    photo = tmp_path / "photo.png"
    photo.write_bytes(b"not a picture gpvac drew")
    assert main(args + ["--png", str(photo)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gpvac: error: --png") and "not a PNG picture gpvac drew" in err
    assert photo.read_bytes() == b"not a picture gpvac drew"


def test_starts_beyond_a_rooms_poses_are_refused(capsys):
    assert main(["compare", "north-south", "--rooms", "two_rooms_door", "--starts", "3", "--minutes", "0.1"]) == 2
    err = capsys.readouterr().err
    assert "starts = 3" in err and "two_rooms_door has only 2 start poses" in err


def test_sweeps_run_every_strategy_under_every_condition(tmp_path, capsys):
    cfg = tmp_path / "sweep.toml"
    cfg.write_text('[compare]\nstrategies = ["random-bounce"]\nrooms = ["empty_rectangle"]\nminutes = 0.2\n'
                   'seeds = 1\nodometry_error = [0, 3]\nlighting = ["standard", "half"]\nworkers = 1\n')
    assert main(["compare", str(cfg), "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["strategies"] == ["random-bounce [odometry x0, standard light]", "random-bounce [odometry x0, half light]",
                                  "random-bounce [odometry x3, standard light]", "random-bounce [odometry x3, half light]"]
    assert {(r["odometry_error"], r["lighting"]) for r in data["runs"]} == {
        (0.0, "standard"), (0.0, "half"), (3.0, "standard"), (3.0, "half")}
