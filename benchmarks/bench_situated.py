"""Speed of the situated evaluator (gpvac.robot.situated) against SimRobot + the Python behaviors.

One command, everything measured side by side in one run (so machine load cancels out):

    .venv/bin/python benchmarks/bench_situated.py
    .venv/bin/python benchmarks/bench_situated.py --program checkpoints/quickstart/best.json --room bedroom

Prints (1) the kernel's wall time for --minutes (default 10) simulated minutes of one program
in one room with one world seed (targets: <= 60 ms, stretch 20 ms, i.e. >= 10,000x real time
per core), (2) the same run through SimRobot + ProgramBehavior + the control loop (the Python
twin, ``localize=False``) and the speed-up (target >= 20x), checking that both gave the same
coverage, and (3) batch throughput: --batch random programs x 3 rooms x 2 seeds in one
``evaluate`` call, as program-runs per second and simulated minutes per wall second.
Numba's cached kernels are loaded by a warm-up call first.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.primitives import VACUUM  # noqa: E402
from gpvac.primitives.files import load_any_program  # noqa: E402
from gpvac.primitives.random_programs import random_program  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402
from gpvac.robot.situated import SituatedCase, SituatedEvaluator, reference_run  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def best_of(fn, repeat: int) -> tuple[float, float]:
    """Best wall time and best CPU time (process time) of ``repeat`` calls."""
    wall = cpu = float("inf")
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        wall = min(wall, time.perf_counter() - t)
        cpu = min(cpu, time.process_time() - c)
    return wall, cpu


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--program", default=str(ROOT / "experiments/programs/north_south.txt"))
    ap.add_argument("--room", default="living_room")
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--batch", type=int, default=20, help="random programs in the throughput batch")
    ap.add_argument("--repeat", type=int, default=3, help="kernel timings (the best is kept)")
    args = ap.parse_args(argv)

    program = load_any_program(Path(args.program))
    room = load_room(args.room)
    case = SituatedCase(room, 0, args.seed)
    ev = SituatedEvaluator([case], minutes=args.minutes)
    SituatedEvaluator([case], minutes=0.1).evaluate([program])  # warm-up: load the cached kernels
    ev.evaluate([program])  # builds the case's world once

    holder = {}
    t_kernel, c_kernel = best_of(lambda: holder.__setitem__("k", ev.evaluate([program])), args.repeat)
    t, c = time.perf_counter(), time.process_time()
    ref = reference_run(program, case, args.minutes)
    t_ref, c_ref = time.perf_counter() - t, time.process_time() - c
    k = holder["k"]
    same = float(k.coverage[0, 0]) == ref["coverage"] and int(k.collisions[0, 0]) == ref["collisions"]

    rng = np.random.default_rng(0)
    progs = [random_program(VACUUM, rng, max_height=6, min_height=2) for _ in range(args.batch)]
    rooms = [load_room(r) for r in ("living_room", "bedroom", "cluttered_office")]
    cases = [SituatedCase(r, 0, s) for r in rooms for s in (0, 1)]
    bev = SituatedEvaluator(cases, minutes=args.minutes)
    bev.evaluate(progs[:1])
    t = time.perf_counter()
    bev.evaluate(progs)
    t_batch = time.perf_counter() - t
    runs = len(progs) * len(cases)

    sim_s = args.minutes * 60
    print(f"situated evaluator, {args.minutes:g} simulated minutes, {Path(args.program).name} in "
          f"{room.name}, seed {args.seed} (one core; the machine may be shared)")
    print(f"  kernel               {t_kernel * 1000:8.1f} ms wall {c_kernel * 1000:8.1f} ms cpu   "
          f"{sim_s / t_kernel:9.0f}x real time   target <= 60 ms (stretch 20 ms): "
          f"{'ok' if t_kernel <= 0.060 else 'MISSED'} (wall), {'ok' if c_kernel <= 0.060 else 'MISSED'} (cpu)")
    print(f"  SimRobot + behaviors {t_ref * 1000:8.1f} ms wall {c_ref * 1000:8.1f} ms cpu   {sim_s / t_ref:9.0f}x real time")
    print(f"  speed-up             {t_ref / t_kernel:8.1f}x wall {c_ref / c_kernel:6.1f}x cpu   target >= 20x: "
          f"{'ok' if t_ref / t_kernel >= 20 else 'MISSED'}   same result: {'yes' if same else 'NO'} "
          f"(coverage {ref['coverage']:.4f}, {ref['collisions']} collisions)")
    print(f"  batch                {len(progs)} programs x {len(cases)} cases = {runs} runs in "
          f"{t_batch:.2f} s: {runs / t_batch:.1f} runs/s, {runs * args.minutes / t_batch:.0f} "
          f"simulated minutes per second")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
