"""The situated kernel: one vacuum program on the simulated Pioneer, all in numba.

It runs, operation for operation, what ``reference_run`` runs in Python -- SimRobot stepped in
lockstep (``gpvac.robot.interface``), the control loop (``gpvac.robot.control``), the
priority arbiter over Escape (110), ``Avoid(turn=False)`` (100; with the set's ``guard = "full"``
also its lights, bumps and Recall) and ``ProgramBehavior`` (50)
(``gpvac.robot.strategies.evolved``), the behaviors DriveDistance, TurnTo, Settle
(``gpvac.robot.behaviors._basic``) and the sensor readings of ``behaviors._sensing`` -- so that
the two give the same floats. The world's own kernels (``gpvac.sim.continuous.kernels``) move
the body, cast the sonar and light rays and sweep the floor; the noise comes from the very
``numpy.random.Generator`` objects SimRobot would use (numba draws from them bit for bit as
numpy does), so nothing is re-implemented there.

The program walk is a resumable interpreter with an explicit stack of node indices (the next
node to run on top): it runs until it reaches a motor node, which starts a macro; it resumes
when the macro has finished. A sensor node is read when the walk reaches it, as the Python
generator does. The steering helpers, sensor readings, cell maps and the walk are in
``_steps``; this module is the control loop that runs them.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from gpvac._borrow import borrow, keep
from gpvac.primitives.goto_plan import goto_point, plan_uncleaned
from gpvac.robot import _localize_kernel as LK
from gpvac.sim.continuous import kernels as K
from gpvac.robot.situated._vacuum4 import LANE, lane_target  # vacuum-4
from gpvac.robot.situated._steps import (  # noqa: F401  (R_* and the records are the evaluator's too)
    AXIS_SNAP, CRUISE, ECHO_FRACTION, FORWARD, GOTO, GOTO_OFFSET, GOTO_TURN, HEADING_GAIN, LANE_GAIN, LANE_MAX,
    N_RESULTS, RUN, RUN_CELLS, R_ACTIONS, R_AUC, R_COLLISIONS, R_COVERAGE, R_CYCLES, R_DISTANCE, STOP_CLEARANCE,
    TURN_HI, TURN_LEFT, TURN_LO, TURN_RANDOM, TURN_RATE, TURN_TOLERANCE, WALK_ALL, WALK_NONE, WALK_QUICK, Clock,
    Corrector, Generators, ProgramParams, StartState, _approach_speed, _clearance_ahead, _keep_off, _key, _map_set,
    _side_pressure, _snap, _stopping_speed, _turn_rate_for, _walk, _wrap, ESC_SIZE, _echo_points, _escape,
    _read_sonar, GUARD_SIZE, RECALL_SIZE, _bump_memory, _light_memory, _recall, GOTO_DOOR_SHIFT, GOTO_RETRIES,
    GOTO_RETRYING, OPENING, _opening_watch, FLIP,
)


@njit(cache=True, nogil=True)
def run_program(codes, ends, root, world, sensors, start, clock, prog, rngs, plan_obst, loc, out):
    """One program (prefix ``codes[root:]`` with subtree ``ends``) on one case; see the module
    docstring. The records: ``world`` (``kernels.WorldArrays``) and ``sensors``
    (``kernels.SensorParams``) from the world, ``start`` (:data:`StartState`; its ``cleaned``
    raster, with the start already swept, is mutated), ``clock`` (:data:`Clock`), ``prog``
    (:data:`ProgramParams`), ``rngs`` (:data:`Generators`). ``plan_obst`` (goto_uncleaned's
    map of cells it may not enter, flat over the cell maps: the room map's obstacles, then the
    cells where its drives were blocked) is mutated. ``loc`` is the pose corrector
    (:data:`Corrector`: on or off, its settings, the room's map, its carried state, mutated,
    and a log scratch), run on each cycle's odometry pose and latest sonar readings as
    ``Localizer.correct`` runs on SimRobot's. ``out`` gets the ``R_*`` results."""
    # The arguments, and below every array the run allocates, are used through borrowed views
    # (gpvac._borrow): no reference counting in the loop. The caller holds the arguments.
    B = borrow
    world, sensors = K.borrowed_world(world), K.borrowed_sensors(sensors)
    start = StartState(B(start.state), B(start.cleaned), start.count, B(start.odo))
    codes, ends, plan_obst = B(codes), B(ends), B(plan_obst)
    loc_p, loc_m, loc_s, loc_cone = LK.borrowed_records(loc.params, loc.map, loc.state, loc.cone)
    loc_on, loc_log = loc.on, B(loc.log)
    body = sensors.body
    radius = body[0]
    max_v = body[2]
    max_w = body[3]
    sonar_poses = sensors.sonar_poses
    light_poses = sensors.light_poses
    sonar_max = sensors.sonar_max
    light_range = sensors.light_range
    occp = world.occp
    res = world.res
    floor_cells = world.floor_cells
    cleaned = start.cleaned
    odo = start.odo
    times = clock.times
    n_cycles = clock.n_cycles
    nsub = clock.nsub
    dt = clock.dt
    cell = prog.cell
    speed = prog.speed
    settle = prog.settle
    ahead = prog.ahead
    side_gap = prog.side_gap
    flow = prog.flow
    predict = prog.predict
    margin = prog.margin
    map_shape = prog.map_shape
    sonar_table = prog.sonar_table
    odo_rng = rngs.odo
    sonar_rng = rngs.sonar
    esc_rng = rngs.escape
    turn_rng = rngs.turn
    reach = radius + light_range

    st = start.state.copy()
    count = start.count
    auc_sum = 0.0
    n_curve = 0
    noise, true_s, reading, light_r = K.cycle_scratch(nsub, sensors)
    n_s = true_s.shape[0]
    n_l = light_r.shape[0]
    latest = np.empty(n_s)
    window = np.empty((3, n_s))
    win_n = 0
    win_pos = 0
    recent = np.empty(n_s)
    ex = np.empty(n_s)
    ey = np.empty(n_s)
    seen = np.zeros(n_s, dtype=np.bool_)
    sonar_th = sonar_poses[:, 2]
    cleaned_map = np.zeros((map_shape[0], map_shape[1]), dtype=np.bool_)
    evidence = np.zeros((map_shape[0], map_shape[1]), dtype=np.bool_)
    stack = np.empty(codes.shape[0] + 2, dtype=np.int64)
    trial = np.empty(codes.shape[0] + 2, dtype=np.int64)
    sp = 0
    cmd_v = 0.0
    cmd_w = 0.0
    actions = 0
    last_x = 0.0
    last_y = 0.0
    last_th = 0.0

    # Avoid's memories (the full guard)
    full_guard = prog.full_guard
    door = GOTO_DOOR_SHIFT if full_guard else 0.0  # goto_uncleaned's lanes through doors (vacuum-5)
    light_points = prog.light_points
    guard_mem = np.zeros(GUARD_SIZE)
    rec_pts = np.empty((RECALL_SIZE, 2))
    rec_t = np.empty(RECALL_SIZE)
    rec_n = 0
    # Escape
    hist = np.zeros(10, dtype=np.bool_)
    esc = np.zeros(ESC_SIZE)
    # program macro
    cur = -1  # -1 none, 0 drive, 1 turn, 2 settle, 3 flip (vacuum-7; ends at once)
    settle_left = 0
    d_dist = 0.0
    d_next = -1
    d_heading = 0.0
    d_sx = 0.0
    d_sy = 0.0
    d_blocked = False
    d_travelled = 0.0
    d_zero = 0
    d_run = False
    flag = False  # vacuum-7's bit of memory (flip, if_flag)
    d_open = False  # the run is vacuum-7's forward_to_opening ...
    watch = np.zeros(6)  # ... and its watch (OpeningDrive)
    stalls = 0
    trail = np.empty((12, 2))
    trail_n = 0
    t_target = 0.0
    # goto_uncleaned
    nx = map_shape[0]
    ny = map_shape[1]
    gmark = np.zeros(nx * ny, dtype=np.int64)
    gcame = np.zeros(nx * ny, dtype=np.int8)
    gqueue = np.zeros(nx * ny, dtype=np.int64)
    gstamp = 0
    gorder = np.empty(4, dtype=np.int64)
    unit = np.array([ny, 1, -ny, -1], dtype=np.int64)
    g_on = False  # the macro is a goto_uncleaned
    l_on = False  # the macro is a lane_forward (vacuum-4)
    g_turning = False  # ... and turns before it drives
    g_drive_now = False  # ... and starts its drive now
    new_drive = False
    gx = 0.0
    gy = 0.0
    lane = 0.0
    plan_obst0 = plan_obst.copy()
    blocked = np.zeros(plan_obst.shape[0], dtype=np.int64)  # drives blocked per cell since the last new pass
    # every array the run allocates, held in ``owned`` to its end (keep), used through a borrowed view
    owned = (st, noise, true_s, reading, light_r, latest, window, recent, ex, ey, seen, cleaned_map, evidence,
             stack, trial, guard_mem, rec_pts, rec_t, hist, esc, watch, trail, gmark, gcame, gqueue, gorder, unit,
             plan_obst0, blocked)
    st, noise, true_s, reading, light_r = B(st), B(noise), B(true_s), B(reading), B(light_r)
    latest, window, recent, ex, ey, seen = B(latest), B(window), B(recent), B(ex), B(ey), B(seen)
    cleaned_map, evidence, stack, trial = B(cleaned_map), B(evidence), B(stack), B(trial)
    guard_mem, rec_pts, rec_t, hist = B(guard_mem), B(rec_pts), B(rec_t), B(hist)
    esc, watch, trail = B(esc), B(watch), B(trail)
    gmark, gcame, gqueue, gorder, unit = B(gmark), B(gcame), B(gqueue), B(gorder), B(unit)
    plan_obst0, blocked = B(plan_obst0), B(blocked)
    cleaned_flat = cleaned_map.reshape(nx * ny)
    # the percepts' parts that stay put (see _steps._sense)
    echo = (ex, ey, seen)
    look = (radius, light_range, cell, side_gap, margin)
    maps = (cleaned_map, evidence)

    saturated = clock.saturated
    quiet = clock.window  # cycles without new floor that end the case (0: never)
    last_new = 0
    simulated = n_cycles
    for cyc in range(n_cycles + 1):
        if cyc > 0:
            new_floor = K.advance_drawn(world, cleaned, st, body, odo, cmd_v, cmd_w, dt, noise, odo_rng)
            count += new_floor
            auc_sum += count / floor_cells
            n_curve += 1
            if new_floor > 0:
                last_new = cyc
            if cyc < n_cycles and ((saturated and count >= floor_cells) or (quiet > 0 and cyc - last_new >= quiet)):
                held = count / floor_cells  # early stop: the rest of the curve as if this held
                for _ in range(n_cycles - cyc):
                    auc_sum += held
                    n_curve += 1
                simulated = cyc
                break
        if cyc == n_cycles:
            break
        now = times[cyc]
        # ---------------------------------------------------------------- the robot state
        px = st[K.S_OX]
        py = st[K.S_OY]
        pth = math.atan2(math.sin(st[K.S_OTH]), math.cos(st[K.S_OTH]))
        vel = st[K.S_V]
        stall_any = st[K.S_STALL_L] > 0.5 or st[K.S_STALL_R] > 0.5
        moved = cyc == 0 or st[K.S_X] != last_x or st[K.S_Y] != last_y or st[K.S_TH] != last_th
        if moved:  # the same true pose casts the same rays
            last_x = st[K.S_X]
            last_y = st[K.S_Y]
            last_th = st[K.S_TH]
            K.sense_padded(occp, res, last_x, last_y, last_th, sonar_poses, sonar_max, true_s)
            K.sense_lights(world, last_x, last_y, last_th, light_poses, light_range, light_r)
        win_pos, win_n = _read_sonar(true_s, reading, window, win_pos, win_n, recent, sensors, sonar_rng)
        lights = 0
        for k in range(n_l):
            if light_r[k] < light_range:
                lights |= 1 << k
        if loc_on:  # the pose corrector (Localizer.correct): the estimate replaces the odometry
            slot = (win_pos + 2) % 3  # this cycle's readings
            for k in range(n_s):
                latest[k] = window[slot, k]
            px, py, pth, _ = LK.correct(loc_p, loc_m, loc_s, loc_cone, LK.LocRobot(sonar_poses, sonar_max, reach),
                                        LK.LocCycle(now, cyc, px, py, pth, vel, st[K.S_W], latest, lights), loc_log)
        _echo_points(recent, sonar_table, sonar_max * ECHO_FRACTION, seen, ex, ey)
        # ---------------------------------------------------------------- Escape (110)
        esc_on, esc_v, esc_w = _escape(esc, hist, stall_any, recent, sonar_th, sonar_max, lights, (px, py, pth),
                                       now, esc_rng)

        # ---------------------------------------------------------------- Avoid (100), speed guard
        clear = _clearance_ahead(ex, ey, seen, lights, stall_any, vel, radius, light_range)
        guard_clear = clear
        if full_guard:  # Avoid(lights=True, bumps=True, recall=True)
            guard_clear = _light_memory(guard_mem, clear, lights, px, py, pth, light_range)
            rc, rec_n = _recall(rec_pts, rec_t, rec_n, now, (px, py, pth), echo, lights, light_points, radius)
            guard_clear = min(guard_clear, rc)
            if _bump_memory(guard_mem, stall_any, vel, px, py, pth):
                guard_clear = 0.0
        avoid_on = False
        avoid_limit = 0.0
        if guard_clear < 0.45:
            avoid_on = True
            avoid_limit = _approach_speed(guard_clear, CRUISE, STOP_CLEARANCE)

        # ---------------------------------------------------------------- the program (50)
        # maps from the pose estimate
        _map_set(cleaned_map, margin, _key(px, cell), _key(py, cell))
        c = math.cos(pth)
        s = math.sin(pth)
        for k in range(n_s):
            if not seen[k]:
                continue
            wx = px + c * ex[k] - s * ey[k]
            wy = py + s * ex[k] + c * ey[k]
            d = math.hypot(wx - px, wy - py)
            if d > 1.2 or d < 1e-6:
                continue
            f = 0.02 / d
            _map_set(evidence, margin, _key(wx + (wx - px) * f, cell), _key(wy + (wy - py) * f, cell))
        pending = -1
        if cur < 0:
            pending, sp = _walk(codes, ends, root, stack, sp, WALK_ALL, echo, (lights, stall_any, vel, flag),
                                (px, py, pth), ahead, look, maps)
        elif flow and cur == 0 and d_next < 0 and not d_run and not g_on:
            travelled = (px - d_sx) * math.cos(d_heading) + (py - d_sy) * math.sin(d_heading)
            if d_dist - travelled <= cell / 2:
                trial[:sp] = stack[:sp]
                if predict:
                    # read the next sensors now, for the drive's end point: the pose there and
                    # the clearance ahead less the distance still to go
                    rem = d_dist - travelled
                    tx = d_sx + d_dist * math.cos(d_heading)
                    ty = d_sy + d_dist * math.sin(d_heading)
                    op2, sp2 = _walk(codes, ends, root, trial, sp, WALK_ALL, echo, (lights, stall_any, vel, flag),
                                     (tx, ty, pth), ahead + rem, look, maps)
                else:
                    # a forward that follows with no sensor between moves the target on by a cell
                    op2, sp2 = _walk(codes, ends, root, trial, sp, WALK_NONE, echo, (lights, stall_any, vel, flag),
                                     (px, py, pth), ahead, look, maps)
                if op2 >= 0 and (predict or op2 == FORWARD):
                    stack[:sp2] = trial[:sp2]
                    sp = sp2
                    if op2 == FORWARD:
                        actions += 1
                        d_dist += cell
                    else:
                        d_next = op2
        prog_v = 0.0
        prog_w = 0.0
        while True:
            if pending >= 0:
                actions += 1
                h = _snap(pth)
                g_on = False
                g_turning = False
                if pending == GOTO or pending == GOTO_RETRYING:
                    retries = GOTO_RETRIES if pending == GOTO_RETRYING else 0  # vacuum-6
                    pending = GOTO
                    axis = int(np.rint(h / (math.pi / 2))) % 4
                    renewed = False
                    while True:  # again after freeing blocked cells (vacuum-6) or after a new pass
                        kx = _key(px, cell)
                        ky = _key(py, cell)
                        i0 = kx + margin
                        j0 = ky + margin
                        q = -1
                        n_leg = 0
                        if 0 < i0 < nx - 1 and 0 < j0 < ny - 1:
                            gorder[0] = unit[axis]
                            gorder[1] = unit[(axis + 1) % 4]
                            gorder[2] = unit[(axis + 3) % 4]
                            gorder[3] = unit[(axis + 2) % 4]
                            gstamp += 1
                            q, n_leg = plan_uncleaned(plan_obst, cleaned_flat, i0 * ny + j0, gorder, RUN_CELLS,
                                                      gmark, gstamp, gcame, gqueue)
                        if q >= 0 or renewed:
                            break
                        freed = False
                        if retries > 0:  # vacuum-6: GridMaps.retry_blocked
                            for e in range(plan_obst.shape[0]):
                                if 0 < blocked[e] < retries and plan_obst[e] != plan_obst0[e]:
                                    plan_obst[e] = plan_obst0[e]
                                    freed = True
                        if freed:
                            continue
                        cleaned_map[:, :] = False  # every reachable cell is in the map: a new pass
                        _map_set(cleaned_map, margin, kx, ky)
                        plan_obst[:] = plan_obst0
                        blocked[:] = 0
                        renewed = True
                    if q < 0:
                        pending = FORWARD
                    else:
                        g_on = True
                        new_axis = (axis + (0, 1, 3, 2)[q]) % 4
                        gx, gy = goto_point(plan_obst, i0 * ny + j0, unit[new_axis], n_leg, ny, margin, cell,
                                            GOTO_OFFSET, door)
                        lane = _wrap(new_axis * math.pi / 2)
                        if abs(_wrap(lane - pth)) > GOTO_TURN:
                            g_turning = True
                            cur = 1
                            t_target = _wrap(lane)
                        else:
                            g_drive_now = True
                d_open = pending == OPENING  # vacuum-7: a run that also ends beside an opening
                d_run = pending == RUN or pending == LANE or d_open  # vacuum-4: lane_forward is a run ...
                l_on = pending == LANE  # ... that steers onto its lane
                if g_on:
                    pass
                elif pending == FLIP:  # vacuum-7: the bit flips, the robot stands (Settle(0))
                    flag = not flag
                    cur = 3
                elif pending == FORWARD or d_run:
                    cur = 0
                    if l_on:  # vacuum-4: to the lane's last uncleaned cell, on its centre line
                        gx, gy = lane_target(px, py, h, cell, cleaned_map, margin)
                        d_dist = (gx - px) * math.cos(h) + (gy - py) * math.sin(h)
                        d_heading = h
                    elif d_run:
                        d_dist = RUN_CELLS * cell
                        d_heading = h if abs(_wrap(pth - h)) <= AXIS_SNAP else pth
                    else:
                        d_dist = cell
                        d_heading = h
                    new_drive = True
                elif pending == TURN_RANDOM:
                    cur = 1
                    sign = 1.0 if turn_rng.random() < 0.5 else -1.0
                    t_target = _wrap(_wrap(pth + sign * (TURN_LO + (TURN_HI - TURN_LO) * turn_rng.random())))
                else:
                    cur = 1
                    t_target = _wrap(_wrap(h + (math.pi / 2 if pending == TURN_LEFT else -math.pi / 2)))
                pending = -1
                d_next = -1
            if g_drive_now:  # goto_uncleaned's drive along its lane, from here
                g_drive_now = False
                cur = 0
                d_dist = (gx - px) * math.cos(lane) + (gy - py) * math.sin(lane)
                d_heading = lane
                new_drive = True
            if new_drive:  # a drive starts here (DriveDistance.initialize)
                new_drive = False
                d_sx = px
                d_sy = py
                d_travelled = 0.0
                d_blocked = False
                stalls = 0
                trail_n = 0
                d_zero = 0
                watch[:] = 0.0
                watch[0] = px
                watch[1] = py
            done = False
            if cur == 0:
                cd = math.cos(d_heading)
                sd = math.sin(d_heading)
                d_travelled = (px - d_sx) * cd + (py - d_sy) * sd
                remaining = d_dist - d_travelled
                # vacuum-7's forward_to_opening ends beside an opening (OpeningDrive's watch first)
                if (d_open and _opening_watch(watch, px, py, echo, lights, radius, light_range)) or remaining <= 0.01:
                    done = True
                    prog_v = 0.0
                    prog_w = 0.0
                else:
                    v = min(speed, _stopping_speed(remaining, speed), _approach_speed(clear, speed, STOP_CLEARANCE))
                    d_zero = d_zero + 1 if v == 0.0 else 0
                    # StuckWatch(12, 0.03)
                    stalls = stalls + 1 if stall_any else 0
                    stuck = False
                    if stalls >= 2:
                        stuck = True
                    else:
                        if trail_n == 12:
                            for q in range(11):
                                trail[q, 0] = trail[q + 1, 0]
                                trail[q, 1] = trail[q + 1, 1]
                            trail[11, 0] = px
                            trail[11, 1] = py
                        else:
                            trail[trail_n, 0] = px
                            trail[trail_n, 1] = py
                            trail_n += 1
                        if trail_n == 12:
                            stuck = math.hypot(trail[11, 0] - trail[0, 0], trail[11, 1] - trail[0, 1]) < 0.03
                    if stuck or d_zero >= 3:
                        d_blocked = True
                        done = True
                        v = 0.0
                    steer = 0.0
                    if g_on or l_on:  # goto_uncleaned's drive (and vacuum-4's lane_forward) steers onto its lane
                        off = (py - gy) * math.cos(d_heading) - (px - gx) * math.sin(d_heading)
                        steer = max(-LANE_MAX, min(LANE_MAX, -LANE_GAIN * off))
                    err = _wrap(d_heading + _keep_off(ex, ey, seen, lights, radius, light_range) + steer - pth)
                    prog_v = v
                    prog_w = max(-TURN_RATE, min(TURN_RATE, HEADING_GAIN * err))
            elif cur == 3:  # flip's macro ends at once
                done = True
                prog_v = 0.0
                prog_w = 0.0
            elif cur == 1:
                err = _wrap(t_target - pth)
                if abs(err) < TURN_TOLERANCE and abs(st[K.S_W]) < 0.15:
                    done = True
                prog_v = 0.0
                prog_w = 0.0 if done else _turn_rate_for(err, TURN_RATE)
            else:  # settle
                settle_left -= 1
                prog_v = 0.0
                prog_w = 0.0
                done = settle_left <= 0
            if not done:
                break
            if cur == 1 and g_turning:  # goto_uncleaned has turned: now it drives
                g_turning = False
                g_drive_now = True
                continue
            if cur == 0 and (d_run or g_on):  # one action per whole cell driven, at least one
                actions += max(0, min(RUN_CELLS, math.floor(d_travelled / cell)) - 1)
            if cur == 0 and g_on and (d_blocked or d_travelled < d_dist - cell / 2):
                bi = _key(px + cell * math.cos(d_heading), cell) + margin  # do not plan into that cell again
                bj = _key(py + cell * math.sin(d_heading), cell) + margin
                if 0 <= bi < nx and 0 <= bj < ny:
                    plan_obst[bi * ny + bj] = 1
                    blocked[bi * ny + bj] += 1
            if cur == 2:
                cur = -1
                break
            if d_next >= 0:  # decided during the drive
                pending = d_next
                continue
            if flow and cur != 3:  # a flip never flows on: a settle follows it
                trial[:sp] = stack[:sp]
                op2, sp2 = _walk(codes, ends, root, trial, sp, WALK_QUICK, echo, (lights, stall_any, vel, flag),
                                 (px, py, pth), ahead, look, maps)
                if op2 >= 0:
                    stack[:sp2] = trial[:sp2]
                    sp = sp2
                    pending = op2
                    continue
            cur = 2
            settle_left = settle
        # ---------------------------------------------------------------- resolve and send
        v = esc_v if esc_on else prog_v
        w = esc_w if esc_on else prog_w
        if avoid_on:
            v = min(v, max(avoid_limit, 0.0))
        cmd_v = min(max(v, -max_v), max_v)
        cmd_w = min(max(w, -max_w), max_w)

    out[R_COVERAGE] = count / floor_cells
    out[R_AUC] = auc_sum / n_curve if n_curve > 0 else count / floor_cells
    out[R_COLLISIONS] = st[K.S_COLL]
    out[R_DISTANCE] = st[K.S_DIST]
    out[R_ACTIONS] = actions
    out[R_CYCLES] = simulated
    keep(owned)
