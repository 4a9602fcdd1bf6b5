"""Screen vacuum programs on the simulated Pioneer in the situated kernel, with room-level tests.

The programs run in ``gpvac.robot.situated``, the numba twin of ``gpvac simulate PROGRAM``:
the same floats as SimRobot with the pose corrector on (``--no-localize``: without it, the
default before round 12), from start 0 of each room, world seeds 0 .. N-1. The script prints,
for each program and each time mark, the mean coverage over rooms (each room's mean over
seeds first) and the collisions per run; for every program after the first, its difference
from the first with the room as the unit: mean and median, the paired Wilcoxon p (SciPy),
Holm-adjusted over the programs compared, and Vargha-Delaney A12 (``--json`` also keeps the
bootstrap CI of the median difference and the TOST p: ``gpvac.science.stats.compare_paired``).
It is a screen, about a tenth of a second of CPU per case and 20 minutes: the figures of
record still come from ``gpvac compare`` and ``gpvac study`` (SimRobot).

    python experiments/situated_screen.py --pset vacuum-5 --rooms validation-doors goto_uncleaned \\
        "if_cleaned_left(lane_forward, goto_uncleaned)"
    python experiments/situated_screen.py --rooms validation-60 --seeds 2 --pset vacuum-5 goto_uncleaned \\
        checkpoints/study-guard/record-main.json
    python experiments/situated_screen.py --rooms held-out experiments/programs/situated_vacuum1_best.json

``--rooms`` is a named set or a comma-separated list of rooms:
- ``compare``: the ten rooms of experiments/compare.toml (default);
- ``held-out``: six rooms no situated config trains on (docs/results.md section 5);
- ``validation-doors``: twelve homes and offices drawn for round 12's screens (generator seeds
  8800001-12, used nowhere else before); ``validation-60``: sixty more (20 homes, 20 offices,
  20 furnished rooms; seeds 8800013-72). Both are validation rooms: deciding anything on them
  is their purpose, so no study may test on them.
A program is a file (program text or best.json) or program text in ``--pset`` (default
vacuum-1); a program runs under its own set's speed guard, as ``gpvac simulate`` runs it.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.errors import GpvacError  # noqa: E402
from gpvac.primitives import get_primitive_set, parse_program  # noqa: E402
from gpvac.primitives.files import load_any_program  # noqa: E402
from gpvac.robot.situated import SituatedCase, SituatedEvaluator  # noqa: E402
from gpvac.science.stats import compare_paired, holm  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402

ROOMS = {
    "compare": ["empty_rectangle", "living_room", "l_shaped", "two_rooms_door", "gen:room:5", "gen:home:1",
                "ipa:office_b#room=1", "ipa:lab_ipa#room=2", "ipa:lab_ipa#room=6", "ipa:office_c#room=12"],
    "held-out": ["bedroom", "narrow_gap", "corridor_offices", "gen:room:11", "ipa:office_b#room=3",
                 "ipa:office_a#room=2"],
    "validation-doors": ([f"gen:home:{s}" for s in range(8800001, 8800007)]
                         + [f"gen:office:{s}" for s in range(8800007, 8800013)]),
    "validation-60": ([f"gen:home:{s}" for s in range(8800013, 8800033)]
                      + [f"gen:office:{s}" for s in range(8800033, 8800053)]
                      + [f"gen:room:{s}" for s in range(8800053, 8800073)]),
}


def _is_file(what: str) -> bool:
    try:
        return Path(what).is_file()
    except OSError:  # program text longer than a file name may be
        return False


def _marks(text: str) -> list[float]:
    try:
        marks = sorted({float(m) for m in text.split(",") if m.strip()})
    except ValueError:
        raise argparse.ArgumentTypeError(f"--minutes wants numbers like 10,20, got {text!r}") from None
    if not marks or marks[0] <= 0:
        raise argparse.ArgumentTypeError(f"--minutes wants positive minutes, got {text!r}")
    return marks


def room_list(spec: str) -> list[str]:
    """The rooms of ``--rooms``: a named set, or a comma-separated list."""
    if spec in ROOMS:
        return list(ROOMS[spec])
    rooms = [r.strip() for r in spec.split(",") if r.strip()]
    if not rooms:
        raise SystemExit(f"situated_screen: --rooms is empty; give one of {', '.join(ROOMS)} or ROOM,ROOM")
    return rooms


def screen(programs, rooms, seeds: int, marks, localize: bool = True) -> dict:
    """Per program and mark: each room's mean coverage over seeds (rooms x 1) and the mean
    collisions per run. ``programs`` are parsed Programs; ``rooms`` loaded Rooms."""
    cases = [SituatedCase(r, 0, s) for r in rooms for s in range(seeds)]
    longest = SituatedEvaluator(cases, minutes=max(marks), localize=localize)
    out = {}
    for m in marks:
        res = longest.for_minutes(m).evaluate(programs)  # the rooms are prepared once
        out[m] = {"coverage": res.coverage.reshape(len(programs), len(rooms), seeds).mean(axis=2),
                  "collisions": res.collisions.mean(axis=1)}
    return out


def report(names, room_names, result) -> list[dict]:
    """Rows of the printed table: per program and mark, the means and the room-level test
    against the first program (Holm over the programs after the first, per mark)."""
    rows = []
    for m, r in result.items():
        per_room = [dict(zip(room_names, map(float, c))) for c in r["coverage"]]
        tests = [None] + [compare_paired(x, per_room[0]) for x in per_room[1:]]
        adj = [None] + holm([t["p"] for t in tests[1:]])
        for i, name in enumerate(names):
            d = r["coverage"][i] - r["coverage"][0]
            test = tests[i] or {"mean_diff": 0.0, "median_diff": 0.0, "a12": None}
            rows.append({**test, "program": name, "minutes": m, "coverage": float(r["coverage"][i].mean()),
                         "collisions": float(r["collisions"][i]), "wins": int((d > 0).sum()),
                         "losses": int((d < 0).sum()), "p_holm": adj[i], "per_room": per_room[i]})
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.splitlines()[2:]))
    ap.add_argument("programs", nargs="+", help="program files, best.json files or program text; the "
                                                "first is the baseline the others are tested against")
    ap.add_argument("--rooms", default="compare", help=f"{', '.join(ROOMS)}, or ROOM,ROOM (default compare)")
    ap.add_argument("--pset", default="vacuum-1", help="primitive set of program text (default vacuum-1)")
    ap.add_argument("--seeds", type=int, default=3, help="world seeds per room, 0 .. N-1 (default 3)")
    ap.add_argument("--minutes", type=_marks, default=[10.0, 20.0], help="time marks (default 10,20)")
    ap.add_argument("--no-localize", dest="localize", action="store_false",
                    help="no pose corrector (the default before round 12)")
    ap.add_argument("--per-room", action="store_true", help="also print each room's coverage")
    ap.add_argument("--json", metavar="FILE", help="write every row (per-room coverage too) as JSON")
    args = ap.parse_args(argv)
    if args.seeds < 1:
        ap.error(f"--seeds must be at least 1, got {args.seeds}")
    names = room_list(args.rooms)
    try:
        rooms = [load_room(r) for r in names]
        pset = get_primitive_set(args.pset)
        programs = [load_any_program(w) if _is_file(w) else parse_program(w, pset) for w in args.programs]
    except GpvacError as err:  # an unknown room, set or primitive: one line, exit 2
        ap.error(str(err))
    if len({p.pset.id for p in programs}) > 1:
        ap.error("the programs are from different primitive sets: "
                 + ", ".join(sorted({p.pset.id for p in programs})))
    print(f"{len(names)} rooms x {args.seeds} seeds, start 0, corrector {'on' if args.localize else 'off'}: "
          + ", ".join(names), flush=True)
    rows = report(args.programs, names, screen(programs, rooms, args.seeds, args.minutes, args.localize))
    for row in rows:
        test = "" if row["a12"] is None else (
            f"  vs first {row['mean_diff'] * 100:+5.1f} (median {row['median_diff'] * 100:+5.1f}, "
            f"{row['wins']}/{row['losses']} rooms up/down, Holm p {row['p_holm']:.3g}, A12 {row['a12']:.2f})")
        print(f"{row['program'][-48:]:48s} {row['minutes']:4g} min  {100 * row['coverage']:5.1f} %  "
              f"collisions {row['collisions']:5.1f}{test}", flush=True)
        if args.per_room:
            print("    " + " ".join(f"{r}:{100 * c:.1f}" for r, c in row["per_room"].items()))
    if args.json:
        Path(args.json).write_text(json.dumps({"rooms": names, "seeds": args.seeds, "localize": args.localize,
                                               "rows": rows}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
