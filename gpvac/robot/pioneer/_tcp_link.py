"""The virtual Pioneer's TCP side: one client holds the robot at a time (see
:mod:`gpvac.robot.pioneer.emulator`, whose :class:`VirtualPioneer` serves it through this mixin).

A client holds the robot from its first sync packet until it sends CLOSE or goes away; a
newcomer meanwhile is told :data:`BUSY_MESSAGE` and closed, after a short grace in which a
pending end-of-file from the holder is read; a client without a handshake within
``handshake_timeout`` s is dropped.
"""

from __future__ import annotations

import logging
import os
import select
import socket
import time

from gpvac.errors import RobotConnectionError
from gpvac.robot.pioneer._handshake import BUSY_MESSAGE

log = logging.getLogger("gpvac.emulator")

DEFAULT_TCP_PORT = 8101
HANDSHAKE_TIMEOUT = 3.0  # s of real time a TCP client may take to sync and OPEN
EOF_GRACE = 0.05  # s to wait for the holder's end-of-file before a newcomer is refused
REFUSED_LINGER = 2.0  # s a refused client is read (so it sees the message, not a reset)


class TcpLink:
    """The TCP serving loop and its client bookkeeping; mixed into :class:`VirtualPioneer`, whose
    ``_on_bytes``, ``_tick``, ``tick_period``, ``_disconnect``, ``_finish`` and state it uses."""

    def open_tcp(self, port: int = DEFAULT_TCP_PORT, host: str = "127.0.0.1") -> str:
        """Bind the listening socket (``port=0`` picks a free one); returns the ``socket://`` URL."""
        if host not in ("127.0.0.1", "localhost", "::1"):
            raise ValueError(f"the emulator listens on loopback only, got host {host!r}")
        srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            srv.bind(("127.0.0.1", port))
        except OSError as err:
            srv.close()
            raise RobotConnectionError(f"cannot listen on 127.0.0.1:{port}: {err.strerror or err}; "
                                       f"is another emulator or MobileSim running? try --tcp {port + 1}") from err
        srv.listen(4)
        self._server = srv
        self.port = srv.getsockname()[1]
        self.url = f"socket://127.0.0.1:{self.port}"
        return self.url

    def serve_tcp(self, port: int = DEFAULT_TCP_PORT, host: str = "127.0.0.1", announce=print) -> None:
        """Listen on 127.0.0.1 and serve one client after another until :meth:`shutdown`."""
        url = self.url if getattr(self, "_server", None) else self.open_tcp(port, host)
        if announce:
            announce(url)
        srv = self._server
        out = bytearray()
        period = self.tick_period
        next_tick = time.monotonic()
        try:
            while not self._stop.is_set():
                client = self._client
                fds = [srv, self._wake_r] + ([client] if client else []) + list(self._refused)
                wfds = [client] if client is not None and out else []
                r, w, _ = select.select(fds, wfds, [], max(0.0, next_tick - time.monotonic()))
                if self._wake_r in r:
                    os.read(self._wake_r, 64)
                if client is not None and client in r and not self._read_client(client, out):
                    self._drop_client("client gone")
                for sock in [s for s in r if s in self._refused]:
                    self._drain_refused(sock)
                if srv in r:
                    self._accept(srv, out)
                now = time.monotonic()
                if now >= next_tick:
                    self._tick(out if self._client is not None else bytearray())
                    next_tick += period
                    if now - next_tick > 1.0:  # we fell far behind (debugger, suspended): do not race
                        next_tick = now + period
                if (self._client is not None and self._idle_since is not None
                        and now - self._idle_since > self.handshake_timeout):
                    self.clients["timed_out"] += 1
                    self._drop_client(f"no handshake within {self.handshake_timeout:g} s")
                if self._client is None:
                    out.clear()
                elif out:
                    try:
                        del out[:self._client.send(bytes(out))]
                    except BlockingIOError:
                        pass
                    except OSError:
                        self._drop_client("client gone")
                for sock, deadline in list(self._refused.items()):
                    if now > deadline:
                        self._close_refused(sock)
        finally:
            if self._client is not None:
                self._drop_client("shutdown")
            for sock in list(self._refused):
                self._close_refused(sock)
            self._finish()
            srv.close()
            self._server = None

    def _holds_robot(self) -> bool:
        """Whether the TCP client has begun a handshake or holds an open session (not after CLOSE)."""
        return self._client is not None and not self.conn.idle

    def _read_client(self, client: socket.socket, out: bytearray) -> bool:
        """Read what the client sent; False once it has gone away."""
        try:
            data = client.recv(4096)
        except BlockingIOError:
            return True
        except OSError:
            return False
        if not data:
            return False
        self._on_bytes(data, out)
        return True

    def _accept(self, srv: socket.socket, out: bytearray) -> None:
        try:
            newcomer, _ = srv.accept()
        except OSError:
            return
        newcomer.setblocking(False)
        if self._holds_robot():
            # the holder may have closed its socket just before this client connected
            ready, _, _ = select.select([self._client], [], [], EOF_GRACE)
            if ready and not self._read_client(self._client, out):
                self._drop_client("client gone")
        if self._holds_robot():
            self._refuse(newcomer)
            return
        if self._client is not None:
            self.clients["replaced"] += 1
            self._drop_client("replaced by a new client (the old one had closed its session)")
            out.clear()
        newcomer.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._client = newcomer
        self._idle_since = time.monotonic()
        self.clients["served"] += 1
        log.info("client connected")

    def _drop_client(self, why: str) -> None:
        client, self._client = self._client, None
        try:
            client.close()
        except OSError:
            pass
        with self.lock:
            self._disconnect()
        self._idle_since = None
        log.info("client dropped (%s); waiting for the next", why)

    def _refuse(self, sock: socket.socket) -> None:
        """Tell a second client the robot is busy, then close it once it has read that."""
        self.clients["refused"] += 1
        log.info("refused a second client: one session at a time")
        try:
            sock.send(BUSY_MESSAGE)
            sock.shutdown(socket.SHUT_WR)
        except OSError:
            pass
        self._refused[sock] = time.monotonic() + REFUSED_LINGER

    def _drain_refused(self, sock: socket.socket) -> None:
        try:
            data = sock.recv(4096)
        except BlockingIOError:
            return
        except OSError:
            data = b""
        if not data:
            self._close_refused(sock)

    def _close_refused(self, sock: socket.socket) -> None:
        self._refused.pop(sock, None)
        try:
            sock.close()
        except OSError:
            pass
