"""Speed of the Pioneer in MuJoCo: real-time factor on one core in a furnished room.

One run of a strategy through the whole stack (behaviors, arbiter, control loop, pose
corrector) on MujocoRobot, and the same run on SimRobot beside it, in one process (one core).
The MuJoCo world steps 5 ms physics under 20 ms servo ticks and reads 43 rangefinders per
100 ms cycle. Target (issue 24): at least 50x real time.

    .venv/bin/python benchmarks/bench_mujoco.py                          # north-south, living_room, 10 min
    .venv/bin/python benchmarks/bench_mujoco.py --what boustrophedon --minutes 20 --json out.json

Prints robot minutes, wall seconds and the real-time factor of each world, and their ratio.
One warm-up half minute first (numba's cached kernels, MuJoCo's first model compile).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.robot.simulation import simulate  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402

TARGET = 50.0


def bench(what: str, room, minutes: float, seed: int, world: str) -> dict:
    t = time.perf_counter()
    result, robot, plan, stats = simulate(what, room, minutes=minutes, seed=seed, world=world)
    wall = time.perf_counter() - t
    return {"world": world, "what": what, "room": room.name, "robot_minutes": minutes, "wall_s": round(wall, 3),
            "realtime_factor": round(minutes * 60 / wall, 1), "cycles": stats.cycles,
            "us_per_cycle": round(wall / max(stats.cycles, 1) * 1e6, 1), "coverage": result["coverage"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--what", default="north-south", help="strategy name or program file")
    ap.add_argument("--room", default="living_room")
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = ap.parse_args(argv)
    room = load_room(args.room)
    for world in ("continuous", "mujoco"):
        simulate(args.what, room, minutes=0.5, seed=args.seed, world=world)
    rows = [bench(args.what, room, args.minutes, args.seed, w) for w in ("mujoco", "continuous")]
    for r in rows:
        print(f"{r['world']:10s} {r['what']} in {r['room']}: {r['robot_minutes']:g} robot min in {r['wall_s']:.2f} s "
              f"= {r['realtime_factor']:.0f}x real time ({r['us_per_cycle']:.0f} us per cycle), "
              f"coverage {r['coverage']:.1%}")
    mj, cw = rows
    ok = mj["realtime_factor"] >= TARGET
    print(f"MuJoCo {mj['realtime_factor']:.0f}x real time (target {TARGET:g}x: {'met' if ok else 'MISSED'}); "
          f"SimRobot is {cw['realtime_factor'] / mj['realtime_factor']:.1f}x faster")
    if args.json:
        Path(args.json).write_text(json.dumps({"target": TARGET, "runs": rows}, indent=2), encoding="utf-8")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
