"""The physical Pioneer 1 in MuJoCo: what the robot model does not already say.

The geometry and limits (radius, wheel base, speeds, accelerations, sonar and light poses,
sonar range and near-range dropout) are the robot model's (``gpvac.robot.pioneer.models``,
whose Pioneer 1 geometry is ``PIONEER1_BODY``); the encoder resolution is the model's
``dist_conv``. What no source here gives is estimated below, each value once:

- mass 7.7 kg: the Pioneer 1's published weight (ActivMedia spec sheet), split 6.7 kg
  chassis and 0.5 kg per drive wheel; the chassis centre of mass 3 cm behind the axle, so the
  robot rests on its rear caster;
- drive wheels 0.08 m radius (estimated from pictures), rubber on a hard floor: sliding
  friction 1.0, one contact point per tyre (see ``_mjcf``);
- a rear caster: a 3 cm ball on a ball joint, rolling with the tyres' friction (a frictionless
  sliding sphere made the chassis pitch and lose a third of its speed), and a frictionless
  front skid 5 mm off the floor that only touches when the robot pitches forward;
- chassis against walls and furniture: friction 0.3 (plastic and aluminium on paint);
- each wheel motor: a velocity servo with gain 1 N m per rad/s, limited to 1.6 N m (20 N at
  the tyre, about eight times what the 0.3 m/s^2 acceleration needs);
- the sonar cone: +-15 degrees (``gpvac.body.SONAR_BEAM``, the usual figure for the Polaroid
  6500 transducers the Pioneer 1 carries), sampled by ``SONAR_RAYS`` rangefinder rays (0: a
  single ray, as the continuous world's default; ``simulate(sonar_cone=...)`` sets it in
  either world).

Time: 5 ms physics steps under MuJoCo's implicit-in-velocity integrator; the firmware's
acceleration ramp, the odometry and the vacuum are updated every ``SERVO_STEPS`` steps (20 ms,
the continuous world's sub-step); the sensors are read once per 100 ms SIP cycle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gpvac.body import SONAR_BEAM, check_sonar_cone

#: Rangefinder rays per sonar, spread evenly over its cone.
SONAR_RAYS = 5
#: Physics steps per servo update (firmware ramp, encoders, vacuum).
SERVO_STEPS = 4


@dataclass(frozen=True)
class PioneerPhysics:
    """The physical estimates of the module docstring (SI units)."""

    chassis_mass: float = 6.7
    wheel_mass: float = 0.5
    com_behind_axle: float = 0.03
    wheel_radius: float = 0.08
    tyre_friction: float = 1.0
    wall_friction: float = 0.3
    caster_radius: float = 0.03
    caster_x: float = -0.16
    skid_x: float = 0.16
    skid_gap: float = 0.005
    chassis_bottom: float = 0.04
    chassis_top: float = 0.20
    sonar_height: float = 0.17
    light_height: float = 0.08
    motor_gain: float = 1.0
    motor_torque: float = 1.6
    sonar_cone: float = SONAR_BEAM
    timestep: float = 0.005
    wall_height: float = 0.5

    def __post_init__(self):
        for name, value in self.__dict__.items():
            if not (isinstance(value, (int, float)) and math.isfinite(value) and (value >= 0 or name == "caster_x")):
                raise ValueError(f"PioneerPhysics.{name} must be a finite number >= 0, got {value!r}")
        check_sonar_cone(self.sonar_cone, "PioneerPhysics.sonar_cone")
        if self.timestep <= 0 or self.wheel_radius <= 0:
            raise ValueError("PioneerPhysics.timestep and wheel_radius must be positive")

    @property
    def mass(self) -> float:
        return self.chassis_mass + 2 * self.wheel_mass


PIONEER1_PHYSICS = PioneerPhysics()
