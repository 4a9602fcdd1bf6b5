"""The seed paper's robot, defined once: the Pioneer 1's size and speeds, and what gpvac
derives from them (the grid cell, the lane spacing, the strategies' cruise and turn rate).

Every layer needs these numbers and the sim layer may not import the robot layer, so they
live here, at the base of the stack, and everything else imports them:
``gpvac.sim.continuous.PIONEER1_BODY`` (the continuous world's disc), the Pioneer 1
``RobotModel`` (``gpvac.robot.pioneer.models.PIONEER1``), the room grid's default cell
(``gpvac.sim.room.DEFAULT_CELL_SIZE``), the robot meaning of a GP ``forward``
(``gpvac.primitives.vacuum.ROBOT_CELL``), the behaviours' cruise speed and turn rate
(``gpvac.robot.behaviors``) and the lanes of North/South, Concentric Squares and
boustrophedon.

Sources: ARIA's ``pion1m.p`` (RobotRadius 220 mm, width 400 mm, length 500 mm, MaxVelocity
400 mm/s, MaxRVelocity 100 deg/s; ``shared/reference/pioneer-p2os.md`` section 6). The
cruise speed and the turn rate are gpvac's choices for the strategies, within those limits.
Units: m, m/s, rad/s.
"""

from __future__ import annotations

import math

# ---------------------------------------------------------------- the Pioneer 1 (pion1m.p)
#: Radius of the disc the robot is modelled as (m).
RADIUS = 0.22
#: Width and length of the robot's body (m).
WIDTH = 0.40
LENGTH = 0.50
#: Top translational and rotational speed (m/s, rad/s).
MAX_SPEED = 0.40
MAX_TURN_SPEED = math.radians(100)

# ---------------------------------------------------------------- how gpvac drives it
#: Cruise speed of the strategies and of the evolved programs' drives (m/s).
CRUISE = 0.30
#: Rotational speed limit of a turn in place and of heading corrections (rad/s).
TURN_RATE = 1.2

# ---------------------------------------------------------------- derived sizes
#: One grid cell: the robot's width. The room grid's default cell size, the length of a GP
#: ``forward`` on the robot, and the cleaned-cell maps of the evolved programs.
CELL = WIDTH
#: The spacing of coverage lanes (North/South, Concentric Squares, boustrophedon): one robot
#: width, so neighbouring lanes just meet.
LANE = WIDTH
