"""Packet framing of the Pioneer serial protocol (both directions), with no I/O.

Strategy: a packet on the wire is ``FA FB N body... CH CL`` where ``N`` counts the body and
the two checksum bytes (so the packet is ``N + 3`` bytes long) and the checksum is taken over
the body only (see :func:`checksum`). :class:`FrameDecoder` hunts for the header in whatever
chunks arrive, and on a bad checksum or an impossible count it reports the candidate as
corrupt and resumes hunting *one byte after the false header*, so a real packet that a false
header swallowed is still found.
"""

from __future__ import annotations

from dataclasses import dataclass

from gpvac.errors import LocalProtocolError

HEADER = b"\xfa\xfb"
#: Smallest legal count byte: one body byte (the command/type number) plus the checksum.
MIN_COUNT = 3
#: Largest count byte we accept from the robot (AROS allows up to 249; P2OS/PSOS ~200).
MAX_RECEIVE_COUNT = 249
#: Largest count byte we send: P2OS ignores a client packet whose count exceeds 200.
MAX_SEND_COUNT = 200


def checksum(body: bytes) -> int:
    """The 16-bit packet checksum of ``body`` (the bytes from the type byte to the last data byte).

    Bytes are summed as big-endian 16-bit words (first byte high) modulo 2**16; an odd last
    byte is XORed into the low byte.
    """
    c = 0
    n = len(body)
    for i in range(0, n - 1, 2):
        c = (c + ((body[i] << 8) | body[i + 1])) & 0xFFFF
    if n % 2:
        c ^= body[-1]
    return c


def frame(body: bytes, max_count: int = MAX_SEND_COUNT) -> bytes:
    """Wrap ``body`` (type/command byte + data) into a full packet with header and checksum."""
    if not body:
        raise LocalProtocolError("a packet needs at least the command/type byte; got an empty body")
    count = len(body) + 2
    if count > max_count:
        raise LocalProtocolError(
            f"packet too long: byte count {count} (body {len(body)} bytes + 2) exceeds {max_count}; "
            f"shorten the string argument")
    c = checksum(body)
    return HEADER + bytes([count]) + bytes(body) + bytes([c >> 8, c & 0xFF])


@dataclass(frozen=True)
class Frame:
    """A packet with a correct checksum: its body (type byte first) and its wire bytes."""

    body: bytes
    raw: bytes


@dataclass(frozen=True)
class Corrupt:
    """Bytes that were dropped: a bad checksum, an impossible count or a malformed packet
    (``reason`` says which, ``raw`` holds the bytes). The decoder yields it for a bad frame,
    and the connections pass it on as their event."""

    reason: str
    raw: bytes


class FrameDecoder:
    """Turn a byte stream in any chunking into :class:`Frame` / :class:`Corrupt` items.

    ``feed(data)`` buffers; ``next()`` returns the next item or ``None`` when more bytes are
    needed. ``flush()`` says "no more bytes are coming for now": an incomplete packet left in
    the buffer is reported as truncated and the bytes after its header are scanned again.
    Counters: ``frames``, ``bad_frames``, ``skipped_bytes`` (noise outside any packet).
    """

    def __init__(self, max_count: int = MAX_RECEIVE_COUNT):
        self._buf = bytearray()
        self.max_count = max_count
        self.frames = 0
        self.bad_frames = 0
        self.skipped_bytes = 0

    @property
    def buffered(self) -> int:
        return len(self._buf)

    def feed(self, data: bytes) -> None:
        self._buf += data

    def _skip(self, n: int) -> None:
        del self._buf[:n]

    def _hunt(self) -> bool:
        """Drop noise up to the next header; True if a header (or a lone final 0xFA) starts the buffer."""
        buf = self._buf
        idx = buf.find(HEADER)
        if idx < 0:
            # keep a trailing 0xFA: it may be the first half of a header split across chunks
            keep = 1 if buf.endswith(b"\xfa") else 0
            self.skipped_bytes += len(buf) - keep
            del buf[:len(buf) - keep]
            return False
        if idx:
            self.skipped_bytes += idx
            self._skip(idx)
        return True

    def _bad(self, reason: str, n: int) -> Corrupt:
        raw = bytes(self._buf[:n])
        self.bad_frames += 1
        self.skipped_bytes += 1
        self._skip(1)  # resume hunting right after the false header's first byte
        return Corrupt(reason, raw)

    def next(self) -> Frame | Corrupt | None:
        if not self._hunt() or len(self._buf) < 3:
            return None
        count = self._buf[2]
        if count < MIN_COUNT or count > self.max_count:
            return self._bad(f"impossible byte count {count} (must be {MIN_COUNT}..{self.max_count})", 3)
        total = count + 3
        if len(self._buf) < total:
            return None
        raw = bytes(self._buf[:total])
        body = raw[3:-2]
        want = checksum(body)
        got = (raw[-2] << 8) | raw[-1]
        if want != got:
            return self._bad(f"bad checksum 0x{got:04X} (computed 0x{want:04X})", total)
        self._skip(total)
        self.frames += 1
        return Frame(body, raw)

    def flush(self) -> Corrupt | None:
        """Give up on an incomplete packet at the front of the buffer (the sender paused)."""
        if not self._hunt() or len(self._buf) < 2:
            return None
        if len(self._buf) >= 3 and self._buf[2] + 3 <= len(self._buf):
            return None  # complete: next() will deal with it
        return self._bad(f"truncated packet ({len(self._buf)} bytes of a packet were received)", len(self._buf))
