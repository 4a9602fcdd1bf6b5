"""The connection handshake over a pyserial-like port (read/write/reset_input_buffer).

Strategy: the transition table in ``p2os._state`` says what each reply means; this loop only
sends the next sync step, waits up to ``reply_timeout`` for the answer, retries ``tries``
times per step, and on a stale session (SIPs already flowing) sends CLOSE, drains the line
and starts again at SYNC0. Every failure names the port, the baud rate and the step.

A ``gpvac emulate`` that is serving another client answers a newcomer with the text line
:data:`BUSY_MESSAGE` and closes; the handshake turns that into a RobotConnectionError that
says the robot is busy (instead of "socket disconnected").
"""

from __future__ import annotations

import select
import time

from gpvac.errors import RobotConnectionError, RobotTimeoutError
from gpvac.robot.pioneer.p2os import NEED_DATA, ClientConnection, Cmd, P2osCommand, Sip, Sync2Reply
from gpvac.robot.pioneer import p2os as st

#: What ``gpvac emulate`` sends a TCP client it refuses because another client holds the robot.
BUSY_MESSAGE = b"gpvac emulate: busy: the robot is serving another client\r\n"
_BUSY_MARK = b"gpvac emulate: busy"

_NEXT_STEP = {st.UNSYNCED: 0, st.CLOSED: 0, st.SYNCED0: 1, st.SYNCED1: 2}
_WAITING = {st.WAIT_SYNC0: 0, st.WAIT_SYNC1: 1, st.WAIT_SYNC2: 2}
MAX_STALE_CLOSES = 3


POLL_TIMEOUT = 0.02


def read_some(port) -> bytes:
    """Whatever the port has (at least one byte, or b"" after a short wait).

    A port opened non-blocking (``timeout=0``, as the driver does for ``socket://``, whose
    ``in_waiting`` only says 0 or 1) is polled on its file descriptor and then read in one go.
    """
    if port.timeout == 0 and hasattr(port, "fileno"):
        ready, _, _ = select.select([port.fileno()], [], [], POLL_TIMEOUT)
        return port.read(65536) if ready else b""
    waiting = port.in_waiting
    return port.read(waiting if waiting > 0 else 1)


def write_all(port, data: bytes) -> None:
    port.write(data)
    port.flush()


def drain(port, seconds: float) -> None:
    """Read and discard everything for ``seconds`` (what is in flight after a CLOSE)."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        read_some(port)
    port.reset_input_buffer()


class _BusyWatch:
    """Looks for :data:`BUSY_MESSAGE` in the raw bytes read during the handshake."""

    def __init__(self, where: str):
        self.where = where
        self.tail = b""

    def error(self) -> RobotConnectionError:
        return RobotConnectionError(
            f"{self.where}: the robot is busy with another client (gpvac emulate serves one client "
            f"at a time); close the other client, or connect again when it has finished")

    def feed(self, data: bytes) -> bytes:
        self.tail = (self.tail + data)[-2 * len(BUSY_MESSAGE):]
        if _BUSY_MARK in self.tail:
            raise self.error()
        return data

    def read(self, port) -> bytes:
        try:
            return self.feed(read_some(port))
        except RobotConnectionError:
            raise
        except Exception:
            if _BUSY_MARK in self.tail:
                raise self.error() from None
            raise


def discard_input(port, watch: "_BusyWatch | None" = None) -> None:
    """Throw away what the port has buffered (a busy message is still noticed on a socket)."""
    if watch is not None and port.timeout == 0 and hasattr(port, "fileno"):
        while select.select([port.fileno()], [], [], 0)[0]:
            if not watch.read(port):
                break
        return
    port.reset_input_buffer()


def sync(port, conn: ClientConnection, where: str, tries: int = 3, reply_timeout: float = 0.5,
         make_conn=None) -> tuple[ClientConnection, Sync2Reply]:
    """Run SYNC0/1/2 until the connection is SYNCED; returns the (possibly new) connection and
    the SYNC2 reply. ``where`` is "PORT at BAUD baud" for messages. ``make_conn`` builds a fresh
    connection after a stale session was closed. Whatever the port had buffered is discarded
    first."""
    watch = _BusyWatch(where)
    discard_input(port, watch)
    failures = [0, 0, 0]
    stale = 0
    sends = 0
    reply = None
    while conn.state != st.SYNCED:
        sends += 1
        if sends > 6 * tries + MAX_STALE_CLOSES:
            raise RobotConnectionError(
                f"no proper handshake with {where}: {sends - 1} sync packets sent, the replies never "
                f"came in order (SYNC0 echo, SYNC1 echo, SYNC2 strings); is this a Pioneer?")
        if conn.state == st.STALE:
            stale += 1
            if stale > MAX_STALE_CLOSES:
                raise RobotConnectionError(
                    f"{where}: the robot keeps sending SIPs after {MAX_STALE_CLOSES} CLOSE commands; "
                    f"power-cycle it or close the other program using it")
            write_all(port, conn.send(P2osCommand(Cmd.SYNC2)))  # CLOSE the earlier session
            drain(port, 2 * reply_timeout / 5 + 0.05)
            conn = make_conn() if make_conn else ClientConnection(conn.supported)
            continue
        step = _NEXT_STEP.get(conn.state)
        if step is None:
            raise RobotConnectionError(f"{where}: handshake stuck in state {conn.state}")
        write_all(port, conn.send(P2osCommand(Cmd(step))))
        deadline = time.monotonic() + reply_timeout
        while conn.state in _WAITING and time.monotonic() < deadline:
            data = watch.read(port)
            if not data:
                continue
            conn.receive_data(data)
            while (event := conn.next_event()) is not NEED_DATA:
                if isinstance(event, Sync2Reply):
                    reply = event
                if conn.state == st.STALE or isinstance(event, Sip):
                    break
            if conn.state not in _WAITING:
                break
        if conn.state in _WAITING:
            failures[step] += 1
            conn.timeout()
            if failures[step] >= tries:
                raise RobotTimeoutError(
                    f"no reply to SYNC{step} from {where} after {tries} tries; check that the robot "
                    f"is switched on, the cable or URL is right and the baud rate matches")
    return conn, reply or Sync2Reply("", "", "")
