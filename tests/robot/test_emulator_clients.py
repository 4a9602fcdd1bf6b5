"""One TCP client after another: takeover after CLOSE, reconnects at once, silent and second clients."""

import socket
import time

import pytest

from gpvac.errors import RobotConnectionError
from gpvac.robot.driver import Pioneer
from gpvac.robot.emulator import VirtualPioneer
from gpvac.robot.p2os import NEED_DATA, ClientConnection, Sip, Sync2Reply, SyncEcho
from gpvac.sim.ascii_room import parse_ascii_room

ROOM = parse_ascii_room("""
##########
#........#
#........#
#>.......#
#........#
##########
""", name="box")

H = bytes.fromhex
SYNC0, SYNC1, SYNC2 = H("FA FB 03 00 00 00"), H("FA FB 03 01 00 01"), H("FA FB 03 02 00 02")
OPEN = H("FA FB 06 01 3B 01 00 02 3B")  # ARIA's OPEN 1
CLOSE = SYNC2


class RawClient:
    """A client from the manual: raw bytes out, the codec only to read the robot's packets."""

    def __init__(self, url):
        host, port = url.removeprefix("socket://").split(":")
        self.sock = socket.create_connection((host, int(port)), timeout=2)
        self.conn = ClientConnection()

    def next(self, kind, timeout=2.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            while (event := self.conn.next_event()) is not NEED_DATA:
                if isinstance(event, kind):
                    return event
            self.sock.settimeout(max(0.01, end - time.monotonic()))
            try:
                data = self.sock.recv(4096)
            except socket.timeout:
                continue
            if not data:
                raise AssertionError(f"the emulator closed the connection while we waited for {kind.__name__}")
            self.conn.receive_data(data)
        raise AssertionError(f"no {kind.__name__} within {timeout} s")

    def session(self):
        for step, cmd in enumerate((SYNC0, SYNC1)):
            self.sock.sendall(cmd)
            assert self.next(SyncEcho) == SyncEcho(step)
        self.sock.sendall(SYNC2)
        assert self.next(Sync2Reply).subclass == "psos1m"
        self.sock.sendall(OPEN)
        return self.next(Sip)

    def closed_by_peer(self, timeout):
        """Whether the emulator closes this socket within ``timeout`` s (reading what comes)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.sock.settimeout(max(0.01, end - time.monotonic()))
            try:
                if not self.sock.recv(4096):
                    return True
            except socket.timeout:
                pass
            except ConnectionResetError:
                return True
        return False

    def close(self):
        self.sock.close()


@pytest.fixture
def emulator():
    emu = VirtualPioneer(ROOM, seed=1, speed=20)
    url = emu.start_tcp(port=0)
    yield emu, url
    emu.shutdown()


def test_fifty_clients_one_after_another_none_refused(emulator):
    emu, url = emulator
    for k in range(50):
        c = RawClient(url)
        assert c.session().status in (0x32, 0x33), k
        if k % 2 == 0:
            c.sock.sendall(CLOSE)  # a polite client; the odd ones just vanish (a killed process)
        c.close()  # ... and the next one connects at once
    assert emu.sessions == 50
    assert emu.clients["refused"] == 0 and emu.clients["served"] == 50
    with Pioneer(url, reply_timeout=0.3) as robot:  # the driver still gets in afterwards
        assert robot.wait_sip().sip_count >= 1


def test_a_client_that_sent_close_but_kept_its_socket_open_is_replaced(emulator):
    emu, url = emulator
    old = RawClient(url)
    old.session()
    old.sock.sendall(CLOSE)  # ARIA's disconnect(): CLOSE, but the socket stays open
    time.sleep(0.05)
    new = RawClient(url)
    sip = new.session()
    assert sip.battery == 130
    assert old.closed_by_peer(2.0)  # the old socket was closed by the emulator
    assert emu.clients["replaced"] == 1 and emu.clients["refused"] == 0
    new.close()


def test_a_silent_client_is_dropped_after_a_few_seconds(emulator):
    emu, url = emulator
    silent = RawClient(url)  # connects, never sends a byte
    t0 = time.monotonic()
    assert silent.closed_by_peer(6.0)
    assert 2.0 < time.monotonic() - t0 < 6.0
    assert emu.clients["timed_out"] == 1
    with Pioneer(url, reply_timeout=0.3) as robot:
        assert robot.wait_sip().sip_count >= 1


def test_a_second_client_is_told_the_robot_is_busy_and_the_first_keeps_working(emulator):
    emu, url = emulator
    with Pioneer(url, reply_timeout=0.3) as first:
        first.drive(0.2, 0.0)
        with pytest.raises(RobotConnectionError, match="the robot is busy with another client") as info:
            Pioneer(url, reply_timeout=0.3)
        assert url in str(info.value)
        x0 = first.wait_sip().x
        for _ in range(20):
            s = first.wait_sip()
        assert s.x > x0 + 0.02 and first.is_open
    assert emu.clients["refused"] == 1 and emu.sessions == 1
    with Pioneer(url, reply_timeout=0.3) as later:  # once the first has gone, the robot is free
        assert later.wait_sip().sip_count >= 1


def test_a_client_stuck_in_the_handshake_holds_the_robot_only_until_the_timeout(emulator):
    emu, url = emulator
    stuck = RawClient(url)
    stuck.sock.sendall(SYNC0)
    assert stuck.next(SyncEcho) == SyncEcho(0)  # then nothing more
    with pytest.raises(RobotConnectionError, match="busy"):
        Pioneer(url, reply_timeout=0.3)
    assert stuck.closed_by_peer(6.0)
    with Pioneer(url, reply_timeout=0.3) as robot:
        assert robot.wait_sip().sip_count >= 1
    assert emu.clients["timed_out"] == 1
