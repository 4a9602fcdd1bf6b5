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
    "Pioneer": "gpvac.robot.pioneer.driver", "VirtualPioneer": "gpvac.robot.pioneer.emulator",
    "DEFAULT_MODEL": "gpvac.robot.pioneer.models", "MODELS": "gpvac.robot.pioneer.models",
    "RobotModel": "gpvac.robot.pioneer.models", "get_model": "gpvac.robot.pioneer.models",
    "LoopStats": "control", "run_loop": "control",
    "PioneerRobot": "interface", "RobotInterface": "interface", "RobotState": "interface",
    "SimRobot": "interface", "default_start_pose": "interface",
    "STRATEGY_NAMES": "strategies", "Plan": "strategies", "build_strategy": "strategies",
    "Deployment": "deploy",
    "Localizer": "localize",
    "simulate": "simulation",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
