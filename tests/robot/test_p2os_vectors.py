"""Every byte vector of shared/reference/pioneer-p2os.md section 9, both ways."""

import math

import pytest

from gpvac.errors import LocalProtocolError
from gpvac.robot.pioneer.models import get_model
from gpvac.robot.pioneer.p2os import (
    NEED_DATA, ClientConnection, Cmd, P2osCommand, ConfigPacket, Corrupt, Sip, Sync2Reply, SyncEcho, checksum,
    decode_command, encode_command, encode_config, encode_sip, encode_sync2_reply, frame, parse_config,
    vel2_arg, vel2_split,
)

H = bytes.fromhex

COMMAND_VECTORS = [
    (P2osCommand(Cmd.SYNC0), "FA FB 03 00 00 00"),
    (P2osCommand(Cmd.SYNC1), "FA FB 03 01 00 01"),
    (P2osCommand(Cmd.SYNC2), "FA FB 03 02 00 02"),
    (P2osCommand(Cmd.ENABLE, 1), "FA FB 06 04 3B 01 00 05 3B"),
    (P2osCommand(Cmd.ENABLE, 0), "FA FB 06 04 3B 00 00 04 3B"),
    (P2osCommand(Cmd.SONAR, 0), "FA FB 06 1C 3B 00 00 1C 3B"),
    (P2osCommand(Cmd.SONAR, 1), "FA FB 06 1C 3B 01 00 1D 3B"),
    (P2osCommand(Cmd.SETO), "FA FB 03 07 00 07"),
    (P2osCommand(Cmd.SETA, 1000), "FA FB 06 05 3B E8 03 ED 3E"),
    (P2osCommand(Cmd.SETA, -1000), "FA FB 06 05 1B E8 03 ED 1E"),
    (P2osCommand(Cmd.SETV, 400), "FA FB 06 06 3B 90 01 96 3C"),
    (P2osCommand(Cmd.SETRV, 100), "FA FB 06 0A 3B 64 00 6E 3B"),
    (P2osCommand(Cmd.VEL, 200), "FA FB 06 0B 3B C8 00 D3 3B"),
    (P2osCommand(Cmd.VEL, -200), "FA FB 06 0B 1B C8 00 D3 1B"),
    (P2osCommand(Cmd.RVEL, 30), "FA FB 06 15 3B 1E 00 33 3B"),
    (P2osCommand(Cmd.RVEL, -30), "FA FB 06 15 1B 1E 00 33 1B"),
    (P2osCommand(Cmd.HEAD, 90), "FA FB 06 0C 3B 5A 00 66 3B"),
    (P2osCommand(Cmd.DHEAD, -45), "FA FB 06 0D 1B 2D 00 3A 1B"),
    (P2osCommand(Cmd.MOVE, -500), "FA FB 06 08 1B F4 01 FC 1C"),
    (P2osCommand(Cmd.BUMPSTALL, 3), "FA FB 06 2C 3B 03 00 2F 3B"),
    (P2osCommand(Cmd.STOP), "FA FB 03 1D 00 1D"),
    (P2osCommand(Cmd.E_STOP), "FA FB 03 37 00 37"),
    (P2osCommand(Cmd.SAY, bytes([0x0A, 0x28])), "FA FB 07 0F 2B 02 0A 28 11 1D"),
    (P2osCommand(Cmd.VEL2, vel2_arg(-10, 10)), "FA FB 06 20 1B F6 09 16 24"),
]

SIP_A = H("FA FB 21 33 E8 03 F0 7F 00 04 C8 00 38 FF 7D 01 01 00 04 1F 00 00 02 00 F4 01 03 C4 09 00 05 80 FF 5A 22 3A")
SIP_B = H("FA FB 21 32 00 00 00 00 00 01 B1 FF 4F 00 82 00 00 00 01 00 00 00 02 00 D0 07 06 10 27 00 00 00 00 00 4B 82")
SYNC2_REPLY = H("FA FB 18 02 41 4D 52 49 53 69 6D 00 50 69 6F 6E 65 65 72 00 70 33 64 78 00 EB BD")


def decode_all(data: bytes, conn=None):
    conn = conn or ClientConnection()
    conn.receive_data(data)
    return list(conn.events())


@pytest.mark.parametrize("command,wire", COMMAND_VECTORS, ids=[str(c) for c, _ in COMMAND_VECTORS])
def test_command_encodes_to_reference_bytes(command, wire):
    assert encode_command(command) == H(wire)


@pytest.mark.parametrize("command,wire", COMMAND_VECTORS, ids=[str(c) for c, _ in COMMAND_VECTORS])
def test_robot_side_decodes_reference_bytes(command, wire):
    body = H(wire)[3:-2]
    got = decode_command(body)
    assert got.code == command.code
    assert got.arg == command.arg


def test_client_styles_the_robot_accepts():
    # ARIA sends OPEN 1; P2OS-ROS sends SETO as a type byte without a value.
    assert decode_command(H("FA FB 06 01 3B 01 00 02 3B")[3:-2]).code == Cmd.SYNC1
    assert frame(bytes([0x07, 0x3B])) == H("FA FB 04 07 3B 07 3B")
    seto = decode_command(bytes([0x07, 0x3B]))
    assert (seto.code, seto.arg) == (Cmd.SETO, None)


def test_vel2_positive_int_form_decodes_to_same_wheels():
    aria = decode_command(H("FA FB 06 20 1B F6 09 16 24")[3:-2])
    positive = decode_command(H("FA FB 06 20 3B 0A F6 2B 31")[3:-2])
    assert vel2_split(aria.arg) == vel2_split(positive.arg) == (-10, 10)


def test_big_endian_argument_literals_decode_as_their_wire_value():
    # a public client wrote its arguments big-endian: the checksums are valid, the values are not 1 / 100
    start = decode_command(H("fa fb 06 04 3b 00 01 04 3c")[3:-2])
    onward = decode_command(H("fa fb 06 0b 3b 00 64 0b 9f")[3:-2])
    assert (start.arg, onward.arg) == (256, 25600)
    assert len(decode_all(H("fa fb 06 04 3b 00 01 04 3c"))) == 1  # checksum is valid


def test_checksum_odd_length_xors_last_byte():
    assert checksum(bytes([0x0F, 0x2B, 0x02, 0x0A, 0x28])) == 0x111D
    assert checksum(bytes([0x00])) == 0


def test_wrong_checksum_is_dropped_and_counted():
    conn = ClientConnection()
    events = decode_all(H("FA FB 06 0B 3B C8 00 D3 3C"), conn)
    assert len(events) == 1 and isinstance(events[0], Corrupt)
    assert "checksum" in events[0].reason
    assert conn.corrupt_count == 1
    assert conn.next_event() is NEED_DATA


def test_sync2_reply_strings():
    (reply,) = decode_all(SYNC2_REPLY)
    assert reply == Sync2Reply("AMRISim", "Pioneer", "p3dx")
    assert encode_sync2_reply("AMRISim", "Pioneer", "p3dx") == SYNC2_REPLY


def test_sync_echoes():
    assert decode_all(H("FA FB 03 00 00 00 FA FB 03 01 00 01")) == [SyncEcho(0), SyncEcho(1)]


def test_sip_a_raw_fields_and_round_trip():
    (sip,) = decode_all(SIP_A)
    assert isinstance(sip, Sip) and sip.moving
    assert (sip.xpos, sip.ypos, sip.thpos, sip.lvel, sip.rvel, sip.battery) == (1000, 32752, 1024, 200, -200, 125)
    assert sip.stall_left and sip.stall_right and sip.front_bumpers == 0 and sip.rear_bumpers == 0
    assert (sip.control, sip.flags, sip.compass) == (1024, 0x1F, 0)
    assert sip.motors_enabled_flag
    assert sip.sonar == ((0, 500), (3, 2500))
    assert (sip.grip_state, sip.anport, sip.analog, sip.digin, sip.digout) == (0, 5, 128, 0xFF, 0x5A)
    assert encode_sip(sip) == SIP_A


def test_sip_a_in_p2dx_p3dx_pioneer1_units():
    (sip,) = decode_all(SIP_A)
    p2, p3, p1 = get_model("p2dx"), get_model("p3dx"), get_model("pioneer1")
    assert p2.position_m(sip.xpos) == pytest.approx(0.840)
    assert p2.position_m(sip.ypos) == pytest.approx(27.51168)
    assert math.degrees(p2.heading(sip.thpos)) == pytest.approx(90.0, abs=0.01)
    assert (p2.wheel_speed(sip.lvel), p2.wheel_speed(sip.rvel)) == pytest.approx((0.2, -0.2))
    assert sip.battery / 10 == pytest.approx(12.5)
    assert [p2.sonar_m(r) for _, r in sip.sonar] == pytest.approx([0.134, 0.670])
    assert p3.position_m(sip.xpos) == pytest.approx(0.485)
    assert [p3.sonar_m(r) for _, r in sip.sonar] == pytest.approx([0.5, 2.5])
    assert p1.position_m(sip.xpos) == pytest.approx(0.05066)
    assert math.cos(p1.heading(sip.thpos)) == pytest.approx(1.0)  # 360 deg = 0
    assert p1.wheel_speed(sip.lvel) == pytest.approx(0.50664)
    assert [p1.sonar_m(r) for _, r in sip.sonar] == pytest.approx([0.0867, 0.4335])


def test_sip_b_pioneer1_stopped():
    (sip,) = decode_all(SIP_B)
    p1 = get_model("pioneer1")
    assert not sip.moving and not sip.motors_enabled_flag
    assert math.degrees(p1.heading(sip.thpos)) == pytest.approx(90.0)
    assert p1.wheel_speed(sip.lvel) == pytest.approx(-0.20012, abs=1e-5)
    assert p1.wheel_speed(sip.rvel) == pytest.approx(0.20012, abs=1e-5)
    assert sip.battery / 10 == pytest.approx(13.0)
    assert dict(sip.sonar) == {0: 2000, 6: 10000}
    assert p1.sonar_m(2000) == pytest.approx(0.3468) and p1.sonar_m(10000) == pytest.approx(1.734)
    assert encode_sip(sip) == SIP_B


def test_config_packet_round_trip_and_partial():
    fields = {"robot_class": "Pioneer", "subclass": "p2dx", "serial": "123", "name": "Robbie",
              "sip_cycle": 100, "watchdog": 2000, "trans_vel_max": 400, "rot_vel_max": 100}
    (packet,) = decode_all(encode_config(fields))
    assert isinstance(packet, ConfigPacket)
    assert packet.watchdog == 2000 and packet.name == "Robbie" and packet.subclass == "p2dx"
    short = parse_config(bytes([0x20]) + b"Pioneer\x00p2dx\x00")
    assert short.fields == {"robot_class": "Pioneer", "subclass": "p2dx"}
    with pytest.raises(AttributeError, match="watchdog"):
        short.watchdog


@pytest.mark.parametrize("command,why", [
    (P2osCommand(Cmd.ENABLE, 2), "out of range"),
    (P2osCommand(Cmd.VEL, 40000), "out of range"),
    (P2osCommand(Cmd.VEL, -32768), "out of range"),
    (P2osCommand(Cmd.VEL), "needs"),
    (P2osCommand(Cmd.STOP, 1), "takes no argument"),
    (P2osCommand(Cmd.VEL, 1.5), "integer"),
    (P2osCommand(Cmd.SAY, bytes(41)), "at most 40"),
    (P2osCommand(99, 1), "unknown command"),
])
def test_encoder_refuses_illegal_commands(command, why):
    with pytest.raises(LocalProtocolError, match=why):
        encode_command(command)


def test_encoder_refuses_packet_over_200_bytes():
    with pytest.raises(LocalProtocolError, match="exceeds 200"):
        frame(bytes(199))
    assert len(frame(bytes(198))) == 203


def test_vel2_refuses_out_of_byte_range():
    with pytest.raises(LocalProtocolError, match="-128..127"):
        vel2_arg(128, 0)


def test_encoder_refuses_command_the_firmware_lacks():
    p1 = get_model("pioneer1")
    for cmd in (P2osCommand(Cmd.ENABLE, 1), P2osCommand(Cmd.STOP), P2osCommand(Cmd.SONAR, 1), P2osCommand(Cmd.E_STOP)):
        with pytest.raises(LocalProtocolError, match="not supported"):
            encode_command(cmd, p1.commands)
    assert encode_command(P2osCommand(Cmd.VEL, 0), p1.commands) == H("FA FB 06 0B 3B 00 00 0B 3B")
