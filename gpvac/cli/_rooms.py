"""``gpvac rooms list`` and ``gpvac rooms show ROOM``."""

from __future__ import annotations

import json

import numpy as np

from gpvac.cli import _args as A
from gpvac.cli import add_command, add_command_group

ROOM_FORMS = """\
ROOM, here and in every other command, is one of:
  living_room                     a built-in room (`gpvac rooms list`)
  my_flat.txt                     an ASCII room: '#' obstacle, '.' floor, '^ > v <' a start
                                  pose facing N/E/S/W, ';' a comment; cells are 0.40 m
  maps/flat.yaml                  a ROS map_server map (YAML + its PGM/PNG image)
  maps/flat.png                   a bare PNG/PGM: grey > 250 is free; 0.05 m/pixel unless
                                  --resolution M says otherwise
  maps/office_a.png#room=3        room 3 cut out of a floor plan with its segmentation
                                  image gt_segmentation/office_a_gt_segmentation.png
  ipa:office_a  ipa:lab_ipa#room=2  a floor plan (or one room) of the shared IPA maps
  gen:home:7  gen:office:3:12x9   a generated furnished room: gen:KIND:SEED[:WxH], KIND
                                  room, home or office, WxH the inside size in metres (4-15)

Image maps are cut into 0.40 m cells conservatively: a cell is floor only if every
pixel in it is free. They have no start poses, so three are chosen in the largest
connected floor area (the reachable floor): south-west corner facing north, north-east
corner facing south, centre facing east. Coverage counts only the reachable floor.
"""

LIST_EXAMPLES = """\
  gpvac rooms list
  gpvac rooms list --json
"""

SHOW_EXAMPLES = """\
  gpvac rooms show living_room
  gpvac rooms show narrow_gap --png narrow_gap.png
  gpvac rooms show gen:home:7 --png home7.png --scale 16
  gpvac rooms show kitchen_island --json

With the IPA floor plans (../shared/maps/ipa beside a checkout, or GPVAC_IPA_MAPS): gpvac rooms
show ipa:lab_ipa#room=2 --png room.png. Your own map: gpvac rooms show maps/scan.pgm
--resolution 0.025 --json.

""" + ROOM_FORMS


def register(sub) -> None:
    rooms_sub = add_command_group(sub, "rooms", help="list and look at rooms",
                                  description="List the built-in rooms or look at any room.",
                                  examples="  gpvac rooms list\n  gpvac rooms show living_room --png r.png\n\n"
                                           + ROOM_FORMS)

    lp = add_command(rooms_sub, "list", help="the built-in rooms with size, floor and starts",
                     description="List the built-in rooms (experiments/rooms/*.txt): name, floor "
                                 "size in metres, reachable cells, start poses, description.",
                     examples=LIST_EXAMPLES)
    A.add_json(lp, "print a JSON list for scripts")
    lp.set_defaults(func=_list)

    sp = add_command(rooms_sub, "show", help="draw a room (ASCII, or PNG with --png)",
                     description="Print a room's numbers and its ASCII picture; with --png also "
                                 "draw it (floor white, unreachable floor red, obstacles grey, "
                                 "starts as orange triangles).",
                     examples=SHOW_EXAMPLES)
    sp.add_argument("room", metavar="ROOM", help="built-in name, file path or room spec (see below)")
    sp.add_argument("--png", metavar="FILE", type=A.output_png, help="also write a PNG picture to FILE")
    sp.add_argument("--scale", type=A.integer(2, 64, "pixels per cell"), default=12, metavar="PX", help="PNG pixels per cell (default: 12)")
    A.add_start(sp, "start pose whose reachable floor is shown")
    sp.add_argument("--resolution", type=A.resolution, metavar="M",
                    help="metres per pixel of a bare PNG/PGM (default: 0.05)")
    sp.add_argument("--no-picture", action="store_true", help="print only the numbers")
    A.add_json(sp)
    sp.set_defaults(func=_show)


def floor_extent_m(room) -> tuple[float, float]:
    """Width and height (m) of the bounding box of the room's floor."""
    free = ~room.grid
    rows = np.flatnonzero(free.any(axis=1))
    cols = np.flatnonzero(free.any(axis=0))
    return ((cols[-1] - cols[0] + 1) * room.cell_size, (rows[-1] - rows[0] + 1) * room.cell_size)


def room_description(path) -> str:
    """The first ';' comment line of a room file, without a leading 'name:'."""
    try:
        for line in path.read_text(encoding="utf-8").splitlines():
            line = line.strip()
            if line.startswith(";"):
                text = line.lstrip(";").strip()
                head, sep, rest = text.partition(":")
                return rest.strip() if sep and head.strip() == path.stem else text
            if line:
                break
    except (OSError, UnicodeDecodeError):
        pass
    return ""


def _list(args) -> int:
    from gpvac.sim.render import inside_walls_m
    from gpvac.sim.rooms import builtin_room_names, builtin_room_path, load_room

    rows = []
    for name in builtin_room_names():
        room = load_room(name)
        w, h = floor_extent_m(room)
        iw, ih = inside_walls_m(room)
        rows.append({"room": name, "size_m": [round(iw, 2), round(ih, 2)], "floor_extent_m": [round(w, 2), round(h, 2)],
                     "reachable_cells": room.reachable_cells(0), "floor_cells": room.floor_cells,
                     "starts": len(room.starts),
                     "description": room_description(builtin_room_path(name))})
    if args.json:
        print(json.dumps(rows))
        return 0
    if not rows:
        print("no built-in rooms found (expected experiments/rooms/*.txt)")
        return 1
    width = max(len(r["room"]) for r in rows)
    print(f"{'room':<{width}}  {'w x h m':>11}  {'reach':>5}  starts  description")
    for r in rows:
        size = f"{r['size_m'][0]:.1f} x {r['size_m'][1]:.1f}"
        print(f"{r['room']:<{width}}  {size:>11}  {r['reachable_cells']:>5}  {r['starts']:>6}  {r['description']}")
    print(f"\n{len(rows)} rooms; w x h: width x height inside the outer walls; reach: floor cells (0.40 m) "
          f"reachable from start 0. `gpvac rooms show NAME` draws one.")
    return 0


def _show(args) -> int:
    from gpvac.sim.ascii_room import format_ascii_room
    from gpvac.sim.rooms import load_room

    A.check_outputs({"--png": args.png}, [args.room])
    room = load_room(args.room, resolution=args.resolution)
    room.start_pose(args.start)
    info = room.summary()
    from gpvac.sim.render import inside_walls_m

    info["floor_size_m"] = [round(v, 2) for v in floor_extent_m(room)]
    info["size_m"] = [round(v, 2) for v in inside_walls_m(room)]
    info["reachable_cells"] = room.reachable_cells(args.start)
    info["unreachable_cells"] = room.floor_cells - info["reachable_cells"]
    info["start_poses"] = [str(p) for p in room.starts]
    info["source"] = room.source
    if args.png:
        from gpvac.sim.render import render_room_png

        render_room_png(room, args.png, start=args.start, scale=args.scale)
        info["png"] = args.png
    if args.json:
        print(json.dumps(info))
        return 0
    w, h = info["floor_size_m"]
    print(f"room         {room.name}   ({room.source})")
    iw, ih = inside_walls_m(room)
    print(f"size         {iw:.1f} m wide x {ih:.1f} m high inside the walls; the free floor spans {w:.1f} m x "
          f"{h:.1f} m")
    print(f"grid         {room.cols} x {room.rows} cells (wide x high) of {room.cell_size:.2f} m, walls included")
    print(f"floor        {room.floor_cells} cells, reachable from start {args.start}: "
          f"{info['reachable_cells']}, unreachable: {info['unreachable_cells']}")
    print(f"starts       {len(room.starts)}: " + "; ".join(f"{k}: {p}" for k, p in enumerate(room.starts)))
    if not args.no_picture:
        print()
        print(format_ascii_room(room))
        print("\n'#' obstacle  '.' floor  '^ > v <' start poses")
    if args.png:
        print(f"picture written to {args.png}")
    return 0
