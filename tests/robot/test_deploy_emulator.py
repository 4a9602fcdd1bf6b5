"""Deploying on the virtual Pioneer through a pty: the same strategy lands near SimRobot, an
evolved program from a real (tiny) evolution run vacuums, and `gpvac deploy` stops the robot
on Ctrl-C (a real subprocess and SIGINT)."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from gpvac.body import SONAR_BEAM
from gpvac.cli._simulate import simulate
from gpvac.robot.control import run_loop
from gpvac.robot.pioneer.emulator import VirtualPioneer
from gpvac.robot.interface import PioneerRobot, default_start_pose
from gpvac.robot.runlog import read_run_log
from gpvac.robot.strategies import build_strategy
from gpvac.sim.rooms import load_room

from _wait import wait_until

REPO = Path(__file__).resolve().parents[2]
ENV = {**os.environ, "PYTHONPATH": str(REPO) + os.pathsep + os.environ.get("PYTHONPATH", "")}


@pytest.fixture
def emulator():
    emus = []

    def start(room, speed, seed=0):
        emu = VirtualPioneer(load_room(room), "pioneer1", seed=seed, speed=speed)
        url = emu.start_pty()
        emus.append(emu)
        return emu, url

    yield start
    for emu in emus:
        emu.shutdown()


def gpvac(*args, **kw):
    return subprocess.run([sys.executable, "-m", "gpvac", *args], env=ENV, capture_output=True, text=True,
                          timeout=120, **kw)


@pytest.mark.parametrize("what", ["north-south", "random-bounce"])
def test_the_emulator_lands_within_a_few_percent_of_simrobot(emulator, what):
    room = load_room("empty_rectangle")
    minutes = 2.0
    # SimRobot first: it also loads the world's numba kernels, whose first load would otherwise
    # stall this process (client and emulator share it) while the emulator's clock runs on.
    sim = simulate(what, room, minutes=minutes, seed=0, sonar_cone=SONAR_BEAM)[0]["coverage"]
    # Speed 10 (100 SIPs a second of wall time): fast enough for a short test, slow enough that a
    # loaded 2-core CI machine keeps up; at speed 20 it missed a fifth of the SIPs under load.
    emu, url = emulator("empty_rectangle", speed=10, seed=0)
    pose = default_start_pose(room)
    plan = build_strategy(what, room=room, start_pose=pose, seed=0)
    with PioneerRobot(url, start_pose=pose) as robot:
        stats = run_loop(robot, plan.arbiter, duration=minutes * 60, localizer=plan.localizer)
    with emu.lock:
        over_emulator = emu.world.coverage
    assert stats.reason == "time" and stats.robot_time == pytest.approx(minutes * 60, abs=0.2)
    assert stats.cycles >= 0.8 * minutes * 600  # about one cycle per SIP (few missed)
    assert over_emulator > 0.3
    assert abs(over_emulator - sim) <= 0.05, (over_emulator, sim)


def test_an_evolved_program_from_a_small_run_deploys_and_vacuums(emulator, tmp_path):
    run = gpvac("evolve", str(REPO / "experiments/quickstart.toml"), "--out", str(tmp_path / "run"),
                "--force", "--quiet", "--workers", "1", "--set", "population.size=60",
                "--set", "run.generations=4", "--set", "rooms.held_out_robot_minutes=0")
    assert run.returncode == 0, run.stderr
    best = tmp_path / "run" / "best.json"
    assert json.loads(best.read_text())["primitive_set"]["name"] == "vacuum"
    emu, url = emulator("empty_rectangle", speed=10)
    log = tmp_path / "deploy.jsonl"
    out = gpvac("deploy", str(best), "--port", url, "--room", "empty_rectangle", "--minutes", "1",
                "--log", str(log), "--quiet", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    records = read_run_log(log)
    assert records[0]["kind"] == "header" and records[0]["strategy"] == "program best.json"
    summary = records[-1]
    assert summary["kind"] == "summary" and summary["reason"] == "time"
    cycles = [r for r in records if r["kind"] == "cycle"]
    assert len(cycles) >= 480 and len(cycles[0]["sonar"]) == 7
    with emu.lock:
        coverage = emu.world.coverage
        moving = emu.world.velocity
    assert coverage > 0.08  # it vacuumed: more than the 0.5% under the robot at the start
    assert abs(summary["estimated_coverage"] - coverage) < 0.08
    # the metrics of simulate --json, from the pose estimate (no truth on a robot)
    assert summary["path_length_m"] > 1.0 and summary["rotations"] >= 1 and 0 <= summary["overlap"] <= 1
    assert summary["pose_error_m"] is None and "minutes_to_90" in summary
    assert moving == pytest.approx((0.0, 0.0), abs=0.05)
    assert "stopped (time)" in out.stderr


def test_deploy_stops_the_robot_on_sigint(emulator, tmp_path):
    emu, url = emulator("empty_rectangle", speed=1)
    log = tmp_path / "run.jsonl"
    proc = subprocess.Popen([sys.executable, "-m", "gpvac", "deploy", "random-bounce", "--port", url,
                             "--minutes", "10", "--log", str(log), "--quiet"],
                            env=ENV, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    def world(read):
        with emu.lock:
            return read(emu)

    try:
        wait_until(lambda: world(lambda e: e.world.velocity[0] > 0.1), "the robot driving", timeout=60)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, err
    with emu.lock:  # the client sent VEL 0 / RVEL 0 and CLOSE on its way out
        assert emu.firmware.v == 0.0 and emu.firmware.w == 0.0 and not emu.firmware.session
    # the world takes the zero command at its next 100 ms tick: the client stopped it ...
    wait_until(lambda: world(lambda e: e.world.command == (0.0, 0.0)), "the world commanded to stop")
    assert world(lambda e: e.firmware.watchdog_trips) == 0  # ... not the firmware's 2 s watchdog
    wait_until(lambda: world(lambda e: abs(e.world.velocity[0]) <= 1e-6), "the robot standing still")
    records = read_run_log(log)
    assert records[-1]["kind"] == "summary" and records[-1]["reason"] == "interrupted"
    assert "stopped (interrupted)" in err
