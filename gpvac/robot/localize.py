"""Dead-reckoning correction from sonar lines (the seed paper's "Situatedness").

Strategy: every sonar keeps a *track* of its recent echo points while the robot drives
(not while it turns in place; points placed with the raw odometry; a jump of more than ``gap`` metres starts a new
track). When a track is long enough, a straight line is fitted to it (total least squares),
discarding the worst point until the fit is tight; a fit that kept at least ``keep`` of the
points and spans ``min_length`` metres is taken to be a wall or a furniture side.

- Heading: rooms are rectilinear, so a fitted line within ``axis_tolerance`` of a room axis
  says how far the heading estimate has turned away; the estimate is rotated (about the
  robot) by ``heading_gain`` times that angle. Needs no map.
- Position (only with a room map): the map's obstacle boundaries are cut into straight
  segments, each with the side its floor lies on. The observed (axis-aligned) line is matched
  to the nearest segment with the same orientation, facing the robot, overlapping the line,
  within ``max_offset`` and unambiguous; the estimate moves along the segment's normal by
  ``position_gain`` times the offset.
- Contact (only with ``contact``, off by default; boustrophedon turns it on): a front light
  module coming on while driving toward a map face puts that face the light's range ahead.
- Scan matching (only with ``scan``, off by default; boustrophedon turns it on;
  :mod:`gpvac.robot._scan_match`): every
  ``scan_every`` cycles the sonar echoes of the last ``scan_window`` seconds (placed with the
  raw odometry, so their shape is sound) are laid on the map's distance field; the shift within
  ``scan_search`` that puts them on obstacle boundaries best (truncated squares, with a small
  pull toward no shift, so a direction the echoes do not constrain, as along a corridor, stays
  put) moves the estimate by ``position_gain`` times itself, when it fits markedly better than
  no shift. Door frames, corners and furniture ends then fix the position along a lane too.

The correction is one rigid transform applied to the raw odometry, so stored points stay
consistent after every correction.

Sonar beams: an echo is placed where the surface that returned it lies. A single ray
(``state.sonar_cone`` 0) echoes from its axis. A cone's echo is the nearest surface anywhere
within +-cone of the axis, so :func:`cone_echo_offset` decides per echo: when a room axis lies
within the cone, a wall across that axis returns it from the foot of the perpendicular, and
the echo is placed along that axis; when none does, the nearest surface may lie on either edge
of the beam or be a corner, and the echo is not used. (Placing every echo on the axis put the
diagonal sonars' walls 10 % too near and pulled the estimate 0.5-0.7 m off.) With a map, the
map is cast along ``CONE_RAYS`` rays over the cone from the estimate once per cycle, and the
echo comes from the ray with the nearest surface when its range agrees within
``CONE_TOLERANCE``.

Implementation: :class:`KernelLocalizer` is a thin shell over the numba corrector
(:mod:`gpvac.robot._localize_kernel`), the same functions that the situated kernel runs inside
its control loop (``SituatedEvaluator(localize=True)``). Its plain-Python twin is
``gpvac/robot/_localize_reference.py``, and it is still what :class:`Localizer` builds by
default (``GPVAC_CORRECTOR=numba`` builds the kernel's): the figures of record were measured
with it, and the two differ in the last bits (see :data:`CORRECTOR_ENV`).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from gpvac.robot import _localize_kernel as LK
from gpvac.robot._localize_kernel import CONE_RAYS, CONE_TOLERANCE  # noqa: F401  (part of this module's names)
from gpvac.robot._scan_match import map_segments  # noqa: F401  (part of this module's names)


def fit_line(points, max_rms: float, keep: float):
    """Fit a line to ``points`` (n, 2), dropping the worst point until the rms residual is at
    most ``max_rms``. Returns (centre, unit direction, inlier points) or None when that leaves
    fewer than ``keep`` of the points."""
    pts = np.array(points, dtype=np.float64).reshape(-1, 2)
    m, cx, cy, angle = LK.fit_line(pts, len(pts), float(max_rms), float(keep))
    if m == 0:
        return None
    return np.array([cx, cy]), np.array([math.cos(angle), math.sin(angle)]), pts[:m].copy()


def cone_echo_offset(r: float, beam: float, offsets, predicted, tolerance: float = CONE_TOLERANCE) -> float | None:
    """Where a sonar cone's echo of range ``r`` came from, as an angle from the transducer's
    axis (rad), or None when that is unknown (the echo is not used). ``offsets``: the rays over
    the cone (the last its half-angle); ``predicted``: the map's range along each from the
    estimate, or None without a map (then ``beam``, the axis' heading in the room frame,
    decides; see the module docstring)."""
    offsets = np.ascontiguousarray(offsets, dtype=np.float64)
    has_map = predicted is not None
    pred = np.ascontiguousarray(predicted if has_map else np.zeros(len(offsets)), dtype=np.float64)
    known, off = LK.cone_echo_offset(float(r), float(beam), offsets, pred, 0, has_map, float(tolerance))
    return float(off) if known else None


#: Sonar mounting tables as arrays, per table object (a robot's body keeps one).
_MOUNTS: dict = {}


def _mounts(sonar_poses) -> np.ndarray:
    key = id(sonar_poses)
    hit = _MOUNTS.get(key)
    if hit is None or hit[0] is not sonar_poses:
        hit = (sonar_poses, np.ascontiguousarray(np.asarray(sonar_poses, dtype=np.float64).reshape(-1, 3)))
        _MOUNTS[key] = hit
    return hit[1]


_WARM = []


def _warm_up() -> None:
    """Load (or compile) the numba corrector once per process, before a run: on a robot the
    first cycle must not wait for it (the emulator's SIPs would be lost meanwhile)."""
    if _WARM:
        return
    p = LK.corrector_params(False)
    mounts = np.zeros((1, 3))
    LK.correct(p, LK.loc_map(None, False), LK.loc_state(1, p), LK.loc_cone(0.0, mounts),
               LK.LocRobot(mounts, 5.0, 0.3), LK.LocCycle(0.0, 0, 0.0, 0.0, 0.0, 0.0, 0.0, np.zeros(1), 0),
               np.zeros((LK.log_rows(1), 3)))
    _WARM.append(True)


#: Which implementation a ``Localizer`` is (SimRobot's, the virtual and the real robot's):
#: ``"python"`` (the default, :class:`~gpvac.robot._localize_reference.ReferenceLocalizer`:
#: every SimRobot figure in docs/results.md was measured with its floats) or ``"numba"``
#: (:class:`KernelLocalizer`, the situated kernel's own functions, so that a SimRobot run is the
#: float-for-float twin of a kernel run with the corrector on). The two agree to 1e-9 m on
#: every correction (tests/robot/test_localize_kernel.py), but in a closed loop a last-bit
#: difference can change a later decision: 3 of 13 ten-minute SimRobot runs moved (one by 2.7
#: points), so the default switches to numba only with the regeneration of those figures.
CORRECTOR_ENV = "GPVAC_CORRECTOR"
CORRECTORS = ("python", "numba")


def corrector() -> str:
    """The implementation ``Localizer`` builds now (environment variable ``GPVAC_CORRECTOR``)."""
    import os

    from gpvac.errors import ConfigError

    name = os.environ.get(CORRECTOR_ENV, "python").strip() or "python"
    if name not in CORRECTORS:
        raise ConfigError(f"{CORRECTOR_ENV}={name!r}: the pose corrector is one of {', '.join(CORRECTORS)} "
                          f"(unset it for the default, python)")
    return name


class Localizer:
    """SimRobot's and the robot's pose corrector: ``Localizer(room, **settings)`` builds a
    :class:`KernelLocalizer` or a ReferenceLocalizer (same keywords, same methods), as
    :func:`corrector` says."""

    def __new__(cls, room=None, **settings):
        if corrector() == "numba":
            return KernelLocalizer(room, **settings)
        from gpvac.robot._localize_reference import ReferenceLocalizer

        return ReferenceLocalizer(room, **settings)


class KernelLocalizer:
    """Keeps a corrected pose estimate; ``correct(state)`` returns the state with it.

    The keywords are :func:`gpvac.robot._localize_kernel.loc_params`'s (the module docstring
    says what each part does; an unknown one is a TypeError); ``position``, ``contact`` and
    ``scan`` need a ``room``.
    ``corrections`` lists (time, kind, value) for every correction made, kind one of
    heading, x, y, scan.
    """

    def __init__(self, room=None, **settings):
        self.room = room
        self.params = LK.corrector_params(room is not None, **settings)
        self.map = LK.loc_map(room, self.params.scan)  # (a sonar cone's rays use the room without position too)
        self._state = None
        self._log = None
        self._cone = None
        self._cone_mounts = None  # the mountings self._cone was made for
        _warm_up()
        self.corrections: list[tuple[float, str, float]] = []

    heading = property(lambda self: self.params.heading, doc="Whether headings are corrected.")
    position = property(lambda self: self.params.position, doc="Whether positions are corrected (with a map).")
    contact = property(lambda self: self.params.contact, doc="Whether a front light's touch corrects (with a map).")
    scan = property(lambda self: self.params.scan, doc="Whether scan matching corrects (with a map).")

    @property
    def a(self) -> float:
        """The correction's rotation (rad): corrected = R(a) raw + t."""
        return 0.0 if self._state is None else float(self._state.vec[LK.V_A])

    @property
    def t(self) -> np.ndarray:
        """The correction's translation (m)."""
        return np.zeros(2) if self._state is None else self._state.vec[LK.V_TX:LK.V_TY + 1].copy()

    def correct(self, state):
        mounts = _mounts(state.sonar_poses)
        if self._state is None:
            self._state = LK.loc_state(len(mounts), self.params)
            self._log = np.zeros((LK.log_rows(len(mounts)), 3))
        cone = float(getattr(state, "sonar_cone", 0.0) or 0.0)
        if self._cone is None or self._cone.cone != cone or not np.array_equal(self._cone_mounts, mounts):
            self._cone = LK.loc_cone(cone, mounts)
            self._cone_mounts = mounts
            self._state.vec[LK.V_PRED] = -math.inf  # the map's cone ranges are cast again
        x, y, th = state.pose
        sonar = np.asarray(state.sonar, dtype=np.float64)
        robot = LK.LocRobot(mounts, float(state.sonar_max_range), float(state.radius + state.light_range))
        cycle = LK.LocCycle(float(state.time), int(state.cycle), float(x), float(y), float(th), float(state.v),
                            float(state.w), sonar, int(state.lights))
        cx, cy, cth, n = LK.correct(self.params, self.map, self._state, self._cone, robot, cycle, self._log)
        for k in range(n):
            row = self._log[k]
            self.corrections.append((float(row[0]), LK.KIND_NAMES[int(row[1])], float(row[2])))
        return replace(state, pose=(cx, cy, cth))
