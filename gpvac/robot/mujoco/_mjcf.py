"""The MJCF text of one world: the extruded room and the Pioneer 1 at its start pose.

Bodies: the world (floor plane, one box per merged obstacle rectangle) and the robot: a
chassis cylinder of the model's radius on a free joint, two drive wheels on hinges at
+-wheel_base/2, a rear caster and a front skid. A tyre touches the floor at one point of its
mid-plane (its contact shape is a sphere of the wheel's radius): a 4 cm wide cylinder
scrubbed so hard when turning in place that a commanded 90-degree turn came out 72 degrees. Collision filters keep the jobs apart: the
floor (bit 1) meets wheels, the caster ball (on a ball joint: a swivel
caster rolls) and the skid; walls (bit 2) meet the chassis, whose cylinder
is the footprint the continuous world uses. Sensors: one rangefinder per sonar ray and per
light module, on sites of the chassis, so a ray never sees the robot itself.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.robot.mujoco._physics import SONAR_RAYS, PioneerPhysics

FLOOR_BIT, WALL_BIT = 1, 2


def _f(*values) -> str:
    return " ".join(f"{v:.6g}" for v in values)


def ray_headings(heading: float, cone: float, rays: int) -> list[float]:
    """Headings (robot frame, rad) of ``rays`` rays spread evenly over heading +- cone (all
    ``rays`` along the axis for a cone of 0: a single-ray sonar, as the continuous world's)."""
    if rays <= 1 or cone <= 0:
        return [heading] * max(rays, 1)
    return [heading + cone * (2 * k / (rays - 1) - 1) for k in range(rays)]


def world_xml(boxes: np.ndarray, body, physics: PioneerPhysics, start_pose, name: str = "room") -> str:
    """MJCF for the room ``boxes`` (x, y, half x, half y) and a robot of ``body`` (a RobotBody)
    with ``physics`` standing at ``start_pose`` (x, y, theta)."""
    p = physics
    r, half_b = body.radius, body.wheel_base / 2
    x0, y0, th = start_pose
    qw, qz = math.cos(th / 2), math.sin(th / 2)
    lo, hi = float(boxes[:, :2].min() - 1), float(boxes[:, :2].max() + 1)
    size = max(abs(lo), abs(hi)) + 1
    wh = p.wall_height / 2
    walls = "\n".join(
        f'    <geom name="wall{k}" type="box" pos="{_f(x, y, wh)}" size="{_f(hx, hy, wh)}" '
        f'contype="{WALL_BIT}" conaffinity="{WALL_BIT}" friction="{_f(p.wall_friction, 0.005, 0.0001)}" '
        f'rgba="0.55 0.5 0.45 1"/>'
        for k, (x, y, hx, hy) in enumerate(boxes))
    ch = (p.chassis_top - p.chassis_bottom) / 2
    cz = (p.chassis_top + p.chassis_bottom) / 2
    sites, sensors = [], []
    for i, (sx, sy, sth) in enumerate(body.sonar_poses):
        for j, a in enumerate(ray_headings(sth, p.sonar_cone, SONAR_RAYS)):
            sites.append(f'      <site name="sonar{i}_{j}" pos="{_f(sx, sy, p.sonar_height)}" '
                         f'zaxis="{_f(math.cos(a), math.sin(a), 0)}" size="0.005"/>')
            sensors.append(f'    <rangefinder name="sonar{i}_{j}" site="sonar{i}_{j}"/>')
    for i, (lx, ly, lth) in enumerate(body.light_poses):
        sites.append(f'      <site name="light{i}" pos="{_f(lx, ly, p.light_height)}" '
                     f'zaxis="{_f(math.cos(lth), math.sin(lth), 0)}" size="0.005"/>')
        sensors.append(f'    <rangefinder name="light{i}" site="light{i}"/>')
    wheels = []
    for side, y in (("left", half_b), ("right", -half_b)):
        wheels.append(f"""      <body name="{side}_wheel" pos="{_f(0, y, p.wheel_radius)}">
        <joint name="{side}" type="hinge" axis="0 1 0" damping="0.001"/>
        <geom name="{side}_tyre" type="sphere" size="{p.wheel_radius:g}"
              mass="{p.wheel_mass:g}" contype="{FLOOR_BIT}" conaffinity="{FLOOR_BIT}" condim="3"
              friction="{_f(p.tyre_friction, 0.005, 0.0001)}" rgba="0.1 0.1 0.1 1"/>
      </body>""")
    actuators = "\n".join(
        f'    <velocity name="{side}_motor" joint="{side}" kv="{p.motor_gain:g}" forcelimited="true" '
        f'forcerange="{_f(-p.motor_torque, p.motor_torque)}"/>' for side in ("left", "right"))
    cr = p.caster_radius
    m = p.chassis_mass
    ixx, izz = m * (3 * r * r + 4 * ch * ch) / 12, m * r * r / 2
    return f"""<mujoco model="gpvac-{_xml_name(name)}">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="{p.timestep:g}" integrator="implicitfast" gravity="0 0 -9.81"/>
  <visual><global offwidth="64" offheight="64"/></visual>
  <worldbody>
    <geom name="floor" type="plane" size="{_f(size, size, 0.1)}" contype="{FLOOR_BIT}" conaffinity="{FLOOR_BIT}"
          rgba="0.8 0.8 0.75 1"/>
{walls}
    <body name="chassis" pos="{_f(x0, y0, 0)}" quat="{_f(qw, 0, 0, qz)}">
      <freejoint name="base"/>
      <inertial pos="{_f(-p.com_behind_axle, 0, cz)}" mass="{p.chassis_mass:g}" diaginertia="{_f(ixx, ixx, izz)}"/>
      <geom name="shell" type="cylinder" pos="{_f(0, 0, cz)}" size="{_f(r, ch)}"
            contype="{WALL_BIT}" conaffinity="{WALL_BIT}" condim="3" friction="{_f(p.wall_friction, 0.005, 0.0001)}"
            rgba="0.8 0.15 0.1 1"/>
      <geom name="skid" type="sphere" pos="{_f(p.skid_x, 0, cr + p.skid_gap)}" size="{cr:g}"
            contype="{FLOOR_BIT}" conaffinity="{FLOOR_BIT}" condim="1"/>
{chr(10).join(sites)}
{chr(10).join(wheels)}
      <body name="caster_ball" pos="{_f(p.caster_x, 0, cr)}">
        <joint name="caster" type="ball" damping="0.0001"/>
        <geom name="caster" type="sphere" size="{cr:g}" mass="0.05" contype="{FLOOR_BIT}" conaffinity="{FLOOR_BIT}"
              condim="3" friction="{_f(p.tyre_friction, 0.005, 0.0001)}"/>
      </body>
    </body>
  </worldbody>
  <actuator>
{actuators}
  </actuator>
  <sensor>
{chr(10).join(sensors)}
  </sensor>
</mujoco>
"""


def _xml_name(text: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in str(text))[:60] or "room"
