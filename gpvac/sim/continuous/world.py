"""ContinuousWorld: a disc robot with differential drive in a room at fine resolution.

World frame: x east, y north, metres, origin at the south-west corner of the room grid.
Room cell (r, c) (row 0 = north) spans x in [c*cs, (c+1)*cs], y in [(rows-1-r)*cs, (rows-r)*cs].
theta: 0 = east, counter-clockwise positive (grid heading N = pi/2, E = 0, S = -pi/2, W = pi);
reported angles lie in (-pi, pi].

Models
------
- Motion: commands are clipped to the body's limits; actual velocities follow them under the
  acceleration limits; ``step(dt)`` integrates sub-steps of at most 20 ms (8 mm at full speed).
- Collisions: a translation that would overlap an obstacle stops at contact; the robot's
  translational speed drops to 0 and each wheel driving toward the obstacle is *stalled* (the SIP
  stall bits) while it keeps pushing. Turning in place is always possible (a disc). One stall
  event (``collisions``) is counted each time the robot goes from no stalled wheel to a stalled one.
- Sonar: one ray per transducer from its mounting pose (or, with ``sonar_cone`` > 0, the
  nearest of 5 rays spread over +-``sonar_cone`` rad); the range is measured from the
  transducer. Nothing within ``sonar_max_range`` -> exactly ``sonar_max_range``. Seen echoes get
  relative Gaussian noise ``sonar_noise``. Below ``sonar_min_reliable`` (the paper: sonar is
  unreliable within about a foot) the echo is lost (reading = max range) with probability
  ``1 - range / sonar_min_reliable``. Not modelled: specular reflection, multiple echoes, cross-talk.
- Light sensors: 8 modules, a ray each, bit i of ``lights()`` set when module i has an obstacle
  within 4 in (``lighting="standard"``) or 12 in (``"half"``) of the robot's edge. Noise-free
  (comparator outputs).
- Odometry: the encoders see the true wheel travel (0 on a stalled wheel) through per-wheel scale
  factors and noise. ``odometry_error = (scale, random, heading)``:
  ``scale`` -- sd of the common distance scale error e drawn once per world;
  ``random`` -- sd (m) of each wheel's random error per sqrt(m) of its travel (a random walk);
  ``heading`` -- sd (rad per metre driven straight) of the heading drift h drawn once per world,
  realised as unequal wheels: left scale (1+e)(1 - h*b/2), right (1+e)(1 + h*b/2).
- Vacuum: the disc's swept capsule of every sub-step is marked on the fine raster; coverage is the
  vacuumed fraction of the reachable floor (see ``_raster.py`` for its definition).

Randomness: one ``SeedSequence(seed)`` spawns independent streams for odometry and sonar, so
reading the sonar more or less often does not change the odometry. Same seed, same calls ->
identical floats.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from gpvac.body import check_sonar_cone
from gpvac.sim.continuous import kernels as K
from gpvac.sim.continuous._body import ODOMETRY_ERROR, PIONEER1_BODY, RobotBody, wrap_angle
from gpvac.sim.continuous._front import WorldFront
from gpvac.sim.continuous._raster import DEFAULT_RESOLUTION, room_floor
from gpvac.sim.continuous.record import RunRecord
from gpvac.sim.room import Room

MAX_SUBSTEP = 0.02


def _cone_poses(poses, cone: float, rays: int = 5) -> np.ndarray:
    """Sensor poses as rows (x, y, theta); with a cone, ``rays`` rows per sensor across it."""
    poses = np.array(poses, dtype=np.float64).reshape(-1, 3)
    if cone == 0:
        return poses
    spread = np.linspace(-cone, cone, rays)
    out = np.repeat(poses, rays, axis=0)
    out[:, 2] += np.tile(spread, len(poses))
    return out


def checked_odometry_error(odometry_error) -> tuple[float, float, float]:
    """``odometry_error`` as three floats, or ValueError unless it is three sds >= 0."""
    if len(odometry_error) != 3 or any(not (math.isfinite(e) and e >= 0) for e in odometry_error):
        raise ValueError(f"odometry_error must be three sds >= 0 (scale, random per metre, "
                         f"heading drift), got {odometry_error!r}")
    return tuple(float(e) for e in odometry_error)


def odometry_model(rng: np.random.Generator, odometry_error, wheel_base: float):
    """The odometry error of one world (module doc): ((left scale, right scale, random sd per
    sqrt(m)), (e, h)), e and h drawn from ``rng``. A wheel that travels d metres then counts
    ``scale * d + sd * sqrt(|d|) * z`` (z standard normal, a fresh one per update)."""
    scale_sd, random_sd, heading_sd = odometry_error
    e, hd = rng.standard_normal(2) * (scale_sd, heading_sd)
    half = hd * wheel_base / 2
    return np.array([(1 + e) * (1 - half), (1 + e) * (1 + half), random_sd]), (float(e), float(hd))


def sonar_echoes(true: np.ndarray, rng: np.random.Generator, body: RobotBody, noise: float) -> np.ndarray:
    """The sonar readings for noise-free ranges ``true`` (m): relative Gaussian noise ``noise``
    on every echo, ``body.sonar_max_range`` for none, and the close-range dropout (the module
    docstring); draws len(true) normals, then len(true) uniforms, from ``rng``. The one copy
    of the sonar's echo model (the MuJoCo world uses it too)."""
    n = len(true)
    gauss = rng.standard_normal(n)
    unif = rng.random(n)
    seen = true < body.sonar_max_range
    out = np.where(seen, np.clip(true * (1 + noise * gauss), 0.0, body.sonar_max_range), body.sonar_max_range)
    if body.sonar_min_reliable > 0:
        lost = seen & (true < body.sonar_min_reliable) & (unif < 1 - true / body.sonar_min_reliable)
        out[lost] = body.sonar_max_range
    return out


class ContinuousWorld(RunRecord, WorldFront):
    """One robot in one room; see the module docstring for the models."""

    def __init__(self, room: Room, body: RobotBody = PIONEER1_BODY, *, resolution: float = DEFAULT_RESOLUTION,
                 seed: int = 0, lighting: str = "standard", sonar_noise: float = 0.01,
                 odometry_error: tuple[float, float, float] = ODOMETRY_ERROR,
                 start: int = 0, start_pose: tuple[float, float, float] | None = None,
                 sonar_cone: float = 0.0):
        self.room = room
        self.body = body
        self.seed = seed
        self.lighting = lighting
        if not (math.isfinite(sonar_noise) and sonar_noise >= 0):
            raise ValueError(f"sonar_noise must be a relative sd >= 0, got {sonar_noise!r}")
        self.sonar_noise = float(sonar_noise)
        self.odometry_error = checked_odometry_error(odometry_error)
        self._map = room_floor(room, body.radius, start, resolution, start_pose)
        self._occ_padded = K.pad_raster(self._map.occ)  # for the sensors' rays
        self._shortcuts = None  # the collision shortcut rasters, built by arrays() on first use
        (x, y), theta = self._map.start_xy, self._map.start_theta
        self.resolution = self._map.res

        seq = np.random.SeedSequence(seed)
        odo_seq, sonar_seq = seq.spawn(2)
        self._odo_rng = np.random.default_rng(odo_seq)
        self._sonar_rng = np.random.default_rng(sonar_seq)
        self._odo, self.odometry_bias = odometry_model(self._odo_rng, self.odometry_error, body.wheel_base)
        self._body_vec = np.array([body.radius, body.wheel_base, body.max_speed, body.max_rot_speed,
                                   body.accel, body.rot_accel])
        self.sonar_cone = check_sonar_cone(sonar_cone)
        self._n_sonar = len(body.sonar_poses)
        self._sonar_poses = _cone_poses(body.sonar_poses, self.sonar_cone)
        self._light_poses = np.array(body.light_poses, dtype=np.float64).reshape(-1, 3)
        self._sonar_out = np.empty(len(self._sonar_poses))
        self._light_out = np.empty(len(self._light_poses))

        self._state = np.zeros(K.STATE_SIZE)
        self._state[[K.S_X, K.S_Y, K.S_TH]] = (x, y, theta)
        self._state[[K.S_OX, K.S_OY, K.S_OTH]] = (x, y, theta)
        self.start_pose = self._map.start_pose
        self._cmd = (0.0, 0.0)
        self.time = 0.0
        self._cleaned = np.zeros_like(self._map.occ)
        self._cleaned_count = K.mark_capsule(self._cleaned, self._map.floor, self.resolution,
                                             x, y, x, y, body.radius)
        self._true_rows: list[tuple[float, float, float]] = []
        self._odom_rows: list[tuple[float, float, float]] = []
        self._curve: list[tuple[float, float]] = []

    # ----------------------------------------------------------------- state
    @property
    def true_pose(self) -> tuple[float, float, float]:
        s = self._state
        return (float(s[K.S_X]), float(s[K.S_Y]), wrap_angle(float(s[K.S_TH])))

    @property
    def odom_pose(self) -> tuple[float, float, float]:
        s = self._state
        return (float(s[K.S_OX]), float(s[K.S_OY]), wrap_angle(float(s[K.S_OTH])))

    @property
    def velocity(self) -> tuple[float, float]:
        return (float(self._state[K.S_V]), float(self._state[K.S_W]))

    @property
    def wheel_velocities(self) -> tuple[float, float]:
        v, w = self.velocity
        half = w * self.body.wheel_base / 2
        return (v - half, v + half)

    @property
    def stalled(self) -> tuple[bool, bool]:
        return (bool(self._state[K.S_STALL_L] > 0.5), bool(self._state[K.S_STALL_R] > 0.5))

    @property
    def distance(self) -> float:
        return float(self._state[K.S_DIST])

    @property
    def collisions(self) -> int:
        return int(self._state[K.S_COLL])

    # ----------------------------------------------------------------- acting
    def reset_odometry(self, pose: tuple[float, float, float] | None = None) -> None:
        """Set the dead-reckoning pose (world frame) to ``pose``, or to the true pose."""
        x, y, th = self.true_pose if pose is None else (float(v) for v in pose)
        self._state[[K.S_OX, K.S_OY, K.S_OTH]] = (x, y, th)

    def step(self, dt: float = 0.1) -> None:
        """Advance simulated time by ``dt`` seconds under the current command."""
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"step dt must be a positive number of seconds, got {dt!r}")
        nsub = self.substeps(dt)
        noise = self._odo_rng.standard_normal((nsub, 2))
        m = self._map
        self._cleaned_count += K.advance(m.occ, m.floor, self._cleaned, self.resolution, self._state,
                                         self._body_vec, self._odo, self._cmd[0], self._cmd[1], dt, noise)
        self.time += dt
        self._true_rows.append(self.true_pose)
        self._odom_rows.append(self.odom_pose)
        self._curve.append((self.time, self.coverage))

    # ----------------------------------------------------------------- sensing
    def true_sonar(self) -> np.ndarray:
        """Noise-free ranges (m) from each transducer; ``sonar_max_range`` when nothing is seen."""
        s = self._state
        K.sense_padded(self._occ_padded, self.resolution, s[K.S_X], s[K.S_Y], s[K.S_TH], self._sonar_poses,
                       self.body.sonar_max_range, self._sonar_out)
        return self._sonar_out.reshape(self._n_sonar, -1).min(axis=1)

    def sonar(self) -> np.ndarray:
        """One range (m) per sonar pose, with seeded noise and close-range dropouts."""
        return sonar_echoes(self.true_sonar(), self._sonar_rng, self.body, self.sonar_noise)

    def light_ranges(self) -> np.ndarray:
        """Distance (m) each light module sees along its axis, capped at its current range."""
        s = self._state
        K.sense_padded(self._occ_padded, self.resolution, s[K.S_X], s[K.S_Y], s[K.S_TH], self._light_poses,
                       self.light_range, self._light_out)
        return self._light_out.copy()

    def lights(self) -> int:
        """8-bit mask: bit i set when light module i sees an obstacle within its range."""
        rng = self.light_ranges()
        mask = 0
        for i, r in enumerate(rng):
            if r < self.light_range:
                mask |= 1 << i
        return mask

    # ----------------------------------------------------------------- for the kernels
    def arrays(self, shortcuts: bool = True) -> K.WorldArrays:
        """The world's rasters as the kernels take them (:data:`~kernels.WorldArrays`; row 0
        south). ``shortcuts`` adds the collision shortcut rasters (built once, on first use):
        the same floats, fewer disc tests."""
        m = self._map
        if not shortcuts:
            empty = np.zeros((0, 0), dtype=np.bool_)
            return K.WorldArrays(m.occ, self._occ_padded, empty, np.zeros((0, 0), dtype=np.int32), m.floor,
                                 self.resolution, m.floor_cells, empty)
        if self._shortcuts is None or self._shortcuts[0] != self.light_range:
            self._shortcuts = (self.light_range, K.safe_raster(m.occ, self.resolution, self.body.radius),
                               K.row_counts(m.occ),
                               K.light_free_raster(m.occ, self.resolution, self._light_poses, self.light_range))
        _, safe, rows, light_free = self._shortcuts
        return K.WorldArrays(m.occ, self._occ_padded, safe, rows, m.floor, self.resolution, m.floor_cells,
                             light_free)

    def sensors(self) -> K.SensorParams:
        """The body vector and the sensors' mountings and ranges (:data:`~kernels.SensorParams`)."""
        b = self.body
        return K.SensorParams(self._body_vec, self._sonar_poses, self._light_poses, b.sonar_max_range,
                              b.sonar_min_reliable, self.sonar_noise, self.light_range)

    @property
    def state_vector(self) -> np.ndarray:
        """A copy of the kernels' state vector (``kernels.S_*``): true pose, velocities,
        odometry pose, stall flags, distance, collisions."""
        return self._state.copy()

    @property
    def odometry_vector(self) -> np.ndarray:
        """A copy of the odometry vector (left scale, right scale, random sd per sqrt(m))."""
        return self._odo.copy()

    @property
    def cleaned_fine(self) -> np.ndarray:
        """A copy of the vacuumed raster in the kernels' orientation (row 0 south)."""
        return self._cleaned.copy()

    @property
    def cleaned_count(self) -> int:
        """Vacuumed fine cells of the reachable floor."""
        return int(self._cleaned_count)

    def generators(self) -> tuple[np.random.Generator, np.random.Generator]:
        """Copies of the world's odometry and sonar generators in their present state, for a
        kernel that repeats this world's draws (the world's own are left untouched)."""
        return copy.deepcopy(self._odo_rng), copy.deepcopy(self._sonar_rng)

    @staticmethod
    def substeps(dt: float) -> int:
        """How many sub-steps :meth:`step` integrates ``dt`` seconds in."""
        return max(1, int(math.ceil(dt / MAX_SUBSTEP - 1e-9)))

    # ----------------------------------------------------------------- results
    # (the rasters, coverage, its curve and the paths: RunRecord)
    def cleaned_cells(self, cell_size: float | None = None, threshold: float = 0.5) -> np.ndarray:
        """Bool (rows, cols), row 0 north: cells with at least ``threshold`` of their reachable
        floor vacuumed (cells with no reachable floor are False). ``cell_size`` defaults to the
        room's; another size tiles the room from its north-west corner."""
        k = self._map.k if cell_size is None else max(1, int(round(cell_size / self.resolution)))
        floor = self._map.to_grid_rows(self._map.floor)
        done = self._map.to_grid_rows(self._cleaned) & floor
        ny, nx = floor.shape
        rows, cols = -(-ny // k), -(-nx // k)
        pad = ((0, rows * k - ny), (0, cols * k - nx))
        f = np.pad(floor, pad).reshape(rows, k, cols, k).sum(axis=(1, 3))
        d = np.pad(done, pad).reshape(rows, k, cols, k).sum(axis=(1, 3))
        return (f > 0) & (d >= threshold * f)

    def save_trace(self, path_json, path_png=None, estimate=None) -> None:
        """Write the true path, odometry path and coverage curve as JSON; a picture with Pillow.
        ``estimate`` (rows x, y, theta; optional) is the robot's corrected pose estimate."""
        from gpvac.sim.continuous._trace import save_trace

        save_trace(self, path_json, path_png, estimate)
