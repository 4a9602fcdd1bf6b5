"""The robot's body: a disc with differential drive, its sonar and light-sensor mountings.

Robot frame: x forward, y left, theta counter-clockwise from forward, metres and radians.

Sources (see ``shared/reference/pioneer-p2os.md`` section 5 and 6, and the seed paper):

- Pioneer 1 (ARIA ``pion1m.p``): RobotRadius 220 mm, MaxVelocity 400 mm/s, MaxRVelocity
  100 deg/s, 7 sonars (5-sonar front fan plus one on each side), SonarMaxRange 4335 mm
  (= 25000 raw units x 0.1734 mm, the Pioneer 1 range factor; reference section 6).

:data:`PIONEER1_BODY` is the Pioneer 1 as the continuous world sees it: its size and top
speeds come from :mod:`gpvac.body` (the one definition of the robot), its drive and sensor
mountings are defined here; ``gpvac.robot.pioneer.models.PIONEER1`` takes its numbers from it.
- Wheel base 0.30 m: my reading of the Pioneer 1 DiffConvFactor 0.00333 rad/mm as
  1 / wheel base; not confirmed by a manual.
- Accelerations 0.3 m/s^2 and 100 deg/s^2: the P2OS defaults, assumed for PSOS too.
- Light sensors (seed paper): eight modules, two per side. In this disc model each module
  sits on the tangent line of its side, +-0.10 m from the side's centre line, looking straight
  out, so its range is measured from the robot's edge.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gpvac.body import MAX_SPEED, MAX_TURN_SPEED, RADIUS

#: The default odometry error (scale, random, heading) of the continuous world.
ODOMETRY_ERROR = (0.01, 0.005, 0.002)
#: Light-sensor range by lighting setting (the seed paper: 4 inches under standard light,
#: one foot under half light).
LIGHT_RANGES = {"standard": 4 * 0.0254, "half": 12 * 0.0254}

#: Names of the 8 light modules, in bit order (clockwise around the robot from front-left).
LIGHT_NAMES = ("front-left", "front-right", "right-front", "right-back",
               "back-right", "back-left", "left-back", "left-front")

#: Offset of the two modules of a side from that side's centre line (m).
LIGHT_SIDE_OFFSET = 0.10


def light_poses_for(radius: float, offset: float = LIGHT_SIDE_OFFSET) -> tuple[tuple[float, float, float], ...]:
    """Eight light-module poses for a disc of ``radius``, in ``LIGHT_NAMES`` order."""
    r, o = radius, offset
    h = math.pi / 2
    return (
        (r, o, 0.0), (r, -o, 0.0),            # front: left, right
        (o, -r, -h), (-o, -r, -h),            # right: front, back
        (-r, -o, math.pi), (-r, o, math.pi),  # back: right, left
        (-o, r, h), (o, r, h),                # left: back, front
    )


def wrap_angle(theta: float) -> float:
    """An angle in [-pi, pi] (``atan2(sin, cos)``; the one copy gpvac's Python code uses)."""
    return math.atan2(math.sin(theta), math.cos(theta))


def _mm_deg(x_mm: float, y_mm: float, deg: float) -> tuple[float, float, float]:
    return (x_mm / 1000.0, y_mm / 1000.0, math.radians(deg))


@dataclass(frozen=True)
class RobotBody:
    """A disc-shaped differential-drive robot and where its sensors are mounted.

    ``light_poses`` left empty means "two modules per side on the disc's tangent lines"
    (:func:`light_poses_for`). ``sonar_min_reliable``: below this true range a sonar
    reading is unreliable (see :meth:`ContinuousWorld.sonar`).
    """

    radius: float
    wheel_base: float
    max_speed: float
    max_rot_speed: float
    accel: float
    rot_accel: float
    sonar_poses: tuple[tuple[float, float, float], ...]
    sonar_max_range: float
    sonar_min_reliable: float = 0.30
    light_poses: tuple[tuple[float, float, float], ...] = ()

    def __post_init__(self):
        for name in ("radius", "wheel_base", "max_speed", "max_rot_speed", "accel", "rot_accel",
                     "sonar_max_range"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"RobotBody.{name} must be a positive number, got {value!r}")
        if not 0 <= self.sonar_min_reliable < self.sonar_max_range:
            raise ValueError(f"RobotBody.sonar_min_reliable must lie in [0, sonar_max_range), "
                             f"got {self.sonar_min_reliable!r}")
        sonar = tuple(tuple(float(v) for v in p) for p in self.sonar_poses)
        lights = self.light_poses or light_poses_for(self.radius)
        lights = tuple(tuple(float(v) for v in p) for p in lights)
        for what, poses in (("sonar_poses", sonar), ("light_poses", lights)):
            if any(len(p) != 3 for p in poses):
                raise ValueError(f"RobotBody.{what}: each pose must be (x forward, y left, theta)")
        if len(lights) > 8:
            raise ValueError(f"RobotBody.light_poses: at most 8 modules fit the digital-input byte, "
                             f"got {len(lights)}")
        object.__setattr__(self, "sonar_poses", sonar)
        object.__setattr__(self, "light_poses", lights)


#: The seed paper's robot: a Pioneer 1 with its 7 sonars (ARIA pion1m.p SonarUnit lines).
PIONEER1_BODY = RobotBody(
    radius=RADIUS,
    wheel_base=0.30,
    max_speed=MAX_SPEED,
    max_rot_speed=MAX_TURN_SPEED,
    accel=0.30,
    rot_accel=math.radians(100),
    sonar_poses=(
        _mm_deg(100, 100, 90),
        _mm_deg(120, 80, 30),
        _mm_deg(130, 40, 15),
        _mm_deg(130, 0, 0),
        _mm_deg(130, -40, -15),
        _mm_deg(120, -80, -30),
        _mm_deg(100, -100, -90),
    ),
    sonar_max_range=4.335,
    sonar_min_reliable=0.30,
    light_poses=light_poses_for(RADIUS),
)
