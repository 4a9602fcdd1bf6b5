"""What racing (``[fitness] robot_racing``) saves in a robot-world run, and what it changes,
side by side in one process.

    .venv/bin/python benchmarks/bench_racing.py                         # situated-vacuum3.toml, seeds 1-2
    .venv/bin/python benchmarks/bench_racing.py --seeds 1,2,3 --set fitness.robot_seeds=2

Runs ``gpvac evolve CONFIG`` (through :func:`gpvac.evolve.evolve`, the config's workers) for
each seed twice, without racing and with it, in turn, and prints per seed: the wall time of
each run, the robot case runs simulated (racing: of how many), the best fitness, the generation
that found it, and whether both runs ended on the same best program. The closing robot table is
left out (``rooms.held_out_robot_minutes = 0``); everything else is the run a user gets.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gpvac.evolve import evolve, load_config  # noqa: E402


def _run(config_path: Path, seed: int, racing: bool, extra: list[str], out: Path) -> dict:
    cfg = load_config(config_path, [f"run.seed={seed}", f"fitness.robot_racing={'true' if racing else 'false'}",
                                    "rooms.held_out_robot_minutes=0", *extra])
    t0 = time.perf_counter()
    outcome = evolve(cfg, out, force=True, quiet=True)
    seconds = time.perf_counter() - t0
    best = json.loads((out / "best.json").read_text())
    evals = sum(int(r["evals"]) for r in outcome_rows(out))
    return {"seconds": seconds, "best": best["program"], "fitness": best["fitness"],
            "generation": best["generation_found"], "racing": outcome.racing, "evals": evals}


def outcome_rows(run_dir: Path) -> list[dict]:
    lines = (run_dir / "logbook.csv").read_text().splitlines()
    head = lines[0].split(",")
    return [dict(zip(head, line.split(","))) for line in lines[1:]]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default=str(ROOT / "experiments" / "situated-vacuum3.toml"),
                    help="a robot-world run config (default experiments/situated-vacuum3.toml)")
    ap.add_argument("--seeds", default="1,2", help="run seeds, comma-separated (default 1,2)")
    ap.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                    help="a config override for both runs (repeatable)")
    args = ap.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    print(f"{Path(args.config).name} {' '.join(args.set)}; load {os.getloadavg()[0]:.2f} (1-min average)")
    print(f"{'seed':>4} {'racing':>7} {'wall s':>7} {'case runs':>20} {'best fitness':>13} {'gen':>4}")
    same = 0
    with tempfile.TemporaryDirectory() as tmp:
        for seed in seeds:
            runs = {}
            for racing in (False, True):
                r = runs[racing] = _run(Path(args.config), seed, racing, args.set, Path(tmp) / f"s{seed}{racing}")
                c = r["racing"]
                cases = f"{c['case_runs']:,} of {c['case_runs_full']:,}" if c else "all"
                print(f"{seed:>4} {'on' if racing else 'off':>7} {r['seconds']:>7.1f} {cases:>20} "
                      f"{r['fitness']:>13.6f} {r['generation']:>4}", flush=True)
            off, on = runs[False], runs[True]
            same += off["best"] == on["best"]
            saved = 1 - on["racing"]["case_runs"] / on["racing"]["case_runs_full"]
            print(f"     seed {seed}: racing {off['seconds'] / on['seconds']:.2f}x faster, {saved:.0%} of the "
                  f"case runs saved, same best program: {'yes' if off['best'] == on['best'] else 'no'} "
                  f"(best fitness {on['fitness'] - off['fitness']:+.6f})")
    print(f"same best program in {same} of {len(seeds)} seeds; load {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
