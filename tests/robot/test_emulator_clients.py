"""One TCP client after another: takeover after CLOSE, reconnects at once, silent and second clients."""

import pytest

from gpvac.errors import RobotConnectionError
from gpvac.robot.pioneer.driver import Pioneer
from gpvac.robot.pioneer.emulator import VirtualPioneer
from gpvac.robot.pioneer.p2os import SyncEcho

from _raw_client import CLOSE, ROOM, SYNC0, RawClient
from _wait import wait_until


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
    wait_until(lambda: not emu.firmware.session, "the session closed by the CLOSE")
    new = RawClient(url)
    sip = new.session()
    assert sip.battery == 130
    assert old.closed_by_peer(2.0)  # the old socket was closed by the emulator
    assert emu.clients["replaced"] == 1 and emu.clients["refused"] == 0
    new.close()


def test_a_silent_client_is_dropped_after_a_few_seconds(emulator):
    emu, url = emulator
    silent = RawClient(url)  # connects, never sends a byte
    # kept while it may still sync (its handshake time counts from the emulator's accept, so
    # a loaded machine only makes this wait longer) ...
    assert not silent.closed_by_peer(emu.handshake_timeout / 3)
    # ... then dropped (polled; the long limit only keeps a broken emulator from hanging the test)
    assert silent.closed_by_peer(60.0)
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
