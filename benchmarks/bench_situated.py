"""Speed of the situated evaluator (gpvac.robot.situated) against SimRobot + the Python behaviors.

One command, everything measured side by side in one run (so machine load cancels out of
the ratios; the load average is printed beside them):

    .venv/bin/python benchmarks/bench_situated.py
    .venv/bin/python benchmarks/bench_situated.py --profile
    .venv/bin/python benchmarks/bench_situated.py --profile --localize
    .venv/bin/python benchmarks/bench_situated.py --early-stop
    .venv/bin/python benchmarks/bench_situated.py --evolve experiments/situated-paper.toml

Prints (1) the kernel's time for --minutes (default 10) simulated minutes of one program
(default the vacuum-3 program of record) in one room with one world seed, the same run through
SimRobot + ProgramBehavior + the control loop (the Python twin) and the ratio, checking that
both gave the same coverage, collisions and distance (targets: <= 6 ms, stretch 3 ms;
>= 500x SimRobot; --localize runs both with the pose corrector on, as issue 22 counts it);
(2) with --profile, the per-component times of that evaluation; (3) batch
throughput: --batch random programs x 3 rooms x 2 seeds in one ``evaluate`` call; (5) with
--early-stop, each early stop against none on --batch random programs in 4 rooms; (4) with
--evolve CONFIG, that run for --generations generations on 1 and on 2 workers, and the
paper-scale wall time it implies. Numba's cached kernels are loaded by a warm-up call first.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from gpvac.primitives import get_primitive_set  # noqa: E402
from gpvac.primitives.files import load_any_program  # noqa: E402
from gpvac.primitives.random_programs import random_program  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402
from gpvac.robot.situated import SituatedCase, SituatedEvaluator, reference_run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
KERNEL_SETS = ("vacuum-1", "vacuum-2", "vacuum-3", "vacuum-4")


def best_of(fn, repeat: int) -> tuple[float, float]:
    """Best wall time and best CPU time (process time) of ``repeat`` calls."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - t)
        cpu = min(cpu, time.process_time() - c)
    return wall, cpu


def load(args):
    path = Path(args.program)
    try:
        program = load_any_program(path)
    except Exception as err:  # noqa: BLE001  (any unreadable program: one line, exit 2)
        sys.exit(f"gpvac: error: --program {path}: {err}")
    if program.pset.id not in KERNEL_SETS:
        sys.exit(f"gpvac: error: --program {path} is a {program.pset.id} program; the situated kernel "
                 f"(and --profile) runs {', '.join(KERNEL_SETS)} programs: pick one of those "
                 f"(e.g. experiments/programs/situated_vacuum3_best.json)")
    return program


def one_run(args, program, room) -> bool:
    case = SituatedCase(room, 0, args.seed)
    ev = SituatedEvaluator([case], minutes=args.minutes, localize=args.localize)
    # warm-up: load the cached kernels
    SituatedEvaluator([case], minutes=0.1, localize=args.localize).evaluate([program])
    ev.evaluate([program])  # builds the case's world once
    holder = {}
    t_kernel, c_kernel = best_of(lambda: holder.__setitem__("k", ev.evaluate([program])), args.repeat)
    t, c = time.perf_counter(), time.process_time()
    ref = reference_run(program, case, args.minutes, localize=args.localize)
    t_ref, c_ref = time.perf_counter() - t, time.process_time() - c
    k = holder["k"]
    same = (float(k.coverage[0, 0]) == ref["coverage"] and int(k.collisions[0, 0]) == ref["collisions"]
            and float(k.distance[0, 0]) == ref["distance"])
    sim_s = args.minutes * 60
    print(f"1. {args.minutes:g} simulated minutes of {Path(args.program).name} in {room.name}, world seed "
          f"{args.seed}, noise and drift on, {'the pose corrector on' if args.localize else 'no pose corrector'} "
          f"(one core)")
    print(f"   kernel               {t_kernel * 1000:8.1f} ms wall {c_kernel * 1000:8.1f} ms cpu   "
          f"{sim_s / c_kernel:9.0f}x real time (cpu)   target <= 6 ms (stretch 3 ms): "
          f"{'ok' if c_kernel <= 0.006 else 'MISSED'} (cpu)")
    print(f"   SimRobot + behaviors {t_ref * 1000:8.1f} ms wall {c_ref * 1000:8.1f} ms cpu   "
          f"{sim_s / c_ref:9.0f}x real time (cpu)")
    print(f"   ratio                {t_ref / t_kernel:8.1f}x wall {c_ref / c_kernel:6.1f}x cpu   target >= 500x: "
          f"{'ok' if c_ref / c_kernel >= 500 else 'MISSED'}   same result: {'yes' if same else 'NO'} "
          f"(coverage {ref['coverage']!r}, {ref['collisions']} collisions, {ref['distance']:.6f} m)")
    return same


def profile_table(args, program, room) -> None:
    from _situated_profile import profile

    rows = profile(program, room, args.seed, args.minutes, repeat=args.repeat, localize=args.localize)
    total = rows[0][1]
    print(f"\n2. per component, one evaluation as in 1. (best of {args.repeat}; the rest is the kernel "
          f"less the replayed parts)")
    print(f"   {'component':66s} {'ms':>8s} {'share':>6s}")
    for name, t in rows:
        in_kernel = "pose corrector on SimRobot" not in name and "twin" not in name
        share = f"{100 * t / total:5.1f}%" if in_kernel else "     -"
        print(f"   {name:66s} {t * 1000:8.2f} {share}")


def batch(args) -> None:
    rng = np.random.default_rng(0)
    pset = get_primitive_set("vacuum-3")
    progs = [random_program(pset, rng, max_height=6, min_height=2) for _ in range(args.batch)]
    rooms = [load_room(r) for r in ("living_room", "bedroom", "cluttered_office")]
    cases = [SituatedCase(r, 0, s) for r in rooms for s in (0, 1)]
    bev = SituatedEvaluator(cases, minutes=args.minutes, localize=args.localize)
    bev.evaluate(progs[:1])
    t, c = time.perf_counter(), time.process_time()
    bev.evaluate(progs)
    t_batch, c_batch = time.perf_counter() - t, time.process_time() - c
    runs = len(progs) * len(cases)
    print(f"\n3. batch{' (pose corrector on)' if args.localize else ''}: {len(progs)} random vacuum-3 programs x "
          f"{len(cases)} cases = {runs} runs in "
          f"{t_batch:.2f} s wall ({c_batch:.2f} s cpu): {runs / c_batch:.1f} runs/s, "
          f"{runs * args.minutes / c_batch:.0f} simulated minutes per cpu second")


def early_stop(args) -> None:
    """Early stop against none: cycles and cpu saved, and how much fitness moved."""
    rng = np.random.default_rng(1)
    pset = get_primitive_set("vacuum-3")
    progs = [random_program(pset, rng, max_height=6, min_height=2) for _ in range(args.batch)]
    rooms = [load_room(r) for r in ("empty_rectangle", "living_room", "l_shaped", "kitchen_island")]
    cases = [SituatedCase(r, 0, 0) for r in rooms]
    print(f"\n5. early stop: {len(progs)} random vacuum-3 programs x {len(cases)} rooms, {args.minutes:g} min, "
          f"auc fitness")
    base = None
    for mode in ("off", "saturated", "window"):
        ev = SituatedEvaluator(cases, minutes=args.minutes, early_stop=mode, stop_window=args.stop_window)
        ev.evaluate(progs[:1])
        c = time.process_time()
        r = ev.evaluate(progs)
        c = time.process_time() - c
        full = r.cycles.size * int(r.cycles.max() if base is None else base[0].cycles.max())
        if base is None:
            base = (r, c)
        fit, fit0 = r.fitness("auc"), base[0].fitness("auc")
        label = mode if mode != "window" else f"window {args.stop_window:g} s"
        print(f"   {label:14s} {c:6.2f} s cpu ({base[1] / c:4.2f}x)  cases stopped {int((r.cycles < base[0].cycles).sum()):3d}"
              f" of {r.cycles.size}  cycles saved {100 * (1 - r.cycles.sum() / full):5.1f} %  fitness: same "
              f"{'yes' if np.array_equal(fit, fit0) else 'no'}, largest change {np.abs(fit - fit0).max():.4f}, "
              f"best program the same {'yes' if int(np.argmax(fit)) == int(np.argmax(fit0)) else 'no'}")


def evolve(args) -> None:
    config = Path(args.evolve)
    times = {}
    for workers in (1, 2):
        with tempfile.TemporaryDirectory() as out:
            cmd = [sys.executable, "-m", "gpvac", "evolve", str(config), "--out", out, "--force", "--quiet",
                   "--workers", str(workers), "--set", f"run.generations={args.generations}"]
            t = time.perf_counter()
            subprocess.run(cmd, check=True, cwd=ROOT)
            times[workers] = time.perf_counter() - t
    import tomllib

    gens = tomllib.loads(config.read_text())["run"]["generations"]
    scale = (gens + 1) / (args.generations + 1)  # generation 0 is evaluated too
    print(f"\n4. {config.name}, {args.generations} generations (of {gens}) in a fresh process each:")
    for w, t in times.items():
        print(f"   {w} worker{'s' if w > 1 else ' '}  {t:7.1f} s wall   paper scale ({gens} generations) "
              f"about {t * scale / 60:5.1f} min")
    print(f"   2 workers / 1: {times[1] / times[2]:.2f}x (target >= 1.8x; 15 minutes at paper scale)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--program", default=str(ROOT / "experiments/programs/situated_vacuum3_best.json"))
    ap.add_argument("--room", default="living_room")
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--batch", type=int, default=20, help="random programs in the throughput batch")
    ap.add_argument("--repeat", type=int, default=3, help="kernel timings (the best is kept)")
    ap.add_argument("--profile", action="store_true", help="per-component times of one evaluation")
    ap.add_argument("--localize", action="store_true", help="the pose corrector on (in the kernel and on SimRobot)")
    ap.add_argument("--evolve", metavar="CONFIG", help="time this run config on 1 and 2 workers")
    ap.add_argument("--generations", type=int, default=1, help="--evolve: generations to run")
    ap.add_argument("--early-stop", action="store_true", help="early stop against none (section 5)")
    ap.add_argument("--stop-window", type=float, default=60.0, help="--early-stop: the window (s)")
    args = ap.parse_args(argv)

    program = load(args)
    room = load_room(args.room)
    print(f"situated benchmark; load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} on "
          f"{os.cpu_count()} cores\n")
    same = one_run(args, program, room)
    if args.profile:
        profile_table(args, program, room)
    batch(args)
    if args.early_stop:
        early_stop(args)
    if args.evolve:
        evolve(args)
    print(f"\nload average at the end: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
