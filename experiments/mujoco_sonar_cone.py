"""What MuJoCo revealed, isolated: the sonar beam. Each strategy in each world with each beam.

The transfer table (experiments/mujoco_transfer.py) puts boustrophedon ten points lower in
MuJoCo than on SimRobot. MuJoCo's sonar is a +-15 degree rangefinder fan (a Polaroid
transducer's cone), the continuous world's a single ray. This script swaps only the beam:
every (strategy, room, seed) runs in four settings -- the continuous world with its single ray
and with a +-15 degree cone (its own ``sonar_cone`` option, 5 rays), MuJoCo with its fan and
with a single ray -- and prints coverage, collisions and mean pose error:

    python experiments/mujoco_sonar_cone.py                                     # boustrophedon, north-south
    python experiments/mujoco_sonar_cone.py --what boustrophedon --rooms gen:home:1,living_room --seeds 2
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.robot.mujoco import PIONEER1_PHYSICS  # noqa: E402
from gpvac.robot.simulation import simulate  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402

CONE = PIONEER1_PHYSICS.sonar_cone  # MuJoCo's beam, +-15 degrees
SETTINGS = (("continuous", 0.0), ("continuous", CONE), ("mujoco", CONE), ("mujoco", 0.0))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--what", default="boustrophedon,north-south", help="comma-separated strategies / programs")
    ap.add_argument("--rooms", default="gen:home:1,living_room,l_shaped")
    ap.add_argument("--seeds", type=int, default=1)
    ap.add_argument("--minutes", type=float, default=20.0)
    args = ap.parse_args(argv)
    print("| strategy | room | world | sonar beam | coverage | collisions | pose error m |")
    print("|---|---|---|---|---|---|---|")
    for what in args.what.split(","):
        for spec in args.rooms.split(","):
            room = load_room(spec)
            for world, cone in SETTINGS:
                runs = [simulate(what, room, minutes=args.minutes, seed=s, world=world, sonar_cone=cone)[0]
                        for s in range(args.seeds)]
                beam = "single ray" if cone == 0 else f"+-{math.degrees(cone):g} deg fan"
                cov = statistics.fmean(r["coverage"] for r in runs)
                col = statistics.fmean(r["collisions"] for r in runs)
                err = statistics.fmean(r["pose_error_mean_m"] for r in runs)
                print(f"| {Path(what).name} | {spec} | {world} | {beam} | {cov:.1%} | {col:.1f} | {err:.3f} |",
                      flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
