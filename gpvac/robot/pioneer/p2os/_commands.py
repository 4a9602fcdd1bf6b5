"""Client commands: numbers, argument types, encoding (client side) and decoding (robot side).

Rules:
- A command is its number, then optionally one argument-type byte and the argument.
  ``0x3B`` = positive int (2 bytes little-endian), ``0x1B`` = negative int sent as its
  absolute value, ``0x2B`` = string (a length byte, then the characters).
- Commands without an argument go out as the bare number (``PULSE = FA FB 03 00 00 00``).
- :func:`encode_command` refuses, with :class:`~gpvac.errors.LocalProtocolError`, an unknown
  command, a missing/extra argument, a value outside the command's range and a packet over
  200 bytes. :func:`decode_command` (used by the emulator) is tolerant like a real robot: it
  accepts ARIA's ``OPEN 1`` style and P2OS-ROS's type-byte-without-value style.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from gpvac.errors import LocalProtocolError
from gpvac.robot.pioneer.p2os._framing import MAX_SEND_COUNT, frame

ARG_INT = 0x3B
ARG_NINT = 0x1B
ARG_STR = 0x2B


class Cmd(IntEnum):
    """Command numbers (ARIA ``ArCommands.h``, P2OS manual Table 6)."""

    SYNC0 = 0
    SYNC1 = 1
    SYNC2 = 2
    POLLING = 3
    ENABLE = 4
    SETA = 5
    SETV = 6
    SETO = 7
    MOVE = 8
    SETRV = 10
    VEL = 11
    HEAD = 12
    DHEAD = 13
    SAY = 15
    CONFIG = 18
    ENCODER = 19
    RVEL = 21
    SETRA = 23
    SONAR = 28
    STOP = 29
    DIGOUT = 30
    VEL2 = 32
    PTUPOS = 41
    BUMPSTALL = 44
    HOSTBAUD = 50
    E_STOP = 55
    SIM_SET_POSE = 224  # MobileSim-only
    SIM_RESET = 225


# After the handshake the three SYNC numbers mean something else.
PULSE = Cmd.SYNC0
OPEN = Cmd.SYNC1
CLOSE = Cmd.SYNC2

NONE, INT, SINT, STR = "none", "int", "sint", "str"


@dataclass(frozen=True)
class CommandSpec:
    """What one command takes: ``kind`` of argument and its inclusive range (or max string length)."""

    kind: str
    lo: int = 0
    hi: int = 0
    doc: str = ""


#: The argument rules of every command gpvac may send.
SPECS: dict[int, CommandSpec] = {
    Cmd.SYNC0: CommandSpec(NONE, doc="sync step 0 / PULSE keep-alive"),
    Cmd.SYNC1: CommandSpec(NONE, doc="sync step 1 / OPEN the controller"),
    Cmd.SYNC2: CommandSpec(NONE, doc="sync step 2 / CLOSE the session"),
    Cmd.POLLING: CommandSpec(STR, 0, 32, "sonar polling sequence, one sonar number a byte"),
    Cmd.ENABLE: CommandSpec(INT, 0, 1, "1 = motors on, 0 = off"),
    Cmd.SETA: CommandSpec(SINT, -32767, 32767, "+ accel / - decel, mm/s2"),
    Cmd.SETV: CommandSpec(INT, 0, 32767, "max translational velocity, mm/s"),
    Cmd.SETO: CommandSpec(NONE, doc="reset odometry to 0,0,0"),
    Cmd.MOVE: CommandSpec(SINT, -32767, 32767, "translate by mm"),
    Cmd.SETRV: CommandSpec(INT, 0, 32767, "max rotational velocity, deg/s"),
    Cmd.VEL: CommandSpec(SINT, -32767, 32767, "translational velocity, mm/s"),
    Cmd.HEAD: CommandSpec(SINT, -32767, 32767, "turn to absolute heading, deg"),
    Cmd.DHEAD: CommandSpec(SINT, -32767, 32767, "turn by deg, + = CCW"),
    Cmd.SAY: CommandSpec(STR, 0, 40, "up to 20 (duration, tone) byte pairs"),
    Cmd.CONFIG: CommandSpec(INT, 0, 32767, "request a CONFIG packet"),
    Cmd.ENCODER: CommandSpec(INT, 0, 2, "encoder packets: 2 continuous, 1 once, 0 stop"),
    Cmd.RVEL: CommandSpec(SINT, -32767, 32767, "rotational velocity, deg/s, + = CCW"),
    Cmd.SETRA: CommandSpec(SINT, -32767, 32767, "+ rot accel / - decel, deg/s2"),
    Cmd.SONAR: CommandSpec(INT, 0, 1, "1 = sonar on, 0 = off"),
    Cmd.STOP: CommandSpec(NONE, doc="stop, motors stay enabled"),
    Cmd.DIGOUT: CommandSpec(INT, 0, 0xFFFF, "high byte mask, low byte values"),
    Cmd.VEL2: CommandSpec(SINT, -32767, 32767, "left (high byte) / right (low byte) wheel velocity"),
    Cmd.PTUPOS: CommandSpec(INT, 0, 0xFFFF, "position servo: high byte port, low byte pulse width"),
    Cmd.BUMPSTALL: CommandSpec(INT, 0, 3, "stall on bump: 0 off, 1 front, 2 rear, 3 both"),
    Cmd.HOSTBAUD: CommandSpec(INT, 0, 4, "0=9600 1=19200 2=38400 3=57600 4=115200"),
    Cmd.E_STOP: CommandSpec(NONE, doc="emergency stop"),
}


@dataclass(frozen=True)
class P2osCommand:
    """One client command: its number and argument (``None``, an ``int`` or ``bytes``)."""

    code: int
    arg: int | bytes | None = None

    @property
    def name(self) -> str:
        return command_name(self.code)

    def __str__(self) -> str:
        return self.name if self.arg is None else f"{self.name} {self.arg!r}"


def command_name(code: int) -> str:
    try:
        return Cmd(code).name
    except ValueError:
        return f"command #{code}"


def vel2_arg(left: int, right: int) -> int:
    """Pack VEL2 wheel values (signed bytes, units of Vel2Divisor mm/s) into the signed int sent."""
    for side, value in (("left", left), ("right", right)):
        if not -128 <= value <= 127:
            raise LocalProtocolError(f"VEL2 {side} wheel value {value} is outside -128..127 (units of the "
                                     f"model's Vel2Divisor mm/s); lower the speed")
    word = ((left & 0xFF) << 8) | (right & 0xFF)
    return word - 0x10000 if word >= 0x8000 else word


def vel2_split(arg: int) -> tuple[int, int]:
    """The (left, right) signed byte values carried by a decoded VEL2 argument."""
    word = arg & 0xFFFF
    left, right = word >> 8, word & 0xFF
    return (left - 256 if left > 127 else left), (right - 256 if right > 127 else right)


def encode_command(command: P2osCommand, supported: frozenset[int] | None = None) -> bytes:
    """The wire bytes of ``command``; refuses anything the robot would reject or misread.

    ``supported``: the command numbers the robot's firmware has (see ``RobotModel``); a
    command outside it is refused rather than sent to a robot that would ignore it.
    """
    code, arg = int(command.code), command.arg
    spec = SPECS.get(code)
    if spec is None:
        raise LocalProtocolError(f"unknown command number {code}: gpvac only sends {sorted(int(c) for c in SPECS)}")
    name = command_name(code)
    if supported is not None and code not in supported:
        raise LocalProtocolError(f"{name} is not supported by this robot's firmware; use one of "
                                 f"{', '.join(sorted(command_name(c) for c in supported))}")
    if spec.kind == NONE:
        if arg is not None:
            raise LocalProtocolError(f"{name} takes no argument, got {arg!r}")
        return frame(bytes([code]))
    if arg is None:
        raise LocalProtocolError(f"{name} needs {'a string' if spec.kind == STR else 'an integer'} argument")
    if spec.kind == STR:
        if isinstance(arg, str):
            arg = arg.encode("latin-1")
        if not isinstance(arg, (bytes, bytearray)):
            raise LocalProtocolError(f"{name} takes a bytes argument, got {type(arg).__name__}")
        if len(arg) > spec.hi:
            raise LocalProtocolError(f"{name} argument is {len(arg)} bytes; at most {spec.hi} allowed")
        body = bytes([code, ARG_STR, len(arg)]) + bytes(arg)
        if len(body) + 2 > MAX_SEND_COUNT:
            raise LocalProtocolError(f"{name} packet would be {len(body) + 2} bytes, over {MAX_SEND_COUNT}")
        return frame(body)
    if isinstance(arg, bool) or not isinstance(arg, int):
        raise LocalProtocolError(f"{name} takes an integer argument, got {arg!r}")
    if not spec.lo <= arg <= spec.hi:
        raise LocalProtocolError(f"{name} argument {arg} is out of range {spec.lo}..{spec.hi} ({spec.doc})")
    kind = ARG_NINT if arg < 0 else ARG_INT
    mag = -arg if arg < 0 else arg
    return frame(bytes([code, kind, mag & 0xFF, mag >> 8]))


@dataclass(frozen=True)
class ClientCommand:
    """A command as the robot received it (emulator side).

    ``arg`` is the int (sign applied) or the string bytes, or ``None`` when no value came.
    ``arg_type`` is the type byte seen (``None`` if there was none).
    """

    code: int
    arg: int | bytes | None
    arg_type: int | None = None

    @property
    def name(self) -> str:
        return command_name(self.code)


def decode_command(body: bytes) -> ClientCommand:
    """Read a client packet body (command byte first) as a real robot does, tolerantly."""
    code = body[0]
    if len(body) < 2:
        return ClientCommand(code, None, None)
    kind = body[1]
    rest = body[2:]
    if kind in (ARG_INT, ARG_NINT):
        if len(rest) < 2:
            return ClientCommand(code, None, kind)
        value = rest[0] | (rest[1] << 8)
        return ClientCommand(code, -value if kind == ARG_NINT else value, kind)
    if kind == ARG_STR:
        if not rest:
            return ClientCommand(code, b"", kind)
        text = bytes(rest[1:1 + rest[0]])
        return ClientCommand(code, text.rstrip(b"\x00"), kind)
    return ClientCommand(code, None, kind)
