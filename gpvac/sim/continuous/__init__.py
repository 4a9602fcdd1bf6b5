"""The continuous world: a disc robot with differential drive, sonar, light sensors, odometry
drift and vacuum coverage in a room at fine resolution (used by the virtual Pioneer and SimRobot).

See :mod:`gpvac.sim.continuous.world` for the frames and the models. Names load on first use,
so the robot's body (``PIONEER1_BODY``, ``wrap_angle``) is importable without numba.
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "_body": ("LIGHT_NAMES", "LIGHT_RANGES", "ODOMETRY_ERROR", "PIONEER1_BODY", "RobotBody", "light_poses_for", "wrap_angle"),
    "_front": ("WorldFront",),
    "world": ("ContinuousWorld", "sonar_echoes", "odometry_model", "checked_odometry_error"),
    "_raster": ("FloorMap", "room_floor"),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
