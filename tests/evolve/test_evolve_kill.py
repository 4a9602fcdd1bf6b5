"""A real run killed with SIGKILL (or stopped with Ctrl-C) and resumed ends exactly as if left alone."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gpvac.evolve import evolve, list_checkpoints, load_config

ROOT = Path(__file__).resolve().parents[2]
LONG = """
[run]
name = "long"
seed = 9
generations = 120

[population]
size = 40
init_max_height = 4

[variation]
max_height = 10

[checkpoint]
keep = 2

[rooms]
train = ["empty_rectangle", "bedroom"]
held_out = ["narrow_gap"]

[parallel]
workers = 1
"""


def gpvac(*args, **kw):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "gpvac", *args], cwd=str(ROOT), env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def newest_generation(run_dir: Path) -> int:
    found = list_checkpoints(run_dir) if run_dir.is_dir() else []
    return int(found[0].stem.split("-")[1]) if found else -1


def wait_for_generation(run_dir: Path, proc, at_least: int, timeout: float = 60.0) -> int:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        g = newest_generation(run_dir)
        if g >= at_least:
            return g
        if proc.poll() is not None:
            pytest.fail(f"run ended early: {proc.communicate()}")
        time.sleep(0.005)
    pytest.fail("no checkpoint appeared in time")


def timeless_rows(run_dir: Path):
    return [line.rsplit(",", 1)[0] for line in (run_dir / "logbook.csv").read_text().splitlines()]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    base = tmp_path_factory.mktemp("ref")
    cfg_path = base / "long.toml"
    cfg_path.write_text(LONG)
    evolve(load_config(cfg_path), base / "run", quiet=True)
    return cfg_path, base / "run"


def test_sigkill_twice_then_resume_equals_the_run_left_alone(reference, tmp_path):
    cfg_path, ref = reference
    run = tmp_path / "run"
    proc = gpvac("evolve", str(cfg_path), "--out", str(run), "--workers", "2", "--quiet")
    killed_at = [wait_for_generation(run, proc, 15)]
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    resumed = gpvac("resume", str(run), "--quiet")
    killed_at.append(wait_for_generation(run, resumed, killed_at[0] + 30))
    resumed.send_signal(signal.SIGKILL)
    resumed.wait()
    final = gpvac("resume", str(run), "--workers", "1", "--quiet")
    out, err = final.communicate(timeout=120)
    assert final.returncode == 0, err
    assert killed_at[-1] < 120, "the run finished before it could be killed"
    assert timeless_rows(run) == timeless_rows(ref)
    assert json.loads((run / "best.json").read_text()) == json.loads((ref / "best.json").read_text())


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_ctrl_c_writes_a_checkpoint_and_says_how_to_resume(reference, tmp_path, sig):
    cfg_path, ref = reference
    run = tmp_path / "run"
    proc = gpvac("evolve", str(cfg_path), "--out", str(run), "--quiet")
    wait_for_generation(run, proc, 10)
    proc.send_signal(sig)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert "interrupted after generation" in err and f"gpvac resume {run}" in err
    stopped = int(err.split("interrupted after generation ")[1].split(";")[0])
    assert newest_generation(run) == stopped
    done = gpvac("resume", str(run), "--quiet")
    out, err = done.communicate(timeout=120)
    assert done.returncode == 0, err
    assert timeless_rows(run) == timeless_rows(ref)
    assert json.loads((run / "best.json").read_text()) == json.loads((ref / "best.json").read_text())


STAGED = LONG.replace('name = "long"', 'name = "staged"').replace("generations = 120", "generations = 40") + """
[fitness]
world = "staged"
staged_k = 3
robot_minutes = 0.2
"""


def test_staged_run_sigkilled_then_resumed_equals_the_run_left_alone(tmp_path):
    """Both stages of a staged generation (grid, then robot) survive a real SIGKILL anywhere."""
    cfg_path = tmp_path / "staged.toml"
    cfg_path.write_text(STAGED)
    ref = tmp_path / "ref"
    evolve(load_config(cfg_path), ref, quiet=True)
    run = tmp_path / "run"
    proc = gpvac("evolve", str(cfg_path), "--out", str(run), "--workers", "2", "--quiet")
    killed_at = wait_for_generation(run, proc, 6, timeout=240)  # workers load the robot kernel first
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL
    final = gpvac("resume", str(run), "--workers", "1", "--quiet")
    out, err = final.communicate(timeout=180)
    assert final.returncode == 0, err
    assert killed_at < 40, "the run finished before it could be killed"
    assert timeless_rows(run) == timeless_rows(ref)
    assert all(row.endswith(",staged") for row in timeless_rows(run)[1:])
    assert json.loads((run / "best.json").read_text()) == json.loads((ref / "best.json").read_text())
