"""experiments/situated_screen.py: the situated-kernel screen gives SimRobot's figures, tests
against its first program with the room as the unit, and its validation room sets stay out of
every study's sealed test rooms."""

import json
import tomllib

import pytest

from experiments import situated_screen as screen
from gpvac.paths import experiments_dir
from gpvac.primitives import get_primitive_set, parse_program
from gpvac.robot.simulation import simulate
from gpvac.sim.rooms import load_room

VACUUM5 = get_primitive_set("vacuum-5")


def test_the_screen_gives_simrobot_coverage_and_collisions(tmp_path, capsys):
    """Per room, the screen's figure is gpvac simulate's to the last bit (corrector on, the set's
    full guard)."""
    rooms = ["two_rooms_door", "gen:office:8800007"]
    out = tmp_path / "screen.json"
    assert screen.main(["--pset", "vacuum-5", "--rooms", ",".join(rooms), "--seeds", "1", "--minutes", "1.5",
                        "--json", str(out), "goto_uncleaned", "prog2(goto_uncleaned, turn_left)"]) == 0
    rows = json.loads(out.read_text())["rows"]
    first = next(r for r in rows if r["program"] == "goto_uncleaned")
    for name in rooms:
        robot = simulate(parse_program("goto_uncleaned", VACUUM5), load_room(name), minutes=1.5, seed=0)[1]
        assert first["per_room"][name] == pytest.approx(robot.world.coverage, abs=1e-12)
    second = next(r for r in rows if r["program"] != "goto_uncleaned")
    assert second["a12"] is not None and 0.0 <= second["p_holm"] <= 1.0
    assert second["wins"] + second["losses"] <= len(rooms)
    printed = capsys.readouterr().out
    assert "vs first" in printed and "2 rooms x 1 seeds" in printed


def test_programs_of_two_primitive_sets_are_refused(capsys):
    with pytest.raises(SystemExit) as err:
        screen.main(["--rooms", "empty_rectangle", "--seeds", "1", "--minutes", "0.5", "forward",
                     "experiments/programs/lane_sweep_vacuum4.txt"])
    assert err.value.code == 2
    assert "different primitive sets" in capsys.readouterr().err


@pytest.mark.parametrize("bad", [["--minutes", "ten"], ["--minutes", "0"], ["--seeds", "0"]])
def test_bad_options_are_refused_naming_the_option(bad, capsys):
    with pytest.raises(SystemExit) as err:
        screen.main(["--rooms", "empty_rectangle", *bad, "forward"])
    assert err.value.code == 2
    assert bad[0] in capsys.readouterr().err


@pytest.mark.parametrize("args, word", [(["--rooms", "nosuchroom", "forward"], "'nosuchroom'"),
                                        (["--rooms", "empty_rectangle", "forwrd"], "'forwrd'"),
                                        (["--pset", "vacuum-9", "--rooms", "empty_rectangle", "forward"],
                                         "vacuum-9")])
def test_an_unknown_room_primitive_or_set_is_one_line_naming_it(args, word, capsys):
    with pytest.raises(SystemExit) as err:
        screen.main(["--seeds", "1", *args])
    assert err.value.code == 2
    lines = capsys.readouterr().err.strip().splitlines()
    assert word in lines[-1] and "Traceback" not in "".join(lines)


def test_the_screens_validation_rooms_are_no_studys_test_rooms():
    """Rooms that screens decide on are validation rooms: no study config may test on them."""
    screened = set(screen.ROOMS["validation-doors"]) | set(screen.ROOMS["validation-60"])
    assert len(screened) == 72
    studies = sorted(experiments_dir().glob("study*.toml"))
    assert studies
    every_test_room = set()
    for path in studies:
        cfg = tomllib.loads(path.read_text())
        sealed = set(cfg.get("test", {}).get("rooms", [])) | set(cfg.get("rooms", {}).get("test", []))
        assert not screened & sealed, f"{path.name} tests on screened rooms {sorted(screened & sealed)}"
        every_test_room |= sealed
    assert len(every_test_room) >= 30  # the studies' test lists were read
