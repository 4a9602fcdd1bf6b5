"""Comparison configs: strict keys, clear refusals, paths resolved against the file."""

import pytest

from gpvac.cli import main
from gpvac.errors import ConfigError
from gpvac.science import load_compare_config


def _write(tmp_path, text):
    path = tmp_path / "cmp.toml"
    path.write_text(text)
    return path


def test_the_shipped_config_loads():
    cfg = load_compare_config("experiments/compare.toml")
    assert set(cfg.strategies) == {"north-south", "concentric-squares", "boustrophedon", "random-bounce"}
    assert sum(r.startswith("ipa:") for r in cfg.rooms) >= 2
    assert sum(r.startswith("gen:") for r in cfg.rooms) >= 1
    assert cfg.minutes == 20.0 and cfg.seeds == 3


@pytest.mark.parametrize("body, words", [
    ("[compare]\nminutse = 3\n", ["unknown key 'minutse'", "did you mean 'minutes'"]),
    ("[comparison]\nminutes = 3\n", ["unknown section", "did you mean 'compare'"]),
    ("minutes = 3\n", ["unknown section or key 'minutes'", "[compare]"]),
    ("[compare]\nminutes = 0\n", ["minutes = 0", "at least"]),
    ("[compare]\nseeds = \"3\"\n", ["seeds", "expected an integer"]),
    ("[compare]\nrooms = \"living_room\"\n", ["rooms", "expected a list"]),
    ("[compare]\nrooms = []\n", ["rooms is empty"]),
    ("[compare]\nmarks = [5, -1]\n", ["marks", "positive number"]),
    ("[compare]\nminutes = 3\nminutes = 4\n", ["not valid TOML"]),
    ("[compare]\nodometry_error = [1, 25]\n", ["odometry_error", "from 0 to 20", "25"]),
    ("[compare]\nodometry_error = [-1]\n", ["odometry_error", "from 0 to 20"]),
    ("[compare]\nodometry_error = []\n", ["odometry_error", "non-empty list"]),
    ("[compare]\nlighting = [\"standard\", \"dim\"]\n", ["lighting", "unknown item 'dim'", "half"]),
    ("[compare]\nlighting = []\n", ["lighting is empty"]),
    ("[compare]\nstarts = 0\n", ["starts = 0", "at least 1"]),
])
def test_bad_keys_and_values_are_refused_naming_file_and_key(tmp_path, body, words):
    path = _write(tmp_path, body)
    with pytest.raises(ConfigError) as err:
        load_compare_config(path)
    msg = str(err.value)
    assert str(path) in msg
    for w in words:
        assert w in msg


def test_unknown_strategy_and_room_are_refused_before_running(tmp_path, capsys):
    path = _write(tmp_path, '[compare]\nstrategies = ["north-south", "zigzag"]\nrooms = ["empty_rectangle"]\n')
    assert main(["compare", str(path), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "zigzag" in err and "north-south" in err
    path = _write(tmp_path, '[compare]\nrooms = ["no_such_room"]\n')
    assert main(["compare", str(path), "--no-progress"]) == 2
    assert "no_such_room" in capsys.readouterr().err
    path = _write(tmp_path, '[compare]\nrooms = ["living_room", "living_room"]\n')
    assert main(["compare", str(path), "--no-progress"]) == 2
    assert "listed twice" in capsys.readouterr().err


def test_paths_resolve_against_the_config_folder(tmp_path):
    (tmp_path / "rooms").mkdir()
    (tmp_path / "rooms" / "box.txt").write_text("#####\n#...#\n#...#\n#####\n")
    path = _write(tmp_path, '[compare]\nrooms = ["rooms/box.txt", "gen:room:2"]\n'
                            'strategies = ["random-bounce", "progs/p.txt"]\n')
    cfg = load_compare_config(path)
    assert cfg.rooms[0] == str((tmp_path / "rooms" / "box.txt").resolve()) and cfg.rooms[1] == "gen:room:2"
    assert cfg.strategies == ("random-bounce", str((tmp_path / "progs" / "p.txt").resolve()))


def test_command_line_options_override_the_file_and_are_checked(tmp_path, capsys):
    path = _write(tmp_path, '[compare]\nrooms = ["empty_rectangle"]\nstrategies = ["random-bounce"]\n')
    assert main(["compare", str(path), "--minutes", "-1"]) == 2
    assert "minutes = -1" in capsys.readouterr().err
    assert main(["compare", str(path), "--minutes", "0.2", "--seeds", "1", "--workers", "1",
                 "--no-progress"]) == 0
    assert "random-bounce" in capsys.readouterr().out
