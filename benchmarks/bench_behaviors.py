"""Speed of the behavior layer on SimRobot: a 20-minute vacuuming run in a furnished room.

The whole robot stack runs in Python per 100 ms cycle -- sonar/light sensing in the
continuous world, the pose corrector, the behaviors, the ARIA priority arbiter, the control
loop -- with the world stepped in lockstep. Target: at least 200x faster than real time.

    .venv/bin/python benchmarks/bench_behaviors.py                     # north-south, living_room
    .venv/bin/python benchmarks/bench_behaviors.py --all               # every strategy + a program
    .venv/bin/python benchmarks/bench_behaviors.py --room kitchen_island --minutes 20 --json out.json

Prints, per strategy, robot minutes / wall seconds and the ratio (robot time / wall time).
One warm-up minute first so numba's cached kernels are loaded.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.cli._simulate import simulate  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402

TARGET = 200.0
ALL = ("north-south", "concentric-squares", "random-bounce", "experiments/programs/north_south.txt")


def bench(what: str, room, minutes: float, seed: int) -> dict:
    t = time.perf_counter()
    result, robot, plan, stats = simulate(what, room, minutes=minutes, seed=seed)
    wall = time.perf_counter() - t
    return {"what": what, "room": room.name, "robot_minutes": minutes, "wall_s": round(wall, 3),
            "ratio": round(minutes * 60 / wall, 1), "loop_ratio": round(stats.speedup, 1),
            "cycles": stats.cycles, "us_per_cycle": round(wall / max(stats.cycles, 1) * 1e6, 1),
            "coverage": result["coverage"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--what", default="north-south", help="strategy name or program file")
    ap.add_argument("--all", action="store_true", help="every strategy and the grid North/South program")
    ap.add_argument("--room", default="living_room")
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = ap.parse_args(argv)
    room = load_room(args.room)
    simulate("north-south", room, minutes=1.0, seed=args.seed)  # warm-up: load cached kernels
    rows = [bench(w, room, args.minutes, args.seed) for w in (ALL if args.all else (args.what,))]
    print(f"SimRobot, {args.minutes:g} robot minutes in {room.name} (target >= {TARGET:.0f}x real time)")
    for r in rows:
        ok = "ok" if r["ratio"] >= TARGET else "BELOW TARGET"
        print(f"  {r['what']:40s} {r['wall_s']:6.2f} s wall  {r['ratio']:7.1f}x  "
              f"({r['us_per_cycle']:.0f} us/cycle, coverage {r['coverage']:.1%})  {ok}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2) + "\n")
    return 0 if all(r["ratio"] >= TARGET for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
