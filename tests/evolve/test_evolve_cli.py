"""`gpvac evolve` and `gpvac resume` through the real command line, on a tiny quickstart."""

import json
import os
import subprocess
import sys
from pathlib import Path

from gpvac.cli import main
from gpvac.primitives import parse_program

ROOT = Path(__file__).resolve().parents[2]
QUICKSTART = ROOT / "experiments" / "quickstart.toml"


def cli(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "gpvac", *args], cwd=str(ROOT), env=env,
                          capture_output=True, text=True, timeout=180)


def test_tiny_quickstart_through_the_cli(tmp_path):
    run = tmp_path / "qs"
    res = cli("evolve", str(QUICKSTART), "--out", str(run), "--set", "population.size=40",
              "--set", "run.generations=3", "--workers", "2", "--seed", "4",
              "--set", "rooms.held_out_robot_minutes=0")  # the robot column: test_evolve_worlds.py
    assert res.returncode == 0, res.stderr
    lines = res.stdout.splitlines()
    assert sum(line.startswith("gen ") for line in lines) == 4  # one plain line per generation off a terminal
    assert any(line.startswith("evolved best") for line in lines)
    assert any(line.startswith("north_south") for line in lines)
    assert any(line.startswith("random_walk") for line in lines)
    for name in ("config.toml", "logbook.csv", "best.json", "fitness.png", "checkpoint-000003.json"):
        assert (run / name).is_file(), name
    best = json.loads((run / "best.json").read_text())
    assert best["primitive_set"] == {"name": "vacuum", "version": 1, "id": "vacuum-1"}
    assert best["seed"] == 4 and 0 <= best["generation_found"] <= 3 and best["gpvac_version"]
    parse_program(best["program"], "vacuum")
    held_out = best["held_out"]["rooms"]
    assert set(held_out) == {"bedroom", "kitchen_island", "narrow_gap", "corridor_offices", "unreachable_closet"}
    assert len(best["training"]["rooms"]) == 5
    for room in held_out:
        assert (run / f"best_{room}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    saved = (run / "config.toml").read_text()
    assert "size = 40" in saved and "seed = 4" in saved and "workers = 2" in saved
    assert "Overrides:" in saved
    again = cli("resume", str(run), "--generations", "4", "--quiet")
    assert again.returncode == 0, again.stderr
    assert "best fitness" in again.stdout and len((run / "logbook.csv").read_text().splitlines()) == 6


def test_cli_refusals_exit_2_with_a_clear_message(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text("[population]\nsise = 3\n")
    assert main(["evolve", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "'sise'" in err and "did you mean 'size'" in err
    assert main(["evolve", str(QUICKSTART), "--set", "selection.method=roulette"]) == 2
    assert "double_tournament" in capsys.readouterr().err
    assert main(["resume", str(tmp_path)]) == 2
    assert "no checkpoint" in capsys.readouterr().err
    assert main(["evolve"]) == 2 and "needs a CONFIG" in capsys.readouterr().err
    # the README's path, typed outside the project folder: point to the built-in of that name
    missing = str(tmp_path / "experiments" / "quickstart.toml")
    assert main(["evolve", missing]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "gpvac evolve quickstart" in err and not (tmp_path / "checkpoints").exists()
    # a built-in config of another kind names the command that runs it; a study by name too
    assert main(["evolve", "study"]) == 2
    assert "'study' is a built-in study config" in capsys.readouterr().err
    assert main(["study", "quickstart"]) == 2
    assert "gpvac evolve quickstart" in capsys.readouterr().err
    assert main(["study", str(tmp_path / "experiments" / "study.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "gpvac study study" in err and not (tmp_path / "checkpoints").exists()
    assert main(["study", "no-such-study"]) == 2
    assert "study-reactive-scale" in capsys.readouterr().err  # the built-in studies are listed
    assert main(["evolve", "--list-keys"]) == 0
    listed = capsys.readouterr().out
    assert "[variation]" in listed and "max_height = 17" in listed and "[parallel]" in listed
