"""The situated kernel's parts below the program run: the behaviors' steering helpers, the
sensor readings of ``behaviors._sensing``, the robot's cell maps, and the resumable program
walk (the numba twins of their Python counterparts; see ``_kernel``'s docstring)."""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np
from numba import njit

from gpvac.primitives import vacuum as V
# The behaviors' own constants (defined once, in gpvac.robot.behaviors): this kernel is their
# numba twin. numba freezes them at compile time; gpvac keys numba's cache folder on every
# source a kernel can reach (gpvac/_numba_cache.py), so a change there compiles afresh.
from gpvac.robot.behaviors import (
    CREEP, CRUISE, DECEL, ECHO_FRACTION, GRAZE_RANGE, HEADING_GAIN, LIGHT_TURNED, RECALL_KEEP, RECALL_NEAR,
    STOP_CLEARANCE, TURN_DECEL, TURN_RATE, TURN_TOLERANCE, Avoid,
)
from gpvac.robot._localize_kernel import wrap as _wrap  # an angle in (-pi, pi], the corrector's
from gpvac.sim.continuous import kernels as K

# opcodes of vacuum-1, -2 and -3 (gpvac.primitives.vacuum)
FORWARD, TURN_LEFT, TURN_RIGHT = V.FORWARD, V.TURN_LEFT, V.TURN_RIGHT
RUN, TURN_RANDOM = V.FORWARD_UNTIL_OBSTACLE, V.TURN_RANDOM
GOTO, GOTO_TURN, GOTO_OFFSET = V.GOTO_UNCLEANED, V.GOTO_TURN, V.GOTO_OFFSET  # vacuum-3
GOTO_RETRYING, GOTO_RETRIES = V.GOTO_RETRYING, V.GOTO_RETRIES  # vacuum-6
GOTO_DOOR_SHIFT = V.GOTO_DOOR_SHIFT  # vacuum-5
LANE_GAIN, LANE_MAX = V.LANE_GAIN, V.LANE_MAX
MOTOR_BELOW = V.MOTOR_OPCODES_BELOW
IF_OBSTACLE_AHEAD, IF_OBSTACLE_LEFT, IF_OBSTACLE_RIGHT = V.IF_OBSTACLE_AHEAD, V.IF_OBSTACLE_LEFT, V.IF_OBSTACLE_RIGHT
IF_CLEANED_AHEAD, IF_PASSED_OBSTACLE_LEFT, IF_FACING_NORTH = (V.IF_CLEANED_AHEAD, V.IF_PASSED_OBSTACLE_LEFT,
                                                              V.IF_FACING_NORTH)
PROG2, PROG3 = V.PROG2, V.PROG3
IF_CLEANED_LEFT = V.IF_CLEANED_LEFT  # vacuum-4 (and IF_CLEANED_RIGHT, the opcode after it)
OPENING, FLIP, IF_FLAG = V.FORWARD_TO_OPENING, V.FLIP, V.IF_FLAG  # vacuum-7
OPENING_WALL, OPENING_WALL_FOR, OPENING_GAP, OPENING_FOR = (V.OPENING_WALL, V.OPENING_WALL_FOR, V.OPENING_GAP,
                                                            V.OPENING_FOR)
# the robot meanings' numbers (the primitive table's)
RUN_CELLS = V.RUN_CELLS
AXIS_SNAP = V.AXIS_SNAP
NORTH_TOLERANCE = V.NORTH_TOLERANCE
TURN_LO, TURN_HI = V.RANDOM_TURN


#: ProgramBehavior's keywords and its cell maps' geometry, as the kernel takes them (frozen):
#: the cell (m), cruise speed, settle cycles, ahead clearance and side gap (m), flow and
#: predict (bools), the cell maps' margin (cells) and shape (int64 (2,)), the sonar pose
#: table of ``behaviors.sonar_pose_table`` (the echo points' geometry), the speed guard (True:
#: the set's ``guard = "full"``, ``Avoid(lights, bumps, recall)``, and goto_uncleaned's lanes
#: through doors near their middle, ``GOTO_DOOR_SHIFT``) and the points its Recall
#: stores for lit light modules (``behaviors.light_point_table``).
ProgramParams = namedtuple("ProgramParams", "cell speed settle ahead side_gap flow predict margin map_shape "
                                            "sonar_table full_guard light_points")
#: Avoid's stall memory (``Avoid.bump_reach``, ``Avoid.bump_turn``): the way ahead stays
#: blocked until the robot has moved this far (m) or turned this much (rad) from the stall.
BUMP_REACH = Avoid.bump_reach
BUMP_TURN = Avoid.bump_turn
#: Recall's store in the kernel: at most this many points (2 s of cycles x 15 points is 315).
RECALL_SIZE = 512
#: The full guard's carried state: LightMemory's onset (on, x, y, cos, sin, heading), the
#: stall memory (on, x, y, heading).
GUARD_SIZE = 10
#: The control loop's clock: robot time per cycle as SimRobot gives it, the cycles the loop
#: runs, the world's sub-steps per cycle and the cycle (s); early stop: ``saturated`` ends a
#: case once all its reachable floor is vacuumed, ``window`` (cycles; 0 = none) once that many
#: cycles in a row have vacuumed no new floor. Either way the rest of the coverage curve is
#: filled in as if the final coverage held (added cycle by cycle: the floats of a full run
#: when nothing more would have been vacuumed).
Clock = namedtuple("Clock", "times n_cycles nsub dt saturated window")
#: Where a case starts: the world's state vector, its vacuumed raster (mutated: pass a copy),
#: the vacuumed count and the odometry vector.
StartState = namedtuple("StartState", "state cleaned count odo")
#: The generators SimRobot and program_strategy draw from: odometry, sonar, Escape, turn_random.
Generators = namedtuple("Generators", "odo sonar escape turn")
#: The pose corrector as the kernel runs it: on (bool), its settings, the room's map, its
#: carried state and the sonar beam (``gpvac.robot._localize_kernel``'s LocParams, LocMap,
#: LocState, LocCone; the state is mutated) and a scratch log (rows of
#: ``_localize_kernel.log_rows``).
Corrector = namedtuple("Corrector", "on params map state cone log")

# results vector
# (R_CYCLES: the control cycles simulated, fewer than the clock's after an early stop)
R_COVERAGE, R_AUC, R_COLLISIONS, R_DISTANCE, R_ACTIONS, R_CYCLES = range(6)
N_RESULTS = 6

INF = math.inf


@njit(cache=True)
def _snap(theta):
    q = math.pi / 2
    return _wrap(np.rint(theta / q) * q)


@njit(cache=True)
def _turn_rate_for(error, rate):
    mag = min(rate, math.sqrt(2 * TURN_DECEL * 0.8 * abs(error)), 4.0 * abs(error))
    return math.copysign(mag, error)


@njit(cache=True)
def _approach_speed(clearance, cruise, stop):
    if clearance <= stop:
        return 0.0
    return min(cruise, max(CREEP, 1.0 * (clearance - stop)))


@njit(cache=True)
def _stopping_speed(remaining, cruise):
    if remaining <= 0:
        return 0.0
    return min(cruise, max(0.04, math.sqrt(2 * DECEL * remaining)))


@njit(cache=True)
def _clearance_ahead(ex, ey, seen, lights, stall_any, v, radius, light_range):
    best = INF
    if lights & 0b00000011:
        best = light_range
    if stall_any and v >= -1e-3:
        best = 0.0
    for k in range(ex.shape[0]):  # the travel to the nearest echo in the disc's path
        y = ey[k]
        if seen[k] and ex[k] > 0 and abs(y) < radius:
            best = min(best, max(ex[k] - math.sqrt(radius * radius - y * y), 0.0))
    return best


@njit(cache=True)
def _clearance_side(ex, ey, seen, lights, side, radius, light_range):
    best = INF
    mask = 0b11000000 if side > 0 else 0b00001100
    if lights & mask:
        best = light_range
    for k in range(ex.shape[0]):  # the gap to the nearest echo beside the robot's edge
        y = ey[k] * side
        if seen[k] and y > 0 and abs(ex[k]) <= radius:
            best = min(best, max(y - radius, 0.0))
    return best


@njit(cache=True)
def _keep_off(ex, ey, seen, lights, radius, light_range):
    lit = lights if light_range <= GRAZE_RANGE else 0
    left = (lit & 0b10000000) != 0 or _clearance_side(ex, ey, seen, lights, 1, radius, light_range) < 0.03
    right = (lit & 0b00000100) != 0 or _clearance_side(ex, ey, seen, lights, -1, radius, light_range) < 0.03
    if left == right:
        return 0.0
    return -0.08 if left else 0.08


@njit(cache=True)
def _side_pressure(recent, sonar_th, max_range, lights, reach):
    left = 0.0
    right = 0.0
    lim80 = math.radians(80)
    for k in range(recent.shape[0]):
        th = sonar_th[k]
        r = recent[k]
        if abs(th) >= lim80 or not r < max_range * ECHO_FRACTION:
            continue
        near = max(0.0, 1.0 - r / reach)
        if th > 1e-6:
            left = max(left, near)
        elif th < -1e-6:
            right = max(right, near)
        else:
            left = max(left, near * 0.5)
            right = max(right, near * 0.5)
    if lights & 0b10000001:
        left = 1.0
    if lights & 0b00000110:
        right = 1.0
    return left, right


@njit(cache=True)
def _key(v, cell):
    return int(math.floor(v / cell))


@njit(cache=True)
def _map_get(grid, margin, kx, ky):
    i = kx + margin
    j = ky + margin
    if i < 0 or j < 0 or i >= grid.shape[0] or j >= grid.shape[1]:
        return False
    return grid[i, j]


@njit(cache=True)
def _map_set(grid, margin, kx, ky):
    i = kx + margin
    j = ky + margin
    if 0 <= i < grid.shape[0] and 0 <= j < grid.shape[1]:
        grid[i, j] = True


@njit(cache=True)
def _offset_key(x, y, th, cell, forward, left):
    h = _snap(th)
    c = math.cos(h)
    s = math.sin(h)
    return (_key(x + cell * (forward * c - left * s), cell), _key(y + cell * (forward * s + left * c), cell))


WALK_ALL, WALK_QUICK, WALK_NONE = 0, 1, 2


@njit(cache=True)
def _opening_watch(watch, px, py, echo, lights, radius, light_range):
    """``OpeningDrive``'s watch for one cycle (vacuum-7's ``forward_to_opening``): ``watch`` is
    (last x, last y, wall left, open left, wall right, open right), mutated; True once a side
    has been open for ``OPENING_FOR`` after ``OPENING_WALL_FOR`` of wall."""
    ex, ey, seen = echo
    step = math.hypot(px - watch[0], py - watch[1])
    watch[0] = px
    watch[1] = py
    opened = False
    for k in range(2):
        gap = _clearance_side(ex, ey, seen, lights, 1 if k == 0 else -1, radius, light_range)
        if gap < OPENING_WALL:
            watch[2 + 2 * k] += step
            watch[3 + 2 * k] = 0.0
        elif gap > OPENING_GAP and watch[2 + 2 * k] >= OPENING_WALL_FOR:
            watch[3 + 2 * k] += step
            opened = opened or watch[3 + 2 * k] >= OPENING_FOR
        else:
            watch[3 + 2 * k] = 0.0
    return opened


@njit(cache=True)
def _sense(op, echo, now, pose, ahead, look, maps):
    """ProgramBehavior.sense for sensor opcode ``op``: ``echo`` the echo points (ex, ey, seen),
    ``now`` (lights, stall, v, vacuum-7's bit of memory), ``pose`` the estimate (x, y, theta),
    ``look`` (radius, light range, cell, side gap, map margin), ``maps`` (cleaned map, evidence
    map)."""
    ex, ey, seen = echo
    lights, stall_any, vel, flag = now
    if op == IF_FLAG:  # vacuum-7
        return flag
    px, py, pth = pose
    radius, light_range, cell, side_gap, margin = look
    cleaned_map, evidence = maps
    if op == IF_OBSTACLE_AHEAD:
        return _clearance_ahead(ex, ey, seen, lights, stall_any, vel, radius, light_range) < ahead
    if op == IF_OBSTACLE_LEFT:
        return _clearance_side(ex, ey, seen, lights, 1, radius, light_range) < side_gap
    if op == IF_OBSTACLE_RIGHT:
        return _clearance_side(ex, ey, seen, lights, -1, radius, light_range) < side_gap
    if op == IF_CLEANED_AHEAD:
        kx, ky = _offset_key(px, py, pth, cell, 1.0, 0.0)
        return _map_get(cleaned_map, margin, kx, ky)
    if op == IF_PASSED_OBSTACLE_LEFT:
        if not _clearance_side(ex, ey, seen, lights, 1, radius, light_range) >= side_gap:
            return False
        kx, ky = _offset_key(px, py, pth, cell, -1.0, 1.0)
        return _map_get(evidence, margin, kx, ky)
    if op >= IF_CLEANED_LEFT:  # vacuum-4: the cleaned map one cell to the left / right
        kx, ky = _offset_key(px, py, pth, cell, 0.0, 1.0 if op == IF_CLEANED_LEFT else -1.0)
        return _map_get(cleaned_map, margin, kx, ky)
    return abs(_wrap(pth - math.pi / 2)) < NORTH_TOLERANCE  # IF_FACING_NORTH


@njit(cache=True)
def _walk(codes, ends, root, stack, sp, mode, echo, now, pose, ahead, look, maps):
    """Walk.next / try_next: pop to the next motor node; returns (opcode, stack size), or
    (-1, _) when ``mode`` forbids the sensor reached (WALK_QUICK: sonar sensors; WALK_NONE: all).
    The percepts as in :func:`_sense`."""
    while True:
        if sp == 0:
            stack[0] = root
            sp = 1
        sp -= 1
        i = stack[sp]
        op = codes[i]
        if op < MOTOR_BELOW:
            return op, sp
        if op == PROG2 or op == PROG3:
            c1 = i + 1
            c2 = ends[c1]
            if op == PROG3:
                stack[sp] = ends[c2]
                sp += 1
            stack[sp] = c2
            stack[sp + 1] = c1
            sp += 2
            continue
        if mode == WALK_NONE or (mode == WALK_QUICK and op != IF_CLEANED_AHEAD and op != IF_FACING_NORTH
                                 and op < IF_CLEANED_LEFT):  # vacuum-4's map sensors are quick too
            return -1, sp
        cond = _sense(op, echo, now, pose, ahead, look, maps)
        stack[sp] = i + 1 if cond else ends[i + 1]
        sp += 1


@njit(cache=True)
def _read_sonar(true_s, reading, window, win_pos, win_n, recent, sensors, sonar_rng):
    """ContinuousWorld.sonar (noise, close-range dropouts; the draws in its order) and the
    robot's sonar window (RobotInterface: each sonar's minimum over the last 3 cycles) into
    ``recent``; returns the window's next slot and fill."""
    n_s = true_s.shape[0]
    K.sonar_readings(true_s, sonar_rng, sensors.sonar_max, sensors.sonar_min_rel, sensors.sonar_noise, reading,
                     window[win_pos])
    win_pos = (win_pos + 1) % 3
    win_n = min(win_n + 1, 3)
    for k in range(n_s):
        m = window[0, k]
        for q in range(1, win_n):
            if window[q, k] < m:
                m = window[q, k]
        recent[k] = m
    return win_pos, win_n


@njit(cache=True)
def _echo_points(recent, sonar_table, lim, seen, ex, ey):
    """behaviors._sensing's echo points (robot frame) of the sonar window ``recent``."""
    for k in range(recent.shape[0]):
        r = recent[k]
        seen[k] = r < lim
        ex[k] = sonar_table[k, 0] + r * sonar_table[k, 2]
        ey[k] = sonar_table[k, 1] + r * sonar_table[k, 3]


# Escape's state vector: phase (0 idle, 1 backing off, 2 turning), stall-history fill, start
# point, start time, target heading
E_PHASE, E_HIST, E_SX, E_SY, E_T0, E_TARGET = range(6)
ESC_SIZE = 6


@njit(cache=True)
def _escape(esc, hist, stall_any, recent, sonar_th, sonar_max, lights, pose, now, esc_rng):
    """Escape (behaviors._basic) for one cycle: (active, v, w); ``esc`` and the stall history
    ``hist`` are its state, mutated."""
    px, py, pth = pose
    if esc[E_PHASE] == 0:
        hist_n = int(esc[E_HIST])
        if hist_n == 10:
            for q in range(9):
                hist[q] = hist[q + 1]
            hist[9] = stall_any
        else:
            hist[hist_n] = stall_any
            hist_n += 1
        total = 0
        for q in range(hist_n):
            total += hist[q]
        if total >= 3:
            hist_n = 0
            left, right = _side_pressure(recent, sonar_th, sonar_max, lights, 1.0)
            if left == right:
                sign = 1.0 if esc_rng.random() < 0.5 else -1.0
            else:
                sign = -1.0 if left > right else 1.0
            esc[E_PHASE] = 1
            esc[E_SX] = px
            esc[E_SY] = py
            esc[E_T0] = now
            esc[E_TARGET] = _wrap(pth + sign * 1.0)
        esc[E_HIST] = hist_n
    if esc[E_PHASE] == 0:
        return False, 0.0, 0.0
    v = 0.0
    w = 0.0
    if esc[E_PHASE] == 1:
        if (math.hypot(px - esc[E_SX], py - esc[E_SY]) >= 0.10 or (lights & 0b00110000) != 0
                or now - esc[E_T0] > 2.0):
            esc[E_PHASE] = 2
        else:
            v = -0.10
    if esc[E_PHASE] == 2:
        err = _wrap(esc[E_TARGET] - pth)
        if abs(err) < 0.05 or now - esc[E_T0] > 6.0:
            esc[E_PHASE] = 0
            v = 0.0
            w = 0.0
        else:
            v = 0.0
            w = _turn_rate_for(err, TURN_RATE)
    return True, v, w


# ------------------------------------------------------------------ the full speed guard
@njit(cache=True)
def _light_memory(mem, best, lights, px, py, pth, light_range):
    """``LightMemory.clearance``: ``best`` (``_clearance_ahead``) against a front light's onset;
    ``mem[0:6]`` is the onset (on, x, y, cos, sin, heading)."""
    if not lights & 0b00000011:
        mem[0] = 0.0
        return best
    if mem[0] == 0.0 or abs(_wrap(pth - mem[5])) > LIGHT_TURNED:
        mem[0] = 1.0
        mem[1] = px
        mem[2] = py
        mem[3] = math.cos(pth)
        mem[4] = math.sin(pth)
        mem[5] = pth
    driven = max(0.0, (px - mem[1]) * mem[3] + (py - mem[2]) * mem[4])
    return min(best, max(0.0, light_range - driven))


@njit(cache=True)
def _bump_memory(mem, stall_any, vel, px, py, pth):
    """``Avoid._bumped``: whether a stall while driving forward still blocks the way;
    ``mem[6:10]`` is the stall (on, x, y, heading)."""
    if stall_any and vel >= -1e-3:
        mem[6] = 1.0
        mem[7] = px
        mem[8] = py
        mem[9] = pth
    if mem[6] != 0.0:
        if math.hypot(px - mem[7], py - mem[8]) > BUMP_REACH or abs(_wrap(pth - mem[9])) > BUMP_TURN:
            mem[6] = 0.0
    return mem[6] != 0.0


@njit(cache=True)
def _recall(pts, tms, n, now, pose, echo, lights, light_points, radius):
    """``Recall.update`` then ``Recall.clearance`` (margin 0): store this cycle's near echoes
    and lit light modules' points in the pose-estimate frame, drop the old, far and inside
    ones, and return (the room free ahead against them, the points kept)."""
    px, py, pth = pose
    ex, ey, seen = echo
    c = math.cos(pth)
    s = math.sin(pth)
    for k in range(ex.shape[0]):
        if seen[k] and math.hypot(ex[k], ey[k]) < RECALL_NEAR and n < pts.shape[0]:
            pts[n, 0] = px + c * ex[k] - s * ey[k]
            pts[n, 1] = py + s * ex[k] + c * ey[k]
            tms[n] = now
            n += 1
    for k in range(light_points.shape[0]):
        if lights >> k & 1 and n < pts.shape[0]:
            pts[n, 0] = px + c * light_points[k, 0] - s * light_points[k, 1]
            pts[n, 1] = py + s * light_points[k, 0] + c * light_points[k, 1]
            tms[n] = now
            n += 1
    m = 0
    best = INF
    for q in range(n):
        dx = pts[q, 0] - px
        dy = pts[q, 1] - py
        d = math.hypot(dx, dy)
        if now - tms[q] <= RECALL_KEEP and d < RECALL_NEAR and d > radius - 0.01:
            pts[m, 0] = pts[q, 0]
            pts[m, 1] = pts[q, 1]
            tms[m] = tms[q]
            m += 1
            lx = c * dx + s * dy
            ly = -s * dx + c * dy
            if lx > 0 and abs(ly) < radius:
                best = min(best, max(lx - math.sqrt(radius * radius - ly * ly), 0.0))
    return best, m
