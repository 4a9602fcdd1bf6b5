"""Quick screen of evolved programs on the simulated Pioneer, in the situated kernel.

The programs run in ``gpvac.robot.situated`` (the numba twin of ``gpvac simulate PROGRAM
--no-localize``: the same floats, without the sonar-line pose correction) from start 0 of each
room with world seeds 0, 1, 2, for 10 and for 20 simulated minutes, and the script prints the
mean coverage over rooms and each room's mean over seeds. It is a screen, a few seconds of CPU
per program: the figures of record come from ``gpvac compare`` (SimRobot, corrector on).

    python experiments/situated_screen.py experiments/programs/situated_best.json
    python experiments/situated_screen.py --rooms held-out experiments/programs/situated_vacuum1_best.json
    python experiments/situated_screen.py --pset vacuum-2 "if_obstacle_ahead(turn_random, forward_until_obstacle)"

``--rooms compare`` (default) is the ten rooms of experiments/compare.toml; ``--rooms held-out``
six rooms that no situated config trains on (docs/results.md section 5). A program is a file
(program text or best.json) or program text in ``--pset`` (default vacuum-1).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.primitives import get_primitive_set, parse_program  # noqa: E402
from gpvac.primitives.files import load_any_program  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402
from gpvac.robot.situated import SituatedCase, SituatedEvaluator  # noqa: E402

ROOMS = {
    "compare": ["empty_rectangle", "living_room", "l_shaped", "two_rooms_door", "gen:room:5", "gen:home:1",
                "ipa:office_b#room=1", "ipa:lab_ipa#room=2", "ipa:lab_ipa#room=6", "ipa:office_c#room=12"],
    "held-out": ["bedroom", "narrow_gap", "corridor_offices", "gen:room:11", "ipa:office_b#room=3",
                 "ipa:office_a#room=2"],
}


def _is_file(what: str) -> bool:
    try:
        return Path(what).is_file()
    except OSError:  # program text longer than a file name may be
        return False


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("programs", nargs="+", help="program files, best.json files or program text")
    ap.add_argument("--rooms", choices=sorted(ROOMS), default="compare")
    ap.add_argument("--pset", default="vacuum-1", help="primitive set of program text (default vacuum-1)")
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args(argv)
    rooms = [load_room(r) for r in ROOMS[args.rooms]]
    cases = [SituatedCase(r, 0, s) for r in rooms for s in range(args.seeds)]
    print("rooms: " + ", ".join(ROOMS[args.rooms]))
    for what in args.programs:
        prog = (load_any_program(what) if _is_file(what)
                else parse_program(what, get_primitive_set(args.pset)))
        for minutes in (10.0, 20.0):
            res = SituatedEvaluator(cases, minutes=minutes).evaluate([prog])
            cov = res.coverage[0].reshape(len(rooms), args.seeds).mean(axis=1)
            print(f"{what[-48:]:48s} {minutes:3.0f} min  mean {100 * cov.mean():5.1f} %  "
                  f"collisions {res.collisions[0].mean():5.1f}  per room "
                  + " ".join(f"{100 * c:4.1f}" for c in cov), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
