"""The robot side of gpvac, robot-agnostic: the robot interface (SimRobot, PioneerRobot),
behaviors and the arbiter, the control loop, the strategies, pose correction, the situated
kernel (the control loop and behaviors compiled with numba, :mod:`gpvac.robot.situated`),
:func:`simulate` and the run metrics, deploy and its run log. The Pioneer itself (protocol codec, models, driver, firmware, emulator) is
:mod:`gpvac.robot.pioneer`.

Names load on first use; importing this package never imports pyserial (the driver imports
it when it opens a port).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "gpvac.robot.pioneer.driver": ("Pioneer",),
    "gpvac.robot.pioneer.emulator": ("VirtualPioneer",),
    "gpvac.robot.pioneer.models": ("DEFAULT_MODEL", "MODELS", "RobotModel", "get_model"),
    "control": ("LoopStats", "run_loop"),
    "interface": ("PioneerRobot", "RobotInterface", "RobotState", "SimRobot", "default_start_pose"),
    "strategies": ("STRATEGY_NAMES", "Plan", "build_strategy"),
    "deploy": ("Deployment",),
    "localize": ("Localizer",),
    "simulation": ("simulate",),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
