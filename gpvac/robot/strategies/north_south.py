"""North/South (the seed paper's first strategy): north-south lanes one robot width apart.

The robot starts in the south-west corner facing north. Modes:

- **North** / **South**: drive due north / south (odometry heading), slowing when the sonar
  sees something ahead and stopping when the front light sensors see it (about 0.1 m).
  An obstacle ahead -> **Shift**.
- **Shift**: face east, move one lane (0.40 m, the Pioneer 1's width) east, face the
  opposite direction and start the other leg. A shift blocked before half a lane (furniture
  in the corner) just reverses: the lane is swept back and the shift is tried at its other
  end. Blocked at both ends of a lane means the east wall: the sweep direction flips and the
  robot sweeps back west (an addition: the paper does not say what happens at the far wall).
- **TraverseObstacle**: during North, when the left side sensors (side sonar, left light
  modules) have seen an object within a metre (the side sonar; up to two lanes away) for at least
  ``seen_for`` metres and then lose it, the robot has "just passed an object immediately on
  its left". The paper then says the robot "turns
  to face east and follows the top edge of the object on its left", and afterwards vacuums
  "the area of the room that lies north of the piece of furniture". Facing east the object
  (to the west) cannot be on the left, so we implement the intent: the robot moves on until
  its body clears the object's top (north) edge, turns to face **west** (against the sweep
  direction; the object is then on its left, to the south), finds and follows the top edge
  until the edge drops off, moves on by one robot radius, turns north and resumes North. The lanes
  north of the furniture that the earlier lanes could not reach are then swept on the way
  back east. When sweeping west the mirror image holds (the object on the right, facing east).
  Without a map the robot cannot tell that it has already swept behind an object, and the
  same object would trigger again on every later pass; so a trigger within ``memory`` (1 m,
  pose estimate) of an earlier one is ignored -- the one use of a position estimate here.

Sensor-driven: the pose information used is the odometry heading (to face N/S/E/W), the
distance driven within one manoeuvre, and the trigger memory above -- never a map.
"""

from __future__ import annotations

import math

from gpvac.robot.behaviors import (CRUISE, Avoid, Behavior, Desire, DriveDistance, HoldHeading,
                                   PriorityArbiter, TurnTo, approach_speed)
from gpvac.robot.behaviors._basic import StuckWatch
from gpvac.robot.behaviors._sensing import clearance_ahead, clearance_side

NORTH, EAST, SOUTH, WEST = math.pi / 2, 0.0, -math.pi / 2, math.pi
LANE = 0.40


class _Leg(Behavior):
    """Drive along ``heading`` until an obstacle ahead; watch one side for a passed object."""

    def __init__(self, heading: float, speed: float, watch_side: int = 0, near: float = 1.0,
                 seen_for: float = 0.30, clear_cycles: int = 6):
        self.hold = HoldHeading(heading, speed)
        self.speed = speed
        self.watch_side = watch_side
        self.near = near
        self.seen_for = seen_for
        self.clear_cycles = clear_cycles
        self.outcome = ""  # "blocked" or "passed"
        self._seen = 0.0
        self._clear = 0
        self._last = None
        self._stuck = StuckWatch()
        self._zero = 0

    def initialize(self, state) -> None:
        self.outcome = ""
        self._seen = 0.0
        self._clear = 0
        self._last = state.pose[:2]
        self._stuck.reset()
        self._zero = 0

    def update(self, state) -> Desire:
        step = math.hypot(state.pose[0] - self._last[0], state.pose[1] - self._last[1])
        self._last = state.pose[:2]
        clear = clearance_ahead(state)
        v = approach_speed(clear, self.speed)
        self._zero = self._zero + 1 if v == 0.0 else 0
        if self._stuck.update(state, True) or self._zero >= 2:
            self.outcome = "blocked"
            return Desire(speed=0.0, turn=0.0)
        if self.watch_side:
            side = clearance_side(state, self.watch_side)
            if side < self.near:
                self._seen += step
                self._clear = 0
            elif self._seen >= self.seen_for:
                self._clear += 1
                if self._clear >= self.clear_cycles:
                    self.outcome = "passed"
            else:
                self._seen = 0.0
        d = self.hold.update(state)
        return Desire(speed=v, turn=d.turn)

    def is_finished(self) -> bool:
        return bool(self.outcome)


class _Follow(Behavior):
    """Drive along ``heading`` with an object on ``side``: first find its edge (within
    ``find_within`` metres, else ``outcome="lost"``), then follow it until the edge drops off
    (the side clear for a few cycles: ``"dropped"``) or something blocks the way."""

    def __init__(self, heading: float, side: int, speed: float, near: float = 0.38,
                 clear_cycles: int = 6, find_within: float = 1.2, max_distance: float = 12.0):
        self.leg = _Leg(heading, speed)
        self.side = side
        self.near = near
        self.clear_cycles = clear_cycles
        self.find_within = find_within
        self.max_distance = max_distance
        self.outcome = ""
        self._clear = 0
        self._found = 0.0
        self._start = (0.0, 0.0)
        self._last = (0.0, 0.0)

    def initialize(self, state) -> None:
        self.leg.initialize(state)
        self.outcome = ""
        self._clear = 0
        self._found = 0.0
        self._start = self._last = state.pose[:2]

    def update(self, state) -> Desire:
        d = self.leg.update(state)
        if self.leg.outcome:
            self.outcome = "blocked"
            return d
        here = state.pose[:2]
        step = math.hypot(here[0] - self._last[0], here[1] - self._last[1])
        self._last = here
        gone = math.hypot(here[0] - self._start[0], here[1] - self._start[1])
        if clearance_side(state, self.side) < self.near:
            self._clear = 0
            self._found += step
        elif self._found >= 0.2:
            self._clear += 1
            if self._clear >= self.clear_cycles:
                self.outcome = "dropped"
        elif gone > self.find_within:
            self.outcome = "lost"
        if gone > self.max_distance:
            self.outcome = "far"
        return d

    def is_finished(self) -> bool:
        return bool(self.outcome)


class NorthSouth(Behavior):
    """The North/South strategy as one behavior (see the module docstring)."""

    name = "NorthSouth"

    def __init__(self, lane: float = LANE, speed: float = CRUISE, traverse: bool = True,
                 memory: float = 1.0):
        self.lane = lane
        self.memory = memory
        self.triggers: list[tuple[float, float]] = []
        self._here = (0.0, 0.0)
        self.speed = speed
        self.traverse = traverse
        self.sweep = EAST        # direction of the shifts
        self.mode = ""
        self.steps: list[tuple[str, Behavior]] = []
        self.current: Behavior | None = None
        self.history: list[str] = []  # modes entered, for tests and logs

    # ------------------------------------------------------------------ modes
    def _leg(self, heading: float) -> None:
        north = heading == NORTH
        side = (1 if self.sweep == EAST else -1) if (north and self.traverse) else 0
        self._plan("North" if north else "South", [("leg", _Leg(heading, self.speed, watch_side=side))])

    def _shift(self, after: float) -> None:
        self._after = after
        self._plan("Shift", [("turn", TurnTo(self.sweep)),
                             ("move", DriveDistance(self.lane, self.sweep, self.speed)),
                             ("turn2", None)])

    def _traverse(self, side: int) -> None:
        back = WEST if self.sweep == EAST else EAST
        self._side = side
        self._plan("TraverseObstacle", [("clear", DriveDistance(0.12, NORTH, self.speed)),
                                        ("turn", TurnTo(back)),
                                        ("follow", _Follow(back, side, self.speed)),
                                        ("past", DriveDistance(0.12, back, self.speed)),
                                        ("turn2", TurnTo(NORTH))])

    def _plan(self, mode: str, steps) -> None:
        self.mode = mode
        self.history.append(mode)
        self.steps = list(steps)
        self.current = None

    # ------------------------------------------------------------------ lifecycle
    def initialize(self, state) -> None:
        self.sweep = EAST
        self.blocked_shifts = 0
        self.triggers = []
        self.history = []
        self._leg(NORTH)

    def _advance(self, state) -> None:
        """Start the next step of the plan, or pick the next mode when the plan is done."""
        while self.current is None:
            if self.steps:
                tag, b = self.steps.pop(0)
                if tag == "turn2" and b is None:
                    b = TurnTo(self._after)
                self._tag = tag
                self.current = b
                b.initialize(state)
                return
            self._next_mode()

    def _next_mode(self) -> None:
        if self.mode in ("North", "South"):
            leg = self._last
            if leg.outcome == "passed" and not self._near_old_trigger(self._here):
                self.triggers.append(self._here)
                self._traverse(leg.watch_side)
            else:
                self._shift(SOUTH if self.mode == "North" else NORTH)
        elif self.mode == "Shift":
            self._leg(self._after)
        else:  # TraverseObstacle
            self._leg(NORTH)

    def _near_old_trigger(self, here) -> bool:
        return any(math.hypot(here[0] - x, here[1] - y) < self.memory for x, y in self.triggers)

    def update(self, state) -> Desire:
        self._here = state.pose[:2]
        for _ in range(8):
            self._advance(state)
            d = self.current.update(state)
            if not self.current.is_finished():
                return d
            self.current.end(False)
            finished, self.current = self.current, None
            self._last = finished
            if self.mode == "Shift" and self._tag == "move":
                if finished.travelled < 0.5 * self.lane:
                    # blocked: sweep this lane again the other way; blocked at both ends of the
                    # lane means the far wall, so the sweep turns back
                    self.blocked_shifts += 1
                    if self.blocked_shifts >= 2:
                        self.sweep = WEST if self.sweep == EAST else EAST
                        self.blocked_shifts = 0
                else:
                    self.blocked_shifts = 0
            if self.mode == "TraverseObstacle" and self._tag == "follow" and finished.outcome == "blocked":
                self.steps = [("turn2", TurnTo(NORTH))]  # blocked while following: straight north
            if self.mode in ("North", "South"):
                self.steps = []
        return Desire(speed=0.0, turn=0.0)

    def end(self, interrupted: bool) -> None:
        if self.current is not None:
            self.current.end(interrupted)


def north_south(lane: float = LANE, speed: float = CRUISE, traverse: bool = True) -> PriorityArbiter:
    """The arbiter for North/South: a speed guard above the NorthSouth behavior."""
    return PriorityArbiter([(Avoid(turn=False, cruise=max(speed, CRUISE)), 100),
                            (NorthSouth(lane, speed, traverse), 50)])
