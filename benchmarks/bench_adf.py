"""An 8x8 lawnmower run with ADFs against one without, side by side in one process.

    python benchmarks/bench_adf.py              # M = 1000, 51 generations each (about 1.5 min)
    python benchmarks/bench_adf.py --quick      # M = 1000, 11 generations each

Both runs use the same seed and settings (experiments/lawnmower.toml and lawnmower_adf.toml),
in this process with one evaluation worker, and run every generation (the success stop is
turned off, so both do the same number of generations). Printed: seconds per run, seconds
per generation, and the ratio ADF / no ADF (target: at most 3). The two runs alternate in
rounds (no ADF, ADF, no ADF, ...) so that load on a shared machine falls on both alike.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gpvac.evolve import evolve, load_config  # noqa: E402


def one_run(config: str, generations: int, seed: int, out: Path) -> float:
    cfg = load_config(ROOT / "experiments" / config,
                      [f"run.generations={generations - 1}", "run.target_fitness=none",
                       f"run.seed={seed}", "parallel.workers=1"])
    t0 = time.process_time()
    evolve(cfg, out, quiet=True, force=True, progress_bar=False)
    return time.process_time() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="11 generations instead of 51")
    ap.add_argument("--rounds", type=int, default=1, help="runs of each (seeds 1..N), alternating")
    args = ap.parse_args()
    gens = 11 if args.quick else 51
    times = {"lawnmower.toml": [], "lawnmower_adf.toml": []}
    with tempfile.TemporaryDirectory() as tmp:
        one_run("lawnmower_adf.toml", 2, 99, Path(tmp) / "warm")  # numba caches and imports
        for seed in range(1, args.rounds + 1):
            for config in times:
                times[config].append(one_run(config, gens, seed, Path(tmp) / f"{config}-{seed}"))
    plain, adf = (sum(times[c]) for c in times)
    print(f"8x8 lawnmower, M = 1000, {gens} generations, {args.rounds} run(s) each, CPU seconds of this process")
    print(f"  without ADFs  {plain:8.2f} s   {plain / gens / args.rounds:6.3f} s/generation")
    print(f"  with ADFs     {adf:8.2f} s   {adf / gens / args.rounds:6.3f} s/generation")
    print(f"  ratio ADF / no ADF = {adf / plain:.2f}   (target <= 3)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
