"""SIPs (raw robot units) -> SipState (SI units, odometry unwrapped as ARIA does).

Rules:
- x and y come in 15 bits and wrap. Each new raw value is compared with the last one:
  delta = new - old; delta > 0x1000 means it wrapped down (delta -= 0x8000), delta < -0x1000
  means it wrapped up (delta += 0x8000). The first SIP sets the starting point.
- theta is the SIP heading times the model's angle factor, normalised to (-pi, pi].
- Each SIP carries only the sonar readings that are new; the other transducers keep their
  last range, and ``sonar_age`` says how old each is (inf = never read, with range NaN).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gpvac.robot.pioneer.models import RobotModel
from gpvac.robot.pioneer.p2os import SIP_MOVING, Sip

WRAP = 0x8000
WRAP_MASK = 0x7FFF
WRAP_LIMIT = 0x1000


def unwrap_delta(old: int, new: int) -> int:
    """The change from raw 15-bit position ``old`` to ``new``, taking the wrap into account."""
    delta = (new & WRAP_MASK) - (old & WRAP_MASK)
    if delta > WRAP_LIMIT:
        delta -= WRAP
    elif delta < -WRAP_LIMIT:
        delta += WRAP
    return delta


@dataclass(frozen=True)
class SipState:
    """The robot as the latest SIP describes it, in SI units.

    Pose ``x, y`` (m, unwrapped odometry) and ``theta`` (rad in (-pi, pi]) are in the robot's
    own odometry frame. ``left_vel, right_vel, v`` m/s; ``w`` rad/s (+ = CCW); ``battery`` V;
    ``sonar`` m per transducer (NaN = never read) and ``sonar_age`` s; ``digital_inputs`` is
    the SIP's digital-input byte (the paper's light sensors); ``time`` the monotonic clock
    when the SIP arrived; ``sip_count`` how many SIPs this session has received.
    """

    x: float
    y: float
    theta: float
    left_vel: float
    right_vel: float
    v: float
    w: float
    battery: float
    stall_left: bool
    stall_right: bool
    front_bumpers: int
    rear_bumpers: int
    sonar: np.ndarray
    sonar_age: np.ndarray
    sonar_new: tuple[int, ...]
    digital_inputs: int
    digital_outputs: int
    analog: int
    motors_on: bool
    moving: bool
    heading_setpoint: float
    time: float
    sip_count: int
    raw: Sip

    @property
    def pose(self) -> tuple[float, float, float]:
        return (self.x, self.y, self.theta)

    @property
    def stalled(self) -> bool:
        return self.stall_left or self.stall_right


class StateTracker:
    """Keeps the unwrapped odometry and the per-sonar ranges across SIPs."""

    def __init__(self, model: RobotModel):
        self.model = model
        self._raw_xy: tuple[int, int] | None = None
        self._xy = [0, 0]  # unwrapped raw units
        n = model.sonar_count
        self._sonar = np.full(n, np.nan)
        self._sonar_time = np.full(n, -np.inf)
        self.count = 0
        self.unknown_sonar = 0  # readings for transducers the model does not have
        self.state: SipState | None = None

    def update(self, sip: Sip, now: float) -> SipState:
        m = self.model
        if self._raw_xy is None:
            self._xy = [sip.xpos, sip.ypos]
        else:
            self._xy[0] += unwrap_delta(self._raw_xy[0], sip.xpos)
            self._xy[1] += unwrap_delta(self._raw_xy[1], sip.ypos)
        self._raw_xy = (sip.xpos, sip.ypos)
        new = []
        for num, rng in sip.sonar:
            if num < len(self._sonar):
                self._sonar[num] = m.sonar_m(rng)
                self._sonar_time[num] = now
                new.append(num)
            else:
                self.unknown_sonar += 1
        self.count += 1
        left, right = m.wheel_speed(sip.lvel), m.wheel_speed(sip.rvel)
        sonar = self._sonar.copy()
        sonar.setflags(write=False)
        age = now - self._sonar_time
        age.setflags(write=False)
        motors_on = sip.motors_enabled_flag if m.has_motor_enable else sip.status != 0x31
        self.state = SipState(
            x=m.position_m(self._xy[0]), y=m.position_m(self._xy[1]), theta=m.heading(sip.thpos),
            left_vel=left, right_vel=right, v=(left + right) / 2, w=(right - left) / m.wheel_base,
            battery=sip.battery / 10.0, stall_left=sip.stall_left, stall_right=sip.stall_right,
            front_bumpers=sip.front_bumpers, rear_bumpers=sip.rear_bumpers,
            sonar=sonar, sonar_age=age, sonar_new=tuple(new),
            digital_inputs=sip.digin, digital_outputs=sip.digout, analog=sip.analog,
            motors_on=motors_on, moving=sip.status == SIP_MOVING,
            heading_setpoint=m.heading(sip.control), time=now, sip_count=self.count, raw=sip,
        )
        return self.state
