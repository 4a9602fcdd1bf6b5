"""``gpvac emulate ROOM``: a virtual Pioneer on a pty or a TCP port."""

from __future__ import annotations

import json
import logging
import sys

from gpvac.cli import _args as A
from gpvac.cli import add_command

EXAMPLES = """\
  gpvac emulate living_room                     TCP on 127.0.0.1:8101, like MobileSim
  gpvac emulate living_room --pty               a pseudo-terminal; prints its /dev/pts path
  gpvac emulate empty_rectangle --tcp 8102 --model p3dx --speed 10 --trace run.json --trace-png run.png

then, in another terminal:
  gpvac robot info --port socket://127.0.0.1:8101
  gpvac robot drive --port /dev/pts/N

The first line printed is the URL or device to connect to. The robot answers SYNC0-2, OPEN,
CLOSE and the motion commands of the chosen model's firmware and sends a SIP every 100 ms of
simulated time (--speed 10: every 10 ms). Its watchdog stops the motors after 2 s without a
command. CLOSE ends a session; the emulator then waits for the next client. Over TCP it
serves one client at a time: after CLOSE the next client takes over (even if the old socket
stays open, as ARIA leaves it), a second client meanwhile is told the robot is busy, and a
client with no handshake within 3 s is dropped. Ctrl-C stops it.
--trace FILE writes the true path, the odometry path and the coverage as JSON, --trace-png FILE
as a picture, after each session and at the end (nothing is written that was not named). Not modelled: line latency, wheel slip beyond the
odometry noise, sonar cross-talk.
"""


def register(sub) -> None:
    p = add_command(sub, "emulate", help="serve a virtual Pioneer (pty or TCP) from the continuous world",
                    description="Run a virtual Pioneer in ROOM that speaks the robot's serial protocol "
                                "on a pseudo-terminal or a TCP port on 127.0.0.1.",
                    examples=EXAMPLES)
    p.add_argument("room", metavar="ROOM", help="built-in room name or room file")
    link = p.add_mutually_exclusive_group()
    link.add_argument("--pty", action="store_true", help="serve on a new pseudo-terminal")
    link.add_argument("--tcp", type=A.tcp_port(), nargs="?", const=8101, default=None, metavar="PORT",
                      help="serve on 127.0.0.1:PORT (default; PORT 8101 if omitted)")
    A.add_model(p, "robot model (pioneer1 is the paper's Pioneer 1)")
    p.add_argument("--speed", type=A.number(0, 1000, lo_open=True, what="a factor of real time"), default=1.0, metavar="X",
                   help="simulated time runs X times faster than real time (default 1)")
    A.add_seed(p, "world seed: odometry and sonar noise")
    A.add_start(p, "the room's start pose number K")
    p.add_argument("--lighting", choices=("standard", "half"), default="standard",
                   help="light-sensor range: standard 4 in, half light 12 in")
    A.add_sonar_cone(p, "the sonar beam's half-angle the world senses with")
    p.add_argument("--trace", metavar="FILE", type=A.output_file, help="write the paths and coverage to FILE (JSON)")
    p.add_argument("--trace-png", metavar="FILE", type=A.output_png,
                   help="draw the true and odometry paths and the coverage to FILE (PNG)")
    p.add_argument("--verbose", "-v", action="store_true", help="log sessions and clients to stderr")
    p.set_defaults(func=_emulate)


def _emulate(args) -> int:
    from gpvac.robot.pioneer.emulator import VirtualPioneer

    if args.verbose:
        logging.basicConfig(level=logging.INFO, format="gpvac emulate: %(message)s", stream=sys.stderr)
    from gpvac.sim.rooms import load_room

    A.check_outputs({"--trace": args.trace, "--trace-png": args.trace_png}, [args.room])
    room = load_room(args.room)
    room.start_pose(args.start)
    emu = VirtualPioneer(room, model=args.model, seed=args.seed, speed=args.speed, start=args.start,
                         lighting=args.lighting, trace=args.trace, trace_png=args.trace_png,
                         sonar_cone=A.sonar_cone_rad(args.sonar_cone))
    url = emu.open_pty() if args.pty else emu.open_tcp(args.tcp if args.tcp is not None else 8101)
    print(url, flush=True)
    print(f"gpvac emulate: {emu.model.description} in room {emu.room.name!r} at {emu.speed:g}x real time; "
          f"connect with: gpvac robot info --port {url} --model {emu.model.name}  (Ctrl-C stops)",
          file=sys.stderr, flush=True)
    try:
        if args.pty:
            emu.serve_pty(announce=None)
        else:
            emu.serve_tcp(announce=None)
    except KeyboardInterrupt:
        pass
    finally:
        emu.shutdown()
        print(json.dumps(emu.summary()), file=sys.stderr, flush=True)
        written = [str(p) for p in (args.trace, args.trace_png) if p]
        if written:
            print(f"gpvac emulate: trace written to {' and '.join(written)}", file=sys.stderr)
    return 0
