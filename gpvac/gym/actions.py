"""The env's two action modes: velocity commands, or the vacuum macros as behaviors.

- ``continuous``: ``Box([-max_speed, -max_turn], [max_speed, max_turn])`` -- translational
  (m/s) and rotational (rad/s) velocity for one 100 ms cycle. A value outside the box is
  clipped to it (as the robot's firmware clips a command); NaN or infinity is refused.
- ``discrete``: ``Discrete(len(MACROS))``, the vacuum macros the robot runs for a GP program:
  forward one robot cell, turn left or right 90 degrees (odometry heading), forward until an
  obstacle stops the drive. A step runs the macro's behavior (``gpvac.robot.behaviors``,
  under the same Escape as a program) until it finishes, the episode's time runs out, or
  ``MACRO_CYCLES`` cycles have passed. An index outside the set is refused.
"""

from __future__ import annotations

import math

from gpvac.primitives.vacuum import ROBOT_CELL

ACTION_MODES = ("continuous", "discrete")
MACROS = ("forward", "turn_left", "turn_right", "forward_until_obstacle")
#: The longest a macro step may run (cycles of 100 ms).
MACRO_CYCLES = 600
#: forward_until_obstacle drives at most this far (m); it ends earlier where something blocks it.
LONG_DRIVE = 30.0


def macro_behavior(index: int):
    """A fresh behavior for macro ``index`` of :data:`MACROS`."""
    from gpvac.robot.behaviors import DriveDistance, TurnBy

    name = MACROS[index]
    if name == "forward":
        return DriveDistance(ROBOT_CELL)
    if name == "turn_left":
        return TurnBy(math.pi / 2, hold_speed=True)
    if name == "turn_right":
        return TurnBy(-math.pi / 2, hold_speed=True)
    return DriveDistance(LONG_DRIVE)
