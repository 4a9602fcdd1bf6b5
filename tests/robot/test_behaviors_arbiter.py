"""The priority resolver (ARIA's worked cases), the fuzzy blend (Saphira's), the paper's
Turn90Degrees / Constant_Velocity example (built from TurnBy and a constant-speed behavior),
and the behavior lifecycle."""

import math

import numpy as np
import pytest

from gpvac.robot.behaviors import (Behavior, Desire, FuzzyArbiter, PriorityArbiter, TurnBy, Want,
                                   fuzzy_blend, resolve_priority)
from gpvac.robot.interface import RobotState
from gpvac.sim.continuous import PIONEER1_BODY


def state(t=0.0, pose=(1.0, 1.0, math.pi / 2)):
    poses = PIONEER1_BODY.sonar_poses
    return RobotState(time=t, pose=pose, v=0.0, w=0.0, sonar=np.full(len(poses), 4.3), sonar_poses=poses)


# ------------------------------------------------------------------ ARIA section 8.1
def test_r1_lower_group_gets_only_what_is_left_and_equal_priorities_average_by_strength():
    out = resolve_priority([
        (100, [Desire(speed=(0, 0.4))]),
        (50, [Desire(speed=(300, 1.0)), Desire(speed=(0, 0.5))]),
        (10, [Desire(speed=(500, 1.0))]),
    ])
    assert out.speed.value == pytest.approx(120.0)
    assert out.speed.strength == pytest.approx(1.0)


def test_r2_heading_blend_and_a_lower_priority_speed_limit_still_applies():
    out = resolve_priority([
        (50, [Desire(turn=(30, 0.3), max_speed=400)]),
        (20, [Desire(turn=(-60, 0.5), max_speed=250), Desire(turn=(0, 0.5))]),
    ])
    assert out.turn.value == pytest.approx(-12.0)
    assert out.turn.strength == pytest.approx(1.0)
    assert out.max_speed.value == pytest.approx(250.0)


def test_r2_second_check_a_saturated_group_locks_the_channel():
    out = resolve_priority([
        (50, [Desire(turn=(30, 0.5)), Desire(turn=(-10, 0.5))]),
        (20, [Desire(turn=(90, 1.0))]),
    ])
    assert out.turn.value == pytest.approx(10.0)
    assert out.turn.strength == pytest.approx(1.0)


def test_aria_overview_example():
    out = resolve_priority([
        (4, [Desire(speed=(-400, 0.25))]),
        (3, [Desire(speed=(-100, 1.0)), Desire(speed=(200, 0.5))]),
        (1, [Desire(speed=(500, 0.5))]),
    ])
    assert out.speed.value == pytest.approx(-100.0)
    assert out.speed.strength == pytest.approx(1.0)


def test_strengths_clamp_and_tiny_ones_count_as_nothing():
    assert Desire(speed=(1.0, 3.0)).speed.strength == 1.0
    assert Desire(speed=(1.0, 1e-7)).speed.strength == 0.0
    out = resolve_priority([(1, [Desire(speed=(5.0, 1e-7))])])
    assert out.speed is None and out.turn is None


def test_same_priority_limits_min_by_default_or_arias_earliest_added():
    groups = [(50, [Desire(max_speed=400), Desire(max_speed=250)])]
    assert resolve_priority(groups).max_speed.value == 250
    assert resolve_priority(groups, same_priority_limits="aria").max_speed.value == 400


def test_channels_not_commanded_stay_none_and_order_of_groups_does_not_matter():
    a = [(1, [Desire(speed=(0.2, 0.5))]), (9, [Desire(speed=(0.4, 0.7))])]
    b = list(reversed(a))
    assert resolve_priority(a) == resolve_priority(b)
    assert resolve_priority(a).turn is None


# ------------------------------------------------------------------ the paper's example
class ConstantVelocity(Behavior):
    """The paper's Constant_Velocity: one value on the speed channel, forever."""

    def __init__(self, speed=0.3, strength=1.0):
        self.speed, self.strength = speed, strength

    def update(self, s):
        return Desire(speed=(self.speed, self.strength))


def Turn90Degrees(hold_speed=False, strength=1.0):  # noqa: N802 -- the paper's name
    return TurnBy(math.pi / 2, hold_speed=hold_speed, strength=strength)


def run_cycles(arbiter, n=3):
    cmd = None
    for k in range(n):
        cmd = arbiter.step(state(t=0.1 * k))
    return cmd


def test_turn90_and_constant_velocity_on_different_channels_run_independently():
    arb = PriorityArbiter([(Turn90Degrees(), 100), (ConstantVelocity(0.3), 10)])
    cmd = run_cycles(arb)
    assert cmd.v == pytest.approx(0.3)
    assert cmd.w > 0.5  # turning left at speed


def test_turn90_commanding_speed_overrides_constant_velocity():
    arb = PriorityArbiter([(Turn90Degrees(hold_speed=True), 100), (ConstantVelocity(0.3), 10)])
    cmd = run_cycles(arb)
    assert cmd.v == 0.0
    assert cmd.w > 0.5


def test_at_equal_priority_they_blend():
    arb = PriorityArbiter([(Turn90Degrees(hold_speed=True), 10), (ConstantVelocity(0.3), 10)])
    cmd = run_cycles(arb)
    assert cmd.v == pytest.approx(0.15)  # (0 * 1 + 0.3 * 1) / 2
    arb = PriorityArbiter([(Turn90Degrees(hold_speed=True, strength=0.25), 10), (ConstantVelocity(0.3), 10)])
    assert run_cycles(arb).v == pytest.approx(0.3 * 1 / 1.25)


# ------------------------------------------------------------------ Saphira section 8.2
def test_f1_context_dependent_blending_product_and_min():
    controls = np.arange(-20, 21)
    terms = [(8, 4, 0.7), (-4, 4, 0.3)]
    value, mass = fuzzy_blend(terms, controls, "product")
    assert value == pytest.approx(4.4, abs=1e-9)
    value, mass = fuzzy_blend(terms, controls, "min")
    assert value == pytest.approx(20.8 / 5.6, abs=1e-9)
    assert mass == pytest.approx(5.6)


def test_f2_overlapping_sets_and_a_single_context():
    controls = np.arange(-20, 21)
    v, m = fuzzy_blend([(6, 6, 0.5), (0, 6, 0.5)], controls, "product")
    assert (v, m) == (pytest.approx(3.0), pytest.approx(5.25))
    v, m = fuzzy_blend([(6, 6, 0.5), (0, 6, 0.5)], controls, "min")
    assert (v, m) == (pytest.approx(3.0), pytest.approx(7.5))
    v, _ = fuzzy_blend([(6, 6, 1.0), (0, 6, 0.0)], controls, "product")
    assert v == pytest.approx(6.0)


def test_fuzzy_arbiter_blends_behaviors_by_context():
    class Fixed(Behavior):
        def __init__(self, w, ctx):
            self.w, self.ctx = w, ctx

        def update(self, s):
            return Desire(turn=Want(self.w, self.ctx, 0.4))

    arb = FuzzyArbiter([(Fixed(0.8, 0.7), 0), (Fixed(-0.4, 0.3), 0)])
    cmd = arb.step(state())
    assert cmd.w == pytest.approx((0.7 * 0.8 + 0.3 * -0.4) / 1.0, abs=0.01)
    assert cmd.v == 0.0


# ------------------------------------------------------------------ lifecycle
class Recorder(Behavior):
    def __init__(self, log, tag, cycles):
        self.log, self.tag, self.cycles = log, tag, cycles
        self.n = 0

    def initialize(self, s):
        self.log.append((self.tag, "init", s.time))

    def update(self, s):
        self.n += 1
        self.log.append((self.tag, "update", s.time))
        return Desire(speed=0.1)

    def is_finished(self):
        return self.n >= self.cycles

    def end(self, interrupted):
        self.log.append((self.tag, "end", interrupted))


def test_lifecycle_order_finish_and_interrupt():
    log = []
    arb = PriorityArbiter()
    arb.add(Recorder(log, "a", 2), 5)
    arb.add(Recorder(log, "b", 99), 1)
    for k in range(3):
        arb.step(state(t=0.1 * k))
    assert [e for e in log if e[0] == "a"] == [("a", "init", 0.0), ("a", "update", 0.0),
                                               ("a", "update", 0.1), ("a", "end", False)]
    assert len(arb) == 1
    arb.stop()
    assert log[-1] == ("b", "end", True) and len(arb) == 0


def test_arbiter_refuses_non_behaviors_and_duplicates():
    arb = PriorityArbiter()
    b = ConstantVelocity()
    arb.add(b, 1)
    with pytest.raises(ValueError):
        arb.add(b, 2)
    with pytest.raises(TypeError):
        arb.add(object(), 1)
