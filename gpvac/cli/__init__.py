"""``gpvac <command>``: a thin layer that parses arguments, calls the library and prints.

Each command lives in its own module here with a ``register(subparsers)`` function that adds
its parser and sets ``func``; add the module's name to ``COMMAND_MODULES`` to expose it.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import signal
import sys
import threading
import warnings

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
    "_study",
]

EPILOG = """\
a first session:
  gpvac rooms list                                   the built-in rooms
  gpvac rooms show living_room --png living.png      look at one
  gpvac run north_south --room living_room          a built-in program, by name
  gpvac evolve quickstart                            evolve a controller (seconds)
  gpvac run checkpoints/quickstart/best.json --room bedroom
  gpvac simulate checkpoints/quickstart/best.json --room bedroom     on the simulated Pioneer
  gpvac simulate north-south --room living_room      the paper's hand-made strategies
  gpvac emulate living_room --pty                    a virtual Pioneer; then, with its /dev/pts/N:
  gpvac deploy concentric-squares --port /dev/pts/N --room living_room

Every command has its own --help with examples. ROOM is a built-in room name, a room
file (.txt, .yaml, .png), gen:KIND:SEED, or a floor-plan room PLAN.png#room=K.
"""


class Parser(argparse.ArgumentParser):
    """argparse with gpvac's error contract: one ``gpvac: error: ...`` line and exit 2."""

    def error(self, message: str):
        command = self.prog[len("gpvac"):].strip()
        where = f"{command}: " if command else ""
        self.exit(2, f"gpvac: error: {where}{message} (see `{self.prog} --help`)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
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


_PACKAGE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_format_warning = warnings.formatwarning


def _one_line(message, category, filename, lineno, line=None):
    """A warning gpvac itself gives (a corrupt checkpoint skipped, a map's scale assumed) as one
    ``gpvac: warning:`` line, without the Python source line; others as Python shows them."""
    if str(filename).startswith(_PACKAGE + os.sep):
        return f"gpvac: warning: {message}\n"
    return _format_warning(message, category, filename, lineno, line)


def main(argv: list[str] | None = None) -> int:
    previous, warnings.formatwarning = warnings.formatwarning, _one_line
    try:
        return _main(argv)
    finally:
        warnings.formatwarning = previous
        if argv is None:  # the gpvac command itself, not a caller in Python
            _quiet_ctrl_c_at_exit()


def _quiet_ctrl_c_at_exit() -> None:
    """Let a Ctrl-C that comes after the command's own end stop the process without a traceback.

    Once a command has returned, Python still joins the threads of joblib's worker pool at
    exit; a Ctrl-C then would raise KeyboardInterrupt inside that join and print a traceback
    from the standard library. With the default handler the process just ends, as any Unix
    tool does on Ctrl-C.
    """
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_DFL)


def _main(argv: list[str] | None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help, --version, a bad argument: a return code for callers
        return stop.code if isinstance(stop.code, int) else (0 if stop.code is None else 2)
    if not hasattr(args, "func"):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except GpvacError as err:
        print(f"gpvac: error: {err}", file=sys.stderr)
        return 2
    except MemoryError:
        print("gpvac: error: out of memory (the input is too large for this machine; "
              "GPVAC_MEMORY_LIMIT sets the budget gpvac plans with)", file=sys.stderr)
        return 2
    except BrokenPipeError:
        return 0
    except OSError as err:
        if err.errno not in _DISK_ERRNOS:
            raise
        where = f" writing {err.filename}" if err.filename else ""
        print(f"gpvac: error: the disk is full{where} ({err.strerror}); nothing half-written was "
              f"left behind. Free some space and run the command again", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("gpvac: interrupted", file=sys.stderr)
        return 130


_DISK_ERRNOS = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)


def add_command(sub, name: str, help: str, description: str, examples: str) -> argparse.ArgumentParser:
    """Add a sub-command whose --help ends with worked examples."""
    return sub.add_parser(
        name, help=help, description=description,
        epilog="examples:\n" + examples,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )


def add_command_group(sub, name: str, help: str, description: str, examples: str):
    """Add a command of sub-commands (``gpvac rooms list``); alone it prints its help and exits 2.
    Returns the sub-parsers to add the sub-commands to."""
    p = add_command(sub, name, help=help, description=description, examples=examples)
    p.set_defaults(func=lambda args: (p.print_help(), 2)[1])
    return p.add_subparsers(title="sub-commands", metavar="SUBCOMMAND")
