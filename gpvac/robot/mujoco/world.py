"""MujocoWorld: the Pioneer 1 in MuJoCo, in a room extruded from its map.

Strategy: MuJoCo owns the physics (a free-flying chassis on two velocity-servoed wheels and a
caster, soft contacts with the floor and the walls); this class plays the robot's firmware
around it and measures what SimRobot's world measures, on the same quantities:

- Commands: (v, w) clipped to the model's limits; every servo tick (20 ms) the set-points
  move toward them under the model's accelerations and become the two wheel-speed targets.
- Odometry: each wheel's joint angle counted in encoder ticks (the model's ``dist_conv``),
  integrated with the nominal wheel radius and wheel base. By default there is no error model:
  the odometry drifts only where the tyres slip or the contacts are soft. ``odometry_error``
  (scale, random, heading) adds the continuous world's model on top of the encoders (a real
  Pioneer's wheels are not the nominal ones: ``gpvac.sim.continuous.odometry_model``), drawn
  from the same seed, one random term per servo tick.
- Bumps: a contact between the chassis and a wall or piece of furniture. A wheel is stalled
  while the chassis touches an obstacle ahead of (or behind) the axle and that wheel drives
  toward it; ``collisions`` counts the changes from no stalled wheel to one, as SimRobot does.
- Sonar: the nearest of each transducer's rangefinder fan, through the continuous world's
  echo model (``sonar_echoes``: the same noise, range limit and near-range dropout). Light
  modules: one short rangefinder each, bit set within the lighting's range.
- Coverage: the chassis' true position swept as a disc of the robot's radius on the same fine
  raster and reachable floor as SimRobot (``room_floor``), every servo tick.

Randomness: the sonar noise and, with ``odometry_error``, the odometry's, from
``SeedSequence(seed)`` as in the continuous world; the physics is deterministic, so the same
seed and commands give the same floats.
"""

from __future__ import annotations

import math

import numpy as np

from gpvac.errors import SimError
from gpvac.robot.mujoco._geometry import room_boxes
from gpvac.robot.mujoco._mjcf import world_xml
from gpvac.robot.mujoco._physics import PIONEER1_PHYSICS, SERVO_STEPS, SONAR_RAYS, PioneerPhysics
from gpvac.sim.continuous import (PIONEER1_BODY, WorldFront, checked_odometry_error, kernels as K, odometry_model,
                                  room_floor, sonar_echoes, wrap_angle)
from gpvac.sim.continuous.record import RunRecord

INSTALL_HINT = "pip install -e '.[mujoco]' (or: pip install mujoco)"
#: Memory of one MuJoCo world beyond its boxes (model, data arena), and per box (bytes).
MUJOCO_BASE_BYTES = 32 * 2**20
MUJOCO_BYTES_PER_BOX = 8 * 2**10
#: Fine-raster bytes per fine cell (obstacles, floor, c-space, cleaned map and temporaries).
RASTER_BYTES_PER_CELL = 12
#: |forward component| of the direction to a contact above which it blocks a wheel.
BLOCKING = 0.2


def import_mujoco():
    """The mujoco module, or SimError saying how to install the optional extra."""
    try:
        import mujoco
    except ImportError:
        raise SimError(f"the MuJoCo world needs the mujoco package, which is not installed: "
                       f"{INSTALL_HINT}") from None
    return mujoco


def check_mujoco_memory(room, boxes: int, resolution: float, where: str = "") -> None:
    """Refuse a MuJoCo world whose model and rasters would not fit the memory budget."""
    from gpvac.inputs import check_memory

    k = max(1, int(round(room.cell_size / resolution)))
    need = MUJOCO_BASE_BYTES + boxes * MUJOCO_BYTES_PER_BOX + float(room.rows) * room.cols * k * k * RASTER_BYTES_PER_CELL
    check_memory(need, f"{where + ': ' if where else ''}the MuJoCo world of the {room.rows} x {room.cols}-cell "
                 f"room {room.name!r} ({boxes} boxes)",
                 "use a smaller room (or a single room of a floor plan, PLAN#room=K)", SimError)


class MujocoWorld(RunRecord, WorldFront):
    """One Pioneer in one room under MuJoCo; see the module docstring for the models."""

    def __init__(self, room, body=PIONEER1_BODY, *, seed: int = 0, start: int = 0, lighting: str = "standard",
                 sonar_noise: float = 0.01, physics: PioneerPhysics = PIONEER1_PHYSICS, encoder_tick: float | None = None,
                 resolution: float | None = None, start_pose: tuple[float, float, float] | None = None,
                 odometry_error: tuple[float, float, float] = (0.0, 0.0, 0.0)):
        mujoco = import_mujoco()
        from gpvac.sim.continuous.world import DEFAULT_RESOLUTION

        self._mj = mujoco
        self.room, self.body, self.physics, self.seed = room, body, physics, seed
        self.lighting = lighting
        if not (math.isfinite(sonar_noise) and sonar_noise >= 0):
            raise ValueError(f"sonar_noise must be a relative sd >= 0, got {sonar_noise!r}")
        self.sonar_noise = float(sonar_noise)
        where = room.source or room.name
        boxes = room_boxes(room.grid, room.cell_size, where)
        check_mujoco_memory(room, len(boxes), resolution or DEFAULT_RESOLUTION, where)
        self._map = room_floor(room, body.radius, start, resolution or DEFAULT_RESOLUTION, start_pose)
        self.resolution = self._map.res
        self.start_pose = self._map.start_pose
        self.boxes = boxes
        self.xml = world_xml(boxes, body, physics, self.start_pose, room.name)
        try:
            self.model = mujoco.MjModel.from_xml_string(self.xml)
        except ValueError as err:
            raise SimError(f"{where}: MuJoCo refused the extruded room: {err}") from None
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_SENSOR)
        jid = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in ("base", "left", "right")}
        self._base = int(m.jnt_qposadr[jid["base"]])
        self._wheel_q = np.array([m.jnt_qposadr[jid["left"]], m.jnt_qposadr[jid["right"]]])
        self._wheel_v = np.array([m.jnt_dofadr[jid["left"]], m.jnt_dofadr[jid["right"]]])
        self._shell = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "shell")
        self._n_sonar = len(body.sonar_poses)
        self._n_light = len(body.light_poses)
        self.encoder_tick = float(encoder_tick) if encoder_tick is not None else _default_tick()
        odo_seq, sonar_seq = np.random.SeedSequence(seed).spawn(2)
        self._sonar_rng = np.random.default_rng(sonar_seq)
        self.odometry_error = checked_odometry_error(odometry_error)
        self._odo_rng = np.random.default_rng(odo_seq) if any(self.odometry_error) else None
        if self._odo_rng is not None:
            self._odo_model, self.odometry_bias = odometry_model(self._odo_rng, self.odometry_error, body.wheel_base)
        self._cmd = (0.0, 0.0)
        self._target = [0.0, 0.0]  # the firmware's ramped (v, w) set-point
        x, y, th = self.start_pose
        self._xy = (x, y)
        self._ticks = np.zeros(2, dtype=np.int64)
        self._odom = [x, y, th]
        self._stall = (False, False)
        self.time = 0.0
        self.distance = 0.0
        self.collisions = 0
        self.bumps = 0
        self._touching = False
        self._cleaned = np.zeros_like(self._map.occ)
        self._cleaned_count = K.mark_capsule(self._cleaned, self._map.floor, self.resolution, x, y, x, y, body.radius)
        self._true_rows: list[tuple[float, float, float]] = []
        self._odom_rows: list[tuple[float, float, float]] = []
        self._curve: list[tuple[float, float]] = []
        mujoco.mj_forward(m, self.data)

    # ----------------------------------------------------------------- settings
    @property
    def sonar_cone(self) -> float:
        """The sonar fan's half-angle (rad), as the continuous world's ``sonar_cone``."""
        return self.physics.sonar_cone

    #: Without ``odometry_error`` no error model: odometry drifts from slip and contact only.
    odometry_bias = (0.0, 0.0)

    # ----------------------------------------------------------------- state
    @property
    def true_pose(self) -> tuple[float, float, float]:
        q = self.data.qpos[self._base:self._base + 7]
        w, z = float(q[3]), float(q[6])
        yaw = math.atan2(2 * (w * z + float(q[4]) * float(q[5])), 1 - 2 * (float(q[5]) ** 2 + z * z))
        return (float(q[0]), float(q[1]), yaw)

    @property
    def odom_pose(self) -> tuple[float, float, float]:
        x, y, th = self._odom
        return (x, y, wrap_angle(th))

    @property
    def wheel_velocities(self) -> tuple[float, float]:
        vl, vr = self.data.qvel[self._wheel_v] * self.physics.wheel_radius
        return (float(vl), float(vr))

    @property
    def velocity(self) -> tuple[float, float]:
        vl, vr = self.wheel_velocities
        return ((vl + vr) / 2, (vr - vl) / self.body.wheel_base)

    @property
    def stalled(self) -> tuple[bool, bool]:
        return self._stall

    # ----------------------------------------------------------------- acting
    def step(self, dt: float = 0.1) -> None:
        """Advance simulated time by ``dt`` seconds (whole servo ticks) under the current command."""
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"step dt must be a positive number of seconds, got {dt!r}")
        p, b = self.physics, self.body
        tick = SERVO_STEPS * p.timestep
        n = max(1, int(round(dt / tick)))
        mj, m, d = self._mj, self.model, self.data
        half_b = b.wheel_base / 2
        for _ in range(n):
            v = _toward(self._target[0], self._cmd[0], b.accel * tick)
            w = _toward(self._target[1], self._cmd[1], b.rot_accel * tick)
            self._target = [v, w]
            d.ctrl[0] = (v - w * half_b) / p.wheel_radius
            d.ctrl[1] = (v + w * half_b) / p.wheel_radius
            mj.mj_step(m, d, nstep=SERVO_STEPS)
            self._servo_tick(v, w, half_b)
        if not np.isfinite(d.qpos).all():
            raise SimError(f"the MuJoCo simulation of room {self.room.name!r} became unstable at {self.time:.1f} s "
                           f"(a non-finite state); report the room and seed")
        self.time += n * tick
        self._true_rows.append(self.true_pose)
        self._odom_rows.append(self.odom_pose)
        self._curve.append((self.time, self.coverage))

    def _servo_tick(self, v: float, w: float, half_b: float) -> None:
        d = self.data
        # encoders -> dead reckoning (midpoint rule)
        ticks = np.floor(d.qpos[self._wheel_q] * self.physics.wheel_radius / self.encoder_tick).astype(np.int64)
        dl, dr = (ticks - self._ticks) * self.encoder_tick
        self._ticks = ticks
        if self._odo_rng is not None:  # the continuous world's error model on top of the encoders
            kl, kr, sd = self._odo_model
            nl, nr = self._odo_rng.standard_normal(2)
            dl, dr = kl * dl + sd * math.sqrt(abs(dl)) * nl, kr * dr + sd * math.sqrt(abs(dr)) * nr
        ds, dth = (dl + dr) / 2, (dr - dl) / self.body.wheel_base
        x, y, th = self._odom
        mid = th + dth / 2
        self._odom = [x + ds * math.cos(mid), y + ds * math.sin(mid), th + dth]
        # vacuum and distance from the true position
        q = d.qpos
        x1, y1 = float(q[self._base]), float(q[self._base + 1])
        x0, y0 = self._xy
        self._cleaned_count += K.mark_capsule(self._cleaned, self._map.floor, self.resolution, x0, y0, x1, y1,
                                              self.body.radius)
        self.distance += math.hypot(x1 - x0, y1 - y0)
        self._xy = (x1, y1)
        # bumps and stalls from the chassis' contacts
        stall = (False, False)
        ncon = d.ncon
        touching = False
        if ncon:
            c = d.contact
            g1, g2 = c.geom1[:ncon], c.geom2[:ncon]
            hit = (g1 == self._shell) | (g2 == self._shell)
            if hit.any():
                touching = True
                th_true = self.true_pose[2]
                rel = c.pos[:ncon][hit, :2] - (x1, y1)
                fwd = (rel[:, 0] * math.cos(th_true) + rel[:, 1] * math.sin(th_true)) / np.maximum(
                    np.hypot(rel[:, 0], rel[:, 1]), 1e-9)
                wheels = (v - w * half_b, v + w * half_b)
                stall = tuple(bool(np.any(fwd * s > BLOCKING * abs(s)) and abs(s) > 1e-3) for s in wheels)
        if touching and not self._touching:
            self.bumps += 1
        self._touching = touching
        if any(stall) and not any(self._stall):
            self.collisions += 1
        self._stall = stall

    # ----------------------------------------------------------------- sensing
    def _rangefinders(self) -> np.ndarray:
        mj, m, d = self._mj, self.model, self.data
        m.opt.disableflags &= ~int(mj.mjtDisableBit.mjDSBL_SENSOR)
        try:
            mj.mj_kinematics(m, d)
            mj.mj_sensorPos(m, d)
        finally:
            m.opt.disableflags |= int(mj.mjtDisableBit.mjDSBL_SENSOR)
        return d.sensordata

    def true_sonar(self) -> np.ndarray:
        """Noise-free ranges (m): the nearest echo of each transducer's fan, or the max range."""
        raw = self._rangefinders()[:self._n_sonar * SONAR_RAYS].reshape(self._n_sonar, SONAR_RAYS)
        top = self.body.sonar_max_range
        ranges = np.where((raw < 0) | (raw > top), top, raw)
        return ranges.min(axis=1)

    def sonar(self) -> np.ndarray:
        """One range (m) per sonar, with the continuous world's noise and close-range dropouts."""
        return sonar_echoes(self.true_sonar(), self._sonar_rng, self.body, self.sonar_noise)

    def light_ranges(self) -> np.ndarray:
        """Distance (m) each light module sees along its axis, capped at its current range."""
        start = self._n_sonar * SONAR_RAYS
        raw = self._rangefinders()[start:start + self._n_light]
        top = self.light_range
        return np.where((raw < 0) | (raw > top), top, raw).copy()

    def lights(self) -> int:
        """8-bit mask: bit i set when light module i sees an obstacle within its range."""
        mask = 0
        for i, r in enumerate(self.light_ranges()):
            if r < self.light_range:
                mask |= 1 << i
        return mask

    # ----------------------------------------------------------------- results
    # (the rasters, coverage, its curve and the paths: RunRecord)
    def save_trace(self, path_json, path_png=None, estimate=None) -> None:
        """The continuous world's trace JSON and picture, from this world's paths and raster."""
        from gpvac.sim.continuous import ContinuousWorld

        ContinuousWorld.save_trace(self, path_json, path_png, estimate)


def _toward(value: float, target: float, step: float) -> float:
    if target > value:
        return min(target, value + step)
    return max(target, value - step)


def _default_tick() -> float:
    from gpvac.robot.pioneer.models import PIONEER1

    return PIONEER1.dist_conv / 1000.0
