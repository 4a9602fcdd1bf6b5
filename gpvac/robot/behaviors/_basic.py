"""Basic behaviors: turns, heading hold, driving a distance, settling,
Avoid and Wander. Units: m, m/s, rad, rad/s; headings in the pose-estimate frame
(0 = east, counter-clockwise)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gpvac.body import CRUISE, TURN_RATE
from gpvac.robot.behaviors._behavior import Behavior
from gpvac.robot.behaviors._desire import NOTHING, Desire
from gpvac.robot.behaviors._sensing import (LightMemory, Recall, clearance_ahead, heading_error, keep_off,
                                            side_pressure, wrap)

#: The deceleration assumed when turning in place (rad/s^2); the cruise speed ``CRUISE`` and
#: the turn-rate limit ``TURN_RATE`` are the robot definition's (:mod:`gpvac.body`).
TURN_DECEL = 1.2
#: Translational deceleration assumed when stopping at a point (m/s^2).
DECEL = 0.25
#: Creep speed near obstacles and the clearance at which the robot stops (m).
CREEP = 0.08
STOP_CLEARANCE = 0.06
#: Heading hold's proportional gain (rad/s per rad) and a turn's tolerance at its end (rad).
HEADING_GAIN = 2.5
TURN_TOLERANCE = 0.03


def turn_rate_for(error: float, rate: float = TURN_RATE) -> float:
    """Rotational speed that turns ``error`` radians without overshoot (P plus braking curve)."""
    mag = min(rate, math.sqrt(2 * TURN_DECEL * 0.8 * abs(error)), 4.0 * abs(error))
    return math.copysign(mag, error)


def approach_speed(clearance: float, cruise: float = CRUISE, gain: float = 1.0,
                   stop: float = STOP_CLEARANCE, creep: float = CREEP) -> float:
    """Forward speed allowed with ``clearance`` metres free ahead: cruise far away, slowing
    in proportion, creeping at the end, 0 at ``stop``."""
    if clearance <= stop:
        return 0.0
    return min(cruise, max(creep, gain * (clearance - stop)))


def stopping_speed(remaining: float, cruise: float = CRUISE) -> float:
    """Speed from which the robot can still stop within ``remaining`` metres."""
    if remaining <= 0:
        return 0.0
    return min(cruise, max(0.04, math.sqrt(2 * DECEL * remaining)))


class StuckWatch:
    """Notices a robot that wants to move but does not: two stalled cycles in a row, or less
    than ``min_move`` metres made good over ``window`` cycles of asking for speed (a wheel
    stall that flickers on and off against a corner the sensors cannot see)."""

    def __init__(self, window: int = 12, min_move: float = 0.03):
        self.window = window
        self.min_move = min_move
        self._trail: list = []
        self._stalls = 0

    def reset(self) -> None:
        self._trail.clear()
        self._stalls = 0

    def update(self, state, wants_to_move: bool) -> bool:
        self._stalls = self._stalls + 1 if any(state.stall) else 0
        if self._stalls >= 2:
            return True
        if not wants_to_move:
            return False
        self._trail.append(state.pose[:2])
        if len(self._trail) > self.window:
            del self._trail[0]
        if len(self._trail) == self.window:
            (x0, y0), (x1, y1) = self._trail[0], self._trail[-1]
            return math.hypot(x1 - x0, y1 - y0) < self.min_move
        return False


@dataclass(eq=False, repr=False)
class TurnBy(Behavior):
    """Turn by ``angle`` radians (odometry heading) on the turn channel; finishes when there.

    ``hold_speed`` also commands speed 0 on the speed channel (like the paper's Turn90Degrees
    that "gives commands on the speed channel" and so overrides a lower Constant_Velocity).
    """

    angle: float
    tolerance: float = TURN_TOLERANCE
    hold_speed: bool = False
    strength: float = 1.0
    rate: float = TURN_RATE
    target: float = field(default=0.0, init=False)
    _done: bool = field(default=False, init=False)

    def __post_init__(self):
        self.angle = float(self.angle)

    def initialize(self, state) -> None:
        self.target = wrap(state.pose[2] + self.angle)
        self._done = False

    def update(self, state) -> Desire:
        err = heading_error(self.target, state.pose[2])
        if abs(err) < self.tolerance and abs(state.w) < 0.15:
            self._done = True
        w = 0.0 if self._done else turn_rate_for(err, self.rate)
        speed = (0.0, self.strength) if self.hold_speed else None
        return Desire(speed=speed, turn=(w, self.strength))

    def is_finished(self) -> bool:
        return self._done


class TurnTo(TurnBy):
    """Turn in place to the absolute heading ``heading`` (speed held at 0)."""

    def __init__(self, heading: float, tolerance: float = TURN_TOLERANCE, rate: float = TURN_RATE):
        super().__init__(0.0, tolerance=tolerance, hold_speed=True, rate=rate)
        self.heading = float(heading)

    def initialize(self, state) -> None:
        self.target = wrap(self.heading)
        self._done = False


class HoldHeading(Behavior):
    """Drive at ``speed`` along ``heading`` (a heading servo on the turn channel); never ends.
    With ``keep_off`` it steers a little away from a wall that grazes one side."""

    def __init__(self, heading: float, speed: float = CRUISE, gain: float = HEADING_GAIN, keep_off: bool = True):
        self.heading, self.speed, self.gain, self.keep_off = float(heading), float(speed), gain, keep_off

    def update(self, state) -> Desire:
        target = self.heading + (keep_off(state) if self.keep_off else 0.0)
        err = heading_error(target, state.pose[2])
        return Desire(speed=self.speed, turn=max(-TURN_RATE, min(TURN_RATE, self.gain * err)))


class DriveDistance(Behavior):
    """Drive ``distance`` metres straight along ``heading`` (default: the heading at start),
    slowing for obstacles; finishes when there or when blocked (``blocked`` is then True)."""

    def __init__(self, distance: float, heading: float | None = None, speed: float = CRUISE,
                 stop_clearance: float = STOP_CLEARANCE, gain: float = HEADING_GAIN):
        self.distance = float(distance)
        self.heading_arg = heading
        self.speed = speed
        self.stop_clearance = stop_clearance
        self.gain = gain
        self.heading = 0.0
        self.start = (0.0, 0.0)
        self.travelled = 0.0
        self.blocked = False
        self._done = False
        self._stuck = StuckWatch()
        self._zero = 0

    def initialize(self, state) -> None:
        self.start = (state.pose[0], state.pose[1])
        self.heading = state.pose[2] if self.heading_arg is None else float(self.heading_arg)
        self.travelled = 0.0
        self.blocked = False
        self._done = False
        self._stuck.reset()
        self._zero = 0

    def update(self, state) -> Desire:
        x, y, th = state.pose
        c, s = math.cos(self.heading), math.sin(self.heading)
        self.travelled = (x - self.start[0]) * c + (y - self.start[1]) * s
        remaining = self.distance - self.travelled
        clear = clearance_ahead(state)
        if remaining <= 0.01:
            self._done = True
            return Desire(speed=0.0, turn=0.0)
        v = min(self.speed, stopping_speed(remaining, self.speed),
                approach_speed(clear, self.speed, stop=self.stop_clearance))
        self._zero = self._zero + 1 if v == 0.0 else 0
        if self._stuck.update(state, True) or self._zero >= 3:
            self.blocked = True
            self._done = True
            v = 0.0
        err = heading_error(self.heading + keep_off(state) + self.steer(state), th)
        return Desire(speed=v, turn=max(-TURN_RATE, min(TURN_RATE, self.gain * err)))

    def steer(self, state) -> float:
        """A heading offset on top of ``heading`` (none here; a lane drive steers onto its lane)."""
        return 0.0

    def is_finished(self) -> bool:
        return self._done


class Settle(Behavior):
    """Stand still (speed and turn 0) for ``cycles`` control cycles."""

    def __init__(self, cycles: int = 2):
        self.cycles = int(cycles)
        self._left = self.cycles

    def initialize(self, state) -> None:
        self._left = self.cycles

    def update(self, state) -> Desire:
        self._left -= 1
        return Desire(speed=0.0, turn=0.0)

    def is_finished(self) -> bool:
        return self._left <= 0


@dataclass(eq=False, repr=False)
class Avoid(Behavior):
    """Slow down for obstacles ahead and (with ``turn``) turn away before touching them.

    Below ``slow_clearance`` metres free ahead (in the robot's path) it limits the speed
    (``max_speed`` channel, so it applies whatever the priorities) to :func:`approach_speed`.
    Below ``turn_clearance`` it also turns toward the freer side, with a strength growing to 1
    as the clearance shrinks to ``stop_clearance``, and keeps turning the same way while the
    obstacle stays in the path (no dithering). ``active`` / ``last_active_time`` tell others
    when it last turned.

    With ``lights`` (default off) the clearance ahead also uses the front light modules'
    onset (:class:`~gpvac.robot.behaviors._sensing.LightMemory`): the obstacle a light sees
    comes closer by the distance driven since it came on, so the robot slows, turns and stops
    before contact where the sonar cannot see (within a foot). With ``bumps`` (default off)
    a wheel stall while driving forward leaves an obstacle where the robot touched it: the
    way ahead reads as blocked until the robot has turned ``bump_turn`` radians away or moved
    ``bump_reach`` metres, so it does not drive into the same corner again and again. With
    ``recall`` (default off) the clearance and the side to turn to also use what was seen in
    the last seconds (:class:`~gpvac.robot.behaviors._sensing.Recall`), so an obstacle the
    sonar loses at close range, or one beside the front diagonals that no sensor looks at,
    still counts.
    """

    slow_clearance: float = 0.45
    turn_clearance: float = 0.15
    stop_clearance: float = STOP_CLEARANCE
    cruise: float = CRUISE
    turn: bool = True
    turn_rate: float = 0.9
    reach: float = 0.9
    lights: bool = False
    bumps: bool = False
    bump_turn: float = 0.7
    bump_reach: float = 0.25
    recall: bool = False  # on: __post_init__ puts the Recall memory here
    direction: int = field(default=0, init=False)
    active: bool = field(default=False, init=False)
    level: float = field(default=0.0, init=False)  # the strength of this cycle's turn (0 when not turning)
    last_active_time: float = field(default=-math.inf, init=False)
    _bump: tuple | None = field(default=None, init=False)

    def __post_init__(self):
        self.memory = LightMemory() if self.lights else None
        self.recall = Recall() if self.recall else None

    def _bumped(self, state) -> bool:
        x, y, th = state.pose
        if any(state.stall) and state.v >= -1e-3:
            self._bump = (x, y, th)
        if self._bump is not None:
            bx, by, bth = self._bump
            if math.hypot(x - bx, y - by) > self.bump_reach or abs(wrap(th - bth)) > self.bump_turn:
                self._bump = None
        return self._bump is not None

    def update(self, state) -> Desire:
        clear = clearance_ahead(state) if self.memory is None else self.memory.clearance(state)
        if self.recall is not None:
            clear = min(clear, self.recall.clearance(state))
        if self.bumps and self._bumped(state):
            clear = 0.0
        self.active = False
        self.level = 0.0
        if clear >= self.slow_clearance:
            self.direction = 0
            return NOTHING
        limit = approach_speed(clear, self.cruise, stop=self.stop_clearance)
        if not self.turn or clear >= self.turn_clearance:
            return Desire(max_speed=limit)
        self.active = True
        self.last_active_time = state.time
        if self.direction == 0:
            left, right = side_pressure(state, self.reach)
            if self.recall is not None:
                rl, rr = self.recall.pressure(state, self.reach)
                left, right = max(left, rl), max(right, rr)
            self.direction = -1 if left > right else 1
        span = max(self.turn_clearance - self.stop_clearance, 1e-6)
        strength = min(max((self.turn_clearance - clear) / span, 0.2), 1.0)
        self.level = strength
        return Desire(turn=(self.direction * self.turn_rate, strength), max_speed=limit)


@dataclass(eq=False, repr=False)
class Escape(Behavior):
    """Get free after touching something the sensors missed (a corner between two sonar
    beams): when a wheel stalls in 3 of the last 10 cycles, back up ``back`` metres (unless a
    rear light is lit; at most 2 s) and turn ``angle`` radians away, overriding everything
    else."""

    rng: np.random.Generator | None = None
    back: float = 0.10
    angle: float = 1.0
    speed: float = 0.10
    _stalls: list = field(default_factory=list, init=False)
    _phase: str = field(default="", init=False)
    _start: tuple = field(default=(0.0, 0.0), init=False)
    _target: float = field(default=0.0, init=False)
    _t0: float = field(default=0.0, init=False)
    escapes: int = field(default=0, init=False)

    @property
    def active(self) -> bool:
        """True while backing up or turning away."""
        return bool(self._phase)

    def update(self, state) -> Desire:
        x, y, th = state.pose
        if not self._phase:
            self._stalls.append(any(state.stall))
            del self._stalls[:-10]
            if sum(self._stalls) < 3:
                return NOTHING
            self._stalls.clear()
            self.escapes += 1
            left, right = side_pressure(state)
            if left == right and self.rng is not None:
                sign = 1.0 if self.rng.random() < 0.5 else -1.0
            else:
                sign = -1.0 if left > right else 1.0
            self._phase = "back"
            self._start = (x, y)
            self._t0 = state.time
            self._target = wrap(th + sign * self.angle)
        if self._phase == "back":
            if (math.hypot(x - self._start[0], y - self._start[1]) >= self.back
                    or state.lights & 0b00110000 or state.time - self._t0 > 2.0):
                self._phase = "turn"
            else:
                return Desire(speed=-self.speed, turn=0.0)
        err = heading_error(self._target, th)
        if abs(err) < 0.05 or state.time - self._t0 > 6.0:
            self._phase = ""
            return Desire(speed=0.0, turn=0.0)
        return Desire(speed=0.0, turn=turn_rate_for(err))


class Wander(Behavior):
    """The default behavior: cruise with a slowly changing random turn rate (seeded)."""

    def __init__(self, rng: np.random.Generator, speed: float = CRUISE, turn_sd: float = 0.3,
                 period: tuple[float, float] = (1.0, 3.0), strength: float = 1.0):
        self.rng = rng
        self.speed = speed
        self.turn_sd = turn_sd
        self.period = period
        self.strength = strength
        self._w = 0.0
        self._next = -math.inf

    def update(self, state) -> Desire:
        if state.time >= self._next:
            self._w = float(self.rng.normal(0.0, self.turn_sd))
            self._next = state.time + float(self.rng.uniform(*self.period))
        return Desire(speed=(self.speed, self.strength), turn=(self._w, self.strength))
