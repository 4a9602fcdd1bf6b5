"""A client written from the manual, for the emulator tests: raw bytes out over TCP, the codec
only to read the robot's packets; and the box room those tests serve."""

from __future__ import annotations

import socket
import time

from gpvac.robot.pioneer.p2os import NEED_DATA, ClientConnection, Sip, Sync2Reply, SyncEcho
from gpvac.sim.ascii_room import parse_ascii_room

ROOM = parse_ascii_room("""
##########
#........#
#........#
#>.......#
#........#
##########
""", name="box")

H = bytes.fromhex
SYNC0, SYNC1, SYNC2 = H("FA FB 03 00 00 00"), H("FA FB 03 01 00 01"), H("FA FB 03 02 00 02")
OPEN_ARIA = H("FA FB 06 01 3B 01 00 02 3B")  # ARIA's OPEN 1
CLOSE = SYNC2


class RawClient:
    """Raw bytes to the robot; ``next(kind)`` waits for the robot's next packet of that kind."""

    def __init__(self, url):
        host, port = url.removeprefix("socket://").split(":")
        self.sock = socket.create_connection((host, int(port)), timeout=2)
        self.conn = ClientConnection()

    def send(self, data: bytes):
        self.sock.sendall(data)

    def next(self, kind, timeout=2.0):
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            while (event := self.conn.next_event()) is not NEED_DATA:
                if isinstance(event, kind):
                    return event
            self.sock.settimeout(max(0.01, end - time.monotonic()))
            try:
                data = self.sock.recv(4096)
            except socket.timeout:
                continue
            if not data:
                raise AssertionError(f"the emulator closed the connection while we waited for {kind.__name__}")
            self.conn.receive_data(data)
        raise AssertionError(f"no {kind.__name__} within {timeout} s")

    def session(self):
        """SYNC0, SYNC1, SYNC2 (a Pioneer 1 answers psos1m), OPEN; the first SIP."""
        for step, cmd in enumerate((SYNC0, SYNC1)):
            self.send(cmd)
            assert self.next(SyncEcho) == SyncEcho(step)
        self.send(SYNC2)
        assert self.next(Sync2Reply).subclass == "psos1m"
        self.send(OPEN_ARIA)
        return self.next(Sip)

    def closed_by_peer(self, timeout):
        """Whether the emulator closes this socket within ``timeout`` s (reading what comes)."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.sock.settimeout(max(0.01, end - time.monotonic()))
            try:
                if not self.sock.recv(4096):
                    return True
            except socket.timeout:
                pass
            except ConnectionResetError:
                return True
        return False

    def close(self):
        self.sock.close()
