"""The virtual Pioneer as a client written from the manual sees it: raw bytes over TCP and a pty."""

import os
import time

import pytest

from gpvac.robot.pioneer.emulator import VirtualPioneer
from gpvac.robot.pioneer.models import get_model
from gpvac.robot.pioneer.p2os import ConfigPacket, Sip, Sync2Reply, SyncEcho

from _raw_client import CLOSE, H, OPEN_ARIA, ROOM, SYNC0, SYNC1, SYNC2, RawClient

ENABLE_1 = H("FA FB 06 04 3B 01 00 05 3B")
VEL_200 = H("FA FB 06 0B 3B C8 00 D3 3B")


@pytest.fixture
def tcp_emulator(request):
    model = getattr(request, "param", "pioneer1")
    emu = VirtualPioneer(ROOM, model=model, seed=1, speed=20)
    url = emu.start_tcp(port=0)
    yield emu, url
    emu.shutdown()


def handshake(client):
    client.send(SYNC0)
    assert client.next(SyncEcho) == SyncEcho(0)
    client.send(SYNC1)
    assert client.next(SyncEcho) == SyncEcho(1)
    client.send(SYNC2)
    return client.next(Sync2Reply)


def test_a_manual_client_syncs_opens_and_gets_sips(tcp_emulator):
    emu, url = tcp_emulator
    c = RawClient(url)
    assert handshake(c) == Sync2Reply("Pioneer", "Pioneer", "psos1m")
    c.send(OPEN_ARIA)
    sip = c.next(Sip)
    assert sip.status == 0x32 and sip.battery == 130 and sip.sonar
    assert all(0 <= num < 7 for num, _ in sip.sonar)
    c.send(CLOSE)
    c.close()


def test_watchdog_stops_a_silent_client(tcp_emulator):
    emu, url = tcp_emulator
    model = get_model("pioneer1")
    c = RawClient(url)
    handshake(c)
    c.send(OPEN_ARIA)
    c.send(VEL_200)
    moving = [c.next(Sip) for _ in range(12)]
    assert model.wheel_speed(moving[-1].lvel) == pytest.approx(0.2, abs=0.02)
    assert moving[-1].moving
    # silence: after 2 s of robot time (20 SIPs) the watchdog stops the motors
    later = [c.next(Sip) for _ in range(40)]
    assert later[-1].lvel == 0 and later[-1].rvel == 0 and not later[-1].moving
    assert emu.firmware.watchdog_trips == 1
    # the robot resumes on the next client packet
    c.send(VEL_200)
    resumed = [c.next(Sip) for _ in range(12)]
    assert resumed[-1].moving
    c.close()


@pytest.mark.parametrize("tcp_emulator", ["p2dx"], indirect=True)
def test_p2dx_needs_enable_and_reports_motor_flags_and_config(tcp_emulator):
    emu, url = tcp_emulator
    c = RawClient(url)
    assert handshake(c).subclass == "p2dx"
    c.send(OPEN_ARIA)
    c.send(VEL_200)
    for _ in range(8):
        sip = c.next(Sip)
    assert not sip.motors_enabled_flag and not sip.moving  # motors disabled until ENABLE 1
    c.send(ENABLE_1 + VEL_200)
    for _ in range(10):
        sip = c.next(Sip)
    assert sip.motors_enabled_flag and sip.moving and sip.flags & 0b11110
    c.send(H("FA FB 06 12 3B 01 00 13 3B"))  # CONFIG 1
    config = c.next(ConfigPacket)
    assert config.subclass == "p2dx" and config.watchdog == 2000 and config.sip_cycle == 100
    c.close()


def test_pioneer1_ignores_commands_psos_lacks(tcp_emulator):
    emu, url = tcp_emulator
    c = RawClient(url)
    handshake(c)
    c.send(OPEN_ARIA + VEL_200)
    for _ in range(8):
        c.next(Sip)
    c.send(H("FA FB 03 1D 00 1D"))  # STOP: not in PSOS, so the robot keeps going
    for _ in range(8):
        sip = c.next(Sip)
    assert sip.moving and emu.firmware.ignored == 1
    c.close()


def test_a_client_that_disconnects_ends_its_session_and_the_next_one_is_served(tcp_emulator):
    emu, url = tcp_emulator
    c = RawClient(url)
    handshake(c)
    c.send(OPEN_ARIA + VEL_200)
    c.next(Sip)
    c.close()  # no CLOSE: the socket just goes away
    end = time.monotonic() + 3
    while emu.firmware.session and time.monotonic() < end:
        time.sleep(0.01)
    assert not emu.firmware.session
    c2 = RawClient(url)
    assert handshake(c2).name == "Pioneer"
    c2.close()


def test_garbage_from_a_client_is_dropped_and_the_handshake_still_works(tcp_emulator):
    emu, url = tcp_emulator
    c = RawClient(url)
    c.send(os.urandom(300).replace(b"\xfa", b"\x00") + b"\xfa\xfb\x09junk")
    time.sleep(0.05)
    c.send(os.urandom(8).replace(b"\xfa", b"\x00"))
    assert handshake(c).subclass == "psos1m"
    c.close()


def test_trace_is_written_at_the_end_of_a_session(tmp_path):
    trace = tmp_path / "run.json"
    picture = tmp_path / "picture.png"
    emu = VirtualPioneer(ROOM, seed=1, speed=20, trace=trace, trace_png=picture)
    url = emu.start_tcp(port=0)
    try:
        c = RawClient(url)
        handshake(c)
        c.send(OPEN_ARIA + VEL_200)
        for _ in range(10):
            c.next(Sip)
        c.send(CLOSE)
        end = time.monotonic() + 3
        while not trace.exists() and time.monotonic() < end:
            time.sleep(0.01)
        c.close()
    finally:
        emu.shutdown()
    import json

    data = json.loads(trace.read_text())
    assert data["true_path"] and data["odom_path"] and data["coverage"] > 0
    assert picture.stat().st_size > 0
    assert not trace.with_suffix(".png").exists()  # nothing written that was not named
