"""vacuum-4 knock-outs: each primitive of a program taken out in turn, in the situated kernel.

A motor primitive is knocked out by replacing every one of its nodes with ``forward`` (one
cell: the move is gone, the program's shape stays), a sensor by replacing every one of its
nodes with its else-branch (the sensor reads false for ever). Each variant, the program
itself and the one-primitive program of every motor primitive of the pool run from start 0
of each room with world seeds 0 and 1 for 10 simulated minutes, drift-free as fitness is
scored (``experiments/situated-vacuum4.toml``), and the script prints mean coverage, mean
area under the coverage curve and collisions per run. A screen on training and validation
rooms only: the figures of record come from ``gpvac compare`` (SimRobot, corrector on).

    python experiments/vacuum4_ablation.py experiments/programs/lane_goto_vacuum4.txt
    python experiments/vacuum4_ablation.py --rooms validation checkpoints/situated-vacuum4/best.json
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from gpvac.primitives import VACUUM4, Node, Program  # noqa: E402
from gpvac.primitives.files import load_any_program  # noqa: E402
from gpvac.primitives.walk import subtree_ends  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402
from gpvac.robot.situated import SituatedCase, SituatedEvaluator  # noqa: E402

ROOMS = {  # situated-vacuum4.toml's training rooms and its held-out (validation) rooms
    "train": ["empty_rectangle", "living_room", "l_shaped", "two_rooms_door", "cluttered_office",
              "kitchen_island", "gen:room:4", "gen:room:7", "gen:home:3", "ipa:office_d#room=4",
              "ipa:lab_ipa#room=7", "ipa:office_e#room=8"],
    "validation": ["bedroom", "narrow_gap", "corridor_offices"],
}


def knock_out(program: Program, name: str) -> Program:
    """``program`` without primitive ``name`` (see the module docstring)."""
    nodes, ends = list(program.nodes), subtree_ends(program.nodes)
    out, i = [], 0
    while i < len(nodes):
        node = nodes[i]
        if node.name != name:
            out.append(node)
            i += 1
        elif node.arity == 0:
            out.append(Node("forward", 0))
            i += 1
        else:  # a sensor: keep its else-branch only
            then_end = ends[i + 1]
            out.extend(knock_out(Program(program.pset, tuple(nodes[then_end:ends[then_end]])), name).nodes)
            i = ends[i]
    return Program(program.pset, tuple(out))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("programs", nargs="+", help="vacuum-4 program files (text or best.json)")
    ap.add_argument("--rooms", choices=sorted(ROOMS), default="train")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--minutes", type=float, default=10.0)
    args = ap.parse_args(argv)
    rows: list[tuple[str, Program]] = [(f"only {p.name}", Program(VACUUM4, (Node(p.name, 0),)))
                                       for p in VACUUM4.terminals]
    for path in args.programs:
        prog = load_any_program(path)
        if prog.pset.name != "vacuum":
            raise SystemExit(f"gpvac: error: {path}: not a vacuum program ({prog.pset.id})")
        prog = Program(VACUUM4, prog.nodes)
        rows.append((Path(path).name, prog))
        for name in sorted({n.name for n in prog.nodes if n.name not in ("prog2", "prog3")}):
            if name != "forward":
                rows.append((f"  without {name}", knock_out(prog, name)))
    cases = [SituatedCase(load_room(r), 0, s) for r in ROOMS[args.rooms] for s in range(args.seeds)]
    res = SituatedEvaluator(cases, minutes=args.minutes, noise=False).evaluate([p for _, p in rows])
    print(f"{len(ROOMS[args.rooms])} {args.rooms} rooms x {args.seeds} seeds, {args.minutes:g} min, drift-free kernel")
    print(f"| program | coverage | AUC | collisions/run | nodes |\n|---|---:|---:|---:|---:|")
    for k, (label, prog) in enumerate(rows):
        print(f"| {label} | {100 * res.coverage[k].mean():.1f} % | {100 * res.auc[k].mean():.1f} % | "
              f"{res.collisions[k].mean():.1f} | {len(prog.nodes)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
