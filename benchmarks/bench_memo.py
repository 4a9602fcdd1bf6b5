"""What the Evolver's fitness memo saves in a robot-world run, side by side in one process.

    .venv/bin/python benchmarks/bench_memo.py
    .venv/bin/python benchmarks/bench_memo.py --size 200 --generations 50   # the issue's 10,000

Runs the same vacuum-4 evolution twice through ask/tell on one core (situated kernel, noise
and drift on, --rooms, --minutes, AUC less 0.03 per collision per minute, as the study scores):
once with the memo (a program scored earlier in the run is not simulated again), once without.
Prints the programs each simulated, the wall time of each and the ratio, and checks that both
runs gave the same logbook (evaluation counts included) and the same best program.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gpvac.evolve.config.run_config import load_config  # noqa: E402
from gpvac.evolve.evaluation.problem import Problem  # noqa: E402
from gpvac.evolve.run.evolver import Evolver  # noqa: E402


def _run(cfg, scorer, memo: bool):
    ev, simulated, t0 = Evolver(cfg, memo=memo), 0, time.perf_counter()
    while not ev.done:
        programs = ev.ask()
        simulated += len(programs)
        ev.tell(scorer.fitness(programs.encoded, ev.eval_seed, "robot") if len(programs) else [])
    seconds = time.perf_counter() - t0
    rows = [{k: v for k, v in r.items() if k != "seconds"} for r in ev.logbook]
    return rows, ev.best, simulated, ev.memo_hits, seconds


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--size", type=int, default=80, help="population size (default 80)")
    ap.add_argument("--generations", type=int, default=15, help="generations (default 15)")
    ap.add_argument("--minutes", type=float, default=2.0, help="simulated minutes per case (default 2)")
    ap.add_argument("--rooms", default="empty_rectangle,cluttered_office,gen:home:3",
                    help="training rooms, comma-separated (default: three of study.toml's)")
    args = ap.parse_args(argv)
    rooms = ",".join(f'"{r}"' for r in args.rooms.split(","))
    cfg = load_config(ROOT / "experiments" / "situated-vacuum3.toml", [
        "fitness.primitive_set=vacuum-4", "fitness.robot_noise=true", f"fitness.robot_minutes={args.minutes}",
        "fitness.robot_bump_penalty=0.03", f"population.size={args.size}",
        f"run.generations={args.generations}", "parallel.workers=1", f"rooms.train=[{rooms}]",
        "rooms.held_out=[]"])
    scorer = Problem(cfg).evaluator()
    warm = Evolver(cfg).ask()  # load numba's cached kernels before timing
    scorer.fitness(warm.encoded.take(0, 2), 0, "robot")
    off = _run(cfg, scorer, memo=False)
    on = _run(cfg, scorer, memo=True)
    print(f"vacuum-4, {args.size} x {args.generations}, rooms {args.rooms}, {args.minutes:g} min, "
          f"load {os.getloadavg()[0]:.2f} (1-min average)")
    print(f"{'':14}{'simulated':>10}{'from memo':>10}{'wall s':>9}")
    print(f"{'memo on':14}{on[2]:>10}{on[3]:>10}{on[4]:>9.2f}")
    print(f"{'memo off':14}{off[2]:>10}{off[3]:>10}{off[4]:>9.2f}")
    same = on[0] == off[0] and on[1] == off[1]
    print(f"speed-up {off[4] / on[4]:.2f}x; {on[3] / (on[2] + on[3]):.0%} of the distinct new programs "
          f"came from the memo; same logbook and best: {'yes' if same else 'NO'}")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
