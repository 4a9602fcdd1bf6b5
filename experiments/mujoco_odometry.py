"""The odometry asymmetry between the two worlds, isolated (issue 24's misses by about 3 points).

MuJoCo's encoders count the wheel joints almost exactly (their odometry drifts only by tyre
creep), while the continuous world draws an error model (``odometry_error``: a 1 % scale
error, 5 mm per sqrt(m), 0.002 rad/m). This script runs each (strategy, room, seed) with the
odometry model swapped and nothing else: the continuous world with its model and without
it, MuJoCo without one (its default) and with the continuous world's on top of its encoders,
and prints mean coverage, collisions and pose error per strategy and setting, then the
per-room coverage:

    GPVAC_IPA_MAPS=../shared/maps/ipa python experiments/mujoco_odometry.py
    python experiments/mujoco_odometry.py --what north-south --rooms living_room,l_shaped --seeds 2
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from gpvac.robot.simulation import simulate  # noqa: E402
from gpvac.science import load_compare_config  # noqa: E402
from gpvac.sim.continuous import ODOMETRY_ERROR as DRIFT  # noqa: E402  (the continuous world's)
from gpvac.sim.rooms import load_room  # noqa: E402

NONE = (0.0, 0.0, 0.0)
SETTINGS = (("continuous", DRIFT, "SimRobot, its drift"), ("continuous", NONE, "SimRobot, no drift"),
            ("mujoco", NONE, "MuJoCo, encoders only"), ("mujoco", DRIFT, "MuJoCo, encoders + drift"))
WHAT = "north-south,concentric-squares,experiments/programs/situated_vacuum1_best.json"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--what", default=WHAT, help="comma-separated strategies / programs")
    ap.add_argument("--rooms", help="comma-separated rooms (default: experiments/compare.toml's)")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--minutes", type=float, default=20.0)
    args = ap.parse_args(argv)
    rooms = ([r.strip() for r in args.rooms.split(",")] if args.rooms
             else list(load_compare_config(str(ROOT / "experiments" / "compare.toml")).rooms))
    table: dict = {}
    for what in args.what.split(","):
        for spec in rooms:
            room = load_room(spec)
            for world, odometry, label in SETTINGS:
                for seed in range(args.seeds):
                    r = simulate(str(ROOT / what) if (ROOT / what).is_file() else what, room, minutes=args.minutes,
                                 seed=seed, world=world, odometry_error=odometry)[0]
                    table.setdefault((what, label), []).append((spec, r))
            cells = [f"{statistics.fmean(r['coverage'] for s, r in table[what, lab] if s == spec):.1%}"
                     for _, _, lab in SETTINGS]
            print(f"{Path(what).name} {spec}: " + " / ".join(cells), file=sys.stderr, flush=True)
    print("| strategy | setting | coverage | collisions | pose error m |")
    print("|---|---|---|---|---|")
    for what in args.what.split(","):
        for _, _, label in SETTINGS:
            runs = [r for _, r in table[what, label]]
            print(f"| {Path(what).name} | {label} | {statistics.fmean(r['coverage'] for r in runs):.1%} | "
                  f"{statistics.fmean(r['collisions'] for r in runs):.1f} | "
                  f"{statistics.fmean(r['pose_error_mean_m'] for r in runs):.3f} |")
    print()
    print("| strategy | room | " + " | ".join(label for _, _, label in SETTINGS) + " |")
    print("|---|---|" + "---|" * len(SETTINGS))
    for what in args.what.split(","):
        for spec in rooms:
            cells = [f"{statistics.fmean(r['coverage'] for s, r in table[what, lab] if s == spec):.1%}"
                     for _, _, lab in SETTINGS]
            print(f"| {Path(what).name} | {spec} | " + " | ".join(cells) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
