"""North/South (the seed paper's first strategy): north-south lanes one robot width apart.

The robot starts in the south-west corner facing north. Modes:

- **North** / **South**: drive due north / south (odometry heading), slowing when the sonar
  or the front light sensors see something ahead. An obstacle ahead -> **Shift**.
- **Shift**: face east, move one lane (0.40 m, the Pioneer 1's width) east, face the
  opposite direction and start the other leg.
- **TraverseObstacle**: during North, "just passed an object immediately on its left" ->
  follow the object's top edge, then go north again (details below).

Departures from the paper's text (one line each):

1. A shift blocked before half a lane (furniture in the corner) just reverses: the lane is swept back and the shift is tried at its other end.
2. Blocked at both ends of a lane means the far wall (the paper does not say): the robot turns its lanes by 90 degrees (east-west lanes, shifting away from the wall it is at), so the second pass reaches what the first pass's lanes could not; the next far wall turns them back.
3. Doors: on the leg swept back after a blocked shift (the last lane before a wall), an opening on the sweep side (the side sonar sees nothing within a metre for 0.35 m of travel, after a wall beside it) is a door: the robot turns through it and sweeps on beyond it.
4. "Immediately on its left" means within ``near`` (0.25 m) of the robot's edge (side sonar or a left light module), seen for 0.30 m; "just passed" means that side clear for 0.25 m of travel while the way ahead is open (over 1 m), so a wall ending in a corner never triggers it.
5. Turn to face east and follow the top edge: facing east the object (west of the robot) cannot be on its left, so the robot moves on until its body clears the top edge, faces west (the object on its left, to the south), follows the edge until it drops off, moves on one robot radius, faces north again.
6. A trigger within ``memory`` (1 m, pose estimate) of an earlier one is ignored: without a map the same object would trigger again on every later pass (the one use of a position estimate).
7. With the lanes turned (2.), "north" is the leg heading of that pass and "east" its sweep direction; the rules are the same.

Sensor-driven: the pose information used is the odometry heading (to face N/S/E/W), the
distance driven within one manoeuvre, and the trigger memory above -- never a map.
"""

from __future__ import annotations

import math

from gpvac.body import LANE
from gpvac.robot.behaviors import (CRUISE, Avoid, Behavior, Desire, DriveDistance, HoldHeading,
                                   PriorityArbiter, TurnTo, approach_speed)
from gpvac.robot.behaviors import StuckWatch
from gpvac.robot.behaviors import LIGHTS_LEFT, LIGHTS_RIGHT, clearance_ahead, clearance_side, wrap

NORTH, EAST, SOUTH, WEST = math.pi / 2, 0.0, -math.pi / 2, math.pi


def _side_near(state, side: int) -> float:
    """Gap (m) beside the robot on ``side`` (+1 left, -1 right), 0 when a light there is lit."""
    if state.lights & (LIGHTS_LEFT if side > 0 else LIGHTS_RIGHT):
        return 0.0
    return clearance_side(state, side)


class _Leg(Behavior):
    """Drive along ``heading`` until an obstacle ahead. Optionally watch ``watch_side`` for a
    passed object (outcome "passed") and ``door_side`` for an opening (outcome "door")."""

    def __init__(self, heading: float, speed: float, watch_side: int = 0, near: float = 0.25,
                 seen_for: float = 0.30, clear_for: float = 0.25, open_ahead: float = 1.0,
                 door_side: int = 0, door_open: float = 1.0, door_for: float = 0.35):
        self.hold = HoldHeading(heading, speed)
        self.heading = heading
        self.speed = speed
        self.watch_side = watch_side
        self.near = near
        self.seen_for = seen_for
        self.clear_for = clear_for
        self.open_ahead = open_ahead
        self.door_side = door_side
        self.door_open = door_open
        self.door_for = door_for
        self.outcome = ""  # "blocked", "passed" or "door"
        self.travelled = 0.0

    def initialize(self, state) -> None:
        self.outcome = ""
        self.travelled = 0.0
        self._seen = self._clear = 0.0
        self._wall = self._gap = 0.0
        self._last = state.pose[:2]
        self._stuck = StuckWatch()
        self._zero = 0

    def update(self, state) -> Desire:
        step = math.hypot(state.pose[0] - self._last[0], state.pose[1] - self._last[1])
        self._last = state.pose[:2]
        self.travelled += step
        clear = clearance_ahead(state)
        v = approach_speed(clear, self.speed)
        self._zero = self._zero + 1 if v == 0.0 else 0
        if self._stuck.update(state, True) or self._zero >= 2:
            self.outcome = "blocked"
            return Desire(speed=0.0, turn=0.0)
        if self.watch_side:
            side = _side_near(state, self.watch_side)
            if side < self.near:
                self._seen += step
                self._clear = 0.0
            elif self._seen >= self.seen_for and side > self.near + LANE and clear > self.open_ahead:
                self._clear += step
                if self._clear >= self.clear_for:
                    self.outcome = "passed"
            elif side > self.near + LANE:
                self._seen = self._clear = 0.0
        if self.door_side and not self.outcome:
            side = _side_near(state, self.door_side)
            if side < 0.5:
                self._wall += step
                self._gap = 0.0
            elif side > self.door_open and self._wall >= 0.3:
                self._gap += step
                if self._gap >= self.door_for:
                    self.outcome = "door"
            else:
                self._gap = 0.0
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
        if _side_near(state, self.side) < self.near:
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


def _opposite(heading: float) -> float:
    return wrap(heading + math.pi)


class NorthSouth(Behavior):
    """The North/South strategy as one behavior (see the module docstring)."""

    name = "NorthSouth"

    def __init__(self, lane: float = LANE, speed: float = CRUISE, traverse: bool = True,
                 memory: float = 1.0, doors: bool = True, turn_lanes: bool = True):
        self.lane = lane
        self.memory = memory
        self.speed = speed
        self.traverse = traverse
        self.doors = doors
        self.turn_lanes = turn_lanes
        self.triggers: list[tuple[float, float]] = []
        self._here = (0.0, 0.0)
        self.up = NORTH          # the pass's "north": the leg heading that watches for objects
        self.sweep = EAST        # direction of the shifts
        self.mode = ""
        self.steps: list[tuple[str, Behavior]] = []
        self.current: Behavior | None = None
        self.history: list[str] = []  # modes entered, for tests and logs

    # ------------------------------------------------------------------ geometry
    def _against_side(self, heading: float) -> int:
        """The robot side (+1 left) that faces against the sweep direction on ``heading``."""
        left = wrap(heading + math.pi / 2)
        return 1 if abs(wrap(left - self.sweep)) > math.pi / 2 else -1

    # ------------------------------------------------------------------ modes
    def _leg(self, heading: float) -> None:
        up = abs(wrap(heading - self.up)) < 0.1
        watch = self._against_side(heading) if (up and self.traverse) else 0
        door = -self._against_side(heading) if (self.doors and self.blocked_shifts == 1) else 0
        self._plan("North" if up else "South",
                   [("leg", _Leg(heading, self.speed, watch_side=watch, door_side=door))])

    def _shift(self, after: float) -> None:
        self._after = after
        self._plan("Shift", [("turn", TurnTo(self.sweep)),
                             ("move", DriveDistance(self.lane, self.sweep, self.speed)),
                             ("turn2", None)])

    def _door(self) -> None:
        self._plan("Door", [("turn", TurnTo(self.sweep)),
                            ("through", DriveDistance(3 * self.lane, self.sweep, self.speed)),
                            ("turn2", TurnTo(self.up))])

    def _traverse(self, side: int) -> None:
        back = _opposite(self.sweep)
        self._plan("TraverseObstacle", [("clear", DriveDistance(0.12, self.up, self.speed)),
                                        ("turn", TurnTo(back)),
                                        ("follow", _Follow(back, side, self.speed)),
                                        ("past", DriveDistance(0.12, back, self.speed)),
                                        ("turn2", TurnTo(self.up))])

    def _plan(self, mode: str, steps) -> None:
        self.mode = mode
        self.history.append(mode)
        self.steps = list(steps)
        self.current = None

    # ------------------------------------------------------------------ lifecycle
    def initialize(self, state) -> None:
        self.up, self.sweep = NORTH, EAST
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
            if leg.outcome == "door":
                self._door()
            elif leg.outcome == "passed" and not self._near_old_trigger(self._here):
                self.triggers.append(self._here)
                self._traverse(leg.watch_side)
            else:
                heading = leg.heading
                self._shift(_opposite(heading))
        elif self.mode == "Shift":
            self._leg(self._after)
        else:  # TraverseObstacle, Door
            if self.mode == "Door":
                self.blocked_shifts = 0
            self._leg(self.up)

    def _near_old_trigger(self, here) -> bool:
        return any(math.hypot(here[0] - x, here[1] - y) < self.memory for x, y in self.triggers)

    def _far_wall(self) -> None:
        """Blocked at both ends of a lane: turn the lanes (or, without that, sweep back)."""
        self.blocked_shifts = 0
        if not self.turn_lanes:
            self.sweep = _opposite(self.sweep)
            return
        # the robot stands at one end of its lane, facing the leg it just finished:
        # the new legs run along the old sweep axis, the new sweep goes back along the old legs
        leg_heading = self._after  # the heading it was about to take (away from this end)
        self.up, self.sweep = _opposite(self.sweep), leg_heading
        self._after = self.up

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
                    # lane means the far wall
                    self.blocked_shifts += 1
                    if self.blocked_shifts >= 2:
                        self._far_wall()
                else:
                    self.blocked_shifts = 0
            if self.mode == "TraverseObstacle" and self._tag == "follow" and finished.outcome == "blocked":
                self.steps = [("turn2", TurnTo(self.up))]  # blocked while following: straight on
            if self.mode in ("North", "South"):
                self.steps = []
        return Desire(speed=0.0, turn=0.0)

    def end(self, interrupted: bool) -> None:
        if self.current is not None:
            self.current.end(interrupted)


def north_south(lane: float = LANE, speed: float = CRUISE, traverse: bool = True) -> PriorityArbiter:
    """The arbiter for North/South: a speed guard above the NorthSouth behavior."""
    return PriorityArbiter([(Avoid(turn=False, cruise=max(speed, CRUISE), lights=True, bumps=True), 100),
                            (NorthSouth(lane, speed, traverse), 50)])
