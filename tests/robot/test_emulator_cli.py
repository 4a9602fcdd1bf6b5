"""``gpvac emulate`` and ``gpvac robot info`` as a user runs them: two real processes."""

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
ROOM_TEXT = """
; a small test room
########
#......#
#>.....#
#......#
########
"""


@pytest.fixture
def room_file(tmp_path):
    path = tmp_path / "small.txt"
    path.write_text(ROOM_TEXT)
    return path


def start_emulator(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT), PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "gpvac", "emulate", *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
    return proc, proc.stdout.readline().strip()


def stop(proc):
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise
    return err


@pytest.mark.parametrize("link", [["--pty"], ["--tcp", "0"]], ids=["pty", "tcp"])
def test_emulate_then_robot_info(run_cli, room_file, tmp_path, link):
    trace = tmp_path / "trace.json"
    picture = tmp_path / "picture.png"
    proc, url = start_emulator(room_file, *link, "--speed", "20", "--trace", trace, "--trace-png", picture)
    try:
        assert url.startswith("/dev/") if link == ["--pty"] else url.startswith("socket://127.0.0.1:")
        out = run_cli("robot", "info", "--port", url, "--json", timeout=30)
        assert out.returncode == 0, out.stderr
        info = json.loads(out.stdout)
        assert (info["name"], info["class"], info["subclass"]) == ("Pioneer", "Pioneer", "psos1m")
        assert info["battery_v"] == 13.0 and len(info["sonar_m"]) == 7
        assert all(r is not None for r in info["sonar_m"])
        text = run_cli("robot", "info", "--port", url, timeout=30)
        assert text.returncode == 0 and "battery   13.0 V" in text.stdout and "sonar     #0" in text.stdout
    finally:
        err = stop(proc)
    assert proc.returncode == 0, err
    summary = json.loads(err.strip().splitlines()[-2])
    assert summary["sessions"] == 2
    assert json.loads(trace.read_text())["room"] == "small"
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(p.name for p in tmp_path.iterdir() if p.suffix in (".json", ".png")) == ["picture.png", "trace.json"]


def test_robot_info_on_a_missing_port_fails_clearly(run_cli):
    out = run_cli("robot", "info", "--port", "/dev/gpvac-no-such-port", timeout=30)
    assert out.returncode == 2
    assert "cannot open /dev/gpvac-no-such-port at 9600 baud" in out.stderr


def test_emulate_refuses_a_busy_port(run_cli, room_file):
    proc, url = start_emulator(room_file, "--tcp", "0")
    try:
        port = url.rsplit(":", 1)[1]
        out = run_cli("emulate", room_file, "--tcp", port, timeout=30)
        assert out.returncode == 2 and f"cannot listen on 127.0.0.1:{port}" in out.stderr
    finally:
        stop(proc)


def test_robot_drive_from_the_keyboard(room_file):
    """Keys typed on a terminal reach the robot; q stops it and closes the session."""
    import time

    from gpvac.robot.pioneer.emulator import VirtualPioneer
    from gpvac.sim.rooms import load_room

    emu = VirtualPioneer(load_room(room_file), speed=10)
    url = emu.start_tcp(port=0)
    master, slave = os.openpty()
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "gpvac", "robot", "drive", "--port", url], stdin=slave,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env, cwd=ROOT)
    os.close(slave)
    try:
        end = time.monotonic() + 20
        while not emu.firmware.session and time.monotonic() < end:
            time.sleep(0.02)
        assert emu.firmware.session, "the teleop never connected"
        os.write(master, b"ww")
        end = time.monotonic() + 10
        while emu.world.velocity[0] < 0.05 and time.monotonic() < end:
            time.sleep(0.02)
        assert emu.world.velocity[0] > 0.05
        os.write(master, b"q")
        assert proc.wait(timeout=10) == 0, proc.stderr.read().decode()
        assert emu.received["VEL"] >= 3  # two key presses, then the stop on closing
        end = time.monotonic() + 5
        while emu.firmware.session and time.monotonic() < end:
            time.sleep(0.02)
        assert not emu.firmware.session
    finally:
        if proc.poll() is None:
            proc.kill()
        os.close(master)
        emu.shutdown()
