"""The pose corrector in numba: the one implementation behind :class:`gpvac.robot.localize.Localizer`
(SimRobot, the serial Pioneer) and the situated kernel (``SituatedEvaluator(localize=True)``).

Everything is a pure function of arrays and scalars. A corrector is three records:

- :data:`LocParams`, its settings (frozen; :func:`loc_params` builds it from the Localizer's
  keywords);
- :data:`LocMap`, the room map it matches against, precomputed once per room: the obstacle
  boundaries as rows (axis, position, lo, hi, free side) and scan matching's distance field
  (:func:`gpvac.robot._scan_match.distance_field`); :func:`loc_map` builds it;
- :data:`LocState`, what it carries from cycle to cycle (mutated): the correction (a rigid
  transform of the raw odometry: ``corrected = R(a) raw + t``), the front light's last state,
  every sonar's track of echo points (placed with the raw odometry) and scan matching's ring
  of recent echoes; :func:`loc_state` allocates it.

Two more records travel with each call: :data:`LocRobot`, the robot's sonar mountings and
reach, and :data:`LocCycle`, one control cycle's odometry, velocities and readings.

:func:`correct` runs one control cycle (the module docstring of ``gpvac.robot.localize`` says
what each part does) and returns the corrected pose; each correction it makes is written to
a log row (time, kind, value; kinds ``K_*``). ``gpvac/robot/_localize_reference.py`` is the
plain-Python twin (the corrector as it was written first, numpy throughout) that the tests
hold this one to.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from gpvac._borrow import borrow
from gpvac.robot._scan_match import (SCAN_CAP, SCAN_GAIN, SCAN_MAX_POINTS, SCAN_MIN_POINTS, SCAN_ON,  # noqa: F401
                                     SCAN_PULL, SCAN_RES, SCAN_SHARE, SCAN_TURN_PULL, SCAN_TURN_STEP,
                                     distance_field, map_segments)
from gpvac.robot.behaviors import ECHO_FRACTION
from gpvac.sim.continuous import kernels as K
from gpvac.sim.continuous.kernels import pad_raster

#: The settings (see ``Localizer``'s keywords); ``turn_angles`` are scan matching's headings
#: tried (rad; empty: none), ``scan_steps`` its (step, span) grid stages.
LocParams = namedtuple("LocParams", "heading position contact scan heading_gain position_gain axis_tolerance "
                                    "max_range gap min_points min_length max_points refit_every rms_base rms_per_m "
                                    "halves_agree keep max_offset straight_w contact_offset scan_every "
                                    "scan_window scan_search turn_angles")
#: A room map: ``segments`` (m, 5) rows (axis 0 = horizontal at y / 1 = vertical at x,
#: position, lo, hi, free side +-1); ``field`` the float32 distance field (row 0 south),
#: ``res`` its cell (m); ``occp`` the room grid as a padded ray raster (row 0 south; 1 x 1 for
#: no map) and ``cell`` its cell (m), along which a sonar cone's rays are cast.
LocMap = namedtuple("LocMap", "segments field res occp cell")
#: A sonar cone as the corrector takes it (per robot; :func:`loc_cone`): its half-angle (rad,
#: 0 = a single ray), the ray offsets over it (CONE_RAYS), every sonar's rays as sensor poses
#: (n_sonar x CONE_RAYS rows x, y, theta) and a buffer for the map's range along each; ``axes``
#: the cosine and sine of each transducer's axis (n_sonar x 2), where a single ray echoes from.
LocCone = namedtuple("LocCone", "cone offsets poses predicted axes")
#: The carried state: ``vec`` (``V_*``), ``tracks`` (n_sonar, max_points, 3) rows (x, y,
#: range), ``track_n`` and ``fresh`` (points since the last fit) per sonar, ``echoes``
#: (SCAN_MAX_POINTS, 3) a ring of (time, x, y), and scratch rows for the fits.
LocState = namedtuple("LocState", "vec tracks track_n fresh echoes work")
#: The robot as the corrector sees it (fixed per robot): its sonar mountings ``sonar_poses``
#: (rows x, y, theta), the sonar's range ``sonar_max`` (m) and the front lights' ``reach``
#: (robot radius + light range, m).
LocRobot = namedtuple("LocRobot", "sonar_poses sonar_max reach")
#: One control cycle's input: the time ``now`` (s) and ``cycle`` number, the raw odometry pose
#: (``x``, ``y``, ``th``), the velocities ``v`` and ``w``, the latest ``sonar`` ranges and the
#: ``lights`` bit mask.
LocCycle = namedtuple("LocCycle", "now cycle x y th v w sonar lights")

V_A, V_TX, V_TY, V_LIT, V_HEAD, V_COUNT, V_PRED = range(7)
VEC_SIZE = 7
#: A sonar cone's echo: the rays over the cone along which the map is cast from the estimate,
#: and how far (m) the echo's range may lie from the nearest of them to be placed there.
CONE_RAYS = 7
CONE_TOLERANCE = 0.25
#: Kinds of correction in the log.
K_HEADING, K_X, K_Y, K_SCAN = range(4)
KIND_NAMES = ("heading", "x", "y", "scan")


def log_rows(n_sonar: int) -> int:
    """The log rows one cycle may need (two per sonar fit, a touch, a scan match)."""
    return 2 * n_sonar + 2


def loc_params(*, heading=True, position=True, contact=False, scan=False, heading_gain=0.5, position_gain=0.5,
               axis_tolerance=math.radians(6), max_range=3.0, gap=0.20, min_points=16, min_length=0.8,
               max_points=60, refit_every=10, rms_base=0.004, rms_per_m=0.008, halves_agree=math.radians(4),
               keep=0.75, max_offset=0.25, straight_w=0.4, contact_offset=0.4, scan_every=10,
               scan_window=3.0, scan_search=0.4, scan_turn=0.0) -> LocParams:
    """The frozen settings record (``position``, ``contact`` and ``scan`` as given: the caller
    turns them off without a map). ValueError for a track limit outside [min_points, MAX_TRACK]."""
    if not 3 <= int(min_points) <= int(max_points) <= MAX_TRACK:
        raise ValueError(f"the corrector keeps 3 <= min_points <= max_points <= {MAX_TRACK} echoes per track, "
                         f"got min_points={min_points!r}, max_points={max_points!r}")
    turn = float(scan_turn)
    angles = (np.linspace(-turn, turn, 2 * int(round(turn / SCAN_TURN_STEP)) + 1) if turn > 0
              else np.zeros(0))
    return LocParams(bool(heading), bool(position), bool(contact), bool(scan), float(heading_gain),
                     float(position_gain), float(axis_tolerance), float(max_range), float(gap), int(min_points),
                     float(min_length), int(max_points), int(refit_every), float(rms_base), float(rms_per_m),
                     float(halves_agree), float(keep), float(max_offset), float(straight_w), float(contact_offset),
                     int(scan_every), float(scan_window), float(scan_search), angles.astype(np.float64))


def corrector_params(has_map: bool, *, heading=True, position=True, contact=False, scan=False,
                     **settings) -> LocParams:
    """``Localizer``'s keywords as the record it runs: position, contact and scan need a map."""
    position = bool(position) and has_map
    return loc_params(heading=heading, position=position, contact=bool(contact) and position,
                      scan=bool(scan) and position, **settings)


def loc_map(room, scan: bool) -> LocMap:
    """The map record of ``room`` (None: no map); the distance field only with ``scan``."""
    if room is None:
        segs = np.zeros((0, 5))
        occp, cell = np.ones((1, 1), dtype=np.bool_), 1.0
    else:
        segs = np.array(map_segments(room), dtype=np.float64).reshape(-1, 5)
        occp, cell = pad_raster(np.asarray(room.grid, dtype=bool)[::-1]), float(room.cell_size)
    if room is not None and scan:
        field, res = distance_field(room, SCAN_RES)
    else:
        field, res = np.full((1, 1), SCAN_CAP, dtype=np.float32), SCAN_RES
    return LocMap(segs, np.ascontiguousarray(field, dtype=np.float32), float(res), np.ascontiguousarray(occp), cell)


def loc_cone(cone: float, sonar_poses) -> LocCone:
    """The cone record for half-angle ``cone`` (0: single rays) and the mountings (rows x, y, theta)."""
    mounts = np.asarray(sonar_poses, dtype=np.float64).reshape(-1, 3)
    # math's cosine and sine, as _echo_point would take them of each axis every cycle
    axes = np.array([(math.cos(pth), math.sin(pth)) for pth in mounts[:, 2]], dtype=np.float64).reshape(-1, 2)
    if not cone:
        return LocCone(0.0, np.zeros(1), np.zeros((0, 3)), np.zeros(0), axes)
    offsets = np.linspace(-cone, cone, CONE_RAYS)
    poses = np.array([(px, py, pth + o) for px, py, pth in mounts for o in offsets], dtype=np.float64)
    return LocCone(float(cone), offsets, poses, np.zeros(len(poses)), axes)


def loc_state(n_sonar: int, params: LocParams) -> LocState:
    """A fresh carried state (no correction yet) for ``n_sonar`` sonars."""
    rows = max(params.max_points + 1, SCAN_MAX_POINTS)
    vec = np.zeros(VEC_SIZE)
    vec[V_PRED] = -math.inf  # no cone ranges cast yet
    return LocState(vec, np.zeros((n_sonar, params.max_points + 1, 3)),
                    np.zeros(n_sonar, dtype=np.int64), np.zeros(n_sonar, dtype=np.int64),
                    np.zeros((SCAN_MAX_POINTS, 3)), np.zeros((4, rows, 2)))


# ---------------------------------------------------------------------- small pieces


@njit(cache=True)
def borrowed_records(p, m, s, cone):
    """The corrector's records (:data:`LocParams`, :data:`LocMap`, :data:`LocState`,
    :data:`LocCone`) with every array borrowed (:mod:`gpvac._borrow`: no reference counting in
    a drive loop); the caller must hold the originals while it uses them."""
    B = borrow
    return (LocParams(p.heading, p.position, p.contact, p.scan, p.heading_gain, p.position_gain, p.axis_tolerance,
                      p.max_range, p.gap, p.min_points, p.min_length, p.max_points, p.refit_every, p.rms_base,
                      p.rms_per_m, p.halves_agree, p.keep, p.max_offset, p.straight_w, p.contact_offset,
                      p.scan_every, p.scan_window, p.scan_search, B(p.turn_angles)),
            LocMap(B(m.segments), B(m.field), m.res, B(m.occp), m.cell),
            LocState(B(s.vec), B(s.tracks), B(s.track_n), B(s.fresh), B(s.echoes), B(s.work)),
            LocCone(cone.cone, B(cone.offsets), B(cone.poses), B(cone.predicted), B(cone.axes)))


@njit(cache=True)
def wrap(a):
    """An angle in (-pi, pi] (``behaviors.wrap``)."""
    a = math.atan2(math.sin(a), math.cos(a))
    if a <= -math.pi + 1e-12:
        return math.pi
    return a


@njit(cache=True)
def _apply(vec, x, y, th):
    a = vec[V_A]
    c = math.cos(a)
    s = math.sin(a)
    return c * x - s * y + vec[V_TX], s * x + c * y + vec[V_TY], wrap(th + a)


@njit(cache=True)
def _to_points(vec, src, n, dst):
    """``dst[:n]`` = the corrected frame of raw points ``src[:n, :2]``."""
    a = vec[V_A]
    c = math.cos(a)
    s = math.sin(a)
    for k in range(n):
        x = src[k, 0]
        y = src[k, 1]
        dst[k, 0] = x * c + y * -s + vec[V_TX]
        dst[k, 1] = x * s + y * c + vec[V_TY]


@njit(cache=True)
def _rotate_about(vec, delta, cx, cy):
    c = math.cos(delta)
    s = math.sin(delta)
    dx = vec[V_TX] - cx
    dy = vec[V_TY] - cy
    vec[V_A] = wrap(vec[V_A] + delta)
    vec[V_TX] = c * dx - s * dy + cx
    vec[V_TY] = s * dx + c * dy + cy


#: The longest track a sonar keeps (``max_points``): numpy sums up to this many in one block.
MAX_TRACK = 128


@njit(cache=True)
def _mean_pairwise(col, n):
    """numpy's mean of ``col[:n]``, n <= MAX_TRACK (its pairwise summation: the same floats)."""
    if n < 8:
        res = 0.0
        for k in range(n):
            res += col[k]
        return res / n
    r0 = col[0]
    r1 = col[1]
    r2 = col[2]
    r3 = col[3]
    r4 = col[4]
    r5 = col[5]
    r6 = col[6]
    r7 = col[7]
    k = 8
    while k < n - n % 8:
        r0 += col[k]
        r1 += col[k + 1]
        r2 += col[k + 2]
        r3 += col[k + 3]
        r4 += col[k + 4]
        r5 += col[k + 5]
        r6 += col[k + 6]
        r7 += col[k + 7]
        k += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while k < n:
        res += col[k]
        k += 1
    return res / n


@njit(cache=True)
def _centre(pts, n):
    """The mean (x, y) of ``pts[:n]``, summed in order."""
    mx = 0.0
    my = 0.0
    for k in range(n):
        mx += pts[k, 0]
        my += pts[k, 1]
    return mx / n, my / n


@njit(cache=True)
def principal(pts, n):
    """Centre (x, y), direction angle and the smaller second moment of ``pts[:n]`` (closed-form
    2x2 principal axes)."""
    mx, my = _centre(pts, n)
    sxx = 0.0
    syy = 0.0
    sxy = 0.0
    for k in range(n):
        dx = pts[k, 0] - mx
        dy = pts[k, 1] - my
        sxx += dx * dx
        syy += dy * dy
        sxy += dx * dy
    angle = 0.5 * math.atan2(2 * sxy, sxx - syy)
    half = 0.5 * (sxx + syy)
    small = half - math.sqrt(max(0.25 * (sxx - syy) ** 2 + sxy * sxy, 0.0))
    return mx, my, angle, max(small, 0.0)


@njit(cache=True)
def fit_line(pts, n, max_rms, keep):
    """Fit a line to ``pts[:n]``, dropping the worst point (in place, order kept) until the rms
    residual is at most ``max_rms``; returns (inliers, cx, cy, angle), inliers 0 when that
    leaves fewer than ``keep`` of the points."""
    need = max(3, int(math.ceil(keep * n)))
    while n >= need:
        cx, cy, angle, small = principal(pts, n)
        rms = math.sqrt(small / n)
        if rms <= max_rms:
            return n, cx, cy, angle
        nx = -math.sin(angle)
        ny = math.cos(angle)
        worst = 0
        worst_r = -1.0
        for k in range(n):
            r = abs((pts[k, 0] - cx) * nx + (pts[k, 1] - cy) * ny)
            if r > worst_r:
                worst_r = r
                worst = k
        for k in range(worst, n - 1):
            pts[k, 0] = pts[k + 1, 0]
            pts[k, 1] = pts[k + 1, 1]
        n -= 1
    return 0, 0.0, 0.0, 0.0


# ---------------------------------------------------------------------- echoes


@njit(cache=True)
def cone_echo_offset(r, beam, offsets, predicted, base, has_map, tolerance):
    """Where a sonar cone's echo of range ``r`` came from, as an angle from the transducer's
    axis: (known, angle). ``offsets`` are the rays over the cone (the last its half-angle);
    with a map, ``predicted[base:base + len(offsets)]`` the map's range along each from the
    estimate: the echo came from the ray with the nearest surface when its range agrees with
    that within ``tolerance``. Without one, rooms are taken to be rectilinear: a room axis
    within the cone (``beam``, the axis' heading in the room frame) gives the foot of the
    perpendicular; else it could be either edge or a corner (unknown)."""
    n_r = offsets.shape[0]
    if has_map:
        k = 0
        for q in range(1, n_r):
            if predicted[base + q] < predicted[base + k]:
                k = q
        if not abs(r - predicted[base + k]) <= tolerance:
            return False, 0.0
        return True, offsets[k]
    axis = np.rint(beam / (math.pi / 2)) * (math.pi / 2)
    off = wrap(axis - beam)
    if abs(off) <= offsets[n_r - 1]:
        return True, off
    return False, 0.0


@njit(cache=True)
def _echo_point(m, vec, cone, robot, c, ct, st, r, i):
    """Where (raw odometry frame) sonar ``i``'s echo of range ``r`` came from: (known, x, y).
    A single ray echoes from its axis. A cone's echo is the nearest surface anywhere within it:
    with a map, the cone ray along which the map (cast from the estimate, once per cycle) is
    nearest, when the range agrees with it within CONE_TOLERANCE; without one, the foot of
    the perpendicular to a wall across a room axis within the cone; else unknown. ``ct``,
    ``st``: the cosine and sine of the raw heading ``c.th``."""
    sonar_poses = robot.sonar_poses
    if cone.cone <= 0:  # a single ray: its axis' cosine and sine are the cone record's
        lx = sonar_poses[i, 0] + r * cone.axes[i, 0]
        ly = sonar_poses[i, 1] + r * cone.axes[i, 1]
        return True, c.x + ct * lx - st * ly, c.y + st * lx + ct * ly
    pth = sonar_poses[i, 2]
    has_map = m.occp.shape[0] > 1
    if has_map and vec[V_PRED] != c.now:
        ex, ey, eth = _apply(vec, c.x, c.y, c.th)
        K.sense_padded(m.occp, m.cell, ex, ey, eth, cone.poses, robot.sonar_max, cone.predicted)
        vec[V_PRED] = c.now
    known, off = cone_echo_offset(r, c.th + vec[V_A] + pth, cone.offsets, cone.predicted,
                                  i * cone.offsets.shape[0], has_map, CONE_TOLERANCE)
    if not known:
        return False, 0.0, 0.0
    pth = pth + off
    lx = sonar_poses[i, 0] + r * math.cos(pth)
    ly = sonar_poses[i, 1] + r * math.sin(pth)
    return True, c.x + ct * lx - st * ly, c.y + st * lx + ct * ly


# ---------------------------------------------------------------------- wall lines



@njit(cache=True)
def _nearest_two(off, found, b0, b1):
    """The two offsets of least size seen so far (b0 the nearest), after ``off`` is the
    ``found``-th: a stable sort by size, kept two deep."""
    if found == 0:
        return off, b1
    if abs(off) < abs(b0):
        return off, b0
    if found == 1 or abs(off) < abs(b1):
        return b0, off
    return b0, b1

@njit(cache=True)
def _match(p, segs, vec, here, axis_angle, line, now, log, n_log):
    """Move the estimate (at ``here``, (x, y)) onto the one map face the line ``line`` (centre
    cx, cy; [lo, hi] along its axis) lies on."""
    here_x, here_y = here
    cx, cy, lo, hi = line
    horizontal = abs(math.sin(axis_angle)) < 0.5  # the line runs along x
    axis = 0 if horizontal else 1
    pos = cy if horizontal else cx
    robot_pos = here_y if horizontal else here_x
    side = 1 if robot_pos > pos else -1
    if horizontal and math.cos(axis_angle) < 0 or not horizontal and math.sin(axis_angle) < 0:
        lo, hi = -hi, -lo
    found = 0
    b0 = 0.0
    b1 = 0.0
    for k in range(segs.shape[0]):
        if int(segs[k, 0]) != axis or int(segs[k, 4]) != side:
            continue
        overlap = min(hi, segs[k, 3]) - max(lo, segs[k, 2])
        if overlap < 0.5 * (hi - lo):
            continue
        off = segs[k, 1] - pos
        if abs(off) <= p.max_offset:
            b0, b1 = _nearest_two(off, found, b0, b1)
            found += 1
    if found == 0:
        return n_log
    if found > 1 and abs(b1 - b0) < 0.15:
        return n_log
    shift = b0 * p.position_gain
    if horizontal:
        vec[V_TY] += shift
    else:
        vec[V_TX] += shift
    log[n_log, 0] = now
    log[n_log, 1] = K_Y if horizontal else K_X
    log[n_log, 2] = shift
    return n_log + 1


@njit(cache=True)
def _extent(pts, n, ux, uy, along):
    """The least and greatest of ``pts[:n]`` measured along the direction (ux, uy); each
    point's measure goes to ``along[:n]``."""
    a_min = math.inf
    a_max = -math.inf
    for k in range(n):
        a = pts[k, 0] * ux + pts[k, 1] * uy
        along[k] = a
        a_min = min(a_min, a)
        a_max = max(a_max, a)
    return a_min, a_max


@njit(cache=True)
def _fit(p, segs, s, i, c, log, n_log):
    """A sonar's track is due a fit: heading from its line, then position against the map."""
    vec = s.vec
    n = s.track_n[i]
    track = s.tracks[i]
    pts = s.work[0]
    _to_points(vec, track, n, pts)
    max_rms = p.rms_base + p.rms_per_m * _mean_pairwise(track[:, 2], n)
    m, cx, cy, angle = fit_line(pts, n, max_rms, p.keep)
    if m == 0:
        return n_log
    dx = math.cos(angle)
    dy = math.sin(angle)
    along = np.empty(n)
    a_min, a_max = _extent(pts, m, dx, dy, along)
    if a_max - a_min < p.min_length:
        return n_log
    half = m // 2
    if half >= 6:  # a straight surface, not a corner: both halves point the same way
        order = np.argsort(along[:m])
        part = s.work[2]
        for k in range(half):
            part[k, 0] = pts[order[k], 0]
            part[k, 1] = pts[order[k], 1]
        a0 = principal(part, half)[2]
        for k in range(half, m):
            part[k - half, 0] = pts[order[k], 0]
            part[k - half, 1] = pts[order[k], 1]
        a1 = principal(part, m - half)[2]
        if abs(wrap(2 * (a0 - a1))) / 2 > p.halves_agree:
            return n_log
    phi = math.atan2(dy, dx)
    axis_angle = np.rint(phi / (math.pi / 2)) * (math.pi / 2)
    dev = wrap(phi - axis_angle)
    if abs(dev) > p.axis_tolerance:
        return n_log
    here_x, here_y, _ = _apply(vec, c.x, c.y, c.th)
    now = c.now
    if p.heading and abs(dev) > 1e-4:
        delta = -dev * p.heading_gain
        _rotate_about(vec, delta, here_x, here_y)
        log[n_log, 0] = now
        log[n_log, 1] = K_HEADING
        log[n_log, 2] = delta
        n_log += 1
        # the whole track again, in the turned frame, measured along the room axis
        _to_points(vec, track, n, pts)
        cx, cy = _centre(pts, n)
        a_min, a_max = _extent(pts, n, math.cos(axis_angle), math.sin(axis_angle), along)
    if p.position:
        n_log = _match(p, segs, vec, (here_x, here_y), axis_angle, (cx, cy, a_min, a_max), now, log, n_log)
    return n_log


@njit(cache=True)
def _observe(p, m, s, cone, robot, c, limit, log, n_log):
    """Grow each sonar's track while the robot drives straight; fit the tracks that are due."""
    if not (abs(c.w) < p.straight_w and abs(c.v) > 0.03):
        s.track_n[:] = 0
        return n_log
    sonar = c.sonar
    ct = math.cos(c.th)
    st = math.sin(c.th)
    for i in range(sonar.shape[0]):
        r = sonar[i]
        if not (r < limit) or r < 0.05:
            continue
        known, ptx, pty = _echo_point(m, s.vec, cone, robot, c, ct, st, r, i)
        if not known:
            continue
        track = s.tracks[i]
        n = s.track_n[i]
        if n:
            d = math.hypot(ptx - track[n - 1, 0], pty - track[n - 1, 1])
            if d < 0.005:
                continue
            if d > p.gap:
                n = 0
                s.fresh[i] = 0
        track[n, 0] = ptx
        track[n, 1] = pty
        track[n, 2] = r
        n += 1
        if n > p.max_points:
            for k in range(n - 1):
                track[k, 0] = track[k + 1, 0]
                track[k, 1] = track[k + 1, 1]
                track[k, 2] = track[k + 1, 2]
            n -= 1
        s.track_n[i] = n
        s.fresh[i] += 1
        if n >= p.min_points and s.fresh[i] >= p.refit_every:
            s.fresh[i] = 0
            n_log = _fit(p, m.segments, s, i, c, log, n_log)
    return n_log


# ---------------------------------------------------------------------- touch


@njit(cache=True)
def _touch(p, segs, vec, c, reach, log, n_log):
    """A front light coming on while driving straight at a map face puts that face the
    light's ``reach`` ahead of the robot's front (see ``Localizer._touch``)."""
    lit = (c.lights & 0b11) != 0
    onset = lit and vec[V_LIT] == 0.0
    vec[V_LIT] = 1.0 if lit else 0.0
    if not onset or c.v < 0.03 or abs(c.w) > p.straight_w:
        return n_log
    now = c.now
    x, y, th = _apply(vec, c.x, c.y, c.th)
    axis_angle = np.rint(th / (math.pi / 2)) * (math.pi / 2)
    if abs(wrap(th - axis_angle)) > p.axis_tolerance:
        return n_log
    dx = int(np.rint(math.cos(axis_angle)))
    dy = int(np.rint(math.sin(axis_angle)))
    if dx:
        axis, pos, lat, ahead = 1, x, y, dx
    else:
        axis, pos, lat, ahead = 0, y, x, dy
    found = 0
    b0 = 0.0
    b1 = 0.0
    for k in range(segs.shape[0]):
        if not (int(segs[k, 0]) == axis and int(segs[k, 4]) == -ahead and segs[k, 2] - 0.12 <= lat <= segs[k, 3] + 0.12
                and abs(segs[k, 1] - ahead * reach - pos) <= p.contact_offset):
            continue
        off = segs[k, 1] - ahead * reach - pos
        b0, b1 = _nearest_two(off, found, b0, b1)
        found += 1
    if found == 0 or found > 1 and abs(b1 - b0) < 0.15:
        return n_log
    shift = b0 * p.position_gain
    if axis == 1:
        vec[V_TX] += shift
    else:
        vec[V_TY] += shift
    log[n_log, 0] = now
    log[n_log, 1] = K_X if axis == 1 else K_Y
    log[n_log, 2] = shift
    return n_log + 1


# ---------------------------------------------------------------------- scan matching


@njit(cache=True)
def _cost(field, res, pts, n, sx, sy):
    """Mean square (truncated by the field) distance of ``pts[:n]`` shifted by (sx, sy), and
    the share of them on a boundary."""
    rows = field.shape[0]
    cols = field.shape[1]
    total = 0.0
    on = 0
    for k in range(n):
        i = min(max(int((pts[k, 1] + sy) / res), 0), rows - 1)
        j = min(max(int((pts[k, 0] + sx) / res), 0), cols - 1)
        d = field[i, j]
        total += d * d
        if d < SCAN_ON:
            on += 1
    return total / n, on / n


@njit(cache=True)
def _turn_about(src, n, cx, cy, a, dst):
    """``dst[:n]`` = the points ``src[:n]`` turned by ``a`` about (cx, cy) (``dst`` may be ``src``)."""
    c = math.cos(a)
    s_ = math.sin(a)
    for k in range(n):
        dx = src[k, 0] - cx
        dy = src[k, 1] - cy
        dst[k, 0] = dx * c + dy * -s_ + cx
        dst[k, 1] = dx * s_ + dy * c + cy


@njit(cache=True)
def best_shift(field, res, pts, n, search, cx, cy, angles, rot):
    """The shift that lays ``pts[:n]`` on the map best (a coarse grid; then the best of
    ``angles`` about (cx, cy); then a fine grid) and that turn: (found, sx, sy, angle), found
    False when not markedly better than none (see ``_scan_match``'s constants). ``rot`` is
    scratch rows for the turned points; ``pts`` is turned in place when a turn wins."""
    c0, _ = _cost(field, res, pts, n, 0.0, 0.0)
    bx = 0.0
    by = 0.0
    best_cost = c0
    angle = 0.0
    for stage in range(3):
        if stage == 1:
            if angles.shape[0] == 0:
                continue
            kbest = -1
            cbest = math.inf
            for q in range(angles.shape[0]):
                a = angles[q]
                _turn_about(pts, n, cx, cy, a, rot)
                cost = _cost(field, res, rot, n, bx, by)[0] + SCAN_TURN_PULL * a * a
                if cost < cbest:
                    cbest = cost
                    kbest = q
            if cbest < best_cost:
                angle = angles[kbest]
                best_cost = cbest
                _turn_about(pts, n, cx, cy, angle, pts)
            continue
        step = 0.04 if stage == 0 else 0.01
        span = search if stage == 0 else 0.04
        half = int(np.rint(span / step))
        ox = bx
        oy = by
        mcost = math.inf
        mx = 0.0
        my = 0.0
        for a in range(-half, half + 1):
            sy = oy + a * step
            for b in range(-half, half + 1):
                sx = ox + b * step
                cost = (_cost(field, res, pts, n, sx, sy)[0] + SCAN_PULL * (sx * sx + sy * sy)
                        + SCAN_TURN_PULL * angle * angle)
                if cost < mcost:
                    mcost = cost
                    mx = sx
                    my = sy
        if mcost < best_cost:
            bx = mx
            by = my
            best_cost = mcost
    if best_cost > c0 - SCAN_GAIN:
        return False, 0.0, 0.0, 0.0
    if _cost(field, res, pts, n, bx, by)[1] < SCAN_SHARE:
        return False, 0.0, 0.0, 0.0
    return True, bx, by, angle


@njit(cache=True)
def _scan(p, m, s, cone, robot, c, limit, log, n_log):
    """Collect echoes; every ``scan_every`` cycles shift the estimate onto the map."""
    now = c.now
    sonar = c.sonar
    vec = s.vec
    ring = s.echoes
    cap = ring.shape[0]
    head = int(vec[V_HEAD])  # the next slot
    count = int(vec[V_COUNT])
    ct = math.cos(c.th)
    st = math.sin(c.th)
    for i in range(sonar.shape[0]):
        r = sonar[i]
        if r < limit and r >= 0.05:
            known, ex, ey = _echo_point(m, vec, cone, robot, c, ct, st, r, i)
            if not known:
                continue
            ring[head, 0] = now
            ring[head, 1] = ex
            ring[head, 2] = ey
            head = (head + 1) % cap
            count = min(count + 1, cap)
    while count > 0 and ring[(head - count) % cap, 0] < now - p.scan_window:
        count -= 1
    vec[V_HEAD] = head
    vec[V_COUNT] = count
    if c.cycle % p.scan_every or count < SCAN_MIN_POINTS:
        return n_log
    n = min(count, SCAN_MAX_POINTS)
    raw = s.work[0]
    for k in range(n):
        q = (head - n + k) % cap
        raw[k, 0] = ring[q, 1]
        raw[k, 1] = ring[q, 2]
    pts = s.work[1]
    _to_points(vec, raw, n, pts)
    hx, hy, _ = _apply(vec, c.x, c.y, c.th)
    found, sx, sy, angle = best_shift(m.field, m.res, pts, n, p.scan_search, hx, hy, p.turn_angles, s.work[2])
    if not found:
        return n_log
    if angle:
        # the rotation was searched about the estimate, then the shift
        _rotate_about(vec, p.heading_gain * angle, hx, hy)
    vec[V_TX] += p.position_gain * sx
    vec[V_TY] += p.position_gain * sy
    log[n_log, 0] = now
    log[n_log, 1] = K_SCAN
    log[n_log, 2] = math.hypot(sx, sy)
    return n_log + 1


# ---------------------------------------------------------------------- one cycle


@njit(cache=True)
def correct(p, m, s, cone, robot, c, log):
    """One control cycle of the corrector: the records (settings, map, carried state, sonar
    cone, the robot's :data:`LocRobot`) and the cycle's :data:`LocCycle` (raw odometry pose,
    velocities, latest sonar readings, light mask). Returns (x, y, theta, log rows written)."""
    limit = min(p.max_range, robot.sonar_max * ECHO_FRACTION)
    n_log = _observe(p, m, s, cone, robot, c, limit, log, 0)
    if p.contact:
        n_log = _touch(p, m.segments, s.vec, c, robot.reach, log, n_log)
    if p.scan:
        n_log = _scan(p, m, s, cone, robot, c, limit, log, n_log)
    x, y, th = _apply(s.vec, c.x, c.y, c.th)
    return x, y, th, n_log
