"""experiments/ppo_vacuum.py: PPO on gpvac/Vacuum-v0 where an RL library is installed, a clear exit where not."""

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "experiments" / "ppo_vacuum.py"
HAVE_SB3 = importlib.util.find_spec("stable_baselines3") is not None


def run(*args, timeout=120):
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, timeout=timeout)


def test_help_says_what_it_trains_and_how_to_install_what_it_needs():
    out = run("--help")
    assert out.returncode == 0, out.stderr
    assert "PPO" in out.stdout and "--steps" in out.stdout
    assert "pip install torch stable-baselines3" in out.stdout


def test_bad_numbers_are_refused_before_anything_is_imported():
    out = run("--steps", "0")
    assert out.returncode == 2
    assert "--steps" in out.stderr and "Traceback" not in out.stderr


@pytest.mark.skipif(HAVE_SB3, reason="stable-baselines3 is installed here")
def test_without_stable_baselines3_it_names_what_to_install_and_exits_2(tmp_path):
    out = run("--steps", "100", "--out", str(tmp_path / "ppo"))
    assert out.returncode == 2
    assert "pip install torch stable-baselines3" in out.stderr
    assert "Traceback" not in out.stderr
    assert not (tmp_path / "ppo").exists()


@pytest.mark.skipif(not HAVE_SB3, reason="needs stable-baselines3 and torch (not gpvac dependencies)")
def test_an_unknown_room_is_one_error_line_and_exit_2(tmp_path):
    out = run("--train", "no_such_room", "--out", str(tmp_path / "ppo"))
    assert out.returncode == 2 and "Traceback" not in out.stderr
    assert "no_such_room" in out.stderr.strip().splitlines()[-1]
    out = run("--rooms", "kitchen", "--out", str(tmp_path / "ppo"))
    assert out.returncode == 2 and "--rooms: kitchen not among" in out.stderr
    assert not (tmp_path / "ppo").exists()


@pytest.mark.skipif(not HAVE_SB3, reason="needs stable-baselines3 and torch (not gpvac dependencies)")
def test_a_short_training_run_writes_the_model_and_a_row_per_strategy(tmp_path):
    out = run("--steps", "256", "--envs", "2", "--rooms", "living_room", "--seeds", "1", "--minutes", "1",
              "--baselines", "north-south", "--out", str(tmp_path / "ppo"), timeout=300)
    assert out.returncode == 0, out.stderr
    assert "| PPO |" in out.stdout and "| north-south |" in out.stdout
    record = json.loads((tmp_path / "ppo" / "ppo_vacuum.json").read_text())
    assert record["steps"] == 256 and len(record["episodes"]) == 1
    assert (tmp_path / "ppo" / "ppo.zip").is_file()
