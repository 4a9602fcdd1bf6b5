"""Robot models: factors, limits, sonar, firmware commands, odometry unwrapping."""

import math

import numpy as np
import pytest

from gpvac.robot.pioneer._robot_state import StateTracker, unwrap_delta
from gpvac.robot.pioneer.models import MODELS, get_model, model_for_subclass
from gpvac.robot.pioneer.p2os import Cmd, Sip


def test_three_models_by_name_default_pioneer1():
    assert set(MODELS) == {"pioneer1", "p2dx", "p3dx"}
    p1 = get_model("pioneer1")
    assert p1.firmware == "PSOS" and p1.sonar_count == 7 and p1.angle_units == 1024
    assert get_model("P3DX").sonar_count == 16
    with pytest.raises(ValueError, match="choose one of pioneer1, p2dx, p3dx; did you mean 'p2dx'"):
        get_model("p2dz")


def test_pioneer1_has_no_p2os_only_commands():
    p1 = get_model("pioneer1")
    for cmd in (Cmd.ENABLE, Cmd.STOP, Cmd.SONAR, Cmd.E_STOP, Cmd.CONFIG, Cmd.SETRA, Cmd.BUMPSTALL):
        assert not p1.has(cmd)
    for cmd in (Cmd.VEL, Cmd.RVEL, Cmd.HEAD, Cmd.DHEAD, Cmd.SETO, Cmd.DIGOUT, Cmd.SAY):
        assert p1.has(cmd)
    assert get_model("p2dx").has(Cmd.ENABLE) and not get_model("p2dx").has(Cmd.VEL2)
    assert get_model("p3dx").has(Cmd.VEL2)


def test_subclass_lookup():
    assert model_for_subclass("p3dx") is get_model("p3dx")
    assert model_for_subclass("pion1m") is get_model("pioneer1")
    assert model_for_subclass("amigo") is None


def test_conversions_round_trip():
    for m in MODELS.values():
        assert m.position_m(m.position_raw(1.234)) == pytest.approx(1.234, abs=m.dist_conv / 1000)
        assert m.heading(m.heading_raw(-2.0)) == pytest.approx(-2.0, abs=m.angle_conv)
        half = m.angle_units // 2
        assert m.heading_raw(-0.1) == -round(0.1 / m.angle_conv)  # signed, as PSOS/P2OS report it
        assert m.heading_raw(math.pi) == half and m.heading_raw(-math.pi + 1e-9) == half
        assert all(-half < m.heading_raw(k * 0.37) <= half for k in range(-20, 21))
        assert m.sonar_m(m.sonar_raw(2.0)) == pytest.approx(2.0, abs=m.range_conv / 1000)
        assert m.wheel_speed(m.wheel_speed_raw(0.3)) == pytest.approx(0.3, abs=m.vel_conv / 1000)


def test_body_matches_the_continuous_world_pioneer1():
    from gpvac.sim.continuous import PIONEER1_BODY

    # every field, so `gpvac simulate --model pioneer1` and SimRobot(room) simulate one robot
    assert get_model("pioneer1").body() == PIONEER1_BODY
    assert PIONEER1_BODY.sonar_max_range == pytest.approx(25000 * get_model("pioneer1").range_conv / 1000)
    assert len(get_model("p3dx").body().sonar_poses) == 16


def test_unwrap_reference_vectors():
    assert unwrap_delta(0x7FFE, 0x0003) == 5
    assert unwrap_delta(0x0003, 0x7FFE) == -5
    assert unwrap_delta(100, 300) == 200


def test_tracker_unwraps_a_long_drive_past_the_15_bit_wrap():
    p1 = get_model("pioneer1")
    tracker = StateTracker(p1)
    raw = 0
    for step in range(200):  # 200 x 400 units = 80000 units = 4.05 m, wraps twice
        tracker.update(Sip(xpos=raw & 0x7FFF, thpos=256), now=step * 0.1)
        raw += 400
    state = tracker.state
    assert state.x == pytest.approx(p1.position_m(199 * 400))
    assert math.degrees(state.theta) == pytest.approx(90.0)


def test_tracker_keeps_old_sonar_and_ages():
    tracker = StateTracker(get_model("pioneer1"))
    s1 = tracker.update(Sip(sonar=((0, 1000), (3, 2000))), now=10.0)
    assert np.isnan(s1.sonar[1]) and s1.sonar_age[1] == math.inf
    s2 = tracker.update(Sip(sonar=((1, 3000), (9, 5))), now=10.1)
    assert s2.sonar[0] == pytest.approx(0.1734) and s2.sonar_age[0] == pytest.approx(0.1)
    assert s2.sonar[1] == pytest.approx(3000 * 0.1734 / 1000) and s2.sonar_new == (1,)
    assert tracker.unknown_sonar == 1  # transducer 9 does not exist on a Pioneer 1
