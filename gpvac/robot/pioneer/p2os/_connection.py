"""Both ends of a Pioneer connection as sans-I/O objects (bytes in, events out, bytes to send).

Strategy (h11 style): the caller owns the I/O. It passes whatever bytes arrived to
``receive_data``, then calls ``next_event`` until it returns :data:`NEED_DATA`. To send, it asks
the connection for the bytes (``send``/``send_sip``), which also checks that the message is
legal in the current handshake state (:mod:`._state`) and raises LocalProtocolError if not.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from gpvac.errors import LocalProtocolError
from gpvac.robot.pioneer.p2os import _state as st
from gpvac.robot.pioneer.p2os._commands import ClientCommand, P2osCommand, decode_command, encode_command
from gpvac.robot.pioneer.p2os._framing import MAX_RECEIVE_COUNT, MAX_SEND_COUNT, Corrupt, Frame, FrameDecoder
from gpvac.robot.pioneer.p2os._packets import (
    Sip, Sync2Reply, SyncEcho, encode_config, encode_sip, encode_sync2_reply, encode_sync_echo,
    parse_server_packet,
)


class _NeedData:
    _instance = None

    def __new__(cls):
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return "NEED_DATA"

    def __bool__(self) -> bool:
        return False


#: Returned by ``next_event`` when the buffered bytes hold no complete packet.
NEED_DATA = _NeedData()

# Which table key a command number means, tried in order (the byte is the same; the robot
# reads it by its own state, and so does the table).
_SEND_KEYS = {0: ("send SYNC0", "send PULSE"), 1: ("send SYNC1", "send OPEN"), 2: ("send SYNC2", "send CLOSE")}


def _recv_key(event) -> str:
    if isinstance(event, Sip):
        return "recv SIP"
    if isinstance(event, SyncEcho):
        return f"recv SYNC{event.step}"
    if isinstance(event, Sync2Reply):
        return "recv SYNC2"
    return "recv other"


class _FrameReader:
    """What both ends share: bytes in, frames out, a dropped frame a counted Corrupt event."""

    def _start_reading(self, max_count: int) -> None:
        self._frames = FrameDecoder(max_count)
        self.corrupt_count = 0

    def receive_data(self, data: bytes) -> None:
        self._frames.feed(data)

    def _next_frame(self):
        """The next good Frame, a Corrupt event (counted), or NEED_DATA."""
        item = self._frames.next()
        if item is None:
            return NEED_DATA
        if isinstance(item, Corrupt):
            self.corrupt_count += 1
        return item


class ClientConnection(_FrameReader):
    """The client (computer) end: decodes robot packets, encodes and checks commands.

    ``supported``: command numbers the robot's firmware has; others are refused on send.
    Counters: ``corrupt_count`` (dropped packets), ``skipped_bytes`` (noise between packets).
    """

    def __init__(self, supported: frozenset[int] | None = None):
        self.state = st.CLIENT_START
        self.supported = supported
        self._start_reading(MAX_RECEIVE_COUNT)

    @property
    def skipped_bytes(self) -> int:
        return self._frames.skipped_bytes

    def flush(self):
        """The line went quiet mid-packet: return ``Corrupt`` for the partial packet, or None."""
        bad = self._frames.flush()
        if bad is not None:
            self.corrupt_count += 1
        return bad

    def next_event(self):
        item = self._next_frame()
        if not isinstance(item, Frame):
            return item
        event = parse_server_packet(item.body, item.raw)
        if isinstance(event, Corrupt):
            self.corrupt_count += 1
            return event
        nxt = st.CLIENT_TRANSITIONS[self.state].get(_recv_key(event))
        if nxt is not None:
            self.state = nxt
        return event

    def events(self):
        """Every complete event now buffered (a convenience loop over ``next_event``)."""
        while (event := self.next_event()) is not NEED_DATA:
            yield event

    def _transition(self, code: int) -> str:
        table = st.CLIENT_TRANSITIONS[self.state]
        for key in _SEND_KEYS.get(code, ()):
            if key in table:
                return table[key]
        if code not in _SEND_KEYS and "send *" in table:
            return table["send *"]
        keys = _SEND_KEYS.get(code)
        what = " / ".join(k.split()[1] for k in keys) if keys else P2osCommand(code).name
        raise LocalProtocolError(
            f"cannot send {what} in connection state {self.state}: legal here are "
            f"{', '.join(k for k in table if k.startswith('send')) or 'no sends'}"
            + ("; finish the handshake (SYNC0, SYNC1, SYNC2, OPEN) first" if self.state != st.OPEN else ""))

    def send(self, command: P2osCommand) -> bytes:
        """The wire bytes of ``command``; the state advances only if encoding succeeds."""
        nxt = self._transition(int(command.code))
        supported = self.supported if int(command.code) not in _SEND_KEYS else None
        data = encode_command(command, supported)
        self.state = nxt
        return data

    def timeout(self) -> None:
        """No reply came in time: go back as the table says (to UNSYNCED while syncing)."""
        nxt = st.CLIENT_TRANSITIONS[self.state].get("timeout")
        if nxt is not None:
            self.state = nxt


@dataclass(frozen=True)
class SessionOpened:
    """The client sent OPEN after a complete sync: the robot starts sending SIPs."""


@dataclass(frozen=True)
class SessionClosed:
    """The session ended (CLOSE received, or the client went away)."""

    reason: str = "CLOSE"


_RECV_NAMES_SERVING = {0: "recv PULSE", 1: "recv OPEN", 2: "recv CLOSE"}


class ServerConnection(_FrameReader):
    """The robot end: decodes client commands, answers the sync steps, encodes SIPs.

    ``next_event`` returns every :class:`ClientCommand` (in every state, so a watchdog can see
    any packet), plus :class:`SessionOpened` / :class:`SessionClosed` when the state says so,
    and :class:`Corrupt` for dropped bytes. Sync replies are queued: send ``data_to_send()``.
    """

    def __init__(self, name: str, robot_class: str, subclass: str):
        self.strings = (name, robot_class, subclass)
        self.state = st.SERVER_START
        self._start_reading(MAX_SEND_COUNT)
        self._pending: deque = deque()
        self._out = bytearray()

    @property
    def serving(self) -> bool:
        return self.state == st.SERVING

    @property
    def idle(self) -> bool:
        """No handshake under way and no session open (never synced, or after CLOSE)."""
        return self.state == st.IDLE

    def data_to_send(self) -> bytes:
        out = bytes(self._out)
        self._out.clear()
        return out

    def disconnect(self) -> None:
        """The client went away (socket closed): back to IDLE, ending any session."""
        was = self.state
        self.state = st.SERVER_TRANSITIONS[self.state].get("disconnect", self.state)
        self._frames = FrameDecoder(MAX_SEND_COUNT)
        self._out.clear()
        if was == st.SERVING:
            self._pending.append(SessionClosed("client disconnected"))

    def next_event(self):
        if self._pending:
            return self._pending.popleft()
        item = self._next_frame()
        if not isinstance(item, Frame):
            return item
        command = decode_command(item.body)
        self._advance(command)
        return command

    def _advance(self, command: ClientCommand) -> None:
        was = self.state
        table = st.SERVER_TRANSITIONS[was]
        if was == st.SERVING:
            key = _RECV_NAMES_SERVING.get(command.code, "recv *")
        else:
            key = f"recv SYNC{command.code}" if command.code in (0, 1, 2) else "recv other"
            if was == st.READY and command.code in (1, 2):
                key = "recv OPEN" if command.code == 1 else "recv CLOSE"
        nxt = table.get(key)
        if nxt is None:
            return
        self.state = nxt
        if was != st.SERVING and key.startswith("recv SYNC"):
            if nxt == st.GOT_SYNC0 and command.code == 0:
                self._out += encode_sync_echo(0)
            elif nxt == st.GOT_SYNC1 and command.code == 1:
                self._out += encode_sync_echo(1)
            elif nxt == st.READY:
                self._out += encode_sync2_reply(*self.strings)
        if nxt == st.SERVING and was != st.SERVING:
            self._pending.append(SessionOpened())
        elif was == st.SERVING and nxt != st.SERVING:
            self._pending.append(SessionClosed("CLOSE"))

    def send_sip(self, sip: Sip) -> bytes:
        if self.state != st.SERVING:
            raise LocalProtocolError(f"a SIP may only be sent while a session is open (state {self.state})")
        return encode_sip(sip)

    def send_config(self, fields: dict) -> bytes:
        if self.state != st.SERVING:
            raise LocalProtocolError(f"a CONFIG packet may only be sent while a session is open (state {self.state})")
        return encode_config(fields)
