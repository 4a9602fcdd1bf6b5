"""Per-component times of one situated evaluation (``bench_situated.py --profile``).

Method: the program runs once on SimRobot (the kernel's twin) while every cycle's true state
and clipped command are recorded. Each world component is then replayed alone in a small njit
loop over exactly that run's inputs -- the sonar and light rays at every cycle's true pose,
the body step (with contact) over the recorded commands drawn from the run's own odometry
generator, the coverage raster over the same sub-step segments, the noise draws -- and timed.
The replays use borrowed arrays, as the kernel does (gpvac._borrow), so none pays for
reference counting that the kernel does not do. What the whole kernel takes beyond their sum
is the control loop itself: the behaviours, the arbiter, the program walk, the robot's cell
maps and the map plan. With ``localize`` the
run has the pose corrector on (in the kernel and on SimRobot, with the settings gpvac simulate
gives the program); the corrector is then replayed alone too, in numba over the recorded
states (its share of the kernel), and in both cases it is timed as SimRobot runs it (the
numba corrector behind ``Localizer``'s Python shell) and as its plain-Python twin runs
(``_localize_reference``, the corrector before it moved to numba).
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

from gpvac._borrow import borrow
from gpvac.robot import _localize_kernel as LK
from gpvac.robot._localize_reference import ReferenceLocalizer
from gpvac.robot.control import run_loop
from gpvac.robot.interface import CYCLE, SimRobot
from gpvac.robot.localize import Localizer
from gpvac.robot.strategies import program_localizer_settings
from gpvac.robot.situated import SituatedCase, SituatedEvaluator
from gpvac.robot.strategies.evolved import program_strategy
from gpvac.sim.continuous import kernels as K


@njit(cache=False)
def _rays(occp, res, poses, mounts, max_range, out):
    occp, poses, mounts, out = borrow(occp), borrow(poses), borrow(mounts), borrow(out)  # as the kernel
    for c in range(poses.shape[0]):
        if c > 0 and poses[c, 0] == poses[c - 1, 0] and poses[c, 1] == poses[c - 1, 1] and poses[c, 2] == poses[c - 1, 2]:
            continue  # the kernel casts again only where the robot moved
        K.sense_padded(occp, res, poses[c, 0], poses[c, 1], poses[c, 2], mounts, max_range, out)


@njit(cache=False)
def _body(world, cleaned, st, body, odo, cmds, noise, dt):
    """Each cycle in sub-steps of one, recording the segments the raster sweeps."""
    nsub = noise.shape[1]
    segs = np.empty((cmds.shape[0] * nsub, 4))
    h = dt / nsub
    one = np.empty((1, 2))
    owned = (segs, one)  # as the kernel: borrowed arrays, no reference counting (gpvac._borrow)
    world = K.borrowed_world(world)
    cleaned, st, body, odo = borrow(cleaned), borrow(st), borrow(body), borrow(odo)
    cmds, noise = borrow(cmds), borrow(noise)
    segs, one = borrow(segs), borrow(one)
    n = 0
    for c in range(cmds.shape[0]):
        for k in range(nsub):
            one[0, 0] = noise[c, k, 0]
            one[0, 1] = noise[c, k, 1]
            x0 = st[K.S_X]
            y0 = st[K.S_Y]
            K.advance_safe(world, cleaned, st, body, odo, cmds[c, 0], cmds[c, 1], h, one)
            segs[n, 0] = x0
            segs[n, 1] = y0
            segs[n, 2] = st[K.S_X]
            segs[n, 3] = st[K.S_Y]
            n += 1
    return owned[0]  # the array itself, not the borrowed view


@njit(cache=False)
def _marks(cleaned, floor, res, segs, radius):
    cleaned, floor, segs = borrow(cleaned), borrow(floor), borrow(segs)
    new = 0
    for n in range(segs.shape[0]):
        x0, y0, x1, y1 = segs[n, 0], segs[n, 1], segs[n, 2], segs[n, 3]
        if x1 != x0 or y1 != y0:
            new += K.mark_capsule(cleaned, floor, res, x0, y0, x1, y1, radius)
    return new


@njit(cache=False)
def _draws(odo_rng, sonar_rng, cycles, nsub, n_sonar):
    s = 0.0
    for _ in range(cycles):
        for _ in range(2 * nsub):
            s += odo_rng.standard_normal()
        for _ in range(n_sonar):
            s += sonar_rng.standard_normal()
        for _ in range(n_sonar):
            s += sonar_rng.random()
    return s


@njit(cache=False)
def _corrector(p, m, s, cone, times, poses, vw, sonar, lights, mounts, sonar_max, reach, log):
    """The corrector alone over a run's recorded inputs (as the kernel calls it)."""
    p, m, s, cone = LK.borrowed_records(p, m, s, cone)
    times, poses, vw, sonar, lights = borrow(times), borrow(poses), borrow(vw), borrow(sonar), borrow(lights)
    mounts, log = borrow(mounts), borrow(log)
    acc = 0.0
    for c in range(times.shape[0]):
        x, y, th, _ = LK.correct(p, m, s, cone, LK.LocRobot(mounts, sonar_max, reach),
                                 LK.LocCycle(times[c], c, poses[c, 0], poses[c, 1], poses[c, 2], vw[c, 0], vw[c, 1],
                                             sonar[c], lights[c]), log)
        acc += x + y + th
    return acc


def _best(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def profile(program, room, seed: int, minutes: float, repeat: int = 3, noise: bool = True,
            localize: bool = False) -> list[tuple[str, float]]:
    """[(component, seconds)] for one evaluation of ``program``; the first row is the whole kernel."""
    case = SituatedCase(room, 0, seed)
    ev = SituatedEvaluator([case], minutes=minutes, noise=noise, localize=localize)
    ev.evaluate([program])
    t_kernel = _best(lambda: ev.evaluate([program]), repeat)
    prep = ev.prepared[0]

    # the run on SimRobot, recorded
    robot = SimRobot(room, seed=seed, start=0, **prep.world_options)
    world = robot.world
    arb = program_strategy(program, seed=seed, room=room)
    states, cmds, robot_states = [], [], []

    def on_cycle(state, command):
        s = world.state_vector
        states.append((s[K.S_X], s[K.S_Y], s[K.S_TH]))
        cmds.append(world.command)
        robot_states.append(state)

    settings = program_localizer_settings(program, room)
    raw_states = []

    class Recording:  # the corrector the run has, recording the raw states it is given
        loc = Localizer(room, **settings)

        def correct(self, state):
            raw_states.append(state)
            return self.loc.correct(state)

    run_loop(robot, arb, duration=minutes * 60.0, on_cycle=on_cycle, localizer=Recording() if localize else None)
    poses = np.array(states)
    cmds = np.array(cmds)
    n = len(cmds)
    rec = prep.record
    sens = rec.sensors
    out_s = np.empty(sens.sonar_poses.shape[0])
    out_l = np.empty(sens.light_poses.shape[0])
    w = rec.world
    t_sonar = _best(lambda: _rays(w.occp, w.res, poses, sens.sonar_poses, sens.sonar_max, out_s), repeat)
    t_light = _best(lambda: _rays(w.occp, w.res, poses, sens.light_poses, sens.light_range, out_l), repeat)

    nsub = rec.nsub
    odo, odo_rng, sonar_rng, _, _ = prep.generators()
    noise_all = np.empty((n, nsub, 2))
    for c in range(n):
        noise_all[c] = odo_rng.standard_normal((nsub, 2))
    holder = {}

    def body():
        st = rec.state.copy()
        holder["segs"] = _body(w, prep.cleaned0.copy(), st, sens.body, odo, cmds, noise_all, CYCLE)

    t_body_all = _best(body, repeat)
    segs = holder["segs"]
    t_marks = _best(lambda: _marks(prep.cleaned0.copy(), w.floor, w.res, segs, sens.body[0]), repeat)
    _, odo_rng, sonar_rng, _, _ = prep.generators()
    t_draws = _best(lambda: _draws(odo_rng, sonar_rng, n, nsub, out_s.shape[0]), repeat)

    states = raw_states if localize else robot_states

    def timed(loc):
        t = time.perf_counter()
        for s in states:
            loc.correct(s)
        return time.perf_counter() - t

    t_shell = timed(Localizer(room, **settings))
    t_python = timed(ReferenceLocalizer(room, **settings))

    parts = [("sonar ray casts (7 per cycle)", t_sonar), ("light sensors (8 rays per cycle)", t_light),
             ("body and collision step", max(t_body_all - t_marks, 0.0)), ("coverage raster", t_marks),
             ("noise draws", t_draws)]
    if localize:
        p = LK.corrector_params(True, **settings)
        m = LK.loc_map(room, p.scan)
        mounts = np.ascontiguousarray(np.asarray(states[0].sonar_poses, dtype=float).reshape(-1, 3))
        times = np.array([s.time for s in states])
        poses = np.array([s.pose for s in states])
        vw = np.array([(s.v, s.w) for s in states])
        sonar = np.ascontiguousarray(np.array([s.sonar for s in states], dtype=float))
        lights = np.array([s.lights for s in states], dtype=np.int64)
        reach = states[0].radius + states[0].light_range
        log = np.zeros((LK.log_rows(len(mounts)), 3))

        def replay():
            _corrector(p, m, LK.loc_state(len(mounts), p), LK.loc_cone(0.0, mounts), times, poses, vw, sonar,
                       lights, mounts,
                       states[0].sonar_max_range, reach, log)

        parts.append(("pose corrector (numba, as in the kernel)", _best(replay, repeat)))
    rest = t_kernel - sum(t for _, t in parts)
    where = "in the kernel" if localize else "not in this kernel run"
    return ([("whole kernel", t_kernel)] + parts
            + [("behaviours, arbiter, walk, cell maps, map plan (the rest)", max(rest, 0.0)),
               (f"pose corrector on SimRobot: numba behind Localizer's shell ({where})", t_shell),
               (f"pose corrector, its plain-Python twin ({where})", t_python)])
