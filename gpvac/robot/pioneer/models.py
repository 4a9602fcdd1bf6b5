"""Robot models: conversion factors, sizes, speed limits, sonar poses and firmware commands.

Three models, named on the command line as ``--model``:

- ``pioneer1`` (default): the seed paper's Pioneer 1 running PSOS, 7 sonars, no ENABLE /
  STOP / SONAR / CONFIG / E_STOP commands (P2 manual Table 6, PSOS column).
- ``p2dx``: Pioneer 2-DX with P2OS, 16 sonar positions (ARIA 2.9 ``p2dx.p``).
- ``p3dx``: Pioneer 3-DX with ARCOS, 16 sonars, VEL2.

Sources: ``shared/reference/pioneer-p2os.md`` sections 4-6 (ARIA ``params/*.p``). The angle
factors are the exact 2*pi/1024 and 2*pi/4096 the rounded file values stand for. Not in the
sources, so estimated here: the P2/P3 wheel base (0.33 m), the accelerations (P2OS defaults
0.3 m/s^2 and 100 deg/s^2, assumed for every model), the SYNC2 strings of a real PSOS robot
("Pioneer", "Pioneer", "psos1m" -- the ARIA subtype for PSOS Pioneer 1s), and the P3-DX
speed limits (taken equal to the P2-DX ones). The Pioneer 1's geometry, limits and sonar
(radius, wheel base, speeds, accelerations, sonar poses and range) are defined once, in the
continuous world's ``PIONEER1_BODY``, which is the model's ``geometry``; the P2-DX and P3-DX
share one body.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from difflib import get_close_matches

from gpvac.body import LENGTH, SONAR_BEAM, WIDTH
from gpvac.robot.pioneer.p2os import Cmd
from gpvac.sim.continuous import PIONEER1_BODY, RobotBody, wrap_angle

_BASE = frozenset({Cmd.SYNC0, Cmd.SYNC1, Cmd.SYNC2})
#: PSOS (Pioneer 1): the commands P2-MAN Table 6 lists with a PSOS version.
PSOS_COMMANDS = _BASE | {Cmd.POLLING, Cmd.SETV, Cmd.SETO, Cmd.SETRV, Cmd.VEL, Cmd.HEAD, Cmd.DHEAD,
                         Cmd.SAY, Cmd.RVEL, Cmd.DIGOUT, Cmd.PTUPOS}
#: P2OS (Pioneer 2): everything PSOS has and the P2OS 1.x additions.
P2OS_COMMANDS = PSOS_COMMANDS | {Cmd.ENABLE, Cmd.SETA, Cmd.MOVE, Cmd.CONFIG, Cmd.ENCODER, Cmd.SETRA,
                                 Cmd.SONAR, Cmd.STOP, Cmd.BUMPSTALL, Cmd.HOSTBAUD, Cmd.E_STOP}
#: ARCOS / AROS (Pioneer 3): P2OS plus VEL2.
ARCOS_COMMANDS = P2OS_COMMANDS | {Cmd.VEL2}


def _poses(rows) -> tuple[tuple[float, float, float], ...]:
    """(x mm, y mm, heading deg) rows -> (x m, y m, heading rad)."""
    return tuple((x / 1000.0, y / 1000.0, math.radians(d)) for x, y, d in rows)


@dataclass(frozen=True)
class RobotModel:
    """One Pioneer model as its firmware and its client software see it.

    Factors convert raw SIP units: ``dist_conv`` mm per position unit, ``vel_conv`` mm/s per
    wheel-velocity unit, ``angle_conv`` rad per heading unit, ``range_conv`` mm per sonar unit.
    Sizes and limits are SI (m, m/s, rad/s, m/s^2, rad/s^2). Sonar poses are (x forward,
    y left, heading) in m and rad in the robot frame. The radius, wheel base, speed and
    acceleration limits and the sonar (poses, range) are the ``geometry``'s, a continuous-world
    :class:`RobotBody`, and read as the model's own (``model.max_speed``). ``sonar_beam`` is
    the half-angle (rad) of a transducer's beam, which the driver reports to the pose corrector
    and the virtual Pioneer senses with.
    """

    name: str
    description: str
    firmware: str
    sync_name: str
    robot_class: str
    subclass: str
    angle_conv: float
    dist_conv: float
    vel_conv: float
    range_conv: float
    diff_conv: float
    vel2_divisor: int
    geometry: RobotBody
    width: float
    length: float
    commands: frozenset = field(repr=False)
    sonar_per_sip: int
    battery: float = 13.0
    baud: int = 9600
    switch_to_baud: int = 0
    subclass_aliases: tuple[str, ...] = ()
    sonar_beam: float = SONAR_BEAM

    def __getattr__(self, name):
        if name in _BODY_FIELDS:
            return getattr(self.geometry, name)
        raise AttributeError(f"{type(self).__name__!r} object has no attribute {name!r}")

    @property
    def sonar_count(self) -> int:
        return len(self.sonar_poses)

    @property
    def angle_units(self) -> int:
        """Heading units in one full turn (1024 on PSOS, 4096 on P2OS and later)."""
        return int(round(2 * math.pi / self.angle_conv))

    def has(self, command: int) -> bool:
        return int(command) in self.commands

    @property
    def has_motor_enable(self) -> bool:
        return self.has(Cmd.ENABLE)

    # conversions raw <-> SI (metres, radians, m/s)
    def position_m(self, raw: int) -> float:
        return raw * self.dist_conv / 1000.0

    def position_raw(self, metres: float) -> int:
        return int(round(metres * 1000.0 / self.dist_conv))

    def wheel_speed(self, raw: int) -> float:
        return raw * self.vel_conv / 1000.0

    def wheel_speed_raw(self, mps: float) -> int:
        return int(round(mps * 1000.0 / self.vel_conv))

    def heading(self, raw: int) -> float:
        """Raw heading -> radians in (-pi, pi].

        Reads either form a robot may send: signed (-half, half] of a turn, as the manuals
        and MobileSim give it, or unsigned 0 .. angle_units - 1. Each reading is converted on
        its own (nothing is integrated), so crossing the wrap never shifts the heading.
        """
        return wrap_angle(raw * self.angle_conv)

    def heading_raw(self, rad: float) -> int:
        """Radians -> the raw heading the firmware reports: signed, in (-half, half] of a turn.

        P1-MAN Appendix B ("Th pos: signed int"), the P2 gripper and TCM2 manuals ("THPOS
        Sint", "signed integer") and MobileSim (a signed value from a heading in (-180, 180]
        degrees) agree on a signed value; no source gives 0..4095. ARIA reads it as a signed
        16-bit value and integrates raw differences, so a signed heading keeps its scale
        error (AngleConvFactor 0.00153 against 2*pi/4096) under half a degree.
        """
        units = self.angle_units
        raw = int(round(rad / self.angle_conv)) % units
        return raw - units if raw > units // 2 else raw

    def sonar_m(self, raw: int) -> float:
        return raw * self.range_conv / 1000.0

    def sonar_raw(self, metres: float) -> int:
        return min(0xFFFF, max(0, int(round(metres * 1000.0 / self.range_conv))))

    def matches_subclass(self, subclass: str) -> bool:
        s = subclass.strip().lower()
        return s == self.subclass or s in self.subclass_aliases

    def body(self) -> RobotBody:
        """This model as a continuous-world ``RobotBody`` (its geometry, limits and sonar)."""
        return self.geometry


#: The RobotBody fields a model reads as its own.
_BODY_FIELDS = frozenset(("radius", "wheel_base", "max_speed", "max_rot_speed", "accel", "rot_accel",
                          "sonar_poses", "sonar_max_range", "sonar_min_reliable", "light_poses"))

_P2_SONAR = _poses([(69, 136, 90), (114, 119, 50), (148, 78, 30), (166, 27, 10), (166, -27, -10),
                    (148, -78, -30), (114, -119, -50), (69, -136, -90), (-157, -136, -90),
                    (-203, -119, -130), (-237, -78, -150), (-255, -27, -170), (-255, 27, 170),
                    (-237, 78, 150), (-203, 119, 130), (-157, 136, 90)])

PIONEER1 = RobotModel(
    name="pioneer1", description="Pioneer 1 with PSOS (the seed paper's robot)", firmware="PSOS",
    sync_name="Pioneer", robot_class="Pioneer", subclass="psos1m",
    angle_conv=2 * math.pi / 1024, dist_conv=0.05066, vel_conv=2.5332, range_conv=0.1734,
    diff_conv=1 / 300, vel2_divisor=4,
    geometry=PIONEER1_BODY, width=WIDTH, length=LENGTH, commands=PSOS_COMMANDS, sonar_per_sip=4,
    subclass_aliases=("pion1m", "pion1x", "psos1x", "psos43m"),
)

#: The Pioneer 2-DX and 3-DX share a body (ARIA p2dx.p / p3dx.p).
_P2_BODY = RobotBody(radius=0.25, wheel_base=0.33, max_speed=2.2, max_rot_speed=math.radians(500), accel=0.30,
                     rot_accel=math.radians(100), sonar_poses=_P2_SONAR, sonar_max_range=4.335)

P2DX = RobotModel(
    name="p2dx", description="Pioneer 2-DX with P2OS", firmware="P2OS",
    sync_name="Pioneer", robot_class="Pioneer", subclass="p2dx",
    angle_conv=2 * math.pi / 4096, dist_conv=0.84, vel_conv=1.0, range_conv=0.268,
    diff_conv=0.0056, vel2_divisor=20,
    geometry=_P2_BODY, width=0.425, length=0.511, commands=P2OS_COMMANDS, sonar_per_sip=8,
    switch_to_baud=38400, subclass_aliases=("p2de", "p2ce", "p2df"),
)

#: The P3-DX is a P2-DX (body, speeds, conversions) but for its firmware and two factors.
P3DX = replace(
    P2DX, name="p3dx", description="Pioneer 3-DX with ARCOS", firmware="ARCOS", subclass="p3dx",
    dist_conv=0.485, range_conv=1.0, commands=ARCOS_COMMANDS, subclass_aliases=("p3dx-sh",),
)

#: Every model by its command-line name.
MODELS: dict[str, RobotModel] = {m.name: m for m in (PIONEER1, P2DX, P3DX)}
DEFAULT_MODEL = "pioneer1"


def get_model(name: "str | RobotModel") -> RobotModel:
    """The model called ``name`` (a RobotModel passes through); ValueError naming the choices."""
    if isinstance(name, RobotModel):
        return name
    key = str(name).strip().lower()
    if key in MODELS:
        return MODELS[key]
    for model in MODELS.values():
        if model.matches_subclass(key):
            return model
    near = get_close_matches(key, list(MODELS), n=1)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    raise ValueError(f"unknown robot model {name!r}: choose one of {', '.join(MODELS)}{hint}")


def model_for_subclass(subclass: str) -> RobotModel | None:
    """The model whose firmware reports ``subclass`` in its SYNC2 reply, if any."""
    for model in MODELS.values():
        if model.matches_subclass(subclass):
            return model
    return None
