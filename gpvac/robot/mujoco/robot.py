"""MujocoRobot: the robot interface over :class:`MujocoWorld`, beside SimRobot and PioneerRobot.

Like SimRobot it runs in lockstep: every ``wait_state`` advances MuJoCo by one 100 ms SIP
cycle under the last command, and the state carries the odometry pose (room frame), the
encoder velocities, the sonar and light readings and the stall flags, as a Pioneer's SIP does.
``world`` stays available for the truth (coverage, true pose, collisions).
"""

from __future__ import annotations

from gpvac.robot.interface import RobotInterface, RobotState
from gpvac.robot.mujoco.world import MujocoWorld
from gpvac.sim.continuous import PIONEER1_BODY


class MujocoRobot(RobotInterface):
    """The Pioneer in MuJoCo; keyword arguments beyond these go to :class:`MujocoWorld`."""

    realtime = False

    def __init__(self, room, *, seed: int = 0, start: int = 0, body=None, lighting: str = "standard",
                 **world_kwargs):
        super().__init__()
        self.room = room
        self.body = body or PIONEER1_BODY
        self.world = MujocoWorld(room, self.body, seed=seed, start=start, lighting=lighting, **world_kwargs)
        self._started = False
        self._cycle = 0

    @property
    def start_pose(self) -> tuple[float, float, float]:
        return self.world.start_pose

    def _next_state(self, timeout: float) -> RobotState:
        w = self.world
        if self._started:
            w.step(self.cycle_time)
            self._cycle += 1
        self._started = True
        v, rot = w.velocity
        return RobotState(
            time=round(self._cycle * self.cycle_time, 9), pose=w.odom_pose, v=v, w=rot,
            sonar=w.sonar(), sonar_poses=self.body.sonar_poses, lights=w.lights(),
            stall=w.stalled, radius=self.body.radius, sonar_max_range=self.body.sonar_max_range,
            battery=None, cycle=self._cycle, light_range=w.light_range)

    def _send(self, v: float, w: float) -> None:
        self.world.set_command(v, w)
