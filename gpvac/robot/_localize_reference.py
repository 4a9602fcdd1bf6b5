"""The plain-Python twin of the pose corrector (:mod:`gpvac.robot._localize_kernel`): the
corrector as it was first written, numpy throughout, kept for the tests that hold the numba
implementation to it (``tests/robot/test_localize_kernel.py``). What each part does: the
module docstring of :mod:`gpvac.robot.localize`. Its floats differ from the kernel's in the
last bits (numpy's BLAS products against plain loops), nothing else.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from gpvac.robot._localize_kernel import CONE_RAYS, CONE_TOLERANCE
from gpvac.robot._scan_match import (SCAN_MAX_POINTS, SCAN_MIN_POINTS, SCAN_RES, best_shift, distance_field,
                                     map_segments)
from gpvac.robot.behaviors import ECHO_FRACTION, wrap


def cone_echo_offset(r: float, beam: float, offsets: np.ndarray, predicted: np.ndarray | None,
                     tolerance: float = CONE_TOLERANCE) -> float | None:
    """Where a sonar cone's echo of range ``r`` came from, as an angle from the transducer's
    axis (rad), or None when that is unknown (the echo is not used).

    A cone's echo is the nearest surface anywhere within it, not a point on its axis.
    ``offsets`` are the angles of rays spread over the cone (the last one its half-angle),
    ``predicted`` the map's range along each of them from the estimated pose. With a map, the
    echo came from the ray with the nearest surface, when its range agrees with that surface's
    within ``tolerance`` (else it is not what the map explains: None). Without one
    (``predicted`` None), rooms are taken to be rectilinear: when a room axis lies within the
    cone, a wall across it returns the echo from the foot of the perpendicular (``beam``, the
    axis' heading in the room frame, gives the offset to it); otherwise it could come from
    either edge or a corner (None).
    """
    if predicted is None:
        axis = round(beam / (math.pi / 2)) * (math.pi / 2)
        off = wrap(axis - beam)
        return off if abs(off) <= offsets[-1] else None
    k = int(np.argmin(predicted))
    return float(offsets[k]) if abs(r - predicted[k]) <= tolerance else None


def _principal(pts: np.ndarray):
    """Centre, direction angle and the smaller second moment of (n, 2) points (closed-form 2x2
    principal axes, cheaper than a general eigen-solver)."""
    centre = pts.mean(axis=0)
    d = pts - centre
    sxx = float(d[:, 0] @ d[:, 0])
    syy = float(d[:, 1] @ d[:, 1])
    sxy = float(d[:, 0] @ d[:, 1])
    angle = 0.5 * math.atan2(2 * sxy, sxx - syy)
    half = 0.5 * (sxx + syy)
    small = half - math.sqrt(max(0.25 * (sxx - syy) ** 2 + sxy * sxy, 0.0))
    return centre, angle, max(small, 0.0)


def fit_line(points: np.ndarray, max_rms: float, keep: float):
    """Fit a line to ``points`` (n, 2), dropping the worst point until the rms residual is at
    most ``max_rms``. Returns (centre, unit direction, inlier points) or None when that leaves
    fewer than ``keep`` of the points."""
    pts = np.asarray(points, dtype=float)
    need = max(3, int(math.ceil(keep * len(pts))))
    while len(pts) >= need:
        centre, angle, small = _principal(pts)
        rms = math.sqrt(small / len(pts))
        if rms <= max_rms:
            return centre, np.array([math.cos(angle), math.sin(angle)]), pts
        normal = np.array([-math.sin(angle), math.cos(angle)])
        resid = (pts - centre) @ normal
        pts = np.delete(pts, int(np.argmax(np.abs(resid))), axis=0)
    return None


class ReferenceLocalizer:
    """The Python twin of :class:`gpvac.robot.localize.Localizer` (same keywords)."""

    def __init__(self, room=None, *, heading: bool = True, position: bool = True,
                 heading_gain: float = 0.5, position_gain: float = 0.5,
                 axis_tolerance: float = math.radians(6), max_range: float = 3.0,
                 gap: float = 0.20, min_points: int = 16, min_length: float = 0.8,
                 max_points: int = 60, refit_every: int = 10, rms_base: float = 0.004,
                 rms_per_m: float = 0.008, halves_agree: float = math.radians(4),
                 keep: float = 0.75, max_offset: float = 0.25, straight_w: float = 0.4,
                 contact: bool = False, contact_offset: float = 0.4, scan: bool = False,
                 scan_every: int = 10, scan_window: float = 3.0, scan_search: float = 0.4,
                 scan_turn: float = 0.0):
        self.room = room
        self.heading = heading
        self.position = position and room is not None
        self.heading_gain = heading_gain
        self.position_gain = position_gain
        self.axis_tolerance = axis_tolerance
        self.max_range = max_range
        self.gap = gap
        self.min_points = min_points
        self.min_length = min_length
        self.max_points = max_points
        self.refit_every = refit_every
        self.rms_base = rms_base
        self.rms_per_m = rms_per_m
        self.halves_agree = halves_agree
        self.keep = keep
        self.max_offset = max_offset
        self.straight_w = straight_w
        self.segments = map_segments(room) if self.position else []
        self.contact = contact and self.position
        self.contact_offset = contact_offset
        self._front_lit = False
        self.scan = scan and self.position
        self.scan_every = scan_every
        self.scan_window = scan_window
        self.scan_search = scan_search
        self.scan_turn = scan_turn
        self._echoes: list[tuple[float, float, float]] = []  # (time, x, y), raw odometry frame
        self._field = distance_field(room, SCAN_RES) if self.scan else None
        # correction: corrected = R(a) raw + t
        self.a = 0.0
        self.t = np.zeros(2)
        self._tracks: dict[int, list] = {}
        self._fresh: dict[int, int] = {}
        self.corrections: list[tuple[float, str, float]] = []
        self._cone = None  # with a sonar cone: (cone, ray offsets, rays as sensor poses, map raster)
        self._predicted = (None, None)  # (time, the map's range along every cone ray) at the estimate

    # ------------------------------------------------------------------ transform
    def _apply(self, x: float, y: float, th: float) -> tuple[float, float, float]:
        c, s = math.cos(self.a), math.sin(self.a)
        return (c * x - s * y + self.t[0], s * x + c * y + self.t[1], wrap(th + self.a))

    def _points(self, raw: np.ndarray) -> np.ndarray:
        c, s = math.cos(self.a), math.sin(self.a)
        return raw @ np.array([[c, s], [-s, c]]) + self.t

    def _rotate_about(self, delta: float, cx: float, cy: float) -> None:
        c, s = math.cos(delta), math.sin(delta)
        rot = np.array([[c, -s], [s, c]])
        centre = np.array([cx, cy])
        self.a = wrap(self.a + delta)
        self.t = rot @ (self.t - centre) + centre

    # ------------------------------------------------------------------ per cycle
    def correct(self, state):
        raw = state.pose
        self._observe(state, raw)
        if self.contact:
            self._touch(state, raw)
        if self.scan:
            self._scan(state, raw)
        return replace(state, pose=self._apply(*raw))

    def _scan(self, state, raw) -> None:
        """With ``scan``: collect echoes; now and then shift the estimate onto the map (module doc)."""
        th = raw[2]
        ct, st = math.cos(th), math.sin(th)
        limit = min(self.max_range, state.sonar_max_range * ECHO_FRACTION)
        for i, r in enumerate(state.sonar):
            if r < limit and r >= 0.05:
                pt = self._echo_point(state, raw, ct, st, r, i)
                if pt is not None:
                    self._echoes.append((state.time, *pt))
        cut = 0
        while cut < len(self._echoes) and self._echoes[cut][0] < state.time - self.scan_window:
            cut += 1
        del self._echoes[:cut]
        if state.cycle % self.scan_every or len(self._echoes) < SCAN_MIN_POINTS:
            return
        pts = self._points(np.array(self._echoes[-SCAN_MAX_POINTS:])[:, 1:])
        here = self._apply(*raw)
        found = best_shift(self._field, pts, self.scan_search, np.array(here[:2]), self.scan_turn)
        if found is None:
            return
        shift, angle = found
        if angle:
            # the rotation was searched about the estimate, then the shift
            self._rotate_about(self.heading_gain * angle, here[0], here[1])
        self.t += self.position_gain * shift
        self.corrections.append((state.time, "scan", float(math.hypot(*shift))))

    def _touch(self, state, raw) -> None:
        """With ``contact``: a front light module coming on while driving straight toward a
        map face says that face is the light's range ahead of the robot's front; the estimate
        moves along the heading axis by ``position_gain`` times the offset (within
        ``contact_offset``, the nearest face unambiguous)."""
        lit = bool(state.lights & 0b11)
        onset, self._front_lit = lit and not self._front_lit, lit
        if not onset or state.v < 0.03 or abs(state.w) > self.straight_w:
            return
        x, y, th = self._apply(*raw)
        axis_angle = round(th / (math.pi / 2)) * (math.pi / 2)
        if abs(wrap(th - axis_angle)) > self.axis_tolerance:
            return
        dx, dy = round(math.cos(axis_angle)), round(math.sin(axis_angle))
        axis, pos, lat, ahead = (1, x, y, dx) if dx else (0, y, x, dy)
        reach = state.radius + state.light_range
        offs = sorted((s_pos - ahead * reach - pos for s_axis, s_pos, lo, hi, side in self.segments
                       if s_axis == axis and side == -ahead and lo - 0.12 <= lat <= hi + 0.12
                       and abs(s_pos - ahead * reach - pos) <= self.contact_offset), key=abs)
        if not offs or len(offs) > 1 and abs(offs[1] - offs[0]) < 0.15:
            return
        shift = offs[0] * self.position_gain
        self.t[0 if axis == 1 else 1] += shift
        self.corrections.append((state.time, "x" if axis == 1 else "y", shift))

    def _echo_point(self, state, raw, ct: float, st: float, r: float, i: int) -> tuple[float, float] | None:
        """The raw-odometry-frame point that sonar ``i``'s echo of range ``r`` came from (``ct``,
        ``st``: the raw heading's cosine and sine), or None when its direction is unknown
        (with a cone: :func:`cone_echo_offset`)."""
        px, py, pth = state.sonar_poses[i]
        if state.sonar_cone:
            cone, offsets, predicted = self._cone_rays(state, raw)
            off = cone_echo_offset(r, raw[2] + self.a + pth, offsets,
                                   None if predicted is None else predicted[i])
            if off is None:
                return None
            pth = pth + off
        lx, ly = px + r * math.cos(pth), py + r * math.sin(pth)
        return (raw[0] + ct * lx - st * ly, raw[1] + st * lx + ct * ly)

    def _cone_rays(self, state, raw):
        """(cone, ray offsets over it, the map's range along each ray of each sonar from the
        estimate, (sonars, rays); None without a map), computed once per cycle."""
        from gpvac.sim.continuous import kernels as K

        cone = state.sonar_cone
        if self._cone is None or self._cone[0] != cone:
            offsets = np.linspace(-cone, cone, CONE_RAYS)
            poses = np.array([(px, py, pth + o) for px, py, pth in state.sonar_poses for o in offsets])
            occp = None if self.room is None else K.pad_raster(np.asarray(self.room.grid, dtype=bool)[::-1])
            self._cone = (cone, offsets, poses, occp)
            self._predicted = (None, None)
        cone, offsets, poses, occp = self._cone
        if occp is None:
            return cone, offsets, None
        if self._predicted[0] != state.time:
            x, y, th = self._apply(*raw)
            out = np.empty(len(poses))
            K.sense_padded(occp, float(self.room.cell_size), x, y, th, poses, float(state.sonar_max_range), out)
            self._predicted = (state.time, out.reshape(len(state.sonar_poses), CONE_RAYS))
        return cone, offsets, self._predicted[1]

    def _observe(self, state, raw) -> None:
        straight = abs(state.w) < self.straight_w and abs(state.v) > 0.03
        if not straight:
            self._tracks.clear()
            return
        th = raw[2]
        ct, st = math.cos(th), math.sin(th)
        limit = min(self.max_range, state.sonar_max_range * ECHO_FRACTION)
        for i, r in enumerate(state.sonar):
            if not (r < limit) or r < 0.05:
                continue
            pt = self._echo_point(state, raw, ct, st, r, i)
            if pt is None:
                continue
            track = self._tracks.setdefault(i, [])
            if track:
                last = track[-1]
                d = math.hypot(pt[0] - last[0], pt[1] - last[1])
                if d < 0.005:
                    continue
                if d > self.gap:
                    track.clear()
                    self._fresh[i] = 0
            track.append((pt[0], pt[1], r))
            if len(track) > self.max_points:
                del track[0]
            self._fresh[i] = self._fresh.get(i, 0) + 1
            if len(track) >= self.min_points and self._fresh[i] >= self.refit_every:
                self._fresh[i] = 0
                self._fit(state, i, track)

    def _fit(self, state, i: int, track: list) -> None:
        arr = np.array(track)
        pts = self._points(arr[:, :2])
        max_rms = self.rms_base + self.rms_per_m * float(arr[:, 2].mean())
        found = fit_line(pts, max_rms, self.keep)
        if found is None:
            return
        centre, direction, inliers = found
        along = inliers @ direction
        if along.max() - along.min() < self.min_length:
            return
        order = np.argsort(along)
        half = len(order) // 2
        if half >= 6:  # a straight surface, not a corner: both halves point the same way
            angles = [_principal(part)[1] for part in (inliers[order[:half]], inliers[order[half:]])]
            diff = abs(wrap(2 * (angles[0] - angles[1]))) / 2
            if diff > self.halves_agree:
                return
        phi = math.atan2(direction[1], direction[0])
        axis_angle = round(phi / (math.pi / 2)) * (math.pi / 2)
        dev = wrap(phi - axis_angle)
        if abs(dev) > self.axis_tolerance:
            return
        here = self._apply(*state.pose)
        if self.heading and abs(dev) > 1e-4:
            delta = -dev * self.heading_gain
            self._rotate_about(delta, here[0], here[1])
            self.corrections.append((state.time, "heading", delta))
            pts = self._points(np.array(track)[:, :2])
            centre = pts.mean(axis=0)
            along = pts @ np.array([math.cos(axis_angle), math.sin(axis_angle)])
        if self.position:
            self._match(state, here, axis_angle, centre, along.min(), along.max())

    def _match(self, state, here, axis_angle: float, centre, lo: float, hi: float) -> None:
        horizontal = abs(math.sin(axis_angle)) < 0.5  # the line runs along x
        axis = 0 if horizontal else 1
        pos = centre[1] if horizontal else centre[0]
        robot_pos = here[1] if horizontal else here[0]
        side = 1 if robot_pos > pos else -1
        if horizontal and math.cos(axis_angle) < 0 or not horizontal and math.sin(axis_angle) < 0:
            lo, hi = -hi, -lo
        best = []
        for s_axis, s_pos, s_lo, s_hi, s_side in self.segments:
            if s_axis != axis or s_side != side:
                continue
            overlap = min(hi, s_hi) - max(lo, s_lo)
            if overlap < 0.5 * (hi - lo):
                continue
            off = s_pos - pos
            if abs(off) <= self.max_offset:
                best.append(off)
        if not best:
            return
        best.sort(key=abs)
        if len(best) > 1 and abs(best[1] - best[0]) < 0.15:
            return
        shift = best[0] * self.position_gain
        if horizontal:
            self.t[1] += shift
        else:
            self.t[0] += shift
        self.corrections.append((state.time, "y" if horizontal else "x", shift))
