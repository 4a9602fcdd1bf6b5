"""The driver against the virtual Pioneer over a real pty and over TCP on loopback."""

import math

import pytest

from gpvac.robot.pioneer.driver import Pioneer
from gpvac.robot.pioneer.emulator import VirtualPioneer
from gpvac.sim.ascii_room import parse_ascii_room

from _wait import wait_until

# 10 x 6 cells of 0.40 m; inside x in [0.4, 3.6], y in [0.4, 2.0]; start (3, 1) facing east
ROOM = parse_ascii_room("""
##########
#........#
#........#
#>.......#
#........#
##########
""", name="box")
SPEED = 25


@pytest.fixture(params=["pty", "tcp"])
def emulator(request):
    emu = VirtualPioneer(ROOM, model="pioneer1", seed=3, speed=SPEED)
    url = emu.start_pty() if request.param == "pty" else emu.start_tcp(port=0)
    yield emu, url
    emu.shutdown()


def stopped(emu) -> bool:
    v, w = emu.world.velocity
    return abs(v) < 1e-6 and abs(w) < 1e-6


def test_handshake_names_the_robot_and_fills_the_state(emulator):
    emu, url = emulator
    with Pioneer(url, reply_timeout=0.3) as robot:
        assert (robot.name, robot.robot_class, robot.subclass) == ("Pioneer", "Pioneer", "psos1m")
        s = robot.wait_sip()
        assert s.battery == pytest.approx(13.0)
        assert s.motors_on and not s.moving
        assert (s.x, s.y, s.theta) == pytest.approx((0.0, 0.0, 0.0), abs=1e-3)
        assert not any(math.isnan(r) for r in s.sonar)  # every transducer read at least once
        assert s.sonar_age.max() < 1.0
        assert len(robot.sonar_poses) == 7
        assert s.digital_inputs == emu.world.lights()
    wait_until(lambda: not emu.conn.serving, "the emulator done serving")


def test_driving_one_metre_forward_lands_within_tolerance(emulator):
    emu, url = emulator
    with Pioneer(url, reply_timeout=0.3) as robot:
        x0 = robot.state.x
        true0 = emu.world.true_pose
        robot.drive(0.3, 0.0)
        for _ in range(400):
            if robot.wait_sip().x - x0 >= 0.75:
                break
        robot.set_velocity(0.08)
        for _ in range(400):
            if robot.wait_sip().x - x0 >= 1.0:
                break
        robot.stop()
        for _ in range(400):
            s = robot.wait_sip()
            if abs(s.v) < 1e-3 and not s.moving:
                break
        odo = s.x - x0
    with emu.lock:
        true1 = emu.world.true_pose
    moved = math.hypot(true1[0] - true0[0], true1[1] - true0[1])
    assert odo == pytest.approx(1.0, abs=0.03)
    assert moved == pytest.approx(1.0, abs=0.06)  # odometry error plus stopping distance
    assert abs(true1[1] - true0[1]) < 0.05


def test_a_90_degree_turn(emulator):
    emu, url = emulator
    with Pioneer(url, reply_timeout=0.3) as robot:
        th0 = robot.state.theta
        true0 = emu.world.true_pose[2]
        robot.turn_by(math.pi / 2)
        settled = 0
        for _ in range(600):
            s = robot.wait_sip()
            err = math.remainder(s.theta - (th0 + math.pi / 2), 2 * math.pi)
            settled = settled + 1 if abs(err) < math.radians(1.5) and abs(s.w) < 0.01 else 0
            if settled >= 5:
                break
        assert settled >= 5, "the heading servo never settled"
    with emu.lock:
        true1 = emu.world.true_pose[2]
    turned = math.degrees(math.remainder(true1 - true0, 2 * math.pi))
    assert turned == pytest.approx(90.0, abs=3.0)


@pytest.mark.parametrize("link", ["pty", "tcp"])
def test_sonar_sees_the_wall_at_the_right_distance(link):
    # one ray per transducer, so each range is the wall along its axis (with the model's
    # +-15 degree beam the front sonar's nearest surface is a side wall: tests/robot/test_sonar_beam.py)
    emu = VirtualPioneer(ROOM, model="pioneer1", seed=3, speed=SPEED, sonar_cone=0.0)
    try:
        url = emu.start_pty() if link == "pty" else emu.start_tcp(port=0)
        with Pioneer(url, reply_timeout=0.3) as robot:
            for _ in range(5):
                s = robot.wait_sip()
        with emu.lock:
            x, y, th = emu.world.true_pose
    finally:
        emu.shutdown()
    # sonar #3 looks straight ahead (east) from 0.13 m in front of the centre; east wall at x = 3.6
    expected_front = 3.6 - (x + 0.13)
    assert s.sonar[3] == pytest.approx(expected_front, rel=0.05)
    # sonar #0 looks left (north) from (0.10, 0.10): north wall at y = 2.0
    assert s.sonar[0] == pytest.approx(2.0 - (y + 0.10), rel=0.05)


def test_closing_stops_the_robot(emulator):
    emu, url = emulator
    robot = Pioneer(url, reply_timeout=0.3)
    robot.drive(0.3, 0.0)
    for _ in range(15):
        s = robot.wait_sip()
    assert s.v > 0.2
    robot.close()
    robot.close()  # idempotent
    wait_until(lambda: not emu.conn.serving, "the emulator done serving")
    wait_until(lambda: stopped(emu), "the robot stopped")
    assert emu.world.command == (0.0, 0.0)


def test_a_second_client_connects_after_the_first_closed(emulator):
    emu, url = emulator
    with Pioneer(url, reply_timeout=0.3) as robot:
        robot.wait_sip()
    with Pioneer(url, reply_timeout=0.3) as robot:
        assert robot.wait_sip().sip_count >= 1
    assert emu.sessions == 2


def test_an_exception_in_user_code_closes_and_stops(emulator):
    emu, url = emulator
    with pytest.raises(KeyboardInterrupt):
        with Pioneer(url, reply_timeout=0.3) as robot:
            robot.drive(0.3, 0.2)
            robot.wait_sip()
            raise KeyboardInterrupt  # what Ctrl-C raises in the main thread
    assert not robot.is_open
    wait_until(lambda: not emu.conn.serving, "the emulator done serving")
    wait_until(lambda: stopped(emu), "the robot stopped")
