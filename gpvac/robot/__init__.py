"""The robot side of gpvac: the P2OS codec, robot models, the Pioneer driver, the emulator.

Importing this package never imports pyserial (the driver imports it when it opens a port).
"""

from gpvac.robot.driver import Pioneer
from gpvac.robot.emulator import VirtualPioneer
from gpvac.robot.models import DEFAULT_MODEL, MODELS, RobotModel, get_model
from gpvac.robot.control import LoopStats, run_loop
from gpvac.robot.interface import PioneerRobot, RobotInterface, SimRobot
from gpvac.robot.strategies import STRATEGY_NAMES, Plan, build_strategy
from gpvac.robot.deploy import Deployment, deploy
