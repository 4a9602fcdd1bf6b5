"""The situated kernel at this checkout against the same kernel at another commit.

A kernel change that keeps every float (the twin tests say so) is judged by its speed alone,
and on a shared machine two timings taken minutes apart differ more than most such changes
do. So this benchmark exports the other commit (``git archive``) into a temporary folder
and runs the two in fresh processes by turns, --rounds times. Each process times --repeat
evaluations of one program in one room after a warm-up (numba's cache is per source tree:
the first round of the other commit compiles it). It prints each round, then per side the
best and the median over rounds, their ratio, and whether both gave the same coverage and
collisions:

    .venv/bin/python benchmarks/bench_against.py 1b2e6b1
    .venv/bin/python benchmarks/bench_against.py 1b2e6b1 --localize --rounds 8
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tarfile
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: What each process runs: the case, a warm-up, --repeat timed evaluations; one JSON line.
SNIPPET = """
import json, sys, time
from gpvac.primitives.files import load_any_program
from gpvac.robot.situated import SituatedCase, SituatedEvaluator
from gpvac.sim.rooms import load_room
program_path, room, minutes, seed, localize, repeat = sys.argv[1:7]
program = load_any_program(program_path)
ev = SituatedEvaluator([SituatedCase(load_room(room), 0, int(seed))], minutes=float(minutes), noise=True,
                       localize=localize == "1")
ev.evaluate([program])
times = []
for _ in range(int(repeat)):
    t = time.process_time()
    r = ev.evaluate([program])
    times.append(time.process_time() - t)
print(json.dumps({"times": times, "coverage": float(r.coverage[0, 0]), "collisions": int(r.collisions[0, 0])}))
"""


def export(rev: str, into: Path) -> Path:
    """The tree of ``rev`` (a commit of this repository) unpacked under ``into``."""
    archive = into / "tree.tar"
    try:
        subprocess.run(["git", "-C", str(ROOT), "archive", "--format=tar", "-o", str(archive), rev],
                       check=True, capture_output=True, text=True)
    except subprocess.CalledProcessError as err:
        print(f"gpvac: error: git archive {rev!r}: {err.stderr.strip() or err}", file=sys.stderr)
        sys.exit(2)
    tree = into / "tree"
    with tarfile.open(archive) as tar:
        tar.extractall(tree, filter="data")
    return tree


def timed(tree: Path, args) -> dict:
    env = dict(os.environ, PYTHONPATH=str(tree))
    env.pop("NUMBA_CACHE_DIR", None)  # each tree gets its own cache folder (gpvac._numba_cache)
    program = Path(args.program).resolve()
    out = subprocess.run([sys.executable, "-c", SNIPPET, str(program), args.room, str(args.minutes), str(args.seed),
                          "1" if args.localize else "0", str(args.repeat)],
                         cwd=tree, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        last = (out.stderr.strip().splitlines() or ["(no message)"])[-1]
        print(f"gpvac: error: the kernel of {tree} failed: {last}", file=sys.stderr)
        sys.exit(2)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rev", help="the commit to compare with (anything git accepts: a hash, HEAD~3, a tag)")
    ap.add_argument("--program", default=str(ROOT / "experiments/programs/situated_vacuum3_best.json"))
    ap.add_argument("--room", default="living_room")
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--localize", action="store_true", help="the pose corrector on")
    ap.add_argument("--rounds", type=int, default=5, help="turns of each side")
    ap.add_argument("--repeat", type=int, default=10, help="timed evaluations per process")
    args = ap.parse_args(argv)
    if args.rounds < 1 or args.repeat < 1:
        ap.error("--rounds and --repeat must be at least 1")
    print(f"situated kernel, this checkout against {args.rev}: {Path(args.program).name} in {args.room}, "
          f"{args.minutes:g} min, seed {args.seed}, corrector {'on' if args.localize else 'off'}; "
          f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())} on {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        other = export(args.rev, Path(tmp))
        sides = {args.rev: other, "this checkout": ROOT}
        runs: dict[str, list[dict]] = {name: [] for name in sides}
        for k in range(args.rounds):
            for name, tree in sides.items():
                r = timed(tree, args)
                runs[name].append(r)
                print(f"   round {k + 1}  {name:>14}  best {min(r['times']) * 1e3:7.2f} ms cpu  "
                      f"median {statistics.median(r['times']) * 1e3:7.2f} ms")
    best = {n: min(min(r["times"]) for r in rs) for n, rs in runs.items()}
    med = {n: statistics.median(statistics.median(r["times"]) for r in rs) for n, rs in runs.items()}
    for n in runs:
        print(f"   {n:>14}: best {best[n] * 1e3:7.2f} ms, median of medians {med[n] * 1e3:7.2f} ms")
    results = {(r["coverage"], r["collisions"]) for rs in runs.values() for r in rs}
    same = len(results) == 1
    print(f"   {args.rev} / this checkout: {best[args.rev] / best['this checkout']:.2f}x best, "
          f"{med[args.rev] / med['this checkout']:.2f}x median; same result: {'yes' if same else 'NO'} "
          f"({', '.join(f'coverage {c!r}, {n} collisions' for c, n in sorted(results))})")
    print(f"load average at the end: {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
