"""Evolved programs on the robot: a vacuum program compiled to a behavior object.

Rules:
- The program runs with the grid simulator's semantics: its root runs again and again; each
  motor primitive is one *macro action*; an ``if_*`` primitive reads its sensor at the moment
  the interpreter reaches it (the robot standing still between macros) and runs one branch.
- The prefix node list is walked by a small interpreter (a generator over node indices);
  nothing is ever compiled from text, evaluated or imported.
- What each primitive means on the robot is written once, in the primitive table
  (``Primitive.robot``, :mod:`gpvac.primitives.vacuum`); :data:`MACROS` and :data:`SENSORS`
  below implement exactly those sentences, and a program whose set has a primitive without a
  robot implementation is refused.

Macro actions (each a behavior, run under a higher-priority speed guard, Avoid):
``forward`` drives one cell (0.40 m) along the nearest room axis with heading hold, stopped
short by obstacles (a stall or a move under half a cell counts as a bump); ``turn_left`` /
``turn_right`` turn in place to the next room axis (+-90 degrees, odometry heading). Every
macro ends with a settle of ``settle`` cycles standing still, so the sonar is fresh when the
next sensor is read.

Sensors: ``if_obstacle_ahead`` -- the free path ahead (front sonar fan, front light modules)
is shorter than ``ahead`` (0.15 m: a forward with less room left still vacuums up to the
obstacle and counts as a bump); ``if_obstacle_left/right`` -- the side
gap (side sonar, 30-degree sonar, side light modules) is under ``side`` (0.25 m);
``if_cleaned_ahead`` -- the cell ahead is in the cleaned-cell map (cells the robot's centre
has visited, from the pose estimate); ``if_passed_obstacle_left`` -- the left is clear now
and the obstacle-evidence map (cells where sonar echoes landed, from the pose estimate) marks
the cell behind-left; ``if_facing_north`` -- the odometry heading is within 45 degrees of
north.
"""

from __future__ import annotations

import math

from gpvac.errors import ProgramError
from gpvac.primitives import Program
from gpvac.robot.behaviors import (CRUISE, Avoid, Behavior, Desire, DriveDistance, Escape, PriorityArbiter,
                                   Sequence, Settle, TurnTo)
from gpvac.robot.behaviors._sensing import (clearance_ahead, clearance_side, echo_points_world,
                                            snap_heading, wrap)

CELL = 0.40
MACROS = ("forward", "turn_left", "turn_right")
SENSORS = ("if_obstacle_ahead", "if_obstacle_left", "if_obstacle_right", "if_cleaned_ahead",
           "if_passed_obstacle_left", "if_facing_north")
CONTROLS = ("prog2", "prog3")


def check_robot_support(program: Program) -> None:
    """Refuse a program whose primitive set has primitives with no robot implementation."""
    known = set(MACROS) | set(SENSORS) | set(CONTROLS)
    missing = [p.name for p in program.pset.primitives if p.name not in known]
    if missing:
        raise ProgramError(f"primitive set {program.pset.id} has primitives the robot cannot run: "
                           f"{', '.join(missing)} (only the vacuum set runs on the robot)")


def _skip(nodes, i: int) -> int:
    need = 1
    while need:
        need += nodes[i].arity - 1
        i += 1
    return i


def actions(program: Program, sense):
    """Yield the program's motor primitives in execution order, forever (root repeated).

    ``sense(name) -> bool`` is called when the walk reaches a sensor node.
    """
    nodes = program.nodes

    def run(i: int):
        node = nodes[i]
        if node.arity == 0:
            yield node.name
            return i + 1
        if node.name in CONTROLS:
            j = i + 1
            for _ in range(node.arity):
                j = yield from run(j)
            return j
        then_end = _skip(nodes, i + 1)
        else_end = _skip(nodes, then_end)
        if sense(node.name):
            yield from run(i + 1)
        else:
            yield from run(then_end)
        return else_end

    while True:
        yield from run(0)


class GridMaps:
    """The robot's own cell maps, kept from the pose estimate: cleaned cells and cells where
    sonar echoes landed (obstacle evidence)."""

    def __init__(self, cell: float = CELL, evidence_range: float = 1.2):
        self.cell = cell
        self.evidence_range = evidence_range
        self.cleaned: set[tuple[int, int]] = set()
        self.evidence: dict[tuple[int, int], int] = {}

    def key(self, x: float, y: float) -> tuple[int, int]:
        return (int(math.floor(x / self.cell)), int(math.floor(y / self.cell)))

    def observe(self, state) -> None:
        x, y, th = state.pose
        self.cleaned.add(self.key(x, y))
        pts = echo_points_world(state)
        for px, py in pts:
            d = math.hypot(px - x, py - y)
            if d > self.evidence_range or d < 1e-6:
                continue
            k = 0.02 / d  # a little past the echo, inside the obstacle
            cell = self.key(px + (px - x) * k, py + (py - y) * k)
            self.evidence[cell] = self.evidence.get(cell, 0) + 1

    def offset(self, state, forward: float, left: float) -> tuple[int, int]:
        """The cell ``forward`` cells ahead and ``left`` cells to the left (room axes)."""
        x, y, th = state.pose
        h = snap_heading(th)
        c, s = math.cos(h), math.sin(h)
        return self.key(x + self.cell * (forward * c - left * s), y + self.cell * (forward * s + left * c))


class ProgramBehavior(Behavior):
    """A vacuum program as one behavior (see the module docstring)."""

    name = "Program"

    def __init__(self, program: Program, *, cell: float = CELL, speed: float = CRUISE, settle: int = 3,
                 ahead: float = 0.15, side: float = 0.25, max_actions: int | None = None):
        check_robot_support(program)
        self.program = program
        self.cell = cell
        self.speed = speed
        self.settle = settle
        self.ahead = ahead
        self.side = side
        self.max_actions = max_actions
        self.maps = GridMaps(cell)
        self.actions = 0
        self.bumps = 0
        self.turns = 0
        self.current: Behavior | None = None
        self.last_action = ""
        self._state = None
        self._walk = None
        self._drive: DriveDistance | None = None

    # ------------------------------------------------------------------ sensors
    def sense(self, name: str) -> bool:
        s = self._state
        if name == "if_obstacle_ahead":
            return clearance_ahead(s) < self.ahead
        if name == "if_obstacle_left":
            return clearance_side(s, 1) < self.side
        if name == "if_obstacle_right":
            return clearance_side(s, -1) < self.side
        if name == "if_cleaned_ahead":
            return self.maps.offset(s, 1, 0) in self.maps.cleaned
        if name == "if_passed_obstacle_left":
            return clearance_side(s, 1) >= self.side and self.maps.offset(s, -1, 1) in self.maps.evidence
        if name == "if_facing_north":
            return abs(wrap(s.pose[2] - math.pi / 2)) < math.pi / 4
        raise ProgramError(f"no robot sensor for primitive {name!r}")

    def _macro(self, name: str, state) -> Behavior:
        h = snap_heading(state.pose[2])
        if name == "forward":
            self._drive = DriveDistance(self.cell, h, self.speed)
            move = self._drive
        else:
            self.turns += 1
            self._drive = None
            move = TurnTo(wrap(h + (math.pi / 2 if name == "turn_left" else -math.pi / 2)))
        return Sequence(move, Settle(self.settle), name=name)

    # ------------------------------------------------------------------ lifecycle
    def initialize(self, state) -> None:
        self._state = state
        self._walk = actions(self.program, self.sense)
        self.current = None
        self.maps.observe(state)

    def update(self, state) -> Desire:
        self._state = state
        self.maps.observe(state)
        if self.current is None:
            if self.max_actions is not None and self.actions >= self.max_actions:
                return Desire(speed=0.0, turn=0.0)
            self.last_action = next(self._walk)
            self.actions += 1
            self.current = self._macro(self.last_action, state)
            self.current.initialize(state)
        desire = self.current.update(state)
        if self.current.is_finished():
            self.current.end(False)
            if self._drive is not None and (self._drive.blocked or self._drive.travelled < self.cell / 2):
                self.bumps += 1
            self.current = None
        return desire

    def is_finished(self) -> bool:
        return self.max_actions is not None and self.actions >= self.max_actions and self.current is None

    def end(self, interrupted: bool) -> None:
        if self.current is not None:
            self.current.end(interrupted)


def program_strategy(program: Program, seed: int = 0, **kwargs) -> PriorityArbiter:
    """The arbiter for an evolved program: Escape, Avoid (speed guard), the program."""
    import numpy as np

    rng = np.random.default_rng(np.random.SeedSequence([seed, 0xE5]))
    arb = PriorityArbiter([(Escape(rng), 110), (Avoid(turn=False), 100),
                           (ProgramBehavior(program, **kwargs), 50)])
    return arb
