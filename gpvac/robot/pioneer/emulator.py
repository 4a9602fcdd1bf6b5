"""The virtual Pioneer: the P2OS protocol served from the continuous world, on a pty or TCP.

``VirtualPioneer(room, model, seed, speed)`` runs one :class:`ContinuousWorld` and answers on
the line exactly as the chosen model's firmware does (SYNC echoes, SYNC2 strings, SIP layout
and units), with the same codec the driver uses (robot side: :class:`ServerConnection`).

- A SIP every 100 ms of simulated time; ``speed`` runs the clock faster than real time.
- The watchdog stops the motors after 2 s of simulated time without a client packet.
- CLOSE ends a session and the robot waits for the next client. On a pty the line stays open,
  as a real serial line does: a new client finds SIPs flowing and must CLOSE and sync again
  (the driver does).
- Over TCP one client holds the robot from its first sync packet until it sends CLOSE or goes
  away. A client that has sent CLOSE holds nothing, even with its socket left open (ARIA's
  ``disconnect()`` leaves it open): the next client to connect takes over and the old socket
  is closed. A newcomer while the robot is held gets :data:`BUSY_MESSAGE` and is closed; the
  holder keeps working. Before refusing, a pending end-of-file from the holder is read, so a
  client that reconnects the moment it closed is served, not refused. A client that has not
  completed a handshake (OPEN) within ``handshake_timeout`` s of connecting or of its CLOSE
  is dropped.
- The sonar senses over the model's beam (``sonar_beam``, +-15 degrees: each range is the
  nearest surface within the cone, as a Polaroid transducer returns it), which the driver's
  states report to the pose corrector; ``sonar_cone=0`` gives one ray per transducer, as
  ``gpvac simulate`` senses by default.
- ``trace`` / ``trace_png``: the true path, the odometry path and the coverage are written (as
  JSON to ``trace``, as a picture to ``trace_png``; only what is named) at the end of every
  session and on shutdown.

Not modelled: serial latency and baud-rate timing, wheel slip beyond the world's odometry
noise, sonar cross-talk, SETA/SETRA, the gripper, battery drain (see
:mod:`gpvac.robot.pioneer._firmware`).

Run it in a thread for tests::

    emu = VirtualPioneer(room, speed=20)
    url = emu.start_tcp(port=0)       # or emu.start_pty() -> "/dev/pts/7"
    ...
    emu.shutdown()
"""

from __future__ import annotations

import errno
import logging
import os
import select
import socket
import threading
import time
import tty
from collections import Counter
from pathlib import Path

from gpvac.robot.pioneer._firmware import VirtualFirmware
from gpvac.robot.pioneer._tcp_link import HANDSHAKE_TIMEOUT, TcpLink
from gpvac.robot.pioneer.models import RobotModel, get_model
from gpvac.robot.pioneer.p2os import NEED_DATA, ClientCommand, Cmd, Corrupt, ServerConnection, SessionClosed, SessionOpened

log = logging.getLogger("gpvac.emulator")

SIP_PERIOD = 0.1  # s of simulated time
OUTBOX_LIMIT = 8192  # bytes waiting for a slow reader before new packets are dropped


def _warm_up_world_kernels(room, model, sonar_cone: float) -> None:
    """Load the continuous world's numba kernels before the clock starts.

    Their first call in a process takes a few hundred milliseconds even from numba's cache;
    at ``--speed 25`` that is seconds of robot time during which the robot would drive on
    with stale commands. A throwaway world is stepped, so the served world's state and
    random streams are untouched.
    """
    from gpvac.sim.continuous import ContinuousWorld

    scratch = ContinuousWorld(room, model.body(), seed=0, sonar_cone=sonar_cone)
    scratch.set_command(0.1, 0.1)
    scratch.step(0.1)
    scratch.sonar()
    scratch.lights()


class VirtualPioneer(TcpLink):
    """A simulated Pioneer serving its protocol; see the module docstring (TCP: :class:`TcpLink`)."""

    def __init__(self, room, model: "str | RobotModel" = "pioneer1", seed: int = 0, speed: float = 1.0, *,
                 start: int = 0, lighting: str = "standard", trace: "str | Path | None" = None,
                 trace_png: "str | Path | None" = None,
                 watchdog: float = 2.0, world=None, handshake_timeout: float = HANDSHAKE_TIMEOUT,
                 sonar_cone: float | None = None):
        from gpvac.sim.continuous import ContinuousWorld
        from gpvac.sim.rooms import load_room

        if not (isinstance(speed, (int, float)) and speed > 0):
            raise ValueError(f"speed must be a positive factor of real time, got {speed!r}")
        self.model = get_model(model)
        self.room = load_room(room) if isinstance(room, (str, Path)) else room
        self.speed = float(speed)
        cone = self.model.sonar_beam if sonar_cone is None else sonar_cone
        self.world = world or ContinuousWorld(self.room, self.model.body(), seed=seed, lighting=lighting,
                                              start=start, sonar_cone=cone)
        _warm_up_world_kernels(self.room, self.model, self.world.sonar_cone)
        self.firmware = VirtualFirmware(self.world, self.model, watchdog=watchdog)
        self.trace = Path(trace) if trace else None
        self.trace_png = Path(trace_png) if trace_png else None
        self.handshake_timeout = float(handshake_timeout)
        self.lock = threading.RLock()  # held while the world changes; hold it to read a consistent world
        self.sessions = 0
        self.sips_sent = 0
        self.dropped_packets = 0
        self.corrupt_packets = 0
        self.received: Counter = Counter()  # client commands by name, every session
        self.clients = Counter()  # TCP clients: served, replaced, refused, timed_out
        self._idle_since: float | None = None  # when the TCP client last had no open session
        self._client: socket.socket | None = None  # the TCP client being served
        self._refused: dict[socket.socket, float] = {}  # refused sockets -> when to close them
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self._wake_r, self._wake_w = os.pipe()
        self.url: str | None = None
        self._new_conn()

    @property
    def tick_period(self) -> float:
        """Real seconds between SIPs (``SIP_PERIOD`` of simulated time at ``speed``)."""
        return SIP_PERIOD / self.speed

    def _new_conn(self) -> None:
        m = self.model
        self.conn = ServerConnection(m.sync_name, m.robot_class, m.subclass)

    # ------------------------------------------------------------------ protocol
    def _on_bytes(self, data: bytes, out: bytearray) -> None:
        conn = self.conn
        conn.receive_data(data)
        with self.lock:
            while (event := conn.next_event()) is not NEED_DATA:
                if isinstance(event, ClientCommand):
                    self.received[event.name] += 1
                    self.firmware.packet_received()
                    if conn.serving:
                        self.firmware.handle(event)
                        if event.code == Cmd.CONFIG and self.model.has(Cmd.CONFIG):
                            out += conn.send_config(self.firmware.config_fields())
                elif isinstance(event, SessionOpened):
                    self._idle_since = None
                    self.sessions += 1
                    self.firmware.open_session()
                    log.info("session %d opened", self.sessions)
                elif isinstance(event, SessionClosed):
                    self._idle_since = time.monotonic()
                    self.firmware.close_session()
                    log.info("session closed (%s)", event.reason)
                    self._save_trace()
                elif isinstance(event, Corrupt):
                    self.corrupt_packets += 1
            out += conn.data_to_send()

    def _tick(self, out: bytearray) -> None:
        with self.lock:
            if self.firmware.active:
                self.firmware.tick(SIP_PERIOD)
            if self.conn.serving:
                packet = self.conn.send_sip(self.firmware.sip())
                if len(out) + len(packet) > OUTBOX_LIMIT:
                    self.dropped_packets += 1
                else:
                    out += packet
                    self.sips_sent += 1

    def _disconnect(self) -> None:
        self.conn.disconnect()
        self._on_bytes(b"", bytearray())
        self._new_conn()

    def _save_trace(self) -> None:
        if self.trace is None and self.trace_png is None:
            return
        try:
            self.world.save_trace(self.trace, self.trace_png)
        except Exception as err:  # noqa: BLE001 - a trace must never stop the robot
            log.warning("could not write the trace %s: %s", self.trace or self.trace_png, err)

    # ------------------------------------------------------------------ the loop
    def _serve(self, readable_fd, read, write) -> str:
        """Run until shutdown or the link closes; returns why it stopped ("shutdown" / "eof")."""
        out = bytearray()
        period = self.tick_period
        next_tick = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            wait = max(0.0, next_tick - now)
            fds = [readable_fd, self._wake_r]
            wfds = [readable_fd] if out else []
            r, w, _ = select.select(fds, wfds, [], wait)
            if self._wake_r in r:
                os.read(self._wake_r, 64)
            if readable_fd in r:
                data = read()
                if data is None:
                    return "eof"
                if data:
                    self._on_bytes(data, out)
            now = time.monotonic()
            if now >= next_tick:
                self._tick(out)
                next_tick += period
                if now - next_tick > 1.0:  # we fell far behind (debugger, suspended): do not race
                    next_tick = now + period
            if out:
                sent = write(bytes(out))
                if sent is None:
                    return "eof"
                del out[:sent]
        return "shutdown"

    # ------------------------------------------------------------------ pty
    def open_pty(self) -> str:
        """Create the pty pair (raw mode, kept open across clients) and return the slave path."""
        master, slave = os.openpty()
        tty.setraw(slave)
        os.set_blocking(master, False)
        self._pty = (master, slave)
        self.url = os.ttyname(slave)
        return self.url

    def serve_pty(self, announce=print) -> None:
        """Serve on a new pty until :meth:`shutdown` (blocking); ``announce`` gets the path."""
        path = self.url if getattr(self, "_pty", None) else self.open_pty()
        if announce:
            announce(path)
        master, slave = self._pty

        def read():
            try:
                return os.read(master, 4096)
            except BlockingIOError:
                return b""
            except OSError as err:
                if err.errno == errno.EIO:
                    time.sleep(0.01)
                    return b""
                raise

        def write(data):
            try:
                return os.write(master, data)
            except BlockingIOError:
                self.dropped_packets += 1
                return len(data)  # nobody reads the line: drop, as a serial port would
            except OSError as err:
                if err.errno == errno.EIO:
                    return len(data)
                raise

        try:
            self._serve(master, read, write)
        finally:
            self._finish()
            for fd in (master, slave):
                try:
                    os.close(fd)
                except OSError:
                    pass
            self._pty = None

    # ------------------------------------------------------------------ threads
    def start_pty(self) -> str:
        """Serve a pty in a background thread; returns its path."""
        path = self.open_pty()
        self._start(lambda: self.serve_pty(announce=None))
        return path

    def start_tcp(self, port: int = 0) -> str:
        """Serve TCP on 127.0.0.1 in a background thread; returns the ``socket://`` URL."""
        url = self.open_tcp(port)
        self._start(lambda: self.serve_tcp(announce=None))
        return url

    def _start(self, target) -> None:
        self._thread = threading.Thread(target=target, name="virtual-pioneer", daemon=True)
        self._thread.start()

    def shutdown(self, timeout: float = 5.0) -> None:
        """Stop serving (from any thread) and wait for the loop to end. Idempotent."""
        self._stop.set()
        try:
            os.write(self._wake_w, b"x")
        except OSError:
            pass
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout)

    def _finish(self) -> None:
        with self.lock:
            if self.firmware.session:
                self.firmware.close_session()
            self._save_trace()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.shutdown()
        return False

    def summary(self) -> dict:
        with self.lock:
            x, y, th = self.world.true_pose
            return {"model": self.model.name, "room": self.room.name, "sim_time_s": round(self.world.time, 2),
                    "sessions": self.sessions, "sips_sent": self.sips_sent, "true_pose": [x, y, th],
                    "distance_m": self.world.distance, "coverage": self.world.coverage,
                    "collisions": self.world.collisions, "watchdog_trips": self.firmware.watchdog_trips,
                    "tcp_clients": dict(self.clients)}
