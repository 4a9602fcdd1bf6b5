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
#: Half-angle of a sonar transducer's beam (rad): +-15 degrees, the usual figure for the
#: Polaroid 6500 transducers Pioneers carry. The driver tells the pose corrector this beam, the
#: virtual Pioneer and MuJoCo sense with it; the continuous world's default is one ray (0).
SONAR_BEAM = math.radians(15.0)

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


def check_sonar_cone(value, what: str = "sonar_cone") -> float:
    """``value`` as a sonar beam's half-angle (rad, in [0, pi/2)); ValueError naming ``what``."""
    try:
        cone = float(value)
    except (TypeError, ValueError):
        cone = math.nan
    if not (math.isfinite(cone) and 0 <= cone < math.pi / 2):
        raise ValueError(f"{what} must be a half-angle in [0, pi/2) radians, got {value!r}")
    return cone
