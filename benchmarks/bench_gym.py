"""Speed of the Gymnasium environment gpvac/Vacuum-v0: 10 simulated minutes through env.step.

Each mode runs one episode of ``--minutes`` robot minutes (truncation ends it) in one process
on one core: ``continuous`` with one 100 ms cycle per step (a fixed, gently turning command),
``discrete`` with the vacuum macros (forward until an obstacle, then a turn), and ``vector``
three rooms at once through ``gymnasium.vector.SyncVectorEnv`` (robot time summed over its
envs). Target (issue 25): at least 100x faster than real time with the Python behaviors.

    .venv/bin/python benchmarks/bench_gym.py
    .venv/bin/python benchmarks/bench_gym.py --room kitchen_island --minutes 10 --json out.json

Prints robot minutes, wall seconds and their ratio per mode. A warm-up episode first, so
numba's cached kernels are loaded.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.gym import MACROS, VacuumEnv, vector_env  # noqa: E402

TARGET = 100.0


def continuous(room: str, minutes: float) -> dict:
    env = VacuumEnv(rooms=[room], minutes=minutes)
    env.reset(seed=0)
    steps, k = 0, 0
    t = time.perf_counter()
    while True:
        _, _, term, trunc, info = env.step(np.array([0.3, 0.5 * np.sin(k / 40)], dtype=np.float32))
        steps += 1
        k += 1
        if term or trunc:
            break
    return {"steps": steps, "wall_s": time.perf_counter() - t, "robot_s": info["time_s"], "coverage": info["coverage"]}


def discrete(room: str, minutes: float) -> dict:
    env = VacuumEnv(rooms=[room], minutes=minutes, action_mode="discrete")
    env.reset(seed=0)
    steps = 0
    plan = [MACROS.index("forward_until_obstacle"), MACROS.index("turn_left"), MACROS.index("forward"),
            MACROS.index("turn_left"), MACROS.index("forward_until_obstacle"), MACROS.index("turn_right"),
            MACROS.index("forward"), MACROS.index("turn_right")]
    t = time.perf_counter()
    while True:
        _, _, term, trunc, info = env.step(plan[steps % len(plan)])
        steps += 1
        if term or trunc:
            break
    return {"steps": steps, "wall_s": time.perf_counter() - t, "robot_s": info["time_s"], "coverage": info["coverage"]}


def vector(room: str, minutes: float) -> dict:
    rooms = [room, "bedroom", "l_shaped"]
    env = vector_env(rooms, minutes=minutes)
    env.reset(seed=0)
    n = len(rooms)
    steps = 0
    action = np.tile(np.array([0.3, 0.2], dtype=np.float32), (n, 1))
    t = time.perf_counter()
    done = np.zeros(n, dtype=bool)
    while not done.all():
        _, _, term, trunc, info = env.step(action)
        done |= term | trunc
        steps += 1
    env.close()
    return {"steps": steps * n, "wall_s": time.perf_counter() - t, "robot_s": steps * 0.1 * n,
            "coverage": float(np.mean(info["coverage"]))}


MODES = {"continuous": continuous, "discrete": discrete, "vector": vector}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--room", default="living_room")
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--json", metavar="FILE", help="also write the results as JSON")
    args = ap.parse_args(argv)
    continuous(args.room, 0.5)  # warm-up
    rows = []
    print(f"{'mode':<11} {'steps':>7} {'robot min':>9} {'wall s':>8} {'x real time':>11}")
    ok = True
    for name, fn in MODES.items():
        r = fn(args.room, args.minutes)
        ratio = r["robot_s"] / r["wall_s"]
        ok &= ratio >= TARGET
        rows.append({"mode": name, **{k: round(v, 4) for k, v in r.items()}, "ratio": round(ratio, 1)})
        print(f"{name:<11} {r['steps']:>7} {r['robot_s'] / 60:>9.1f} {r['wall_s']:>8.2f} {ratio:>11.1f}")
    print(f"target: {TARGET:.0f}x real time -> {'met' if ok else 'NOT met'}")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
