"""The virtual robot's onboard controller: client commands in, world commands and SIPs out.

Rules (what a PSOS / P2OS / ARCOS controller does, as far as the emulator models it):
- Commands the model's firmware lacks are ignored (and counted), as a real robot ignores them.
- VEL sets the translational setpoint (mm/s), RVEL a rotational one (deg/s); HEAD / DHEAD switch
  the rotation to a heading servo on the *odometry* heading; VEL2 sets both wheels; STOP,
  E_STOP stop; MOVE drives a distance; SETV / SETRV lower the speed limits; SETO resets the
  odometry origin; DIGOUT sets output bits; SONAR switches the sonar; ENABLE the motors;
  PTUPOS (PSOS) sets the position servo's pulse width.
- The heading and MOVE servos run once per world sub-step (20 ms), far faster than the SIP
  cycle as on a real controller, and plan their braking within the model's rotational (or
  translational) speed and acceleration limits (:mod:`gpvac.sim.continuous.heading`), so a
  turn stops on its target. Plain VEL / RVEL commands step the world once per SIP cycle.
- Models with ENABLE start a session with the motors disabled (P2OS); a Pioneer 1 has none.
- Watchdog: when no client packet came for ``watchdog`` s of simulated time, the setpoints
  go to zero (the robot stops and stays stopped until the client commands again).
- The SIP reports the encoders' (odometry) pose relative to the odometry origin, in robot
  units: x/y wrapped to 15 bits, the heading signed in (-half, half] of a turn
  (:meth:`RobotModel.heading_raw`); a few new sonar readings per SIP in the polling order.
- The word after CONTROL: on P2OS / ARCOS the status flags (bit 0 motors enabled, bits 1-4
  sonar arrays on); on PSOS it is the "PTU, pulse width of position servo" (P1-MAN
  Appendix B), 0 until a PTUPOS sets it. So ARIA's ``areMotorsEnabled()`` (flags bit 0) is
  false on a Pioneer 1, as on the real robot; its motors have no software switch.
Not modelled: latency and serial timing, wheel slip beyond the world's odometry noise, sonar
cross-talk and beam width, SETA / SETRA (the world's body limits apply), the gripper, the
battery draining, HOSTBAUD (a pty or TCP link has no baud rate).
"""

from __future__ import annotations

import math

from gpvac.robot.pioneer.models import RobotModel
from gpvac.robot.pioneer.p2os import SIP_MOVING, SIP_STOPPED, ClientCommand, Cmd, Sip, vel2_split
from gpvac.sim.continuous import wrap_angle as _wrap
from gpvac.sim.continuous.heading import SERVO_STEP, servo_speed

MOVE_DONE = 0.001  # m: a MOVE this close to its distance, and at rest, is finished


class VirtualFirmware:
    """Owns the setpoints of one virtual robot; ``tick(dt)`` advances its world."""

    def __init__(self, world, model: RobotModel, watchdog: float = 2.0):
        self.world = world
        self.model = model
        self.watchdog = float(watchdog)
        self.ignored = 0
        self.watchdog_trips = 0
        self._origin = world.odom_pose  # the odometry frame: where the robot was switched on
        self._sonar_order = list(range(model.sonar_count))
        self._sonar_cursor = 0
        self.digout = 0
        self.ptu = 0  # PSOS: the position servo's pulse width, reported in the SIP
        self.session = False
        self.reset_setpoints()
        self.motors_enabled = not model.has(Cmd.ENABLE)
        self.sonar_on = True
        self._last_packet = world.time

    # ---------------------------------------------------------------- setpoints
    def reset_setpoints(self) -> None:
        self.v = 0.0
        self.w = 0.0
        self.heading_target: float | None = None  # odometry frame, rad
        self.move_left: float | None = None  # MOVE: distance still to go (m), signed
        self.max_v = self.model.max_speed
        self.max_w = self.model.max_rot_speed

    def open_session(self) -> None:
        self.session = True
        self.reset_setpoints()
        self.motors_enabled = not self.model.has(Cmd.ENABLE)
        self.sonar_on = True
        self._last_packet = self.world.time

    def close_session(self) -> None:
        self.session = False
        self.reset_setpoints()
        if self.model.has(Cmd.ENABLE):
            self.motors_enabled = False

    # ---------------------------------------------------------------- odometry frame
    def odometry(self) -> tuple[float, float, float]:
        """The encoders' pose in the robot's own frame (origin at power-on or the last SETO)."""
        ox, oy, oth = self._origin
        x, y, th = self.world.odom_pose
        c, s = math.cos(-oth), math.sin(-oth)
        dx, dy = x - ox, y - oy
        return (c * dx - s * dy, s * dx + c * dy, _wrap(th - oth))

    # ---------------------------------------------------------------- commands
    def packet_received(self) -> None:
        self._last_packet = self.world.time

    def handle(self, cmd: ClientCommand) -> None:
        """Apply one command of an open session (sync numbers 0/1/2 are the connection's job)."""
        self.packet_received()
        code, arg = cmd.code, cmd.arg
        if code in (0, 1, 2):
            return
        if not self.model.has(code):
            self.ignored += 1
            return
        m = self.model
        num = arg if isinstance(arg, int) else 0
        if code == Cmd.VEL:
            self.v = num / 1000.0
            self.move_left = None
        elif code == Cmd.RVEL:
            self.w = math.radians(num)
            self.heading_target = None
        elif code == Cmd.HEAD:
            self.heading_target = _wrap(math.radians(num))
        elif code == Cmd.DHEAD:
            base = self.heading_target if self.heading_target is not None else self.odometry()[2]
            self.heading_target = _wrap(base + math.radians(num))
        elif code == Cmd.VEL2:
            left, right = vel2_split(num)
            lv, rv = left * m.vel2_divisor / 1000.0, right * m.vel2_divisor / 1000.0
            self.v, self.w = (lv + rv) / 2, (rv - lv) / m.wheel_base
            self.heading_target = self.move_left = None
        elif code in (Cmd.STOP, Cmd.E_STOP):
            self.v = self.w = 0.0
            self.heading_target = self.move_left = None
        elif code == Cmd.MOVE:
            self.move_left = num / 1000.0
            self._move_from = self.odometry()[:2]
        elif code == Cmd.SETV:
            self.max_v = min(m.max_speed, max(0.0, num / 1000.0))
        elif code == Cmd.SETRV:
            self.max_w = min(m.max_rot_speed, max(0.0, math.radians(num)))
        elif code == Cmd.SETO:
            self._origin = self.world.odom_pose
            self.heading_target = None
        elif code == Cmd.DIGOUT:
            mask, value = (num >> 8) & 0xFF, num & 0xFF
            self.digout = (self.digout & ~mask) | (value & mask)
        elif code == Cmd.SONAR:
            self.sonar_on = bool(num)
        elif code == Cmd.ENABLE:
            self.motors_enabled = bool(num)
            if not self.motors_enabled:
                self.v = self.w = 0.0
                self.heading_target = self.move_left = None
        elif code == Cmd.PTUPOS:
            self.ptu = num & 0xFF  # low byte: the pulse width (high byte: the port)
        elif code == Cmd.POLLING and isinstance(arg, bytes):
            order = [b for b in arg if b < m.sonar_count]
            if order:
                self._sonar_order, self._sonar_cursor = order, 0
        # SAY, CONFIG (answered by the emulator), ENCODER, SETA, SETRA, BUMPSTALL, HOSTBAUD: no effect

    # ---------------------------------------------------------------- time
    def _command(self, step: float) -> tuple[float, float]:
        if not (self.session and self.motors_enabled):
            return 0.0, 0.0
        if self.world.time - self._last_packet > self.watchdog:
            if self.v or self.w or self.heading_target is not None or self.move_left is not None:
                self.watchdog_trips += 1
            self.v = self.w = 0.0
            self.heading_target = self.move_left = None
        m = self.model
        v_now, w_now = self.world.velocity
        v = self.v
        if self.move_left is not None:
            x0, y0 = self._move_from
            x, y, _ = self.odometry()
            left = (abs(self.move_left) - math.hypot(x - x0, y - y0)) * (1.0 if self.move_left > 0 else -1.0)
            if abs(left) < MOVE_DONE and abs(v_now) <= m.accel * step:
                self.move_left, v = None, 0.0
            else:
                v = servo_speed(left, v_now, m.accel, self.max_v, step)
        w = self.w
        if self.heading_target is not None:
            err = _wrap(self.heading_target - self.odometry()[2])
            w = servo_speed(err, w_now, m.rot_accel, self.max_w, step)
        v = min(max(v, -self.max_v), self.max_v)
        w = min(max(w, -self.max_w), self.max_w)
        return v, w

    @property
    def servoing(self) -> bool:
        """Whether a heading or MOVE servo is steering (then the world is stepped per sub-step)."""
        return self.heading_target is not None or self.move_left is not None

    @property
    def active(self) -> bool:
        """Whether the world needs stepping (a session is open or the robot is still moving)."""
        v, w = self.world.velocity
        return self.session or abs(v) > 1e-6 or abs(w) > 1e-6

    def tick(self, dt: float) -> None:
        """Advance the world by ``dt`` s: in one step under VEL / RVEL, in servo steps under a servo."""
        if not (self.servoing and self.session and self.motors_enabled):
            self.world.set_command(*self._command(dt))
            self.world.step(dt)
            return
        n = max(1, int(round(dt / SERVO_STEP)))
        for _ in range(n):
            self.world.set_command(*self._command(dt / n))
            self.world.step(dt / n)

    # ---------------------------------------------------------------- SIP
    def sip(self) -> Sip:
        m, world = self.model, self.world
        x, y, th = self.odometry()
        left, right = world.wheel_velocities
        v, w = world.velocity
        stall_l, stall_r = world.stalled
        sonar: tuple = ()
        if self.sonar_on and m.sonar_count:
            ranges = world.sonar()
            picked = []
            for _ in range(min(m.sonar_per_sip, len(self._sonar_order))):
                num = self._sonar_order[self._sonar_cursor]
                self._sonar_cursor = (self._sonar_cursor + 1) % len(self._sonar_order)
                picked.append((num, m.sonar_raw(float(ranges[num]))))
            sonar = tuple(picked)
        thpos = m.heading_raw(th)
        control = m.heading_raw(self.heading_target) if self.heading_target is not None else thpos
        if m.has(Cmd.ENABLE):
            flags = (1 if self.motors_enabled else 0) | (0b11110 if self.sonar_on else 0)
        else:
            flags = self.ptu  # PSOS: this word is the PTU pulse width, not flags
        moving = abs(v) > 1e-3 or abs(w) > 1e-3
        return Sip(
            status=SIP_MOVING if moving else SIP_STOPPED,
            xpos=m.position_raw(x) & 0x7FFF, ypos=m.position_raw(y) & 0x7FFF, thpos=thpos,
            lvel=m.wheel_speed_raw(left), rvel=m.wheel_speed_raw(right),
            battery=int(round(m.battery * 10)),
            stall_bumpers=(0x0001 if stall_l else 0) | (0x0100 if stall_r else 0),
            control=control, flags=flags, sonar=sonar, digin=world.lights() & 0xFF,
            digout=self.digout & 0xFF,
        )

    def config_fields(self) -> dict:
        m = self.model
        return {
            "robot_class": m.robot_class, "subclass": m.subclass, "serial": "gpvac-virtual",
            "rot_vel_top": int(math.degrees(m.max_rot_speed)), "trans_vel_top": int(m.max_speed * 1000),
            "rot_accel_top": int(math.degrees(m.rot_accel)), "trans_accel_top": int(m.accel * 1000),
            "name": m.sync_name, "sip_cycle": 100, "front_sonar": 1, "rear_sonar": int(m.sonar_count > 8),
            "watchdog": int(self.watchdog * 1000), "rot_vel_max": int(math.degrees(self.max_w)),
            "trans_vel_max": int(self.max_v * 1000), "rot_accel": int(math.degrees(m.rot_accel)),
            "rot_decel": int(math.degrees(m.rot_accel)), "trans_accel": int(m.accel * 1000),
            "trans_decel": int(m.accel * 1000),
        }
