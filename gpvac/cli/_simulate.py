"""``gpvac simulate`` (a strategy or program on SimRobot) and ``gpvac deploy`` (on a robot)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from gpvac.cli import _args as A
from gpvac.cli import add_command

WHAT_HELP = ("north-south, concentric-squares, concentric-squares-fuzzy (the same behaviors under Saphira's "
             "fuzzy blending), boustrophedon, random-bounce, or a program file / best.json written by gpvac evolve")

SIM_EXAMPLES = """\
  gpvac simulate north-south --room empty_rectangle
  gpvac simulate concentric-squares --room living_room --minutes 30 --png cs.png
  gpvac simulate random-bounce --room bedroom --seed 3 --json
  gpvac simulate checkpoints/quickstart/best.json --room kitchen_island
  gpvac simulate boustrophedon --room living_room --world mujoco --png bcd-mujoco.png

The robot is the paper's Pioneer 1 in the continuous world (sonar, light sensors, odometry
drift), driven by the same behaviors, arbiter and control loop as a real robot, stepped in
lockstep far faster than real time. Coverage is the true swept fraction of the reachable
floor. --json prints {"coverage", "minutes", "distance_m", "collisions", "minutes_to_90"
(null when 90 % is never reached), "overlap" (fraction of the vacuumed floor swept more than
once), "path_length_m", "rotation_rad", "rotations" (turns over 30 degrees; the IPA benchmark's
names), "pose_error_m" / "pose_error_mean_m" (true position against the corrected estimate, at
the end / on average), "coverage_curve": [[minute, fraction], ...]} (one point every 10 s).
--world mujoco runs the same robot in MuJoCo instead (needs the extra: pip install -e
'.[mujoco]'): the room extruded to walls, wheels with inertia, friction and slip, sonar cones,
odometry from the wheel encoders; the same JSON, trace and picture.
"""

DEPLOY_EXAMPLES = """\
  gpvac deploy north-south --port /dev/ttyUSB0                      a real Pioneer 1
  gpvac deploy concentric-squares --port socket://127.0.0.1:8101 --room living_room
  gpvac emulate empty_rectangle --pty --speed 20    (prints /dev/pts/N), then:
  gpvac deploy random-bounce --port /dev/pts/N --room empty_rectangle --minutes 5

Runs until the time is up (robot time: one 100 ms cycle per SIP) or Ctrl-C, always stops the
robot at the end, and writes a run log deploy-<what>-<time>.jsonl (commands, poses, sonar) in
the working folder. Progress shows elapsed time, distance, battery and, when --room is
given, the coverage estimated from the robot's own pose estimate. The robot must stand at the
room's start pose (--start K, default 0: the south-west corner facing north): its odometry
is mapped onto that pose.
"""


def register(sub) -> None:
    p = add_command(sub, "simulate", help="run a strategy or program on the simulated robot",
                    description="Run a vacuuming strategy or an evolved program on SimRobot (the "
                                "continuous world) and print coverage over time.",
                    examples=SIM_EXAMPLES)
    p.add_argument("what", metavar="WHAT", help=WHAT_HELP)
    A.add_room(p, "built-in room name or room file")
    A.add_start(p)
    p.add_argument("--minutes", type=A.number(0, 100_000, lo_open=True, what="minutes"), default=20.0, metavar="N", help="simulated minutes (default 20)")
    A.add_seed(p, "seed of the world and the strategy")
    A.add_model(p)
    p.add_argument("--lighting", choices=("standard", "half"), default="standard", help="light-sensor range")
    p.add_argument("--no-localize", action="store_true", help="do not correct the odometry from sonar lines")
    p.add_argument("--world", choices=WORLDS, default=DEFAULT_WORLD,
                   help="continuous: gpvac's own world (default); mujoco: the Pioneer in MuJoCo (optional extra)")
    p.add_argument("--png", metavar="FILE", type=A.output_png,
                   help="draw the swept floor, the true path (red), the raw odometry (blue) and the corrected "
                        "estimate (orange)")
    p.add_argument("--trace", metavar="FILE", type=A.output_file,
                   help="write the true and odometry paths, the corrected estimate and the coverage curve to FILE (JSON)")
    A.add_json(p)
    p.set_defaults(func=_simulate)

    d = add_command(sub, "deploy", help="run a strategy or program on a robot (real, MobileSim, gpvac emulate)",
                    description="Connect to a Pioneer, run a strategy or evolved program, show live "
                                "progress, stop the robot at the end and write a run log.",
                    examples=DEPLOY_EXAMPLES)
    d.add_argument("what", metavar="WHAT", help=WHAT_HELP)
    d.add_argument("--port", required=True, metavar="URL",
                   help="serial device or pyserial URL: /dev/ttyUSB0, /dev/pts/N, socket://127.0.0.1:8101")
    A.add_model(d)
    A.add_room(d, "the room (built-in name or file): needed by concentric-squares; enables map-based "
                  "pose correction and the coverage estimate", default=None)
    A.add_start(d, "the room start pose the robot stands at")
    d.add_argument("--minutes", type=A.number(0, 100_000, lo_open=True, what="minutes"), default=20.0, metavar="N", help="robot minutes to run (default 20)")
    A.add_seed(d, "seed of the strategy's random choices")
    d.add_argument("--lighting", choices=("standard", "half"), default="standard",
                   help="the room's lighting, which sets the light sensors' range (default standard)")
    d.add_argument("--no-localize", action="store_true", help="do not correct the odometry from sonar lines")
    A.add_sonar_cone(d, "the robot's sonar beam, which the pose correction places echoes by")
    d.add_argument("--log", metavar="FILE", type=A.output_file,
                   help="run log path (default deploy-<what>-<time>.jsonl here); an existing file "
                        "is refused unless --force")
    d.add_argument("--force", action="store_true", help="overwrite an existing --log file")
    d.add_argument("--quiet", action="store_true", help="no live progress line")
    d.set_defaults(func=_deploy)


def _check_minutes(minutes: float) -> None:
    from gpvac.errors import ConfigError

    if not (math.isfinite(minutes) and minutes > 0):
        raise ConfigError(f"--minutes must be a positive number, got {minutes!r}")


# ---------------------------------------------------------------------- simulate
# the run itself lives in gpvac.robot.simulation (shared with gpvac compare)
from gpvac.robot.simulation import DEFAULT_WORLD, WORLDS, simulate  # noqa: E402,F401


def _simulate(args) -> int:
    from gpvac.sim.rooms import load_room

    _check_minutes(args.minutes)
    A.check_outputs({"--png": args.png, "--trace": args.trace}, [args.what, args.room])
    room = load_room(args.room)
    room.start_pose(args.start)
    if not args.json:
        where = "" if args.world == DEFAULT_WORLD else f" [{args.world}]"
        print(f"simulate  {args.what} in {room.name}{where} (start {args.start}), {args.minutes:g} min, seed {args.seed}")
        print("  minute  coverage")

    def on_minute(minute, coverage):
        if not args.json:
            print(f"  {minute:6.1f}  {coverage:7.1%}", flush=True)

    result, robot, plan, stats = simulate(args.what, room, minutes=args.minutes, seed=args.seed,
                                          start=args.start, model=args.model, lighting=args.lighting,
                                          localize=not args.no_localize, on_minute=on_minute, world=args.world)
    if args.png or args.trace:  # only the files named: --png never writes a JSON beside it
        robot.world.save_trace(args.trace, args.png, estimate=robot.estimate_path)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"{plan.label}: {result['coverage']:.1%} of the reachable floor in {result['minutes']:g} min, "
          f"{result['distance_m']:.1f} m driven, {result['collisions']} collisions "
          f"({stats.speedup:.0f}x real time)")
    t90 = result["minutes_to_90"]
    print(f"  {'never reached 90 %' if t90 is None else f'90 % after {t90:g} min'}, overlap {result['overlap']:.0%}, "
          f"{result['rotations']} rotations ({result['rotation_rad']:.0f} rad), pose error "
          f"{result['pose_error_m']:.2f} m at the end, {result['pose_error_mean_m']:.2f} m on average")
    if args.png:
        print(f"picture written to {args.png}")
    return 0


# ---------------------------------------------------------------------- deploy
class _Progress:
    def __init__(self, quiet: bool, stream=None):
        self.quiet = quiet
        self.stream = stream if stream is not None else sys.stderr  # the one in use now
        self.tty = self.stream.isatty()
        self._next = 0.0

    def show(self, state, distance: float, coverage, final: bool = False) -> None:
        if self.quiet or (not final and state.time < self._next):
            return
        self._next = state.time + (1.0 if self.tty else 10.0)
        m, s = divmod(int(state.time), 60)
        parts = [f"{m:3d}:{s:02d}", f"{distance:7.1f} m"]
        if state.battery is not None:
            parts.append(f"{state.battery:4.1f} V")
        if coverage is not None:
            parts.append(f"coverage ~{coverage:5.1%}")
        line = "  ".join(parts)
        if self.tty and not final:
            self.stream.write("\r" + line)
        else:
            self.stream.write(("\r" if self.tty else "") + line + "\n")
        self.stream.flush()


def _deploy(args) -> int:
    from gpvac.robot.deploy import deploy
    from gpvac.sim.rooms import load_room

    _check_minutes(args.minutes)
    A.check_outputs({"--log": args.log}, [args.what, args.room])
    if args.log and Path(args.log).exists() and not args.force:
        from gpvac.errors import GpvacError

        raise GpvacError(f"--log {args.log}: the file exists; give another name, or --force to overwrite it")
    room = load_room(args.room) if args.room else None
    if room is not None:
        room.start_pose(args.start)
    progress = _Progress(args.quiet)
    done = deploy(args.what, args.port, model=args.model, room=room, start=args.start, minutes=args.minutes,
                  seed=args.seed, localize=not args.no_localize, log_path=args.log, lighting=args.lighting,
                  sonar_cone=A.sonar_cone_rad(args.sonar_cone),
                  on_progress=lambda state, dist, cov, final: progress.show(state, dist, cov, final=final),
                  on_start=lambda line: print(line, file=sys.stderr, flush=True))
    if done.stats is None:
        print("gpvac deploy: interrupted while connecting", file=sys.stderr)
        return 130
    stats, estimate = done.stats, done.estimate
    cov = f", estimated coverage {estimate.coverage:.1%}" if estimate else ""
    print(f"stopped ({stats.reason}) after {stats.robot_time / 60:.1f} min, {stats.distance:.1f} m{cov}; "
          f"run log {done.log_path}", file=sys.stderr)
    return 130 if done.interrupted else 0
