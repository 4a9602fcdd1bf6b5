"""``gpvac robot info`` and ``gpvac robot drive``: talk to a Pioneer (real or virtual)."""

from __future__ import annotations

import json
import math
import sys
import time

from gpvac.cli import _args as A
from gpvac.cli import add_command, add_command_group

INFO_EXAMPLES = """\
  gpvac robot info --port /dev/ttyUSB0                   the real Pioneer 1 on a USB serial cable
  gpvac robot info --port socket://127.0.0.1:8101        gpvac emulate (or MobileSim with --model p3dx)
  gpvac robot info --port /dev/pts/N --json
"""

DRIVE_EXAMPLES = """\
  gpvac robot drive --port socket://127.0.0.1:8101
  gpvac robot drive --port /dev/ttyUSB0 --max-speed 0.2

keys: w / up faster, s / down slower (backwards), a / left and d / right turn,
      space stop, q or Ctrl-C quit (the robot stops and the connection closes)
"""


def _common(p) -> None:
    p.add_argument("--port", required=True, metavar="URL",
                   help="serial device or pyserial URL: /dev/ttyUSB0, /dev/pts/N, socket://HOST:PORT")
    A.add_model(p)
    p.add_argument("--baud", type=A.integer(50, 4_000_000, "a baud rate"), default=9600, help="baud rate (default 9600)")


def register(sub) -> None:
    robot_sub = add_command_group(sub, "robot", help="connect to a Pioneer: info, keyboard drive",
                                  description="Talk to a Pioneer robot, MobileSim or `gpvac emulate` over "
                                              "a serial port or TCP.", examples=INFO_EXAMPLES)

    ip = add_command(robot_sub, "info", help="connect, print the robot's identity and sensors, close",
                     description="Connect, print the robot's name, class, subclass, battery, pose, "
                                 "sonar ranges and digital inputs, then close cleanly.",
                     examples=INFO_EXAMPLES)
    _common(ip)
    A.add_json(ip)
    ip.set_defaults(func=_info)

    dp = add_command(robot_sub, "drive", help="drive the robot with the keyboard",
                     description="Keyboard teleoperation; the robot stops when you quit.",
                     examples=DRIVE_EXAMPLES)
    _common(dp)
    dp.add_argument("--max-speed", type=A.number(0, 2.0, lo_open=True, what="a speed in m/s"), default=0.3, metavar="M_S", help="top speed, m/s (default 0.3)")
    dp.set_defaults(func=_drive)


def _info(args) -> int:
    from gpvac.robot.pioneer.driver import Pioneer

    with Pioneer(args.port, model=args.model, baud=args.baud) as robot:
        s = robot.wait_sip(timeout=2.0)
        info = {
            "port": args.port, "model": robot.model.name, "name": robot.name,
            "class": robot.robot_class, "subclass": robot.subclass, "battery_v": s.battery,
            "pose": {"x_m": round(s.x, 4), "y_m": round(s.y, 4), "theta_deg": round(math.degrees(s.theta), 2)},
            "motors_on": s.motors_on, "stall": [s.stall_left, s.stall_right],
            "sonar_m": [None if math.isnan(r) else round(float(r), 3) for r in s.sonar],
            "digital_inputs": f"{s.digital_inputs:08b}", "sips": s.sip_count,
        }
    if args.json:
        print(json.dumps(info))
        return 0
    print(f"robot     {info['name']!r}  class {info['class']!r}  subclass {info['subclass']!r}  "
          f"(model {info['model']}, {args.port})")
    print(f"battery   {s.battery:.1f} V    motors {'on' if s.motors_on else 'off'}    "
          f"stall L {int(s.stall_left)} R {int(s.stall_right)}")
    p = info["pose"]
    print(f"pose      x {p['x_m']:.3f} m  y {p['y_m']:.3f} m  theta {p['theta_deg']:.1f} deg (odometry)")
    print("sonar     " + "  ".join(f"#{i} {'-' if r is None else f'{r:.2f}'}" for i, r in enumerate(info["sonar_m"])))
    print(f"digital   {info['digital_inputs']} (inputs, bit 7 .. bit 0)")
    return 0


def _drive(args) -> int:
    import select
    import termios
    import tty

    from gpvac.robot.pioneer.driver import Pioneer

    if not sys.stdin.isatty():
        from gpvac.errors import GpvacError

        raise GpvacError("robot drive: needs an interactive terminal (stdin is not a tty)")
    keys = {"w": (1, 0), "\x1b[A": (1, 0), "s": (-1, 0), "\x1b[B": (-1, 0),
            "a": (0, 1), "\x1b[D": (0, 1), "d": (0, -1), "\x1b[C": (0, -1)}
    dv, dw = args.max_speed / 5, math.radians(10)
    v = w = 0.0
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    print(DRIVE_EXAMPLES.split("\n\n")[1], file=sys.stderr)
    tty.setcbreak(fd, termios.TCSANOW)  # keys typed while connecting are kept
    try:
        with Pioneer(args.port, model=args.model, baud=args.baud) as robot:
            last = 0.0
            while True:
                r, _, _ = select.select([fd], [], [], 0.1)
                if r:
                    key = _read_key(fd)
                    if key in ("q", "\x03", ""):
                        break
                    if key == " ":
                        v = w = 0.0
                        robot.stop()
                    elif key in keys:
                        kv, kw = keys[key]
                        v = max(-args.max_speed, min(args.max_speed, v + kv * dv))
                        w = max(-robot.model.max_rot_speed, min(robot.model.max_rot_speed, w + kw * dw))
                        robot.drive(v, w)
                now = time.monotonic()
                if now - last > 0.2:
                    last = now
                    s = robot.state
                    sonar = " ".join("--" if math.isnan(x) else f"{x:.1f}" for x in s.sonar)
                    sys.stderr.write(f"\rv {v:+.2f} w {math.degrees(w):+4.0f}  x {s.x:+.2f} y {s.y:+.2f} "
                                     f"th {math.degrees(s.theta):+5.0f}  bat {s.battery:.1f}  sonar {sonar} "
                                     f"in {s.digital_inputs:08b}  ")
                    sys.stderr.flush()
    except KeyboardInterrupt:
        pass
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)
        sys.stderr.write("\n")
    return 0


def _read_key(fd) -> str:
    import os
    import select

    ch = os.read(fd, 1).decode("latin-1")
    if ch == "\x1b":
        while select.select([fd], [], [], 0.01)[0] and len(ch) < 3:
            ch += os.read(fd, 1).decode("latin-1")
    return ch
