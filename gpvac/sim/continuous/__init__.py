"""The continuous world: a disc robot with differential drive, sonar, light sensors, odometry
drift and vacuum coverage in a room at fine resolution (used by the virtual Pioneer and SimRobot).

See :mod:`gpvac.sim.continuous.world` for the frames and the models. Names load on first use,
so the robot's body (``PIONEER1_BODY``, ``wrap_angle``) is importable without numba.
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "LIGHT_NAMES": "_body", "LIGHT_RANGES": "_body", "PIONEER1_BODY": "_body", "RobotBody": "_body",
    "light_poses_for": "_body", "wrap_angle": "_body", "WorldFront": "_front",
    "ContinuousWorld": "world", "sonar_echoes": "world", "odometry_model": "world",
    "checked_odometry_error": "world", "FloorMap": "_raster", "room_floor": "_raster",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
