"""The continuous world: a disc robot with differential drive, sonar, light sensors, odometry
drift and vacuum coverage in a room at fine resolution (used by the virtual Pioneer and SimRobot).

See :mod:`gpvac.sim.continuous.world` for the frames and the models.
"""

from gpvac.sim.continuous._body import (LIGHT_NAMES, LIGHT_RANGES, PIONEER1_BODY, RobotBody,
                                        light_poses_for)
from gpvac.sim.continuous.world import ContinuousWorld, wrap_angle

__all__ = ["ContinuousWorld", "LIGHT_NAMES", "LIGHT_RANGES", "PIONEER1_BODY", "RobotBody",
           "light_poses_for", "wrap_angle"]
