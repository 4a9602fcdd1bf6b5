"""The driver when things go wrong: killed clients, garbage, silence, the wrong model."""

import os
import socket
import subprocess
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

from gpvac.errors import RobotConnectionError, RobotTimeoutError
from gpvac.robot.pioneer.driver import Pioneer
from gpvac.robot.pioneer.emulator import VirtualPioneer
from gpvac.robot.pioneer.p2os import NEED_DATA, ClientCommand, ServerConnection, Sip
from gpvac.sim.ascii_room import parse_ascii_room

from _wait import wait_until

ROOT = Path(__file__).resolve().parents[2]
ROOM = parse_ascii_room("""
########
#......#
#>.....#
#......#
########
""", name="small")


class ScriptedPeer:
    """A fake robot on loopback TCP built from the real codec, with scripted misbehaviour.

    ``mode``: "garbage" sends random bytes forever; "no_sips" syncs but never sends a SIP;
    "go_silent" serves ``sips`` SIPs then stops sending (but keeps reading);
    "noisy" puts random bytes between SIPs.
    """

    def __init__(self, mode: str, sips: int = 10, seed: int = 0):
        self.mode, self.sips = mode, sips
        self.rng = np.random.default_rng(seed)
        self.received: list[ClientCommand] = []
        self.srv = socket.socket()
        self.srv.bind(("127.0.0.1", 0))
        self.srv.listen(1)
        self.url = f"socket://127.0.0.1:{self.srv.getsockname()[1]}"
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        self.srv.settimeout(5)
        try:
            client, _ = self.srv.accept()
        except OSError:
            return
        client.settimeout(0.005)
        conn = ServerConnection("Fake", "Pioneer", "psos1m")
        sent = 0
        try:
            while not self.stop.is_set():
                try:
                    data = client.recv(4096)
                    if not data:
                        return
                    conn.receive_data(data)
                except socket.timeout:
                    pass
                while (event := conn.next_event()) is not NEED_DATA:
                    if isinstance(event, ClientCommand):
                        self.received.append(event)
                out = conn.data_to_send()
                if self.mode == "garbage":
                    out = self.rng.integers(0, 256, 64, dtype=np.uint8).tobytes()
                elif conn.serving and self.mode != "no_sips" and (self.mode != "go_silent" or sent < self.sips):
                    out += conn.send_sip(Sip(xpos=sent, sonar=((sent % 7, 1000),)))
                    sent += 1
                    if self.mode == "noisy":
                        out += self.rng.integers(0, 256, 40, dtype=np.uint8).tobytes()
                if out:
                    client.sendall(out)
                time.sleep(0.01)
        except OSError:
            pass
        finally:
            client.close()

    def close(self):
        self.stop.set()
        self.srv.close()
        self.thread.join(5)


@pytest.fixture
def peer(request):
    p = ScriptedPeer(**request.param)
    yield p
    p.close()


@pytest.mark.parametrize("peer", [{"mode": "garbage"}], indirect=True)
def test_a_peer_that_sends_garbage_does_not_hang_the_driver(peer):
    with pytest.raises((RobotTimeoutError, RobotConnectionError)) as info:
        Pioneer(peer.url, reply_timeout=0.2)
    message = str(info.value)
    # it gave up by its own count of tries, not by a clock of the test's
    assert peer.url in message and "9600 baud" in message and "after 3 tries" in message


def test_no_reply_error_names_port_baud_step_and_tries():
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(1)  # accepts the connection, never answers
    url = f"socket://127.0.0.1:{srv.getsockname()[1]}"
    try:
        with pytest.raises(RobotTimeoutError, match=rf"no reply to SYNC0 from {url} at 9600 baud after 3 tries"):
            Pioneer(url, reply_timeout=0.1)
    finally:
        srv.close()


@pytest.mark.parametrize("peer", [{"mode": "no_sips"}], indirect=True)
def test_a_robot_that_syncs_but_never_serves(peer):
    with pytest.raises(RobotTimeoutError, match="no SIP from .* after OPEN"):
        Pioneer(peer.url, reply_timeout=0.2, lost_after=0.5)


@pytest.mark.parametrize("peer", [{"mode": "go_silent", "sips": 15}], indirect=True)
def test_sips_stopping_gives_connection_lost_and_the_driver_tries_to_stop(peer):
    robot = Pioneer(peer.url, reply_timeout=0.2)
    robot.drive(0.2, 0.0)
    # the peer serves 15 SIPs and falls silent: the wait after them ends in "connection lost"
    # (lost_after, 1 s, by the driver's clock), not in wait_sip's own 3 s timeout (a
    # RobotTimeoutError, which pytest.raises would not take)
    with pytest.raises(RobotConnectionError, match=r"connection lost: no SIP from socket://.* for 1.0 s"):
        for _ in range(100):
            robot.wait_sip(timeout=3.0)
    with pytest.raises(RobotConnectionError, match="connection lost"):
        robot.drive(0.1, 0.0)
    robot.close()  # still fine
    wait_until(lambda: peer.received and peer.received[-1].name == "SYNC2", "the CLOSE received")
    names = [c.name for c in peer.received]
    assert names[-3:] == ["VEL", "RVEL", "SYNC2"]  # VEL 0, RVEL 0, then CLOSE
    assert peer.received[-3].arg == 0


@pytest.mark.parametrize("peer", [{"mode": "noisy"}], indirect=True)
def test_noise_between_sips_is_dropped_and_counted(peer):
    with Pioneer(peer.url, reply_timeout=0.2) as robot:
        for _ in range(20):
            s = robot.wait_sip()
        assert s.sip_count >= 20
        assert robot.stats["skipped_bytes"] > 0


def test_pioneer1_is_never_sent_commands_psos_lacks():
    emu = VirtualPioneer(ROOM, model="pioneer1", speed=20)
    url = emu.start_tcp(port=0)
    try:
        with Pioneer(url, reply_timeout=0.3) as robot:
            robot.drive(0.2, 0.1)
            robot.wait_sip()
            robot.stop()
            robot.set_heading(1.0)
            robot.turn_by(-0.5)
        wait_until(lambda: not emu.firmware.session, "the session closed (every command before it taken)")
        for name in ("ENABLE", "STOP", "SONAR", "E_STOP", "CONFIG", "SETRA", "VEL2"):
            assert emu.received[name] == 0, name
        assert emu.received["VEL"] >= 2 and emu.received["HEAD"] == 1 and emu.received["DHEAD"] == 1
        assert emu.firmware.ignored == 0
    finally:
        emu.shutdown()


def test_p2dx_gets_enable_sonar_and_stop():
    emu = VirtualPioneer(ROOM, model="p2dx", speed=20)
    url = emu.start_tcp(port=0)
    try:
        with Pioneer(url, model="p2dx", reply_timeout=0.3) as robot:
            assert robot.state.motors_on
            assert len(robot.state.sonar) == 16
            robot.drive(0.3, 0.0)
            for _ in range(10):
                s = robot.wait_sip()
            assert s.v > 0.1
            assert robot.config is not None and robot.config.subclass == "p2dx"
        wait_until(lambda: not emu.firmware.session, "the session closed (every command before it taken)")
        assert emu.received["ENABLE"] == 1 and emu.received["SONAR"] == 1 and emu.received["STOP"] == 1
    finally:
        emu.shutdown()


def test_the_wrong_model_is_reported():
    emu = VirtualPioneer(ROOM, model="p3dx", speed=20)
    url = emu.start_tcp(port=0)
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with Pioneer(url, model="pioneer1", reply_timeout=0.3):
                pass
        assert any("pass model='p3dx'" in str(w.message) for w in caught)
    finally:
        emu.shutdown()


CLIENT = """
import sys, time
from gpvac.robot.pioneer.driver import Pioneer
robot = Pioneer(sys.argv[1], reply_timeout=0.3)
robot.drive(0.2, 0.3)
robot.wait_sip()
print("driving", flush=True)
time.sleep(60)
"""


@pytest.mark.parametrize("link", ["pty", "tcp"])
def test_a_killed_client_leaves_the_emulator_ready_for_the_next(link):
    emu = VirtualPioneer(ROOM, speed=20)
    url = emu.start_pty() if link == "pty" else emu.start_tcp(port=0)
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-c", CLIENT, url], stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert proc.stdout.readline().strip() == "driving"
        assert emu.firmware.session
        proc.kill()  # no CLOSE, no stop: the process just dies
        proc.wait(10)
        # over a pty the line stays up: SIPs keep flowing until the next client CLOSEs and syncs
        with Pioneer(url, reply_timeout=0.3) as robot:
            s = robot.wait_sip()
            assert s.sip_count >= 1
            robot.drive(0.1, 0.0)
            robot.wait_sip()
        assert emu.sessions == 2
        assert emu.firmware.watchdog_trips <= 1
    finally:
        if proc.poll() is None:
            proc.kill()
        emu.shutdown()
