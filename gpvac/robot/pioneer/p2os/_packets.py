"""Robot-to-client packets: typed events, parsing (client side) and encoding (robot side).

Strategy: every field stays in raw robot units here (the codec knows no robot model); the
driver converts with the model's factors. All data integers are little-endian; only the
packet checksum (in ``_framing``) is big-endian.

Standard SIP layout after the type byte 0x3S (0x32 stopped, 0x33 moving)::

    xpos u16 (15 bits)  ypos u16 (15 bits)  thpos s16  lvel s16  rvel s16  battery u8
    stall_bumpers u16   control s16   flags u16   compass u8   sonar_count u8
    sonar_count x (number u8, range u16)   grip_state u8  anport u8  analog u8  digin u8  digout u8
    [extra bytes of newer firmware, kept as ``extra``]
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

from gpvac.errors import LocalProtocolError
from gpvac.robot.pioneer.p2os._framing import Corrupt, frame

SIP_STOPPED = 0x32
SIP_MOVING = 0x33
SIP_TYPES = frozenset(range(0x30, 0x35))  # P2OS-ROS accepts 0x30-0x34 as standard SIPs
CONFIG_TYPE = 0x20

_SIP_HEAD = struct.Struct("<HHhhhBHhHBB")  # xpos .. sonar count: 19 bytes
_SIP_TAIL = struct.Struct("<BBBBB")


@dataclass(frozen=True)
class Sip:
    """A standard server information packet, every field in raw robot units."""

    status: int = SIP_STOPPED
    xpos: int = 0
    ypos: int = 0
    thpos: int = 0
    lvel: int = 0
    rvel: int = 0
    battery: int = 0
    stall_bumpers: int = 0
    control: int = 0
    flags: int = 0
    compass: int = 0
    sonar: tuple[tuple[int, int], ...] = ()
    grip_state: int = 0
    anport: int = 0
    analog: int = 0
    digin: int = 0
    digout: int = 0
    extra: bytes = b""

    @property
    def moving(self) -> bool:
        return self.status == SIP_MOVING

    @property
    def stall_left(self) -> bool:
        return bool(self.stall_bumpers & 0x0001)

    @property
    def stall_right(self) -> bool:
        return bool(self.stall_bumpers & 0x0100)

    @property
    def rear_bumpers(self) -> int:
        return (self.stall_bumpers & 0x00FE) >> 1

    @property
    def front_bumpers(self) -> int:
        return (self.stall_bumpers & 0xFE00) >> 9

    @property
    def motors_enabled_flag(self) -> bool:
        return bool(self.flags & 0x0001)


@dataclass(frozen=True)
class SyncEcho:
    """The robot echoed SYNC0 or SYNC1 (``step`` 0 or 1; 2 if a SYNC2 reply carried no strings)."""

    step: int


@dataclass(frozen=True)
class Sync2Reply:
    """The SYNC2 reply: the robot's name, class and subclass (e.g. "Pioneer", "Pioneer", "pion1m")."""

    name: str
    robot_class: str
    subclass: str


@dataclass(frozen=True)
class ConfigPacket:
    """The CONFIG reply (type 0x20): ``fields`` in the firmware's order, as far as the packet goes.

    Read a field as ``packet.watchdog`` or ``packet.fields["watchdog"]``.
    """

    fields: dict = field(default_factory=dict)

    def __getattr__(self, name):
        fields = object.__getattribute__(self, "fields")
        if name in fields:
            return fields[name]
        raise AttributeError(f"CONFIG packet has no field {name!r} (fields: {', '.join(fields)})")


@dataclass(frozen=True)
class OtherPacket:
    """A well-formed packet of a type gpvac does not interpret (encoder, gyro, IO ...)."""

    ptype: int
    data: bytes


#: CONFIG packet fields in order: (name, kind) with kind str / u8 / u16 / s16.
CONFIG_LAYOUT: tuple[tuple[str, str], ...] = (
    ("robot_class", "str"), ("subclass", "str"), ("serial", "str"), ("four_mots", "u8"),
    ("rot_vel_top", "u16"), ("trans_vel_top", "u16"), ("rot_accel_top", "u16"),
    ("trans_accel_top", "u16"), ("pwm_max", "u16"), ("name", "str"), ("sip_cycle", "u8"),
    ("host_baud", "u8"), ("aux1_baud", "u8"), ("has_gripper", "u16"), ("front_sonar", "u16"),
    ("rear_sonar", "u8"), ("low_battery", "u16"), ("rev_count", "u16"), ("watchdog", "u16"),
    ("normal_mpacs", "u8"), ("stall_val", "u16"), ("stall_count", "u16"), ("joy_vel", "u16"),
    ("joy_rot_vel", "u16"), ("rot_vel_max", "u16"), ("trans_vel_max", "u16"),
    ("rot_accel", "u16"), ("rot_decel", "u16"), ("rot_kp", "u16"), ("rot_kv", "u16"),
    ("rot_ki", "u16"), ("trans_accel", "u16"), ("trans_decel", "u16"), ("trans_kp", "u16"),
    ("trans_kv", "u16"), ("trans_ki", "u16"), ("front_bumps", "u8"), ("rear_bumps", "u8"),
    ("has_charger", "u8"), ("sonar_cycle", "u8"), ("reset_baud", "u8"), ("gyro_type", "u8"),
    ("drift_factor", "s16"),
)
_INT_FORMATS = {"u8": "<B", "u16": "<H", "s16": "<h"}

ServerEvent = Sip | SyncEcho | Sync2Reply | ConfigPacket | OtherPacket | Corrupt


def _cstrings(data: bytes, n: int) -> list[str]:
    parts = data.split(b"\x00")
    out = [p.decode("latin-1") for p in parts[:n]]
    return out + [""] * (n - len(out))


def parse_sip(body: bytes) -> Sip:
    """Parse a standard SIP body (type byte first); ValueError if it is too short."""
    if len(body) < 1 + _SIP_HEAD.size:
        raise ValueError(f"SIP too short: {len(body)} bytes, need at least {1 + _SIP_HEAD.size + _SIP_TAIL.size}")
    (x, y, th, lv, rv, batt, stall, control, flags, compass, n) = _SIP_HEAD.unpack_from(body, 1)
    pos = 1 + _SIP_HEAD.size
    need = pos + 3 * n + _SIP_TAIL.size
    if len(body) < need:
        raise ValueError(f"SIP with {n} sonar readings needs {need} bytes, got {len(body)}")
    sonar = tuple((body[pos + 3 * i], body[pos + 3 * i + 1] | (body[pos + 3 * i + 2] << 8)) for i in range(n))
    pos += 3 * n
    grip, anport, analog, digin, digout = _SIP_TAIL.unpack_from(body, pos)
    return Sip(body[0], x & 0x7FFF, y & 0x7FFF, th, lv, rv, batt, stall, control, flags, compass,
               sonar, grip, anport, analog, digin, digout, bytes(body[pos + _SIP_TAIL.size:]))


def parse_config(body: bytes) -> ConfigPacket:
    fields: dict = {}
    pos = 1
    for name, kind in CONFIG_LAYOUT:
        if pos >= len(body):
            break
        if kind == "str":
            end = body.find(b"\x00", pos)
            end = len(body) if end < 0 else end
            fields[name] = body[pos:end].decode("latin-1")
            pos = end + 1
        else:
            fmt = _INT_FORMATS[kind]
            size = struct.calcsize(fmt)
            if pos + size > len(body):
                break
            fields[name] = struct.unpack_from(fmt, body, pos)[0]
            pos += size
    return ConfigPacket(fields)


def parse_server_packet(body: bytes, raw: bytes = b"") -> ServerEvent:
    """Turn a checked packet body from the robot into a typed event (``Corrupt`` if malformed)."""
    ptype = body[0]
    if ptype in (0, 1, 2) and len(body) == 1:
        return SyncEcho(ptype)
    if ptype == 2:
        name, cls, sub = _cstrings(bytes(body[1:]), 3)
        return Sync2Reply(name, cls, sub)
    if ptype in SIP_TYPES:
        try:
            return parse_sip(body)
        except ValueError as err:
            return Corrupt(f"malformed SIP: {err}", raw or bytes(body))
    if ptype == CONFIG_TYPE:
        return parse_config(body)
    return OtherPacket(ptype, bytes(body[1:]))


# ---- robot side: encoding -------------------------------------------------------------------

def _check(name: str, value: int, lo: int, hi: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise LocalProtocolError(f"SIP field {name}={value!r} is outside {lo}..{hi}")
    return value


def encode_sip(sip: Sip) -> bytes:
    """The wire bytes of a standard SIP; positions are masked to 15 bits as the robot does."""
    _check("status", sip.status, 0x30, 0x3F)
    head = _SIP_HEAD.pack(
        sip.xpos & 0x7FFF, sip.ypos & 0x7FFF, _check("thpos", sip.thpos, -32768, 32767),
        _check("lvel", sip.lvel, -32768, 32767), _check("rvel", sip.rvel, -32768, 32767),
        _check("battery", sip.battery, 0, 255), _check("stall_bumpers", sip.stall_bumpers, 0, 0xFFFF),
        _check("control", sip.control, -32768, 32767), _check("flags", sip.flags, 0, 0xFFFF),
        _check("compass", sip.compass, 0, 255), _check("sonar count", len(sip.sonar), 0, 255))
    sonar = b"".join(struct.pack("<BH", _check("sonar number", num, 0, 255), _check("sonar range", rng, 0, 0xFFFF))
                     for num, rng in sip.sonar)
    tail = _SIP_TAIL.pack(*(_check(n, getattr(sip, n), 0, 255)
                            for n in ("grip_state", "anport", "analog", "digin", "digout")))
    return frame(bytes([sip.status]) + head + sonar + tail + bytes(sip.extra))


def encode_sync_echo(step: int) -> bytes:
    if step not in (0, 1, 2):
        raise LocalProtocolError(f"sync step must be 0, 1 or 2, got {step!r}")
    return frame(bytes([step]))


def encode_sync2_reply(name: str, robot_class: str, subclass: str) -> bytes:
    body = bytes([2]) + b"".join(s.encode("latin-1") + b"\x00" for s in (name, robot_class, subclass))
    return frame(body)


def encode_config(fields: dict) -> bytes:
    """A CONFIG packet with the fields of :data:`CONFIG_LAYOUT` (missing ones sent as 0 / "")."""
    out = bytearray([CONFIG_TYPE])
    for name, kind in CONFIG_LAYOUT:
        value = fields.get(name, "" if kind == "str" else 0)
        if kind == "str":
            out += str(value).encode("latin-1") + b"\x00"
        else:
            out += struct.pack(_INT_FORMATS[kind], value)
    return frame(bytes(out))
