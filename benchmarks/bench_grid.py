"""Grid simulator speed, measured side by side in one run.

    python benchmarks/bench_grid.py            # full run (about a minute)
    python benchmarks/bench_grid.py --quick    # smaller samples

Speeds in 1, 1b and 2 are this thread's CPU time, the best of a few repeats on both sides
of a ratio, so other work on a shared machine bends the ratios as little as it can.

1. numba batch evaluator vs the DEAP-standard way (gp.compile closures + Python grid world),
   same programs, same rooms (9 cases): evaluations per second and the ratios (targets: at
   least 200x with cycle skip off, 500x with it on; encoding from DEAP trees included, as an
   evolver holds its programs), and the cost of one robot action on each side.
1b. The same on one small room (66 reachable cells, one start pose, budget 165), where
   encoding, not simulation, used to be the cost (target >= 100x, cycle skip off, encoding
   included), and the encoding of 400 programs on its own (target < 1 ms): from DEAP trees,
   one pass over all their nodes, as an evolver's ask does.
2. Robot actions per second on one core: 500 random programs (height <= 8) on a generated
   15 x 15 m furnished room (target >= 50 M/s).
3. A fresh process with the numba cache populated: seconds from the end of `import gpvac`
   to the first finished evaluation (target < 1 s).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from _deap_grid import deap_evaluate  # noqa: E402

from gpvac.primitives import VACUUM, parse_program  # noqa: E402
from gpvac.primitives.encode import encode_programs  # noqa: E402
from gpvac.primitives.random_programs import random_program  # noqa: E402
from gpvac.sim.evaluate import GridEvaluator, cases_for  # noqa: E402
from gpvac.sim.generate import generate_room  # noqa: E402
from gpvac.sim.ascii_room import parse_ascii_room  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402

#: 12 x 6 floor with a 2 x 3 table: 66 reachable cells, one start; budget 2.5 x 66 = 165.
SMALL_ROOM = """\
##############
#............#
#...##.......#
#...##.......#
#...##.......#
#............#
#^...........#
##############
"""

FRESH = """
import time, sys
t0 = time.perf_counter()
import gpvac
from gpvac.primitives import parse_program
from gpvac.sim.evaluate import GridEvaluator, cases_for
from gpvac.sim.rooms import load_room
t1 = time.perf_counter()
ev = GridEvaluator(cases_for([load_room("empty_rectangle")]))
res = ev.evaluate([parse_program("if_obstacle_ahead(turn_right, forward)", "vacuum")])
t2 = time.perf_counter()
print(f"{t1 - t0:.4f} {t2 - t1:.4f}")
"""


def clock() -> float:
    """This thread's CPU seconds: both sides of a ratio run on this one thread, so time the
    machine's other users take from it counts on neither side (the machine may be shared)."""
    return time.thread_time()


def best_of(fn, repeats):
    times = []
    for _ in range(repeats):
        t = clock()
        fn()
        times.append(clock() - t)
    return min(times)


def small_room(args, rng) -> None:
    from gpvac.evolve.gp.deap_types import deap_set

    room = parse_ascii_room(SMALL_ROOM, name="small_room")
    cases = cases_for([room])
    plain = GridEvaluator(cases, skip_cycles=False)
    assert room.reachable_cells(0) == 66 and int(plain.budgets[0]) == 165
    n_prog = 400
    ds = deap_set(VACUUM)
    # the same kind of programs as in 1., as the DEAP trees an evolver holds
    trees = [ds.to_tree(random_program(VACUUM, rng, max_height=8, min_height=2)) for _ in range(n_prog)]
    programs = [ds.to_program(t) for t in trees]
    plain.evaluate(programs[:2])
    numba_cleaned = plain.evaluate(programs).cleaned

    t_trees = best_of(lambda: ds.encode(trees), 7)  # one pass over the trees' nodes
    t_programs = best_of(lambda: encode_programs(programs), 7)
    encoded = ds.encode(trees)
    t_kernel = best_of(lambda: plain.evaluate(encoded), 7)
    n_deap = 100 if args.quick else 200
    deap_cleaned = np.array(deap_evaluate(programs[:n_deap], cases, plain.budgets))
    t_deap = best_of(lambda: deap_evaluate(programs[:n_deap], cases, plain.budgets), 3)
    assert np.array_equal(deap_cleaned, numba_cleaned[:n_deap]), "DEAP and numba disagree"
    t_full = best_of(lambda: plain.evaluate(ds.encode(trees)), 7)
    parsed = [parse_program(str(t), VACUUM) for t in trees]  # as `gpvac run` and library users hold them
    t_parsed = best_of(lambda: plain.evaluate(parsed), 7)
    r_deap = n_deap / t_deap
    nodes = sum(len(t) for t in trees)
    print(f"1b. one small room: {room.reachable_cells(0)} reachable cells, one start, budget "
          f"{int(plain.budgets[0])}, cycle skip off; {n_prog} random programs of height <= 8 as DEAP trees "
          f"({nodes} nodes)")
    print(f"   encoding {n_prog} programs: from the DEAP trees {1000 * t_trees:6.2f} ms (target < 1 ms), "
          f"from Programs {1000 * t_programs:6.2f} ms")
    print(f"   DEAP gp.compile + Python world : {r_deap:12,.0f} evals/s  ({n_deap} programs, results identical)")
    for label, dt in (("numba, encoding + kernel", t_full), ("numba, kernel alone", t_kernel),
                      ("GridEvaluator.evaluate(parsed)", t_parsed)):
        r = n_prog / dt
        print(f"   {label:31s}: {r:12,.0f} evals/s  ratio {r / r_deap:6.0f} x  ({1000 * dt:.2f} ms)")
    print("   (target >= 100 x)\n")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="smaller samples")
    args = ap.parse_args()
    rng = np.random.default_rng(12345)
    print(f"gpvac grid benchmark (one core, numba kernels warmed up first; load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)\n")

    # 1. numba vs DEAP-standard
    from gpvac.evolve.gp.deap_types import deap_set

    rooms = [load_room(n) for n in ("empty_rectangle", "living_room", "cluttered_office")]
    cases = cases_for(rooms)
    n_prog = 60 if args.quick else 200
    programs = [random_program(VACUUM, rng, max_height=8, min_height=2) for _ in range(n_prog)]
    ds = deap_set(VACUUM)
    trees = [ds.to_tree(p) for p in programs]  # as an evolver holds them, encoded in every repeat
    ev = GridEvaluator(cases)
    plain = GridEvaluator(cases, skip_cycles=False)
    ev.evaluate(programs[:2])  # compile / load cache
    numba_cleaned = ev.evaluate(programs).cleaned
    assert np.array_equal(numba_cleaned, plain.evaluate(programs).cleaned)
    t_numba = best_of(lambda: ev.evaluate(ds.encode(trees)), 5)
    t_plain = best_of(lambda: plain.evaluate(ds.encode(trees)), 5)
    n_deap = n_prog // 4
    deap_cleaned = np.array(deap_evaluate(programs[:n_deap], cases, ev.budgets))
    t_deap = best_of(lambda: deap_evaluate(programs[:n_deap], cases, ev.budgets), 3)
    assert np.array_equal(deap_cleaned, numba_cleaned[:n_deap]), "DEAP and numba disagree"
    evals = len(cases)
    r_numba = n_prog * evals / t_numba
    r_deap = n_deap * evals / t_deap
    per_program = int(ev.budgets.sum())  # every run spends its whole budget (cycle skip off)
    print(f"1. evaluations/s, {len(cases)} cases in {len(rooms)} rooms, random programs of height <= 8, "
          f"encoding from DEAP trees included")
    print(f"   DEAP gp.compile + Python world : {r_deap:12,.0f} evals/s  ({n_deap} programs, results identical)"
          f"  {1e9 * t_deap / (n_deap * per_program):6.0f} ns/action")
    r_plain = n_prog * evals / t_plain
    print(f"   numba, cycle skip off          : {r_plain:12,.0f} evals/s  ratio {r_plain / r_deap:6.0f} x"
          f"  {1e9 * t_plain / (n_prog * per_program):6.1f} ns/action")
    print(f"   numba batch evaluator (default): {r_numba:12,.0f} evals/s  ratio {r_numba / r_deap:6.0f} x"
          f"  ({n_prog} programs)")
    print("   (targets: >= 200 x cycle skip off, >= 500 x on)\n")

    small_room(args, rng)

    # 2. actions per second on a 15 x 15 m furnished room
    big = generate_room(7, kind="home", size=15.0)
    big_cases = cases_for([big])[:1]
    programs = [random_program(VACUUM, rng, max_height=8, min_height=2) for _ in range(500)]
    batch = encode_programs(programs)
    print(f"2. robot actions/s, 500 random programs (height <= 8), generated 15 x 15 m home "
          f"({big.rows}x{big.cols} cells, {big.reachable_cells()} reachable)")
    for skip, label in ((False, "every action interpreted (cycle skip off)"),
                        (True, "default evaluator (cycle skip on), effective")):
        big_ev = GridEvaluator(big_cases, skip_cycles=skip)
        big_ev.evaluate(batch)
        actions = int(big_ev.evaluate(batch).actions.sum())
        t_big = best_of(lambda: big_ev.evaluate(batch), 3 if args.quick else 5)
        print(f"   {label:45s}: {actions:,} actions in {t_big * 1000:7.1f} ms = "
              f"{actions / t_big / 1e6:7.1f} M actions/s")
    print("   (target >= 50 M/s for the interpreter itself)\n")

    # 3. fresh process, cache populated
    env = dict(os.environ)
    samples = []
    for _ in range(3):
        out = subprocess.run([sys.executable, "-c", FRESH], capture_output=True, text=True, env=env, check=True)
        samples.append(tuple(float(x) for x in out.stdout.split()))
    imp, first = min(samples, key=lambda s: s[1])
    print("3. fresh process with the numba cache populated (best of 3)")
    print(f"   import {imp:.2f} s, then first evaluation after {first:.3f} s (target < 1 s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
