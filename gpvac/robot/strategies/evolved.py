"""Evolved programs on the robot: a vacuum program compiled to a behavior object.

Rules:
- The program runs with the grid simulator's semantics: its root runs again and again; each
  motor primitive is one *macro action*; an ``if_*`` primitive reads its sensor at the moment
  the interpreter reaches it (the robot standing still between macros) and runs one branch.
- The prefix node list is walked by a small resumable interpreter with an explicit stack
  (:class:`gpvac.primitives.walk.Walk`, the one Python walk, which the grid reference world
  runs too); nothing is ever compiled from text, evaluated or imported. The situated
  kernel (``gpvac.robot.situated``) runs the same walk and macros in numba, float for float.
- What each primitive means on the robot is written once, in the primitive table
  (``Primitive.robot``, :mod:`gpvac.primitives.vacuum`); :data:`MACROS` and :data:`SENSORS`
  below implement exactly those sentences, and a program whose set has a primitive without a
  robot implementation is refused.

Macro actions (each a behavior, run under a higher-priority speed guard, Avoid: on the sonar
fan, or with the set's ``guard = "full"`` (vacuum-5) also on the front lights, stalls and
recalled echoes; :func:`program_guard`):
``forward`` drives one cell (0.40 m) along the nearest room axis with heading hold, stopped
short by obstacles (a stall or a move under half a cell counts as a bump); ``turn_left`` /
``turn_right`` turn in place to the next room axis (+-90 degrees, odometry heading).
vacuum-2 adds ``forward_until_obstacle``, one drive of up to ``RUN_CELLS`` cells along the
nearest room axis (or the heading it has, when that is more than ``AXIS_SNAP`` off every
axis) that ends where a forward would stop short of an obstacle, counting one action per
whole cell driven, and ``turn_random``, a turn in place by an angle drawn from
``RANDOM_TURN`` to a side drawn with even odds, from the behavior's own generator (``rng``;
``program_strategy`` seeds it from the world seed). vacuum-3 adds ``goto_uncleaned``: the
plan of :func:`gpvac.primitives.goto_plan.plan_uncleaned` on the robot's cell maps
(:class:`GridMaps`: the room map, which it needs -- ``room`` -- and the cleaned-cell map), a
turn in place to the leg's room axis, then a :class:`LaneDrive` along it to the leg's end.
vacuum-4 adds ``lane_forward``, a :class:`LaneDrive` along the nearest room axis on the
centre line of the robot's cell, to the centre of the last of the cells ahead that the
cleaned-cell map shows uncleaned (:meth:`GridMaps.lane_target`: at least one, at most
``RUN_CELLS``), a run like ``forward_until_obstacle`` in every other respect, and the map
sensors ``if_cleaned_left`` / ``if_cleaned_right``. vacuum-7 adds ``forward_to_opening``,
``forward_until_obstacle``'s drive that also ends beside an opening in a wall it passes
(:class:`OpeningDrive`, North/South's door watch on both sides), and one bit of memory:
``flip`` flips it (the robot stands; the macro ends at once and, never flowing on, with a
settle) and ``if_flag`` reads it (a quick sensor). A run never flows into the next macro
early (it ends when it meets something, not at a known point). A macro
ends with a settle of ``settle`` cycles standing still, so the sonar is fresh when the next
sensor is read -- unless the walk reaches the next motor node reading no sonar sensor
(``QUICK_SENSORS``: the cleaned-cell map and the heading): then that macro starts at once,
and a forward that follows a forward with no sensor between them just moves the drive's
target on by a cell, so the robot drives through without braking (``flow``, the default;
``ProgramBehavior(flow=False)`` is the stop-and-go execution). With ``predict`` (default) a
drive half a cell from its end walks on at once, reading the next sensors for the drive's end
point (the cell maps there; the clearance ahead less the distance still to go; side and
heading sensors as they read now): a forward then moves the target on (no braking), a turn
starts as soon as the drive ends. None of this changes the program's grid meaning: the walk
reads the same sensors at the same nodes, only earlier on the robot.

Sensors (the numbers are the primitive table's constants, ``AHEAD_CLEARANCE``, ``SIDE_GAP``,
``NORTH_TOLERANCE``): ``if_obstacle_ahead`` -- the free path ahead (front sonar fan, front
light modules) is shorter than ``ahead`` (0.15 m: a forward with less room left still
vacuums up to the obstacle and counts as a bump); ``if_obstacle_left/right`` -- the side
gap (side sonar, 30-degree sonar, side light modules) is under ``side`` (0.25 m);
``if_cleaned_ahead`` -- the cell ahead is in the cleaned-cell map (cells the robot's centre
has visited, from the pose estimate); ``if_passed_obstacle_left`` -- the left is clear now
and the obstacle-evidence map (cells where sonar echoes landed, from the pose estimate) marks
the cell behind-left; ``if_facing_north`` -- the odometry heading is within 45 degrees of
room-frame north (+y), whatever the start heading.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.errors import ProgramError
from gpvac.primitives import Program, check_guard
from gpvac.primitives.goto_plan import robot_free_map
from gpvac.primitives.vacuum import (AHEAD_CLEARANCE, AXIS_SNAP, GOTO_DOOR_SHIFT, GOTO_RETRIES, GOTO_RETRYING,
                                     GOTO_TURN, NORTH_TOLERANCE, RANDOM_TURN, ROBOT_CELL, RUN_CELLS,
                                     SETTLE_CYCLES, SIDE_GAP, turn_random_generator)
from gpvac.primitives.walk import CONTROLS, Walk, actions, subtree_ends  # noqa: F401  (the shared walk)
from gpvac.robot.behaviors import (CRUISE, Avoid, Behavior, Desire, DriveDistance, Escape, PriorityArbiter,
                                   Settle, TurnTo)
from gpvac.robot.behaviors import clearance_ahead, clearance_side, snap_heading, wrap
from gpvac.robot.strategies._program_maps import GridMaps, LaneDrive, OpeningDrive

CELL = ROBOT_CELL
MACROS = ("forward", "turn_left", "turn_right", "forward_until_obstacle", "turn_random", "goto_uncleaned",
          "lane_forward", "forward_to_opening", "flip")
SENSORS = ("if_obstacle_ahead", "if_obstacle_left", "if_obstacle_right", "if_cleaned_ahead",
           "if_passed_obstacle_left", "if_facing_north", "if_cleaned_left", "if_cleaned_right", "if_flag")
#: The runs: drives that end where they meet something (one action per whole cell driven).
RUNS = ("forward_until_obstacle", "lane_forward", "forward_to_opening")


def plans_on_map(program: Program) -> bool:
    """Whether ``program`` plans on the room map (has vacuum-3's ``goto_uncleaned``)."""
    return any(n.name == "goto_uncleaned" for n in program.nodes)


def goto_retries(program: Program) -> int:
    """How often ``goto_uncleaned`` tries a blocked cell again before a new pass: vacuum-6's
    ``GOTO_RETRIES`` (its opcode ``GOTO_RETRYING``), else 0."""
    pset = program.pset
    return GOTO_RETRIES if "goto_uncleaned" in pset and pset["goto_uncleaned"].opcode == GOTO_RETRYING else 0


def check_robot_support(program: Program) -> None:
    """Refuse a program whose primitive set has primitives with no robot implementation."""
    known = set(MACROS) | set(SENSORS) | set(CONTROLS)
    missing = [p.name for p in program.pset.primitives if p.name not in known]
    if missing:
        raise ProgramError(f"primitive set {program.pset.id} has primitives the robot cannot run: "
                           f"{', '.join(missing)} (only the vacuum set runs on the robot)")


#: Sensors that read the sonar (their reading wants the robot standing still and a fresh window).
SONAR_SENSORS = ("if_obstacle_ahead", "if_obstacle_left", "if_obstacle_right", "if_passed_obstacle_left")
#: Sensors the flow execution reads without stopping first (map and heading only).
QUICK_SENSORS = tuple(n for n in SENSORS if n not in SONAR_SENSORS)


class ProgramBehavior(Behavior):
    """A vacuum program as one behavior (see the module docstring).

    ``flow`` (default) is the execution that keeps the robot moving, with the same program
    meaning: forwards that follow each other with no sensor between them are one continuous
    drive (the target moves on by a cell before the braking starts); when the walk reaches
    the next motor node reading no sonar sensor, that macro starts at once, without the
    settle (so a turn starts while the robot still rolls its last centimetres). ``predict``
    (default, with flow) decides the next macro half a cell before a drive ends, from the
    sensors predicted for its end point (see the module docstring). ``flow=False`` is the
    stop-and-go execution: every macro ends with a settle.
    """

    name = "Program"

    def __init__(self, program: Program, *, cell: float = CELL, speed: float = CRUISE,
                 settle: int = SETTLE_CYCLES, ahead: float = AHEAD_CLEARANCE, side: float = SIDE_GAP,
                 max_actions: int | None = None, flow: bool = True, predict: bool = True,
                 rng: np.random.Generator | None = None, room=None, guard: str | None = None):
        check_robot_support(program)
        plans = plans_on_map(program)
        if plans and room is None:
            raise ProgramError("goto_uncleaned plans on the room map: this program needs a room "
                               "(give --room ROOM)")
        self.program = program
        self.cell = cell
        self.speed = speed
        self.settle = settle
        self.ahead = ahead
        self.side = side
        self.max_actions = max_actions
        self.flow = flow
        self.predict = predict
        self.rng = rng if rng is not None else turn_random_generator(0)
        # under the full guard goto_uncleaned's lanes through doors run near their middle
        door = GOTO_DOOR_SHIFT if guard_of(program, guard) == "full" else 0.0
        self.maps = GridMaps(cell, free=robot_free_map(room, cell) if plans else None, door=door,
                             retries=goto_retries(program))
        self.actions = 0
        self.bumps = 0
        self.turns = 0
        self.current: Behavior | None = None
        self.last_action = ""
        self._state = None
        self._walk: Walk | None = None
        self._drive: DriveDistance | None = None
        self._run = False  # the drive is a forward_until_obstacle
        self._goto: tuple[float, float] | None = None  # goto_uncleaned's target (x, y)
        self._lane = 0.0  # ... and its room axis
        self._moving = False
        self._next: str | None = None
        self.flag = False  # vacuum-7's bit of memory (flip, if_flag)

    # ------------------------------------------------------------------ sensors
    def sense(self, name: str, at: tuple[float, float] | None = None, ahead: float | None = None) -> bool:
        """The sensor ``name`` now; ``at`` reads the maps for that point instead of the pose
        estimate's and ``ahead`` replaces the obstacle-ahead threshold (the predicted reading
        for a drive's end point)."""
        s = self._state
        pose = s.pose if at is None else (at[0], at[1], s.pose[2])
        if name == "if_obstacle_ahead":
            return clearance_ahead(s) < (self.ahead if ahead is None else ahead)
        if name == "if_obstacle_left":
            return clearance_side(s, 1) < self.side
        if name == "if_obstacle_right":
            return clearance_side(s, -1) < self.side
        if name == "if_cleaned_ahead":
            return self.maps.offset(pose, 1, 0) in self.maps.cleaned
        if name == "if_passed_obstacle_left":
            return clearance_side(s, 1) >= self.side and self.maps.offset(pose, -1, 1) in self.maps.evidence
        if name == "if_facing_north":
            return abs(wrap(s.pose[2] - math.pi / 2)) < NORTH_TOLERANCE
        if name == "if_cleaned_left":  # vacuum-4: the next lane, one cell across
            return self.maps.offset(pose, 0, 1) in self.maps.cleaned
        if name == "if_cleaned_right":
            return self.maps.offset(pose, 0, -1) in self.maps.cleaned
        if name == "if_flag":  # vacuum-7: the bit flip last left
            return self.flag
        raise ProgramError(f"no robot sensor for primitive {name!r}")

    def _budget_left(self) -> bool:
        return self.max_actions is None or self.actions < self.max_actions

    def _begin(self, name: str, state) -> None:
        """Start the macro for motor primitive ``name``."""
        th = state.pose[2]
        h = snap_heading(th)
        self.last_action = name
        self.actions += 1
        self._run = name in RUNS
        self._goto = None
        if name == "goto_uncleaned" and not self._start_goto(state):
            name = "forward"  # nothing reachable is left to clean, even after a new pass
        if self._goto is not None:  # _start_goto set the turn or the drive
            pass
        elif name == "flip":  # vacuum-7: the bit flips, the robot stands; a settle follows
            self.flag = not self.flag
            self._drive = None
            self.current = Settle(0)
        elif name == "forward":
            self._drive = DriveDistance(self.cell, h, self.speed)
            self.current = self._drive
        elif name == "lane_forward":  # vacuum-4: to the lane's last uncleaned cell, on its centre line
            gx, gy = self.maps.lane_target(state.pose)
            x, y, _ = state.pose
            self._drive = LaneDrive((gx - x) * math.cos(h) + (gy - y) * math.sin(h), h, (gx, gy), self.speed)
            self.current = self._drive
        elif self._run:  # forward_until_obstacle, or vacuum-7's run that also ends beside an opening
            course = h if abs(wrap(th - h)) <= AXIS_SNAP else th
            drive = OpeningDrive if name == "forward_to_opening" else DriveDistance
            self._drive = drive(RUN_CELLS * self.cell, course, self.speed)
            self.current = self._drive
        else:
            self.turns += 1
            self._drive = None
            if name == "turn_random":
                sign = 1.0 if self.rng.random() < 0.5 else -1.0
                lo, hi = RANDOM_TURN
                target = wrap(th + sign * (lo + (hi - lo) * self.rng.random()))
            else:
                target = wrap(h + (math.pi / 2 if name == "turn_left" else -math.pi / 2))
            self.current = TurnTo(target)
        self._moving = True
        self._next = None
        self.current.initialize(state)

    def _start_goto(self, state) -> bool:
        """goto_uncleaned: plan its leg (after a new pass when every reachable cell is in the
        map) and start the turn to the leg's axis, or its drive when the robot faces it
        already. False when there is nothing to plan."""
        axis, n, start = self.maps.plan(state.pose)
        if axis < 0 and self.maps.retry_blocked():  # vacuum-6: the blocked cells again first
            axis, n, start = self.maps.plan(state.pose)
        if axis < 0:
            self.maps.clear_cleaned(state.pose)
            axis, n, start = self.maps.plan(state.pose)
        if axis < 0:
            return False
        self._goto = self.maps.target(start, axis, n)
        self._lane = wrap(axis * math.pi / 2)
        if abs(wrap(self._lane - state.pose[2])) > GOTO_TURN:
            self.turns += 1
            self._drive = None
            self.current = TurnTo(self._lane)
        else:
            self._drive = self._goto_drive(state)
            self.current = self._drive
        return True

    def _goto_drive(self, state) -> DriveDistance:
        """goto_uncleaned's drive along its axis to its target, from where the robot is now."""
        gx, gy = self._goto
        x, y, _ = state.pose
        h = self._lane
        return LaneDrive((gx - x) * math.cos(h) + (gy - y) * math.sin(h), h, self._goto, self.speed)

    def _extend(self, state) -> None:
        """Flow, half a cell before the drive's end (before it brakes). With ``predict``: walk
        on now, reading the sensors for the end point (the maps there, the clearance ahead
        less the distance still to go); a forward moves the target on by a cell, anything
        else starts when the drive ends. Without: only a forward reached with no sensor
        between does that."""
        d = self._drive
        x, y, _ = state.pose
        c, s = math.cos(d.heading), math.sin(d.heading)
        travelled = (x - d.start[0]) * c + (y - d.start[1]) * s
        if not (d.distance - travelled <= self.cell / 2 and self._budget_left()):
            return
        if self.predict:
            rem = d.distance - travelled
            at = (d.start[0] + d.distance * math.cos(d.heading), d.start[1] + d.distance * math.sin(d.heading))
            name = self._walk.try_next(lambda n: self.sense(n, at=at, ahead=self.ahead + rem), None)
        else:
            name = self._walk.try_next(self.sense, (), want="forward")
        if name == "forward":
            self.last_action = "forward"
            self.actions += 1
            d.distance += self.cell
        elif name is not None:
            self._next = name

    # ------------------------------------------------------------------ lifecycle
    def initialize(self, state) -> None:
        self._state = state
        self._walk = Walk(self.program)
        self.current = None
        self._moving = False
        self.maps.observe(state)

    def update(self, state) -> Desire:
        self._state = state
        self.maps.observe(state)
        if self.current is None:
            if not self._budget_left():
                return Desire(speed=0.0, turn=0.0)
            self._begin(self._walk.next(self.sense), state)
        elif (self.flow and self._moving and self._drive is not None and not self._run and self._goto is None
              and self._next is None):
            self._extend(state)
        while True:
            desire = self.current.update(state)
            if not self.current.is_finished():
                return desire
            self.current.end(False)
            if not self._moving:  # the settle is over: the next macro starts next cycle
                self.current = None
                return desire
            d = self._drive
            if self._goto is not None and d is None:  # goto_uncleaned turned: now it drives
                self._drive = self._goto_drive(state)
                self.current = self._drive
                self.current.initialize(state)
                continue
            if d is not None and (self._run or self._goto is not None):  # one action per whole cell, at least one
                self.actions += max(0, min(RUN_CELLS, math.floor(d.travelled / self.cell)) - 1)
            if d is not None and self._goto is not None:
                if d.blocked or d.travelled < d.distance - self.cell / 2:
                    self.bumps += 1
                    x, y, _ = state.pose
                    self.maps.block(x + self.cell * math.cos(d.heading), y + self.cell * math.sin(d.heading))
            elif d is not None and self._run:
                if d.travelled < self.cell / 2:
                    self.bumps += 1
            elif d is not None and (d.blocked or d.travelled < d.distance - self.cell / 2):
                self.bumps += 1
            nxt, self._next = self._next, None
            if nxt is None and self.flow and self._budget_left() and self.last_action != "flip":
                nxt = self._walk.try_next(self.sense, QUICK_SENSORS)
            if nxt is not None:
                self._begin(nxt, state)
            else:
                self._moving = False
                self._drive = None
                self.current = Settle(self.settle)
                self.current.initialize(state)

    def is_finished(self) -> bool:
        return self.max_actions is not None and self.actions >= self.max_actions and self.current is None

    def end(self, interrupted: bool) -> None:
        if self.current is not None:
            self.current.end(interrupted)


def guard_of(program: Program, guard: str | None = None) -> str:
    """The guard ``program`` runs under: ``guard`` when given (checked), else its set's."""
    return program.pset.guard if guard is None else check_guard(guard)


def program_guard(program: Program, guard: str | None = None) -> Avoid:
    """The speed guard a program runs under (:func:`guard_of`): ``"sonar"``, Avoid on the
    sonar fan; ``"full"``, Avoid that also reads the front lights, remembers stalls and
    recalls the last seconds of echoes. Neither turns the robot."""
    full = guard_of(program, guard) == "full"
    return Avoid(turn=False, lights=full, bumps=full, recall=full)


def program_strategy(program: Program, seed: int = 0, guard: str | None = None, **kwargs) -> PriorityArbiter:
    """The arbiter for an evolved program: Escape, Avoid (speed guard, :func:`program_guard`),
    the program (``room``: the map that ``goto_uncleaned`` plans on)."""
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xE5]))
    kwargs.setdefault("rng", turn_random_generator(seed))
    arb = PriorityArbiter([(Escape(rng), 110), (program_guard(program, guard), 100),
                           (ProgramBehavior(program, guard=guard, **kwargs), 50)])
    return arb
