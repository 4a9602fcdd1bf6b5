"""``gpvac run``: one program on one room in the grid simulator."""

from __future__ import annotations

import json
from pathlib import Path

from gpvac.cli import _args as A
from gpvac.cli import add_command
from gpvac.sim import DEFAULT_BUDGET_FACTOR

EXAMPLES = f"""\
  gpvac run north_south --room empty_rectangle        a built-in program, by name
  gpvac run north_south --room living_room --png ns.png
  gpvac run checkpoints/quickstart/best.json --room bedroom --start 1 --json
  gpvac run random_walk --room gen:home:3 --budget 4 --noise 0.05 --seed 3

Your own files: gpvac run my_program.txt --room maps/flat.yaml (built-in programs: north_south,
random_walk, wall_bounce, goto_uncleaned; a file of that name here comes first).

PROGRAM_FILE holds program text such as
  if_obstacle_ahead(turn_right, forward)
optionally after a '; primitive-set: vacuum-1' header line, or is a best.json written by
`gpvac evolve`. The action budget is F x the reachable floor cells (default {DEFAULT_BUDGET_FACTOR:g}).
"""


def register(sub) -> None:
    p = add_command(sub, "run", help="run one program in the grid simulator",
                    description="Run one vacuum program on one room and report what it vacuumed.",
                    examples=EXAMPLES)
    p.add_argument("program", metavar="PROGRAM_FILE", help="program text file or best.json")
    A.add_room(p, "built-in room name or room file")
    p.add_argument("--resolution", type=A.resolution, metavar="M",
                   help="metres per pixel of a bare PNG/PGM room image (default: 0.05)")
    A.add_start(p)
    p.add_argument("--budget", type=A.number(0, 1000, lo_open=True, what="a multiple of the reachable cells"), default=DEFAULT_BUDGET_FACTOR, metavar="F",
                   help="action budget as a multiple of the reachable floor cells (default: %(default)s)")
    p.add_argument("--noise", type=A.number(0, 1, what="a probability"), default=0.0, metavar="P",
                   help="probability that a sensor reading is wrong (default: 0)")
    A.add_seed(p, "seed of the sensor noise")
    p.add_argument("--png", metavar="FILE", type=A.output_png, help="also draw floor, obstacles, vacuumed cells and the path")
    A.add_json(p)
    p.set_defaults(func=_run)


def builtin_program(spec: str) -> str:
    """``spec`` itself when it is a file here; else the built-in program of that name
    (``north_south`` or ``north_south.txt``: experiments/programs/north_south.txt)."""
    import os

    from gpvac.paths import programs_dir

    if os.path.exists(spec) or "/" in spec or not spec:
        return spec
    for name in (spec, f"{spec}.txt", f"{spec}.json"):
        path = programs_dir() / name
        if path.is_file():
            return str(path)
    return spec


def _run(args) -> int:
    from gpvac.primitives.files import load_any_program
    from gpvac.sim.ascii_room import format_ascii_room
    from gpvac.sim.evaluate import run_program
    from gpvac.sim.rooms import load_room

    args.program = builtin_program(args.program)
    A.check_outputs({"--png": args.png}, [args.program, args.room])
    program = load_any_program(args.program)
    room = load_room(args.room, resolution=args.resolution)
    room.start_pose(args.start)
    result = run_program(program, room, start=args.start, budget_factor=args.budget,
                         noise=args.noise, seed=args.seed)
    if args.png:
        from gpvac.sim.render import render_room_png

        render_room_png(room, args.png, cleaned=result.cleaned, route=result.path, start=args.start)
    if args.json:
        print(json.dumps(result.as_dict()))
        return 0
    print(f"program   {Path(args.program).name}  ({program.pset.id}, {len(program)} nodes)")
    print(f"room      {room.name}  start {args.start}: {room.starts[args.start]}")
    print(f"coverage  {result.coverage:.1%}  ({result.cells_cleaned} of {result.reachable_cells} reachable cells)")
    print(f"actions   {result.actions} of {result.budget}   bumps {result.bumps}   turns {result.turns}")
    print()
    print(format_ascii_room(room, result.cleaned))
    print("\n'o' vacuumed  '.' missed  '#' obstacle")
    if args.png:
        print(f"picture written to {args.png}")
    return 0
