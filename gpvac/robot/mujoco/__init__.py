"""The Pioneer 1 in MuJoCo: a second, independent physics for every strategy and program.

:class:`MujocoRobot` is a robot interface like SimRobot, over :class:`MujocoWorld` (the room
extruded to boxes by :func:`room_boxes`, the robot's MJCF by :func:`world_xml`, its physical
estimates in :data:`PIONEER1_PHYSICS`). MuJoCo is an optional extra (``pip install -e
'.[mujoco]'``): this package imports without it, and building a world without it raises a
SimError that says how to install it.
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "robot": ("MujocoRobot",),
    "world": ("MujocoWorld", "INSTALL_HINT", "import_mujoco"),
    "_geometry": ("room_boxes", "merge_cells", "check_boxes"),
    "_mjcf": ("world_xml",),
    "_physics": ("PIONEER1_PHYSICS", "PioneerPhysics", "SONAR_RAYS"),
}


__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
