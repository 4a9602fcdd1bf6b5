"""The robot interface the control loop talks to, with two implementations.

- :class:`SimRobot` -- the continuous world in-process, stepped in lockstep with the loop:
  every :meth:`~RobotInterface.wait_state` advances simulated time by one 100 ms cycle under
  the last command, so a run goes as fast as the CPU allows.
- :class:`PioneerRobot` -- the Pioneer driver (real robot, MobileSim, ``gpvac emulate``);
  every ``wait_state`` blocks for the next SIP (the robot's own 100 ms clock).

Both give a :class:`RobotState` in the *room frame* (x east, y north, m, from the room grid's
south-west corner; theta 0 = east, counter-clockwise). SimRobot's odometry already lives in
that frame. The Pioneer's odometry starts wherever the firmware (or emulator) puts it, so
PioneerRobot takes the known start pose (default: the room's first start pose, else the
origin facing north) and maps the odometry of the *first SIP* onto it by one rigid
transform; every later pose is that transform of the odometry. ``state.time`` is robot time:
0.1 s per cycle (per SIP), whatever the wall clock does, so an emulator running faster than
real time behaves exactly like the real robot.

Close sonar echoes get lost now and then (the reading jumps to the maximum range), so each
state also carries ``sonar_recent``: each sonar's minimum over the last ``SONAR_WINDOW`` cycles.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np

from gpvac.body import check_sonar_cone
from gpvac.errors import RobotConnectionError
from gpvac.sim.continuous import LIGHT_RANGES, PIONEER1_BODY, wrap_angle

CYCLE = 0.1
SONAR_WINDOW = 3


@dataclass(frozen=True)
class RobotState:
    """What a behavior sees in one cycle (room frame, SI units).

    ``pose`` is the robot's own estimate (odometry), never the simulator's truth. ``sonar``
    holds the latest range per transducer (m; ``sonar_max_range`` or NaN = no echo),
    ``sonar_poses`` their mountings (x forward, y left, heading) in m/rad. ``lights`` is the
    8-bit light-sensor mask, ``stall`` the (left, right) wheel stall flags, ``radius`` the
    robot's radius (m), ``battery`` volts when known. ``light_range`` is the detection range
    (m, from the robot's edge) of a light module under the current lighting
    (``gpvac.sim.continuous.LIGHT_RANGES``: 4 in standard, 12 in half); the defaults are the
    Pioneer 1's (``PIONEER1_BODY``). ``sonar_cone`` is the sonar beam's half-angle (rad): 0 for
    a single ray along each transducer's axis (the continuous world's default), more for a
    cone whose echo is the nearest surface anywhere within it (MuJoCo's fan).
    """

    time: float
    pose: tuple[float, float, float]
    v: float
    w: float
    sonar: np.ndarray
    sonar_poses: tuple
    lights: int = 0
    stall: tuple[bool, bool] = (False, False)
    radius: float = PIONEER1_BODY.radius
    sonar_max_range: float = PIONEER1_BODY.sonar_max_range
    battery: float | None = None
    sonar_recent: np.ndarray | None = None
    cycle: int = 0
    light_range: float = LIGHT_RANGES["standard"]
    sonar_cone: float = 0.0


def _rigid(frm: tuple[float, float, float], to: tuple[float, float, float]):
    """The rigid transform that maps pose ``frm`` onto pose ``to``."""
    dth = to[2] - frm[2]
    c, s = math.cos(dth), math.sin(dth)

    def apply(x: float, y: float, th: float) -> tuple[float, float, float]:
        dx, dy = x - frm[0], y - frm[1]
        return (to[0] + c * dx - s * dy, to[1] + s * dx + c * dy,
                wrap_angle(th + dth))
    return apply


class RobotInterface:
    """Base: the per-cycle state, commands, the sonar window, stop-on-close."""

    cycle_time = CYCLE
    #: False for a simulator stepped in lockstep (a slow cycle cannot hurt it)
    realtime = True

    def __init__(self):
        self._window: deque = deque(maxlen=SONAR_WINDOW)
        self._state: RobotState | None = None
        self._closed = False
        self.last_command = (0.0, 0.0)

    def _with_window(self, state: RobotState) -> RobotState:
        ranges = np.where(np.isnan(state.sonar), state.sonar_max_range, state.sonar)
        self._window.append(ranges)
        recent = np.min(np.stack(self._window), axis=0)
        return RobotState(**{**state.__dict__, "sonar_recent": recent})

    def state(self) -> RobotState:
        """The latest state (waits for the first one if none came yet)."""
        if self._state is None:
            return self.wait_state()
        return self._state

    def wait_state(self, timeout: float = 1.0) -> RobotState:
        """Block until the next state update (one control cycle) and return it."""
        self._state = self._with_window(self._next_state(timeout))
        return self._state

    def command(self, v: float, w: float) -> None:
        """Translational (m/s) and rotational (rad/s) velocity until the next command."""
        self.last_command = (float(v), float(w))
        self._send(float(v), float(w))

    def stop(self) -> None:
        self.last_command = (0.0, 0.0)
        self._stop()

    def close(self) -> None:
        """Stop the robot and release it; safe to call more than once."""
        if self._closed:
            return
        self._closed = True
        try:
            self._stop()
        finally:
            self._release()

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False

    # subclasses
    def _next_state(self, timeout: float) -> RobotState:
        raise NotImplementedError

    def _send(self, v: float, w: float) -> None:
        raise NotImplementedError

    def _stop(self) -> None:
        self._send(0.0, 0.0)

    def _release(self) -> None:
        pass


class SimRobot(RobotInterface):
    """The continuous world in lockstep: ``wait_state`` advances it by one cycle.

    Extra keyword arguments go to :class:`gpvac.sim.continuous.ContinuousWorld`. ``world``
    stays available for the truth (coverage, true pose, collisions).
    """

    realtime = False

    def __init__(self, room, *, seed: int = 0, start: int = 0, body=None, lighting: str = "standard",
                 **world_kwargs):
        super().__init__()
        self.room = room
        self.body = body or PIONEER1_BODY
        self.world = self._make_world(room, self.body, seed=seed, start=start, lighting=lighting, **world_kwargs)
        self._started = False
        self._cycle = 0

    @staticmethod
    def _make_world(room, body, **kwargs):
        """The world this robot steps in lockstep (a subclass may step another one)."""
        from gpvac.sim.continuous import ContinuousWorld

        return ContinuousWorld(room, body=body, **kwargs)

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
            battery=None, cycle=self._cycle, light_range=w.light_range, sonar_cone=w.sonar_cone)

    def _send(self, v: float, w: float) -> None:
        self.world.set_command(v, w)


def default_start_pose(room=None, start: int = 0, body=None) -> tuple[float, float, float]:
    """The room frame pose of ``room``'s start ``start`` (where the continuous world places a
    robot of ``body``, default the Pioneer 1: its floor raster, no world built)."""
    if room is None:
        return (0.0, 0.0, math.pi / 2)
    from gpvac.sim.continuous import room_floor

    return room_floor(room, (body or PIONEER1_BODY).radius, start).start_pose


class PioneerRobot(RobotInterface):
    """The Pioneer driver behind the robot interface (see the module docstring for frames).

    ``robot`` may be an open :class:`gpvac.robot.pioneer.driver.Pioneer` or a URL to open one.
    ``sonar_cone`` is the sonar beam's half-angle (rad) that the states report (the pose
    corrector places echoes by it): default the model's ``sonar_beam`` (+-15 degrees, as the
    real transducers and the virtual Pioneer have); 0 for a robot or simulator whose sonar is
    one ray per transducer.
    """

    def __init__(self, robot, *, model: str = "pioneer1", start_pose=None, sip_timeout: float = 1.0,
                 lighting: str = "standard", sonar_cone: float | None = None, **driver_kwargs):
        super().__init__()
        if lighting not in LIGHT_RANGES:
            raise ValueError(f"lighting must be one of {', '.join(map(repr, LIGHT_RANGES))}, got {lighting!r}")
        if sonar_cone is not None:
            check_sonar_cone(sonar_cone)
        self.lighting = lighting
        self.light_range = LIGHT_RANGES[lighting]
        if isinstance(robot, str):
            from gpvac.robot.pioneer.driver import Pioneer

            robot = Pioneer(robot, model=model, **driver_kwargs)
        self.driver = robot
        self.model = robot.model
        self.sonar_cone = float(self.model.sonar_beam if sonar_cone is None else sonar_cone)
        self.start_pose = tuple(start_pose) if start_pose is not None else (0.0, 0.0, math.pi / 2)
        self.sip_timeout = sip_timeout
        self._to_room = None
        self._first_sip = None

    def _next_state(self, timeout: float) -> RobotState:
        s = self.driver.wait_sip(timeout=max(timeout, self.sip_timeout))
        if self._to_room is None:
            self._to_room = _rigid((s.x, s.y, s.theta), self.start_pose)
            self._first_sip = s.sip_count
        cycle = s.sip_count - self._first_sip
        m = self.model
        return RobotState(
            time=round(cycle * self.cycle_time, 9), pose=self._to_room(s.x, s.y, s.theta), v=s.v, w=s.w,
            sonar=np.asarray(s.sonar, dtype=float), sonar_poses=m.sonar_poses, lights=int(s.digital_inputs),
            stall=(bool(s.stall_left), bool(s.stall_right)), radius=m.radius,
            sonar_max_range=m.sonar_max_range, battery=float(s.battery), cycle=cycle,
            light_range=self.light_range, sonar_cone=self.sonar_cone)

    def _send(self, v: float, w: float) -> None:
        self.driver.drive(v, w)

    def _stop(self) -> None:
        try:
            self.driver.stop()
        except RobotConnectionError:
            pass  # the connection is gone; the driver has already tried to stop the robot

    def _release(self) -> None:
        self.driver.close()
