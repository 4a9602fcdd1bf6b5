"""The transfer table (issue 24): every strategy and program of record in both simulated worlds.

Runs ``experiments/compare.toml``'s rooms with the four hand strategies and the evolved
programs of ``experiments/programs/*.json`` twice -- on SimRobot (gpvac's continuous world)
and on MujocoRobot (the Pioneer in MuJoCo) -- through ``gpvac compare``'s own
``run_comparison``, and prints side by side per strategy: mean coverage at 10 and 20 minutes,
collisions, mean pose error, the rank order in each world and Kendall's tau between the two
orders (scipy), then the per-room coverage differences.

    GPVAC_IPA_MAPS=../shared/maps/ipa python experiments/mujoco_transfer.py --seeds 1 \\
        --json transfer.json --markdown transfer.md
    python experiments/mujoco_transfer.py --seeds 1 --strategies boustrophedon,concentric-squares

Each world's 20-minute run gives its 10-minute figure too (the coverage curve's mark), so one
run per (strategy, room, seed, world) fills both columns.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gpvac.science import load_compare_config  # noqa: E402
from gpvac.science.compare import run_comparison  # noqa: E402

HAND = ["north-south", "concentric-squares", "boustrophedon", "random-bounce"]
WORLDS = ("continuous", "mujoco")


def _mean(values):
    values = [v for v in values if v is not None]
    return statistics.fmean(values) if values else None


def per_strategy(runs: list[dict], strategies: list[str]) -> dict:
    out = {}
    for s in strategies:
        mine = [r for r in runs if r["strategy"] == s]
        out[s] = {"runs": len(mine), "cov10": _mean(r["marks"].get("10min", r["coverage"]) for r in mine),
                  "cov20": _mean(r["coverage"] for r in mine), "collisions": _mean(r["collisions"] for r in mine),
                  "pose_error": _mean(r["pose_error_mean_m"] for r in mine)}
    return out


def ranks(table: dict, key: str) -> dict:
    """Rank 1 = the highest mean coverage."""
    order = sorted(table, key=lambda s: -table[s][key])
    return {s: order.index(s) + 1 for s in table}


def report(runs: dict, settings: dict) -> str:
    """The transfer tables (Markdown) of both worlds' ``runs`` (compare records)."""
    from scipy.stats import kendalltau

    labels, rooms, seeds = settings["strategies"], settings["rooms"], settings["seeds"]
    tables = {w: per_strategy(runs[w], labels) for w in WORLDS}
    rank = {w: ranks(tables[w], "cov20") for w in WORLDS}
    tau = {}
    for k in ("cov10", "cov20"):
        res = kendalltau([tables["continuous"][s][k] for s in labels], [tables["mujoco"][s][k] for s in labels])
        tau[k] = (float(res.statistic), float(res.pvalue))
    wall = settings["wall_s"]
    lines = [f"Transfer table: {len(labels)} strategies x {len(rooms)} rooms x {len(seeds)} seed(s) "
             f"({', '.join(map(str, seeds))}), {settings['minutes']:g} min, start {settings['start']}; coverage = mean "
             f"over rooms x seeds. Wall time: continuous {wall['continuous']:.0f} s, mujoco {wall['mujoco']:.0f} s "
             f"({settings['workers']} workers).", "",
             "| strategy | cov 10 min SimRobot | cov 10 min MuJoCo | cov 20 min SimRobot | cov 20 min MuJoCo "
             "| diff 20 (pts) | collisions Sim / MuJoCo | pose error m Sim / MuJoCo | rank 20 Sim / MuJoCo |",
             "|---|---|---|---|---|---|---|---|---|"]
    for s in labels:
        c, m = tables["continuous"][s], tables["mujoco"][s]
        lines.append(f"| {s} | {c['cov10']:.1%} | {m['cov10']:.1%} | {c['cov20']:.1%} | {m['cov20']:.1%} | "
                     f"{(m['cov20'] - c['cov20']) * 100:+.1f} | {c['collisions']:.1f} / {m['collisions']:.1f} | "
                     f"{c['pose_error']:.3f} / {m['pose_error']:.3f} | {rank['continuous'][s]} / {rank['mujoco'][s]} |")
    lines += ["", f"Kendall tau between the two worlds' orders by mean coverage: at 10 min "
              f"{tau['cov10'][0]:.3f} (p {tau['cov10'][1]:.3g}), at 20 min {tau['cov20'][0]:.3f} "
              f"(p {tau['cov20'][1]:.3g}).", "",
              "Per room, 20-minute coverage MuJoCo minus SimRobot (points, mean over seeds):", "",
              "| room | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for room in rooms:
        cells = []
        for s in labels:
            vals = {w: _mean(r["coverage"] for r in runs[w] if r["strategy"] == s and r["room"] == room) for w in WORLDS}
            cells.append(f"{(vals['mujoco'] - vals['continuous']) * 100:+.1f}")
        lines.append(f"| {room} | " + " | ".join(cells) + " |")
    lines += [""] + [f"Note: {n}" for n in settings["notes"]]
    return "\n".join(lines)


def merge(paths) -> tuple[dict, dict]:
    """The runs and settings of several --json files of the same strategies and rooms."""
    runs = {w: [] for w in WORLDS}
    settings = None
    for path in paths:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
        s = dict(data["settings"])
        if isinstance(s["seeds"], int):  # the first version's files: a count from first_seed
            s["seeds"] = list(range(s.get("first_seed", 0), s.get("first_seed", 0) + s["seeds"]))
        s.setdefault("start", 0)
        s.setdefault("workers", 2)
        s.setdefault("notes", [])
        if settings is None:
            settings = dict(s, seeds=[], wall_s={w: 0.0 for w in WORLDS})
        elif (s["strategies"], s["rooms"], s["minutes"]) != (settings["strategies"], settings["rooms"], settings["minutes"]):
            raise SystemExit(f"{path}: other strategies, rooms or minutes than {paths[0]}")
        settings["seeds"] += [x for x in s["seeds"] if x not in settings["seeds"]]
        for w in WORLDS:
            settings["wall_s"][w] += s["wall_s"][w]
            runs[w] += data["runs"][w]
    settings["seeds"].sort()
    return runs, settings


def write(text: str, runs: dict, settings: dict, args) -> None:
    print(text)
    if args.markdown:
        Path(args.markdown).write_text(text + "\n", encoding="utf-8")
    if args.json:
        Path(args.json).write_text(json.dumps({"settings": settings, "runs": runs}), encoding="utf-8")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--config", default=str(ROOT / "experiments" / "compare.toml"))
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--rooms", help="comma-separated subset of the config's rooms")
    ap.add_argument("--strategies", help="comma-separated subset of the strategies and programs (file names)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", help="write every run and the summary here")
    ap.add_argument("--markdown", help="write the tables here")
    ap.add_argument("--merge", nargs="+", metavar="JSON",
                    help="run nothing: merge the runs of earlier --json files (e.g. other seeds) into one table")
    args = ap.parse_args(argv)
    if args.merge:
        runs, settings = merge(args.merge)
        write(report(runs, settings), runs, settings, args)
        return 0

    programs = sorted(str(p) for p in (ROOT / "experiments" / "programs").glob("*.json"))
    strategies = HAND + programs
    if args.strategies:
        wanted = [w.strip() for w in args.strategies.split(",")]
        strategies = [s for s in strategies if s in wanted or Path(s).name in wanted]
        if len(strategies) != len(wanted):
            raise SystemExit(f"--strategies: not all of {wanted} are among {[Path(s).name for s in HAND + programs]}")
    base = load_compare_config(args.config)
    changes = {"strategies": strategies, "minutes": args.minutes, "seeds": args.seeds,
               "first_seed": args.first_seed, "marks": [10.0], "workers": args.workers}
    if args.rooms:
        changes["rooms"] = [r.strip() for r in args.rooms.split(",")]
    config = base.replace(**changes)
    results, walls = {}, {}
    for world in WORLDS:
        t = time.perf_counter()
        results[world] = run_comparison(config.replace(world=world), progress=True)
        walls[world] = time.perf_counter() - t
        print(f"{world}: {len(results[world].runs)} runs in {walls[world]:.0f} s", file=sys.stderr, flush=True)
    labels = results["continuous"].strategies
    rooms = [r["room"] for r in results["continuous"].rooms]
    notes = sorted(set(results["continuous"].notes) | set(results["mujoco"].notes))
    settings = {"seeds": list(range(config.first_seed, config.first_seed + config.seeds)), "minutes": config.minutes,
                "start": config.start, "rooms": rooms, "strategies": labels, "wall_s": walls,
                "workers": config.workers, "notes": notes}
    runs = {w: results[w].runs for w in WORLDS}
    write(report(runs, settings), runs, settings, args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
