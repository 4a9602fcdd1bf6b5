"""What the sensors say about the space around the robot, from one :class:`RobotState`.

Frames: robot frame x forward, y left (m). ``state.sonar_recent`` (the minimum of each sonar
over the last few cycles, see ``gpvac.robot.interface``) is used when present, because a
sonar loses close echoes now and then (it then reads its maximum range).

Light modules (the seed paper's close-range sensors; bit order of ``state.lights`` as in
``gpvac.sim.continuous.LIGHT_NAMES``): 0 front-left, 1 front-right, 2 right-front,
3 right-back, 4 back-right, 5 back-left, 6 left-back, 7 left-front. A lit module means an
obstacle within ``state.light_range`` of the robot's edge (4 in under standard lighting,
12 in under half light), so it reads as that clearance.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.sim.continuous import wrap_angle

LIGHTS_FRONT = 0b00000011
LIGHTS_RIGHT = 0b00001100
LIGHTS_BACK = 0b00110000
LIGHTS_LEFT = 0b11000000
INF = math.inf
#: A lit side module means "grazing" only while its range is at most this (m): 4 in, not 1 ft.
GRAZE_RANGE = 0.12
#: A reading at or above this fraction of the maximum range is "no echo" (NaN too).
ECHO_FRACTION = 0.98
#: LightMemory: a turn of more than this (rad) since a front light came on starts its count again.
LIGHT_TURNED = 0.3
#: Recall: how long (s) and how near the robot (m) a seen point is remembered.
RECALL_KEEP = 2.0
RECALL_NEAR = 0.6


def wrap(angle: float) -> float:
    """An angle in (-pi, pi] (``wrap_angle``, with -pi and its neighbours taken as pi)."""
    a = wrap_angle(angle)
    return math.pi if a <= -math.pi + 1e-12 else a


def _ranges(state) -> np.ndarray:
    recent = getattr(state, "sonar_recent", None)
    return np.asarray(state.sonar if recent is None else recent, dtype=float)


_POSES: dict = {}
_LAST: list = [None, None]  # the last state seen and its echo points (one cycle's cache)


def sonar_pose_table(sonar_poses) -> np.ndarray:
    """Rows (x, y, cos, sin) of the mountings, computed once per mounting table."""
    key = id(sonar_poses)
    hit = _POSES.get(key)
    if hit is None or hit[0] is not sonar_poses:
        p = np.asarray(sonar_poses, dtype=float).reshape(-1, 3)
        hit = (sonar_poses, np.column_stack((p[:, 0], p[:, 1], np.cos(p[:, 2]), np.sin(p[:, 2]))))
        _POSES[key] = hit
    return hit[1]


def echo_points(state) -> np.ndarray:
    """Robot-frame (x, y) of every sonar echo (readings below the maximum range).

    Cached for the last state object, since every behavior of a cycle asks for the same."""
    if _LAST[0] is state:
        return _LAST[1]
    ranges = _ranges(state)
    table = sonar_pose_table(state.sonar_poses)
    n = min(len(ranges), len(table))
    ranges, table = ranges[:n], table[:n]
    seen = ranges < state.sonar_max_range * ECHO_FRACTION
    r = ranges[seen]
    t = table[seen]
    pts = np.empty((len(r), 2))
    pts[:, 0] = t[:, 0] + r * t[:, 2]
    pts[:, 1] = t[:, 1] + r * t[:, 3]
    _LAST[0], _LAST[1] = state, pts
    return pts


def echo_points_world(state) -> np.ndarray:
    """World-frame (x, y) of every sonar echo, placed with the pose estimate."""
    pts = echo_points(state)
    x, y, th = state.pose
    c, s = math.cos(th), math.sin(th)
    return np.column_stack((x + c * pts[:, 0] - s * pts[:, 1], y + s * pts[:, 0] + c * pts[:, 1]))


def clearance_ahead(state, margin: float = 0.0) -> float:
    """How far (m) the robot can drive straight ahead before its disc (plus ``margin`` at the
    sides) meets a seen obstacle; ``inf`` when nothing is seen, small when a front light is
    lit (its range, ``state.light_range``) or a wheel is stalled while driving forward."""
    best = INF
    if state.lights & LIGHTS_FRONT:
        best = state.light_range
    if any(state.stall) and state.v >= -1e-3:
        best = 0.0
    half = state.radius + margin
    pts = echo_points(state)
    if len(pts):
        x, y = pts[:, 0], pts[:, 1]
        near = (x > 0) & (np.abs(y) < half)
        if near.any():
            travel = x[near] - np.sqrt(half * half - y[near] ** 2)
            best = min(best, max(float(travel.min()), 0.0))
    return best


class LightMemory:
    """Clearance ahead that uses what a front light module's onset says.

    A front module that comes on says an obstacle is at most ``state.light_range`` ahead;
    while it stays on, the obstacle is at most that range less the distance driven forward
    since (the pose estimate projected on the heading at the onset). :meth:`clearance` is the
    smaller of that and :func:`clearance_ahead`, so a robot slows and stops before touching
    what its lights see even where the sonar is blind (within a foot). A turn of more than
    ``turned`` radians since the onset points the lights elsewhere: the count starts again."""

    def __init__(self, turned: float = LIGHT_TURNED):
        self.turned = turned
        self._onset = None

    def reset(self) -> None:
        self._onset = None

    def clearance(self, state, margin: float = 0.0) -> float:
        best = clearance_ahead(state, margin)
        if not state.lights & LIGHTS_FRONT:
            self._onset = None
            return best
        x, y, th = state.pose
        if self._onset is None or abs(wrap(th - self._onset[4])) > self.turned:
            self._onset = (x, y, math.cos(th), math.sin(th), th)
        x0, y0, c, s, _ = self._onset
        driven = max(0.0, (x - x0) * c + (y - y0) * s)
        return min(best, max(0.0, state.light_range - driven))


def clearance_side(state, side: int) -> float:
    """Gap (m) between the robot's edge and the nearest echo beside it (``side`` +1 = left,
    -1 = right); ``inf`` when nothing is seen, ``state.light_range`` when a light on that side is lit."""
    best = INF
    if state.lights & (LIGHTS_LEFT if side > 0 else LIGHTS_RIGHT):
        best = state.light_range
    pts = echo_points(state)
    if len(pts):
        x, y = pts[:, 0], pts[:, 1] * side
        beside = (y > 0) & (np.abs(x) <= state.radius)
        if beside.any():
            best = min(best, max(float((y[beside] - state.radius).min()), 0.0))
    return best


def side_pressure(state, reach: float = 1.0) -> tuple[float, float]:
    """(left, right) nearness in [0, 1] of obstacles in front-left / front-right (from the
    forward-looking sonar and the light modules); 1 = touching, 0 = nothing within ``reach``."""
    ranges = _ranges(state)
    poses = np.asarray(state.sonar_poses, dtype=float).reshape(-1, 3)
    left = right = 0.0
    for r, (_, _, th) in zip(ranges, poses):
        if abs(th) >= math.radians(80) or not r < state.sonar_max_range * ECHO_FRACTION:
            continue
        near = max(0.0, 1.0 - r / reach)
        if th > 1e-6:
            left = max(left, near)
        elif th < -1e-6:
            right = max(right, near)
        else:
            left = max(left, near * 0.5)
            right = max(right, near * 0.5)
    if state.lights & 0b10000001:  # front-left or left-front
        left = 1.0
    if state.lights & 0b00000110:  # front-right or right-front
        right = 1.0
    return left, right


def heading_error(target: float, theta: float) -> float:
    return wrap(target - theta)


def snap_heading(theta: float, quantum: float = math.pi / 2) -> float:
    """The nearest multiple of ``quantum`` (the room axes for 90 degrees)."""
    return wrap(round(theta / quantum) * quantum)


def keep_off(state, angle: float = 0.08) -> float:
    """Heading offset (rad) that steers away from a wall grazing one side: the front light
    module of the left side lit (or a left gap under 3 cm) gives ``-angle``, of the right
    side ``+angle``. A lit module counts only while its range is a graze (standard light,
    4 in); under half light (1 ft) it would push the robot off every wall it sweeps along."""
    lights = state.lights if state.light_range <= GRAZE_RANGE else 0
    left = bool(lights & 0b10000000) or clearance_side(state, 1) < 0.03
    right = bool(lights & 0b00000100) or clearance_side(state, -1) < 0.03
    if left == right:
        return 0.0
    return -angle if left else angle


_LIGHT_POINTS: dict = {}


def light_point_table(radius: float, light_range: float) -> np.ndarray:
    """Robot-frame (x, y) of the point :class:`Recall` stores for each light module when it is
    lit (half its range out from the module), rows in ``state.lights`` bit order. Computed once
    per (radius, range) and shared with the situated kernel, so both store the same floats."""
    key = (float(radius), float(light_range))
    table = _LIGHT_POINTS.get(key)
    if table is None:
        from gpvac.sim.continuous import light_poses_for  # the mountings, one definition

        t = np.asarray(light_poses_for(key[0]), dtype=float)
        d = 0.5 * key[1]
        table = np.ascontiguousarray(np.column_stack((t[:, 0] + d * np.cos(t[:, 2]), t[:, 1] + d * np.sin(t[:, 2]))))
        table.flags.writeable = False
        _LIGHT_POINTS[key] = table
    return table


class Recall:
    """A short memory of what was seen near the robot (Saphira's local perceptual space).

    The sonar loses close echoes (within a foot) and no sonar or light module looks at the
    front diagonals, so an obstacle seen a moment ago can vanish from one cycle's readings
    while the robot turns beside it. Each cycle :meth:`update` stores, in the pose-estimate
    frame, the sonar echoes within ``near`` metres of the robot and a point for each lit light
    module (half its range out from the module); points older than ``keep`` seconds, farther
    than ``near`` or inside the robot's own disc (it is standing there: a stale point) are
    dropped. :meth:`clearance` is the room free ahead against these points (the disc plus
    ``margin`` at the sides), :meth:`pressure` their (left, right) nearness in front."""

    def __init__(self, keep: float = RECALL_KEEP, near: float = RECALL_NEAR, margin: float = 0.0):
        self.keep, self.near, self.margin = keep, near, margin
        self._pts = np.empty((0, 2))
        self._t = np.empty(0)
        self._cycle = None

    def _lights(self, state) -> np.ndarray:
        lit = [k for k in range(8) if state.lights >> k & 1]
        if not lit:
            return np.empty((0, 2))
        return light_point_table(state.radius, state.light_range)[lit]

    def update(self, state) -> None:
        if self._cycle is not None and self._cycle == (state.time, state.pose):
            return
        self._cycle = (state.time, state.pose)
        x, y, th = state.pose
        c, s = math.cos(th), math.sin(th)
        local = echo_points(state)
        local = local[np.hypot(local[:, 0], local[:, 1]) < self.near] if len(local) else local
        local = np.vstack((local, self._lights(state)))
        if len(local):
            world = np.column_stack((x + c * local[:, 0] - s * local[:, 1], y + s * local[:, 0] + c * local[:, 1]))
            self._pts = np.vstack((self._pts, world))
            self._t = np.concatenate((self._t, np.full(len(world), state.time)))
        d = np.hypot(self._pts[:, 0] - x, self._pts[:, 1] - y)
        keep = (state.time - self._t <= self.keep) & (d < self.near) & (d > state.radius - 0.01)
        self._pts, self._t = self._pts[keep], self._t[keep]

    def _local(self, state) -> np.ndarray:
        self.update(state)
        x, y, th = state.pose
        c, s = math.cos(th), math.sin(th)
        dx, dy = self._pts[:, 0] - x, self._pts[:, 1] - y
        return np.column_stack((c * dx + s * dy, -s * dx + c * dy))

    def clearance(self, state) -> float:
        pts = self._local(state)
        if not len(pts):
            return INF
        half = state.radius + self.margin
        near = (pts[:, 0] > 0) & (np.abs(pts[:, 1]) < half)
        if not near.any():
            return INF
        travel = pts[near, 0] - np.sqrt(half * half - pts[near, 1] ** 2)
        return max(float(travel.min()), 0.0)

    def pressure(self, state, reach: float = 1.0) -> tuple[float, float]:
        """(left, right) nearness in [0, 1] of remembered points ahead of the robot's centre."""
        pts = self._local(state)
        left = right = 0.0
        if len(pts):
            ahead = pts[:, 0] > -0.05
            dist = np.hypot(pts[:, 0], pts[:, 1]) - state.radius
            near = np.clip(1.0 - dist / reach, 0.0, 1.0)
            lm = ahead & (pts[:, 1] > 0)
            rm = ahead & (pts[:, 1] < 0)
            left = float(near[lm].max()) if lm.any() else 0.0
            right = float(near[rm].max()) if rm.any() else 0.0
        return left, right
