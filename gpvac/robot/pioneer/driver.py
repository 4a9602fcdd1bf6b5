"""The Pioneer driver: a pyserial URL, the P2OS codec, a reader thread and SI-unit commands.

Strategy: the codec (:mod:`gpvac.robot.pioneer.p2os`) owns every byte; this module owns the port and
the timing. ``Pioneer(url)`` opens the port with ``serial.serial_for_url`` (so ``/dev/ttyUSB0``,
a pty path, ``socket://127.0.0.1:8101`` for MobileSim or ``gpvac emulate`` and ``loop://`` all
work), syncs, sends OPEN (and ENABLE 1 / SONAR 1 where the firmware has them) and starts a
reader thread. The reader keeps the latest :class:`SipState`, sends PULSE when nothing was
sent for 0.5 s (or for 5 SIP cycles of robot time, for an emulator running faster than real
time), and declares the connection lost when no SIP came for ``lost_after`` seconds.

Safety rules: ``close()`` stops the motors, then sends CLOSE; it is idempotent, runs on leaving
a ``with`` block for any reason (Ctrl-C and exceptions included) and at interpreter exit. After
a lost connection every call raises :class:`RobotConnectionError` naming the port.

Example::

    with Pioneer("socket://127.0.0.1:8101", model="pioneer1") as robot:
        robot.drive(0.2, 0.0)
        while robot.wait_sip().x < 1.0:
            pass
        robot.stop()
"""

from __future__ import annotations

import atexit
import logging
import math
import threading
import time
import warnings
import weakref

from gpvac.errors import RobotConnectionError, RobotTimeoutError
from gpvac.robot.pioneer._handshake import read_some, sync, write_all
from gpvac.robot.pioneer._robot_state import SipState, StateTracker
from gpvac.sim.continuous import wrap_angle
from gpvac.robot.pioneer.models import RobotModel, get_model, model_for_subclass
from gpvac.robot.pioneer.p2os import ClientConnection, Cmd, P2osCommand, ConfigPacket, Corrupt, Sip

log = logging.getLogger("gpvac.robot")

PULSE_AFTER = 0.5        # s without a command before a PULSE (ARIA's state-reflection refresh)
PULSE_AFTER_SIPS = 5     # ... or this many SIP cycles (robot time)
PARTIAL_PACKET_TIMEOUT = 0.1  # s of silence that abandons a half-received packet (ARIA)
READ_TIMEOUT = 0.02

_LIVE: "weakref.WeakSet[Pioneer]" = weakref.WeakSet()


@atexit.register
def _close_all() -> None:
    for robot in list(_LIVE):
        robot.close()


class Pioneer:
    """A connected Pioneer robot (real, MobileSim or ``gpvac emulate``).

    ``url``: a pyserial URL or device; ``model``: a name in :data:`gpvac.robot.pioneer.models.MODELS` or
    a RobotModel; ``tries`` sync attempts per step, ``reply_timeout`` s per attempt;
    ``lost_after`` s without a SIP before the connection counts as lost.
    """

    def __init__(self, url: str, model: "str | RobotModel" = "pioneer1", baud: int = 9600, *,
                 tries: int = 3, reply_timeout: float = 0.5, lost_after: float = 1.0,
                 enable_motors: bool = True, sonar: bool = True, sonar_wait: float = 1.0):
        import serial  # imported here so that importing gpvac.robot never needs pyserial

        self.url = str(url)
        self.baud = int(baud)
        self.model = get_model(model)
        self.where = f"{self.url} at {self.baud} baud"
        self.lost_after = float(lost_after)
        self._serial_errors = (serial.SerialException, OSError)
        self._lock = threading.RLock()
        self._cond = threading.Condition(self._lock)
        self._stop_reader = threading.Event()
        self._error: RobotConnectionError | None = None
        self._closed = True  # until the port is open
        self._reader: threading.Thread | None = None
        self.config: ConfigPacket | None = None
        self.pulses = 0
        self.name = self.robot_class = self.subclass = ""
        try:
            self._port = serial.serial_for_url(self.url, baudrate=self.baud, timeout=READ_TIMEOUT,
                                               write_timeout=2.0)
        except (serial.SerialException, OSError, ValueError) as err:
            raise RobotConnectionError(
                f"cannot open {self.where}: {err}; check the device path or URL (e.g. /dev/ttyUSB0, "
                f"socket://127.0.0.1:8101) and that no other program holds it") from err
        self._closed = False
        if self.url.startswith("socket://"):
            self._port.timeout = 0  # read_some polls the socket itself (in_waiting is only 0/1 there)
        self._conn = ClientConnection(self.model.commands)
        self._tracker = StateTracker(self.model)
        try:
            self._connect(tries, reply_timeout, enable_motors, sonar, sonar_wait)
        except BaseException:
            self._shutdown(send_close=True)
            raise
        _LIVE.add(self)

    # ------------------------------------------------------------------ connecting
    def _connect(self, tries, reply_timeout, enable_motors, sonar, sonar_wait) -> None:
        try:
            self._conn, reply = sync(self._port, self._conn, self.where, tries, reply_timeout,
                                     make_conn=lambda: ClientConnection(self.model.commands))
        except (RobotConnectionError, RobotTimeoutError):
            raise  # both are OSErrors too; they already say what failed
        except self._serial_errors as err:
            raise RobotConnectionError(f"{self.where}: the port failed during the handshake: {err}") from err
        self.name, self.robot_class, self.subclass = reply.name, reply.robot_class, reply.subclass
        other = model_for_subclass(self.subclass)
        if other is not None and other is not self.model:
            warnings.warn(f"{self.where} reports subclass {self.subclass!r} (model {other.name!r}) but the "
                          f"driver uses model {self.model.name!r}: positions and speeds will be scaled "
                          f"wrongly; pass model={other.name!r}", stacklevel=3)
        m = self.model
        first = [P2osCommand(Cmd.SYNC1)]  # OPEN
        if enable_motors and m.has(Cmd.ENABLE):
            first.append(P2osCommand(Cmd.ENABLE, 1))
        if m.has(Cmd.SONAR):
            first.append(P2osCommand(Cmd.SONAR, 1 if sonar else 0))
        if m.has(Cmd.CONFIG):
            first.append(P2osCommand(Cmd.CONFIG, 1))
        self._last_sip = self._last_send = self._last_byte = time.monotonic()
        self._sips_since_send = 0
        self._send(*first)
        self._reader = threading.Thread(target=self._read_loop, name=f"pioneer-reader {self.url}", daemon=True)
        self._reader.start()
        with self._cond:
            while self._tracker.count == 0 and self._error is None:
                self._cond.wait(0.1)
            if self._error is not None:
                raise RobotTimeoutError(
                    f"no SIP from {self.where} within {self.lost_after:.1f} s after OPEN: the robot answered "
                    f"the sync but does not serve; is it a Pioneer, and is the model right?") from self._error
            if sonar and m.sonar_count:
                end = time.monotonic() + sonar_wait
                while (self._error is None and time.monotonic() < end
                       and any(math.isnan(r) for r in self._tracker.state.sonar)):
                    self._cond.wait(0.05)
        self._check()

    # ------------------------------------------------------------------ the reader
    def _read_loop(self) -> None:
        conn, port = self._conn, self._port
        while not self._stop_reader.is_set():
            try:
                data = read_some(port)
            except Exception as err:  # noqa: BLE001 - any port failure ends the session
                if not self._stop_reader.is_set():
                    self._fail(f"reading {self.where} failed: {err}")
                return
            now = time.monotonic()
            with self._cond:
                if data:
                    self._last_byte = now
                    conn.receive_data(data)
                    for event in conn.events():
                        self._on_event(event, now)
                elif now - self._last_byte > PARTIAL_PACKET_TIMEOUT and conn.flush() is not None:
                    log.debug("%s: dropped a half-received packet", self.where)
                if self._stop_reader.is_set():
                    return
                if now - self._last_sip > self.lost_after:
                    what = "after OPEN" if self._tracker.count == 0 else f"for {self.lost_after:.1f} s"
                    self._fail(f"connection lost: no SIP from {self.where} {what} "
                               f"({self._tracker.count} SIPs received)")
                    return
                if now - self._last_send >= PULSE_AFTER or self._sips_since_send >= PULSE_AFTER_SIPS:
                    try:
                        self._send(P2osCommand(Cmd.SYNC0))  # PULSE
                        self.pulses += 1
                    except RobotConnectionError:
                        return

    def _on_event(self, event, now: float) -> None:
        if isinstance(event, Sip):
            self._last_sip = now
            self._sips_since_send += 1
            self._tracker.update(event, now)
            self._cond.notify_all()
        elif isinstance(event, ConfigPacket):
            self.config = event
        elif isinstance(event, Corrupt):
            log.debug("%s: dropped %s", self.where, event.reason)

    def _fail(self, message: str) -> None:
        """The connection is gone: remember why, try to stop the robot, release the port."""
        with self._cond:
            if self._error is None:
                self._error = RobotConnectionError(message)
                (log.warning if self._tracker.count else log.debug)("%s", message)
            self._cond.notify_all()
        self._stop_reader.set()
        try:
            self._write(self._stop_commands() + [P2osCommand(Cmd.SYNC2)])
        except Exception:  # noqa: BLE001 - best effort on a broken line
            pass
        try:
            self._port.close()
        except Exception:  # noqa: BLE001
            pass

    # ------------------------------------------------------------------ sending
    def _check(self) -> None:
        if self._error is not None:
            raise self._error
        if self._closed:
            raise RobotConnectionError(f"the connection to {self.where} is closed")

    def _write(self, commands) -> None:
        with self._lock:
            for command in commands:
                write_all(self._port, self._conn.send(command))
            self._last_send = time.monotonic()
            self._sips_since_send = 0

    def _send(self, *commands: P2osCommand) -> None:
        with self._lock:
            self._check()
            try:
                self._write(commands)
            except (RobotConnectionError, RobotTimeoutError):
                raise
            except self._serial_errors as err:
                self._fail(f"writing to {self.where} failed: {err}")
                raise self._error from err

    def _stop_commands(self) -> list[P2osCommand]:
        cmds = [P2osCommand(Cmd.STOP)] if self.model.has(Cmd.STOP) else []
        return cmds + [P2osCommand(Cmd.VEL, 0), P2osCommand(Cmd.RVEL, 0)]

    @staticmethod
    def _finite(name: str, value: float) -> float:
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{name} must be a finite number, got {value!r}")
        return value

    def _vel_mm(self, v: float) -> int:
        v = self._finite("translational velocity (m/s)", v)
        lim = self.model.max_speed
        return int(round(min(max(v, -lim), lim) * 1000))

    def _rvel_deg(self, w: float) -> int:
        w = self._finite("rotational velocity (rad/s)", w)
        lim = self.model.max_rot_speed
        return int(round(math.degrees(min(max(w, -lim), lim))))

    def set_velocity(self, v: float) -> None:
        """Translational velocity in m/s (+ forward), clipped to the model's limit."""
        self._send(P2osCommand(Cmd.VEL, self._vel_mm(v)))

    def drive(self, v: float, w: float) -> None:
        """Translational (m/s) and rotational (rad/s) velocity together (VEL then RVEL)."""
        self._send(P2osCommand(Cmd.VEL, self._vel_mm(v)), P2osCommand(Cmd.RVEL, self._rvel_deg(w)))

    def set_heading(self, theta: float) -> None:
        """Turn to the absolute odometry heading ``theta`` (rad, the frame of ``state.theta``)."""
        theta = self._finite("heading (rad)", theta)
        self._send(P2osCommand(Cmd.HEAD, int(round(math.degrees(theta))) % 360))

    def turn_by(self, angle: float) -> None:
        """Turn by ``angle`` rad (+ = counter-clockwise), taken modulo a turn into (-pi, pi]."""
        angle = self._finite("turn angle (rad)", angle)
        deg = int(round(math.degrees(wrap_angle(angle))))
        self._send(P2osCommand(Cmd.DHEAD, deg))

    def stop(self) -> None:
        """Stop translating and turning (STOP where the firmware has it, then VEL 0, RVEL 0)."""
        self._send(*self._stop_commands())

    # ------------------------------------------------------------------ reading
    @property
    def state(self) -> SipState:
        """The latest state; raises RobotConnectionError once the connection is lost."""
        with self._lock:
            if self._error is not None:
                raise self._error
            return self._tracker.state

    def wait_sip(self, timeout: float = 1.0) -> SipState:
        """Block until a SIP newer than the current one arrives; return the state."""
        with self._cond:
            start = self._tracker.count
            end = time.monotonic() + timeout
            while self._tracker.count == start:
                self._check()
                left = end - time.monotonic()
                if left <= 0:
                    raise RobotTimeoutError(f"no SIP from {self.where} within {timeout} s")
                self._cond.wait(min(left, 0.1))
            return self._tracker.state

    @property
    def sonar_poses(self) -> tuple[tuple[float, float, float], ...]:
        return self.model.sonar_poses

    @property
    def is_open(self) -> bool:
        return not self._closed and self._error is None

    @property
    def stats(self) -> dict:
        return {"sips": self._tracker.count, "corrupt_packets": self._conn.corrupt_count,
                "skipped_bytes": self._conn.skipped_bytes, "pulses": self.pulses,
                "unknown_sonar_readings": self._tracker.unknown_sonar}

    # ------------------------------------------------------------------ closing
    def _shutdown(self, send_close: bool) -> None:
        with self._lock:
            if self._closed:
                return
            self._closed = True
        self._stop_reader.set()
        if self._reader is not None and self._reader is not threading.current_thread():
            self._reader.join(timeout=1.0)
        if send_close and self._error is None:
            try:
                if self._conn.state == "OPEN":
                    self._write(self._stop_commands())
                self._write([P2osCommand(Cmd.SYNC2)])  # CLOSE
            except Exception as err:  # noqa: BLE001 - closing must always finish
                log.warning("%s: could not send stop/CLOSE while closing: %s", self.where, err)
        try:
            self._port.close()
        except Exception:  # noqa: BLE001
            pass
        _LIVE.discard(self)

    def close(self) -> None:
        """Stop the motors, send CLOSE, release the port. Safe to call any number of times."""
        self._shutdown(send_close=True)

    def __enter__(self) -> "Pioneer":
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False

    def __del__(self):
        if not getattr(self, "_closed", True):
            warnings.warn(f"Pioneer({self.url!r}) was not closed; use it in a with-block or call close()",
                          ResourceWarning, stacklevel=2)
            try:
                self.close()
            except Exception:  # noqa: BLE001
                pass

    def __repr__(self) -> str:
        status = "lost" if self._error else ("closed" if self._closed else "open")
        return f"<Pioneer {self.model.name} {self.where} {status}>"
