"""The ``vacuum`` primitive sets: a robot one cell wide on a grid of robot-width cells.

- ``vacuum-1`` is the seed paper's pool: one-cell moves, quarter turns, cell sensors.
- ``vacuum-3`` is vacuum-2 plus ``goto_uncleaned``: the first leg of a shortest path to the
  nearest cell not yet cleaned, planned on the room map and the robot's cleaned-cell map (a
  map-based move, as boustrophedon's planner uses the map; see ``_goto_plan``).
- ``vacuum-2`` keeps every vacuum-1 primitive (same names, same opcodes) and adds two moves
  that a small tree needs to cover a room the way the robot's hand-designed strategies do:
  ``forward_until_obstacle`` (a straight run to the next obstacle: lanes and bouncing) and
  ``turn_random`` (random bounce's turn).
- ``vacuum-4`` is vacuum-3 plus the parts of a planner, for evolution to compose rather than
  one move that is the whole planner: ``lane_forward`` (a lane drive that ends where the
  floor ahead is already cleaned, or at an obstacle) and the map sensors
  ``if_cleaned_left`` / ``if_cleaned_right`` (the neighbouring lane, one cell across, is in
  the cleaned-cell map). A boustrophedon sweep is four of them and two turns; the hand-written
  programs ``experiments/programs/*vacuum4*`` measure what such compositions are worth.
- ``vacuum-5`` is vacuum-4's primitives (same names, opcodes and grid meaning) run on the
  robot under the full speed guard (``guard = "full"``): the Avoid that keeps every macro off
  obstacles also reads the front light modules, remembers a wheel stall where it happened and
  recalls the echoes of the last two seconds, as the hand strategies' guards do; and, since
  that guard stops at a touch, ``goto_uncleaned`` drives through a two-cell passage (a door)
  on a lane near its middle (``GOTO_DOOR_SHIFT``) instead of 0.04 m off one frame. Under the
  sonar-only guard of vacuum-1..4, ``goto_uncleaned`` alone touches an obstacle about 25 times
  in 20 minutes; a pool whose parts collide that often rewards whatever avoids the collisions,
  not what covers the floor (docs/study.md).
- ``vacuum-6`` is vacuum-5 (the same primitives, names and guard) with a ``goto_uncleaned``
  that tries the cells its drives were blocked at again, up to ``GOTO_RETRIES`` times, before
  it starts a new pass. On the robot a drive blocked in a door marks the cell beyond it
  blocked; once the rest of the reachable floor is in the cleaned map, vacuum-5's move starts
  a new pass, which forgets the cleaned map too and sends the robot over floor it has already
  swept before it tries the door again. The grid meaning is vacuum-5's: the grid has no
  blocked cells. It has its own opcode (``GOTO_RETRYING``) so that an encoded program says
  which move it makes.
- ``vacuum-7`` is vacuum-2 (the reactive pool: no map move, the sonar guard) plus the two
  things a vacuum-2 program could not hold of North/South's lead over a plain lane sweep
  (docs/study.md, round 13), as parts to compose: ``forward_to_opening``,
  ``forward_until_obstacle``'s run that also ends beside an opening in a wall it was passing
  (a door, the end of a piece of furniture), so that a program can turn through it; and one
  bit of memory, ``flip`` and ``if_flag``, so that a program can hold a mode (which pass it is
  on, which way its next lane turn goes).

Nothing here needs an absolute map position: every sensor is something the Pioneer can
sense with its sonar, its light sensors, its odometry heading, or a cleaned-cell map kept
from its own pose estimate.

The ``robot`` sentence of each primitive is what ``gpvac.robot.strategies.evolved``
(``ProgramBehavior``) and its numba twin ``gpvac.robot.situated`` do; the numbers in those
sentences are the constants below, which both executors import (one fact, one place).
Execution on the robot (every pool): each motor primitive is a macro run under Escape and
an Avoid speed guard (the set's ``guard``); a macro ends with a settle of ``SETTLE_CYCLES``
cycles standing still unless the next motor node is reached reading no sonar sensor (then it starts at once), and
a ``forward`` that follows a ``forward`` with no sonar read between extends the drive by a
cell without braking (flow); half a cell before a ``forward`` ends, the walk reads the next
sensors as predicted for the drive's end point (predict). The program's grid meaning is
unchanged by this: the same sensors are read at the same nodes, only earlier.
"""

import math

import numpy as np

from gpvac.body import CELL, RADIUS
from gpvac.primitives._table import CONTROL, MOTOR, SENSOR, Primitive, PrimitiveSet

# Opcodes are part of the set's version: change one and bump the version. Motor primitives
# have opcodes below 10, sensors 10..19, control 20 and up (the kernels dispatch on ranges).
FORWARD, TURN_LEFT, TURN_RIGHT = 0, 1, 2
FORWARD_UNTIL_OBSTACLE, TURN_RANDOM = 3, 4  # vacuum-2
GOTO_UNCLEANED = 5  # vacuum-3
LANE_FORWARD = 6  # vacuum-4
GOTO_RETRYING = 7  # vacuum-6: goto_uncleaned that retries blocked cells before a new pass
FORWARD_TO_OPENING, FLIP = 8, 9  # vacuum-7
#: ``goto_uncleaned``'s opcodes in any set (vacuum-3..5's, and vacuum-6's that retries blocked cells).
GOTO_OPCODES = (GOTO_UNCLEANED, GOTO_RETRYING)
IF_OBSTACLE_AHEAD, IF_OBSTACLE_LEFT, IF_OBSTACLE_RIGHT = 10, 11, 12
IF_CLEANED_AHEAD, IF_PASSED_OBSTACLE_LEFT, IF_FACING_NORTH = 13, 14, 15
IF_CLEANED_LEFT, IF_CLEANED_RIGHT = 16, 17  # vacuum-4
IF_FLAG = 18  # vacuum-7
PROG2, PROG3 = 20, 21
MOTOR_OPCODES_BELOW = 10

# ---------------------------------------------------------------- robot facts (m, rad)
#: One grid cell on the robot: the Pioneer 1's width, the length of a ``forward``.
ROBOT_CELL = CELL
#: ``if_obstacle_ahead`` reads true when the free path ahead is shorter than this.
AHEAD_CLEARANCE = 0.15
#: ``if_obstacle_left/right`` read true when the side gap is shorter than this.
SIDE_GAP = 0.25
#: ``if_facing_north``: the odometry heading within this of room-frame north (+y).
NORTH_TOLERANCE = math.pi / 4
#: Cycles (100 ms) a macro stands still before the next sonar sensor is read.
SETTLE_CYCLES = 3
#: ``forward_until_obstacle`` moves at most this many cells (grid) / cell lengths (robot).
RUN_CELLS = 32
#: ``forward_until_obstacle`` on the robot holds the nearest room axis when the heading is
#: within this of one, else the heading it has (after ``turn_random`` or an Escape).
AXIS_SNAP = 0.10
#: ``turn_random`` on the robot: a turn by an angle drawn uniformly from this range, to a
#: side drawn with even odds (random bounce's turn).
RANDOM_TURN = (math.pi / 2, math.pi)
#: ``goto_uncleaned`` on the robot turns in place first when the bearing to its target is
#: more than this off the heading, and otherwise steers onto it while it drives.
GOTO_TURN = 0.25
#: ``goto_uncleaned`` on the robot keeps this much clearance (m) from a side where the map has
#: an obstacle; it drives to its target cell's centre moved ``GOTO_OFFSET`` from that side (the
#: body's radius and that clearance, less half a cell: 0.06 m), so that it sweeps along walls and
#: furniture without rubbing them.
GOTO_CLEARANCE = 0.04
GOTO_OFFSET = RADIUS + GOTO_CLEARANCE - CELL / 2
#: Under the full guard (vacuum-5) a leg through a passage two cells wide (a door) runs this far
#: from the cell centre towards the passage's middle instead (half a cell, less 0.02 m so that
#: the robot's centre stays in its cell): 0.18 m clear of both frames instead of 0.04 m of one,
#: because the full guard stops at a touch where the sonar guard scraped through.
GOTO_DOOR_SHIFT = CELL / 2 - 0.02
#: vacuum-6's ``goto_uncleaned`` on the robot: when no reachable cell is left uncleaned, the
#: cells its drives were blocked at fewer than this many times since the last new pass are
#: planned through again before a new pass forgets the cleaned map (screened on validation
#: rooms with 2, 3, 5, 8 and no limit; docs/study.md, round 12).
GOTO_RETRIES = 3
#: ``goto_uncleaned``'s drive on the robot holds its room axis and steers onto its lane (the
#: line through its target along the axis): this many rad per metre off the lane, at most
#: ``LANE_MAX`` rad.
LANE_GAIN, LANE_MAX = 1.5, 0.35
#: ``forward_to_opening`` on the robot (North/South's door watch, on both sides): a side whose
#: gap is under ``OPENING_WALL`` (m) is a wall; once a wall has been beside the robot for
#: ``OPENING_WALL_FOR`` of travel, the same side seeing nothing within ``OPENING_GAP`` for
#: ``OPENING_FOR`` of travel is an opening, and the run ends there.
OPENING_WALL, OPENING_WALL_FOR, OPENING_GAP, OPENING_FOR = 0.5, 0.30, 1.0, 0.35



def turn_random_generator(world_seed: int) -> np.random.Generator:
    """The generator of a program's ``turn_random`` turns on the robot for a world seed (its
    own stream: Escape's and the world's draws do not depend on whether a program has one)."""
    return np.random.default_rng(np.random.SeedSequence([int(world_seed), 0x7A]))


_FORWARD_ROBOT = (f"Drive one cell ({ROBOT_CELL:.2f} m) along the nearest room axis holding the heading; "
                  "Avoid (higher priority) slows it near obstacles and it stops 0.06 m short of one; "
                  "a stall or a move under half a cell counts as a bump. Forwards that follow one another "
                  "with no sonar sensor read between are one drive that does not brake between cells.")
_SIDE_GRID = "If the cell to the {side} is an obstacle run the first branch, else the second."
_SIDE_ROBOT = ("The gap beside the robot's {side} side (sonar echoes beside the body, a lit {side} light "
               f"module) is under {SIDE_GAP:.2f} m.")
_TURN_ROBOT = ("Turn in place to the next room axis {sign}90 degrees from the nearest one (odometry "
               "heading, within 0.03 rad).")

_VACUUM1 = (
    Primitive("forward", 0, FORWARD, MOTOR,
              "Move one cell ahead and vacuum it. Into an obstacle it is a bump: no move, counted.",
              _FORWARD_ROBOT),
    Primitive("turn_left", 0, TURN_LEFT, MOTOR,
              "Turn 90 degrees counter-clockwise in place.", _TURN_ROBOT.format(sign="+")),
    Primitive("turn_right", 0, TURN_RIGHT, MOTOR,
              "Turn 90 degrees clockwise in place.", _TURN_ROBOT.format(sign="-")),
    Primitive("if_obstacle_ahead", 2, IF_OBSTACLE_AHEAD, SENSOR,
              "If the cell ahead is an obstacle run the first branch, else the second.",
              f"The free path ahead of the robot's body (front sonar echoes, a lit front light module, "
              f"a stall) is shorter than {AHEAD_CLEARANCE:.2f} m."),
    Primitive("if_obstacle_left", 2, IF_OBSTACLE_LEFT, SENSOR, _SIDE_GRID.format(side="left"),
              _SIDE_ROBOT.format(side="left")),
    Primitive("if_obstacle_right", 2, IF_OBSTACLE_RIGHT, SENSOR, _SIDE_GRID.format(side="right"),
              _SIDE_ROBOT.format(side="right")),
    Primitive("if_cleaned_ahead", 2, IF_CLEANED_AHEAD, SENSOR,
              "If the cell ahead was already vacuumed run the first branch, else the second.",
              f"The {ROBOT_CELL:.2f} m cell ahead along the nearest room axis is in the cleaned-cell map "
              "(cells the robot's centre has visited, kept from the pose estimate)."),
    Primitive("if_passed_obstacle_left", 2, IF_PASSED_OBSTACLE_LEFT, SENSOR,
              "The paper's trigger: the cell behind-left is an obstacle and the cell to the left "
              "is floor (the robot has just passed an object on its left).",
              f"The left gap is at least {SIDE_GAP:.2f} m now and the obstacle-evidence map (cells where "
              "sonar echoes landed, from the pose estimate) marks the cell behind-left."),
    Primitive("if_facing_north", 2, IF_FACING_NORTH, SENSOR,
              "If the robot faces north run the first branch, else the second.",
              f"The odometry heading is within {math.degrees(NORTH_TOLERANCE):.0f} degrees of room-frame "
              "north (+y, up on the room's map), whatever the start heading."),
    Primitive("prog2", 2, PROG2, CONTROL, "Run both branches in order.", "Sequencing."),
    Primitive("prog3", 3, PROG3, CONTROL, "Run three branches in order.", "Sequencing."),
)

VACUUM = PrimitiveSet(
    name="vacuum",
    version=1,
    doc="Koza-style vacuuming primitives: move/turn actions, sensor if-then-else, sequencing.",
    primitives=_VACUUM1,
)

VACUUM2 = PrimitiveSet(
    name="vacuum",
    version=2,
    doc="vacuum-1 plus a straight run to the next obstacle and random bounce's turn.",
    primitives=_VACUUM1[:3] + (
        Primitive("forward_until_obstacle", 0, FORWARD_UNTIL_OBSTACLE, MOTOR,
                  f"Move ahead cell by cell, vacuuming, until the cell ahead is an obstacle or "
                  f"{RUN_CELLS} cells are moved; each cell moved is one action of the budget. With an "
                  "obstacle ahead already it is a bump (one action, no move), as forward.",
                  f"One continuous drive of up to {RUN_CELLS} cells ({RUN_CELLS * ROBOT_CELL:.1f} m) "
                  f"holding the nearest room axis (or, when the heading is more than {AXIS_SNAP:.2f} rad "
                  "off every axis, the heading it has), slowed by obstacles and ended 0.06 m short of "
                  "one (or by a stall); one action per whole cell driven (at least one)."),
        Primitive("turn_random", 0, TURN_RANDOM, MOTOR,
                  "Turn 90 degrees left, 90 degrees right or 180 degrees, each with probability "
                  "1/3, drawn from the fitness case's random stream (deterministic per case).",
                  f"Turn in place by an angle drawn uniformly from {math.degrees(RANDOM_TURN[0]):.0f} to "
                  f"{math.degrees(RANDOM_TURN[1]):.0f} degrees to a side drawn with even odds (random "
                  "bounce's turn), from the program's own generator seeded by the world seed; it "
                  "leaves the room axes, which forward and the turns snap back to."),
    ) + _VACUUM1[3:],
)

_GOTO = Primitive(
    "goto_uncleaned", 0, GOTO_UNCLEANED, MOTOR,
    "Face the first move of a shortest path (through free cells) to the nearest cell not yet "
    "vacuumed (ties: ahead, left, right, back), turning by quarter turns (one action each), and "
    "move along it cell by cell (one action each): the path's straight first leg, and when the "
    f"path is that one leg, on through free unvacuumed cells, at most {RUN_CELLS} cells. With "
    "every reachable cell vacuumed it is a forward.",
    f"The same plan on the robot's {ROBOT_CELL:.2f} m cell maps from the pose estimate (the room "
    "map's free cells less those where this drive was blocked since the last new pass; the "
    "cleaned-cell map). The robot turns in place to the leg's room axis when it is more than "
    f"{GOTO_TURN:.2f} rad off, then drives along the axis to the leg's last cell under Avoid, "
    f"steering onto the leg's lane: the cells' centre line, moved {GOTO_OFFSET:.2f} m away from "
    "a side where the map has an obstacle beside the leg (the body is wider than a cell). The "
    "drive ends 0.06 m short of an obstacle or on a stall; one that ends over half a cell short "
    "marks the cell ahead blocked and counts a bump. With every reachable cell in the cleaned "
    "map, both maps start afresh (a new pass) and the plan is made again; one action per whole "
    "cell driven (at least one).")

VACUUM3 = PrimitiveSet(
    name="vacuum",
    version=3,
    doc="vacuum-2 plus goto_uncleaned, a map-based move to the nearest cell not yet vacuumed.",
    primitives=VACUUM2.primitives[:5] + (_GOTO,) + VACUUM2.primitives[5:],
)

_LANE = Primitive(
    "lane_forward", 0, LANE_FORWARD, MOTOR,
    "A lane drive: move one cell ahead, vacuuming (into an obstacle it is a bump, as forward), "
    "then on, cell by cell, while the cell ahead is free and not yet vacuumed, at most "
    f"{RUN_CELLS} cells; each cell moved is one action of the budget.",
    "One continuous drive along the nearest room axis (heading hold, as forward) of n cells: 1, "
    "and one more for each next cell ahead that is not in the cleaned-cell map (counted from "
    f"the map when the drive starts, at most {RUN_CELLS}); Avoid slows it near obstacles, it "
    "ends 0.06 m short of one or on a stall; one action per whole cell driven (at least one), "
    "a drive of under half a cell counts a bump.")
_SIDE_CLEANED_GRID = "If the cell to the {side} (the next lane) was already vacuumed run the first branch, else the second."
_SIDE_CLEANED_ROBOT = (f"The {ROBOT_CELL:.2f} m cell beside the robot's {{side}} (one cell across the nearest room "
                       "axis: the next lane) is in the cleaned-cell map (from the pose estimate; no sonar "
                       "read, so it does not stop a flowing drive).")

VACUUM4 = PrimitiveSet(
    name="vacuum",
    version=4,
    doc="vacuum-3 plus a lane drive that stops at cleaned floor and the cleaned-lane sensors left and right.",
    primitives=VACUUM3.primitives[:6] + (_LANE,) + VACUUM3.primitives[6:12] + (
        Primitive("if_cleaned_left", 2, IF_CLEANED_LEFT, SENSOR, _SIDE_CLEANED_GRID.format(side="left"),
                  _SIDE_CLEANED_ROBOT.format(side="left")),
        Primitive("if_cleaned_right", 2, IF_CLEANED_RIGHT, SENSOR, _SIDE_CLEANED_GRID.format(side="right"),
                  _SIDE_CLEANED_ROBOT.format(side="right")),
    ) + VACUUM3.primitives[12:],
)

_GOTO5 = Primitive(
    _GOTO.name, _GOTO.arity, _GOTO.opcode, _GOTO.kind, _GOTO.doc,
    _GOTO.robot + f" Under the full guard (vacuum-5), where a cell of the leg also has an obstacle two cells "
    f"over on its free side (a passage two cells wide, as a door is), the lane moves {GOTO_DOOR_SHIFT:.2f} m "
    "towards the passage's middle instead.")

VACUUM5 = PrimitiveSet(
    name="vacuum",
    version=5,
    doc="vacuum-4's primitives under the full speed guard on the robot (front lights, stall memory, "
        "two seconds of recalled echoes), goto_uncleaned's lanes centred in doors.",
    primitives=tuple(_GOTO5 if p.name == _GOTO.name else p for p in VACUUM4.primitives),
    guard="full",
)

_GOTO6 = Primitive(
    _GOTO.name, _GOTO.arity, GOTO_RETRYING, _GOTO.kind, _GOTO.doc,
    _GOTO5.robot + f" When no reachable cell is left uncleaned, the cells where a drive was blocked fewer than "
    f"{GOTO_RETRIES} times since the last new pass are free to the plan again, and the plan is made again "
    "from the same cleaned-cell map; only if that finds nothing either does a new pass start.")

VACUUM6 = PrimitiveSet(
    name="vacuum",
    version=6,
    doc="vacuum-5 with a goto_uncleaned that tries the cells it was blocked at again before a new pass.",
    primitives=tuple(_GOTO6 if p.name == _GOTO.name else p for p in VACUUM5.primitives),
    guard="full",
)

_OPENING = Primitive(
    "forward_to_opening", 0, FORWARD_TO_OPENING, MOTOR,
    f"forward_until_obstacle's run (one action per cell, at most {RUN_CELLS} cells; into an "
    "obstacle a bump) that also ends in the first cell with a free cell beside it on a side "
    "that had an obstacle beside a cell the run moved from (beside an opening in a wall it "
    "was passing).",
    "forward_until_obstacle's drive, watching both sides as it drives (the side gap of "
    f"if_obstacle_left/right): a side under {OPENING_WALL:.1f} m is a wall; after a wall for "
    f"{OPENING_WALL_FOR:.2f} m of travel, the same side clear beyond {OPENING_GAP:.1f} m for "
    f"{OPENING_FOR:.2f} m of travel (a gap between them starts that count again) is an "
    "opening, and the drive ends there; one action per whole cell driven (at least one).")

_FLIP = Primitive(
    "flip", 0, FLIP, MOTOR,
    "Flip the program's one bit of memory (clear when the run starts): one action, no move.",
    "Flip the bit; the robot stands still: the macro ends at once, with a settle (it never flows "
    "into the next macro, so a program of flips alone still gives each its cycles).")
_IF_FLAG = Primitive(
    "if_flag", 2, IF_FLAG, SENSOR,
    "If the memory bit is set run the first branch, else the second (memory, not a sensor: "
    "sensor noise never flips it).",
    "The bit that flip last left (no sonar read, so it does not stop a flowing drive).")

VACUUM7 = PrimitiveSet(
    name="vacuum",
    version=7,
    doc="vacuum-2 plus forward_to_opening (a run that also ends beside an opening in a wall it passes) "
        "and one bit of memory (flip, if_flag).",
    primitives=VACUUM2.primitives[:5] + (_OPENING, _FLIP) + VACUUM2.primitives[5:11] + (_IF_FLAG,)
    + VACUUM2.primitives[11:],
)
