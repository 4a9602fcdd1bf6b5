"""MujocoRobot: the robot interface over :class:`MujocoWorld`, beside SimRobot and PioneerRobot.

Like SimRobot it runs in lockstep: every ``wait_state`` advances MuJoCo by one 100 ms SIP
cycle under the last command, and the state carries the odometry pose (room frame), the
encoder velocities, the sonar and light readings and the stall flags, as a Pioneer's SIP does.
``world`` stays available for the truth (coverage, true pose, collisions).
"""

from __future__ import annotations

from gpvac.robot.interface import SimRobot
from gpvac.robot.mujoco.world import MujocoWorld


class MujocoRobot(SimRobot):
    """The Pioneer in MuJoCo; keyword arguments beyond SimRobot's go to :class:`MujocoWorld`.
    Everything but the world is SimRobot's: the same lockstep cycle and the same state."""

    @staticmethod
    def _make_world(room, body, **kwargs):
        return MujocoWorld(room, body, **kwargs)
