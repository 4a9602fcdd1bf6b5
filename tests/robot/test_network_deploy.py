"""An evolved network from a real (tiny) neuroevolution run deploys on the virtual Pioneer
through a pty, as a program's best.json does, and `gpvac compare` runs it beside a strategy."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from gpvac.robot.pioneer.emulator import VirtualPioneer
from gpvac.robot.runlog import read_run_log
from gpvac.sim.rooms import load_room

REPO = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}
TINY = """
[run]
name = "net"
seed = 2
generations = 3
[population]
size = 8
[selection]
tournament_size = 2
[genome]
kind = "network"
hidden = 4
[fitness]
primitive_set = "vacuum-3"
function = "auc"
world = "robot"
robot_minutes = 1.0
[rooms]
train = ["empty_rectangle", "bedroom"]
[parallel]
workers = 1
"""


def gpvac(*args, **kw):
    return subprocess.run([sys.executable, "-m", "gpvac", *args], env=ENV, capture_output=True, text=True,
                          timeout=180, **kw)


@pytest.fixture(scope="module")
def best(tmp_path_factory):
    base = tmp_path_factory.mktemp("net")
    (base / "net.toml").write_text(TINY)
    run = gpvac("evolve", str(base / "net.toml"), "--out", str(base / "run"), "--quiet")
    assert run.returncode == 0, run.stderr
    path = base / "run" / "best.json"
    record = json.loads(path.read_text())
    assert record["genome"]["kind"] == "network" and record["evaluations"] == 8 * 4
    return path


def test_an_evolved_network_deploys_and_vacuums(best, tmp_path):
    emu = VirtualPioneer(load_room("empty_rectangle"), "pioneer1", seed=0, speed=10)
    try:
        url = emu.start_pty()
        log = tmp_path / "deploy.jsonl"
        out = gpvac("deploy", str(best), "--port", url, "--room", "empty_rectangle", "--minutes", "1",
                    "--log", str(log), "--quiet", cwd=tmp_path)
        assert out.returncode == 0, out.stderr
        with emu.lock:
            coverage = emu.world.coverage
            moving = emu.world.velocity
    finally:
        emu.shutdown()
    records = read_run_log(log)
    assert records[0]["strategy"] == "network best.json"
    assert records[-1]["kind"] == "summary" and records[-1]["reason"] == "time"
    assert len([r for r in records if r["kind"] == "cycle"]) >= 480
    assert coverage > 0.02  # it drove and vacuumed (the start disc alone is under 1 %)
    assert moving == pytest.approx((0.0, 0.0), abs=0.05)  # stopped at the end


def test_compare_runs_a_network_beside_a_strategy(best, tmp_path):
    out = gpvac("compare", "random-bounce", str(best), "--rooms", "bedroom", "--minutes", "1", "--seeds", "1", "--workers", "1",
                cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "best" in out.stdout and "random-bounce" in out.stdout
