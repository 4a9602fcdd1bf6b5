"""The virtual Pioneer's heading: its encoding across the wrap, and its HEAD / DHEAD servo."""

import math

import pytest

from gpvac.robot.pioneer._firmware import VirtualFirmware
from gpvac.robot.pioneer._robot_state import StateTracker
from gpvac.robot.pioneer.models import MODELS, get_model
from gpvac.robot.pioneer.p2os import ClientCommand, Cmd, Sip, encode_sip, parse_sip
from gpvac.sim.continuous import ContinuousWorld
from gpvac.sim.rooms import load_room

#: ARIA's parameter files (shared/tools/aria/params, AriaCoda b0d02e0): AngleConvFactor.
ARIA_ANGLE_CONV = {"p3dx": 0.00153, "p2dx": 0.00153, "pioneer1": 0.00614}


def firmware(model, seed=3):
    m = get_model(model)
    fw = VirtualFirmware(ContinuousWorld(load_room("empty_rectangle"), m.body(), seed=seed, start=1), m)
    fw.open_session()
    fw.handle(ClientCommand(Cmd.ENABLE, 1))  # ignored (and counted) on a Pioneer 1
    return fw


def wire(fw) -> Sip:
    """The SIP as a client reads it off the line."""
    return parse_sip(encode_sip(fw.sip())[3:-2])


class AriaHeading:
    """ARIA's reading of THPOS, restated (ArRobot::processMotorPacket): the field is read as a
    signed 16-bit value; the raw difference to the previous SIP, times the parameter file's
    AngleConvFactor, is added to the heading, which is kept in (-180, 180] degrees."""

    def __init__(self, factor, first_raw):
        self.factor, self.last, self.deg = factor, first_raw, 0.0

    def update(self, raw):
        self.deg += math.degrees(self.factor * (raw - self.last))
        self.deg = (self.deg + 180.0) % 360.0 - 180.0
        self.last = raw
        return self.deg


def ang(a):
    return (a + 180.0) % 360.0 - 180.0


@pytest.mark.parametrize("model", sorted(MODELS))
def test_aria_and_the_driver_agree_with_the_odometry_over_ten_turns_across_the_wrap(model):
    fw = firmware(model)
    m = fw.model
    aria = AriaHeading(ARIA_ANGLE_CONV[model], wire(fw).thpos)
    tracker = StateTracker(m)
    th_first = fw.odometry()[2]
    fw.handle(ClientCommand(Cmd.RVEL, 90))
    turned, last, worst_aria, worst_driver, raws = 0.0, th_first, 0.0, 0.0, set()
    while turned < 10 * 2 * math.pi + 1.0:
        fw.packet_received()
        fw.tick(0.1)
        sip = wire(fw)
        raws.add(sip.thpos)
        odo = fw.odometry()[2]
        turned += (odo - last) % (2 * math.pi)
        last = odo
        want = math.degrees(odo - th_first)
        worst_aria = max(worst_aria, abs(ang(aria.update(sip.thpos) - want)))
        worst_driver = max(worst_driver, abs(ang(math.degrees(tracker.update(sip, 0.0).theta - odo))))
    half = m.angle_units // 2
    assert min(raws) <= -half + 20 and max(raws) >= half - 20  # signed: it did cross the wrap
    assert worst_aria < 0.5, worst_aria
    assert worst_driver <= math.degrees(m.angle_conv), worst_driver


@pytest.mark.parametrize("model", sorted(MODELS))
def test_the_driver_reads_an_unsigned_heading_just_as_well(model):
    """Older firmware (and gpvac before) sent 0 .. units-1; the driver reads both forms the same."""
    m = get_model(model)
    tracker = StateTracker(m)
    for k in range(0, 10 * m.angle_units, 37):
        theta = k * m.angle_conv
        signed = m.heading_raw(theta)
        a = tracker.update(Sip(thpos=signed), 0.0).theta
        b = tracker.update(Sip(thpos=signed % m.angle_units), 0.0).theta
        assert a == pytest.approx(b, abs=1e-12)
        assert math.cos(a - theta) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize("model", sorted(MODELS))
@pytest.mark.parametrize("turn", [90, -90, 179, -135, 3])
def test_a_turn_stops_on_target_without_overshoot(model, turn):
    fw = firmware(model)
    start = fw.odometry()[2]
    fw.handle(ClientCommand(Cmd.DHEAD, turn))
    peak, t = 0.0, 0.0
    while t < 8.0:
        fw.packet_received()
        fw.tick(0.1)
        t += 0.1
        done = math.degrees(math.atan2(math.sin(fw.odometry()[2] - start), math.cos(fw.odometry()[2] - start)))
        peak = max(peak, done * math.copysign(1, turn))
    top = math.degrees(fw.model.max_rot_speed)
    assert peak - abs(turn) <= 2.0  # overshoot
    assert done == pytest.approx(turn, abs=1.0)
    assert abs(math.degrees(fw.world.velocity[1])) < 1.0  # and it has stopped there
    assert top >= 100  # the model's own limits applied (100 deg/s on a Pioneer 1, 500 on P2/P3)


def test_the_turn_respects_the_rotational_limits():
    fw = firmware("pioneer1")
    fw.handle(ClientCommand(Cmd.SETRV, 40))
    fw.handle(ClientCommand(Cmd.HEAD, 170))
    fastest = 0.0
    for _ in range(80):
        fw.packet_received()
        fw.tick(0.1)
        fastest = max(fastest, abs(fw.world.velocity[1]))
    assert math.degrees(fastest) <= 40.0 + 1e-6
    assert math.degrees(fw.odometry()[2]) == pytest.approx(170, abs=1.0)


def test_pioneer1_reports_the_ptu_pulse_width_where_p2os_reports_flags():
    fw = firmware("pioneer1")
    assert wire(fw).flags == 0  # no servo pulse set: ARIA's areMotorsEnabled() is false, as on a real PSOS robot
    fw.handle(ClientCommand(Cmd.PTUPOS, 0x0115))  # port 1, pulse width 21
    assert wire(fw).flags == 21
    p2 = firmware("p2dx")
    assert wire(p2).flags & 1 and wire(p2).flags & 0b11110  # motors enabled, sonar on


def test_move_drives_its_distance_and_stops_there():
    fw = firmware("p2dx")  # P2OS has MOVE; the same servo as HEAD, on the translational limits
    for dist in (400, -300):
        x0, peak = fw.odometry()[0], 0.0
        fw.handle(ClientCommand(Cmd.MOVE, dist))
        for _ in range(50):
            fw.packet_received()
            fw.tick(0.1)
            peak = max(peak, abs(fw.odometry()[0] - x0))
        moved = fw.odometry()[0] - x0
        assert moved == pytest.approx(dist / 1000, abs=0.005) and peak <= abs(dist) / 1000 + 0.005
        assert fw.move_left is None and abs(fw.world.velocity[0]) < 1e-6
