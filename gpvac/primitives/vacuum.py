"""The ``vacuum`` primitive set (version 1): a robot one cell wide on a grid of robot-width cells.

Nothing here needs an absolute map position: every sensor is something the Pioneer can
sense with its sonar, its light sensors, its odometry heading, or a cleaned-cell map kept
from its own pose estimate.
"""

from gpvac.primitives._table import CONTROL, MOTOR, SENSOR, Primitive, PrimitiveSet, register

# Opcodes are part of the set's version: change one and bump the version.
FORWARD, TURN_LEFT, TURN_RIGHT = 0, 1, 2
IF_OBSTACLE_AHEAD, IF_OBSTACLE_LEFT, IF_OBSTACLE_RIGHT = 10, 11, 12
IF_CLEANED_AHEAD, IF_PASSED_OBSTACLE_LEFT, IF_FACING_NORTH = 13, 14, 15
PROG2, PROG3 = 20, 21

VACUUM = register(PrimitiveSet(
    name="vacuum",
    version=1,
    doc="Koza-style vacuuming primitives: move/turn actions, sensor if-then-else, sequencing.",
    primitives=(
        Primitive("forward", 0, FORWARD, MOTOR,
                  "Move one cell ahead and vacuum it. Into an obstacle it is a bump: no move, counted.",
                  "Drive one robot width (0.40 m) ahead holding the heading; Avoid (higher priority) "
                  "stops it short of obstacles; a stall or a short move counts as a bump."),
        Primitive("turn_left", 0, TURN_LEFT, MOTOR,
                  "Turn 90 degrees counter-clockwise in place.",
                  "Turn in place by +90 degrees (odometry heading), then settle."),
        Primitive("turn_right", 0, TURN_RIGHT, MOTOR,
                  "Turn 90 degrees clockwise in place.",
                  "Turn in place by -90 degrees (odometry heading), then settle."),
        Primitive("if_obstacle_ahead", 2, IF_OBSTACLE_AHEAD, SENSOR,
                  "If the cell ahead is an obstacle run the first branch, else the second.",
                  "Front sonars (or a front light sensor) read less than one cell plus margin."),
        Primitive("if_obstacle_left", 2, IF_OBSTACLE_LEFT, SENSOR,
                  "If the cell to the left is an obstacle run the first branch, else the second.",
                  "Left side sonar or left light sensors see an object within one cell."),
        Primitive("if_obstacle_right", 2, IF_OBSTACLE_RIGHT, SENSOR,
                  "If the cell to the right is an obstacle run the first branch, else the second.",
                  "Right side sonar or right light sensors see an object within one cell."),
        Primitive("if_cleaned_ahead", 2, IF_CLEANED_AHEAD, SENSOR,
                  "If the cell ahead was already vacuumed run the first branch, else the second.",
                  "Looks up the cell ahead in a cleaned-cell map kept from the pose estimate."),
        Primitive("if_passed_obstacle_left", 2, IF_PASSED_OBSTACLE_LEFT, SENSOR,
                  "The paper's trigger: the cell behind-left is an obstacle and the cell to the left "
                  "is floor (the robot has just passed an object on its left).",
                  "Left sonar/light saw an object on the previous cell and sees none now."),
        Primitive("if_facing_north", 2, IF_FACING_NORTH, SENSOR,
                  "If the robot faces north run the first branch, else the second.",
                  "Odometry heading within 45 degrees of the start heading's north."),
        Primitive("prog2", 2, PROG2, CONTROL, "Run both branches in order.", "Sequencing."),
        Primitive("prog3", 3, PROG3, CONTROL, "Run three branches in order.", "Sequencing."),
    ),
))
