"""``gpvac <command>``: a thin layer that parses arguments, calls the library and prints.

Each command lives in its own module here with a ``register(subparsers)`` function that adds
its parser and sets ``func``; add the module's name to ``COMMAND_MODULES`` to expose it.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from gpvac import __version__
from gpvac.errors import GpvacError

#: Modules of gpvac.cli that each register one or more commands, in --help order.
COMMAND_MODULES = [
    "_rooms",
    "_run",
    "_evolve",
    "_robot",
    "_emulate",
    "_simulate",
    "_compare",
]

EPILOG = """\
a first session:
  gpvac rooms list                                   the built-in rooms
  gpvac rooms show living_room --png living.png      look at one
  gpvac run experiments/programs/north_south.txt --room living_room
  gpvac evolve experiments/quickstart.toml           evolve a controller (seconds)
  gpvac run checkpoints/quickstart/best.json --room bedroom
  gpvac simulate checkpoints/quickstart/best.json --room bedroom     on the simulated Pioneer
  gpvac simulate north-south --room living_room      the paper's hand-made strategies
  gpvac emulate living_room --pty                    a virtual Pioneer; then, with its /dev/pts/N:
  gpvac deploy concentric-squares --port /dev/pts/N --room living_room

Every command has its own --help with examples. ROOM is a built-in room name, a room
file (.txt, .yaml, .png), gen:KIND:SEED, or a floor-plan room PLAN.png#room=K.
"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="gpvac",
        description="Evolve vacuuming-robot controllers by genetic programming and run them "
                    "on a simulated or real ActivMedia Pioneer.",
        epilog=EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"gpvac {__version__}")
    sub = parser.add_subparsers(title="commands", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(f"gpvac.cli.{name}").register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not hasattr(args, "func"):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except GpvacError as err:
        print(f"gpvac: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("gpvac: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


def add_command(sub, name: str, help: str, description: str, examples: str) -> argparse.ArgumentParser:
    """Add a sub-command whose --help ends with worked examples."""
    return sub.add_parser(
        name, help=help, description=description,
        epilog="examples:\n" + examples,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
