"""Speed of the network controller's numba drive loop against its Python twin.

One command; the kernel (``gpvac.robot.network.kernels.run_network`` through
``PreparedWorld``) and the same network under a priority arbiter through the control loop on
SimRobot run side by side in one process, so machine load cancels out of the ratio (the load
average is printed beside it); the two must give the same coverage, collisions and distance.

    .venv/bin/python benchmarks/bench_network.py
    .venv/bin/python benchmarks/bench_network.py --room living_room --minutes 5 --hidden 8 --repeat 20

Prints the kernel's best and median time for --minutes simulated minutes (one random network,
mostly driving forward, so walls, stalls and echoes come into play), the Python twin's time,
and their ratio. A warm-up run loads numba's cached kernels first.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.robot.control import run_loop  # noqa: E402
from gpvac.robot.interface import SimRobot  # noqa: E402
from gpvac.robot.network import NetworkShape, PreparedWorld, cycles_for, network_arbiter  # noqa: E402
from gpvac.robot.network import kernels as KN  # noqa: E402
from gpvac.sim.continuous import PIONEER1_BODY, ContinuousWorld  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402


def forward_leaning_weights(shape: NetworkShape, seed: int) -> np.ndarray:
    """Random weights whose speed output leans forward (its bias 1.5, its hidden weights damped)."""
    w = np.random.default_rng(seed).normal(0.0, 0.8, shape.n_weights)
    speed_row = shape.n_weights - 2 - 2 * shape.hidden
    w[speed_row:speed_row + shape.hidden] *= 0.25
    w[-2] = 1.5
    return w


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--room", default="living_room")
    ap.add_argument("--minutes", type=float, default=5.0)
    ap.add_argument("--seed", type=int, default=0, help="world seed (sonar noise, odometry drift)")
    ap.add_argument("--hidden", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=15, help="kernel timings")
    args = ap.parse_args(argv)
    room = load_room(args.room)
    shape = NetworkShape.for_body(PIONEER1_BODY, hidden=args.hidden, recurrent=True)
    weights = forward_leaning_weights(shape, args.seed)
    prepared = PreparedWorld(ContinuousWorld(room, seed=args.seed))
    n = cycles_for(args.minutes)
    out = prepared.run(weights, shape, n)  # warm-up
    times = []
    for _ in range(args.repeat):
        t = time.process_time()
        prepared.run(weights, shape, n, out)
        times.append(time.process_time() - t)
    t = time.process_time()
    robot = SimRobot(room, seed=args.seed)
    run_loop(robot, network_arbiter(shape, weights), duration=args.minutes * 60.0)
    t_py = time.process_time() - t
    w = robot.world
    same = (out[KN.R_COVERAGE], out[KN.R_COLLISIONS], out[KN.R_DISTANCE]) == (w.coverage, w.collisions, w.distance)
    best = min(times)
    print(f"network drive loop, {args.minutes:g} simulated minutes in {room.name}, {shape.hidden} hidden "
          f"(recurrent), world seed {args.seed}; load average "
          f"{' '.join(f'{v:.2f}' for v in os.getloadavg())} on {os.cpu_count()} cores")
    print(f"  kernel        {1e3 * best:8.2f} ms cpu best, {1e3 * statistics.median(times):8.2f} ms median "
          f"of {args.repeat}")
    print(f"  SimRobot      {1e3 * t_py:8.1f} ms cpu")
    print(f"  ratio         {t_py / best:8.1f}x   same result: {'yes' if same else 'NO'} (coverage "
          f"{out[KN.R_COVERAGE]:.6f}, {out[KN.R_COLLISIONS]:.0f} collisions, {out[KN.R_DISTANCE]:.3f} m)")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
