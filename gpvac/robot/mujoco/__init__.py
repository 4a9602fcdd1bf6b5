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
    "MujocoRobot": "robot", "MujocoWorld": "world", "INSTALL_HINT": "world", "import_mujoco": "world",
    "room_boxes": "_geometry", "merge_cells": "_geometry", "check_boxes": "_geometry",
    "world_xml": "_mjcf", "PIONEER1_PHYSICS": "_physics", "PioneerPhysics": "_physics", "SONAR_RAYS": "_physics",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
