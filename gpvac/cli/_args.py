"""Argument checks shared by every command: numbers in range, ports, resolutions, output paths.

Each function returns an argparse ``type=`` callable. A bad value becomes argparse's error,
which :class:`gpvac.cli.Parser` prints as one ``gpvac: error: COMMAND: argument --x: ...``
line (exit 2), naming the option and what it accepts. Output paths are checked here, when
the command line is parsed, so a bad ``--csv`` is refused before the work, not after it.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path

#: Seeds: what numpy's SeedSequence and Python's random take, and what a config's run.seed does.
SEED_MAX = 2**63 - 1


def _fmt(x) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def number(lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
           hi_open: bool = False, what: str = "a number"):
    """A finite float in [lo, hi] (open ends with ``lo_open``/``hi_open``)."""
    lo_s = "" if lo is None else f"{_fmt(lo)} {'<' if lo_open else '<='} "
    hi_s = "" if hi is None else f" {'<' if hi_open else '<='} {_fmt(hi)}"
    rule = f"{what}, {lo_s}value{hi_s}" if (lo is not None or hi is not None) else f"{what} (a finite number)"

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number; expected {rule}") from None
        bad = (not math.isfinite(value) or (lo is not None and (value <= lo if lo_open else value < lo))
               or (hi is not None and (value >= hi if hi_open else value > hi)))
        if bad:
            raise argparse.ArgumentTypeError(f"{text}: expected {rule}")
        return value

    return parse


def number_list(lo: float | None = None, hi: float | None = None, what: str = "a number"):
    """Comma-separated finite floats (``5,10``), each in [lo, hi]."""
    one = number(lo, hi, what=what)

    def parse(text: str) -> list[float]:
        items = [t.strip() for t in text.split(",") if t.strip()]
        if not items:
            raise argparse.ArgumentTypeError(f"{text!r}: expected {what}s separated by commas, e.g. 5,10")
        return [one(t) for t in items]

    return parse


def integer(lo: int | None = None, hi: int | None = None, what: str = "a whole number"):
    """An int in [lo, hi]."""
    rule = f"{what} from {lo if lo is not None else '-inf'} to {hi if hi is not None else 'inf'}"

    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number; expected {rule}") from None
        if (lo is not None and value < lo) or (hi is not None and value > hi):
            raise argparse.ArgumentTypeError(f"{text}: expected {rule}")
        return value

    return parse


def workers(what: str = "a number of processes"):
    """A local process count from 1 to :func:`gpvac.inputs.worker_limit` (the one machine bound
    that ``[parallel] workers`` has too)."""
    def parse(text: str) -> int:
        from gpvac.inputs import worker_limit, worker_limit_reason

        try:
            value = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number; expected {what} from 1 "
                                             f"to {worker_limit()}") from None
        if not 1 <= value <= worker_limit():
            raise argparse.ArgumentTypeError(f"{text}: expected {what} from 1 to {worker_limit()}: this machine "
                                             f"runs at most {worker_limit()} local processes ({worker_limit_reason()})")
        return value

    return parse


def seed():
    return integer(0, SEED_MAX, "a seed")


def start():
    """A start-pose number (its upper bound is checked against the room: Room.start_pose)."""
    return integer(0, 10_000_000, "a start pose number")


def tcp_port():
    return integer(0, 65535, "a TCP port (0 picks a free one)")


def resolution(text: str) -> float:
    """Metres per pixel of a map image, in gpvac.sim.map_image.RESOLUTION_RANGE."""
    from gpvac.errors import RoomError
    from gpvac.sim.map_image import check_resolution

    try:
        value = float(text)
    except ValueError:
        value = text
    try:
        return check_resolution(value, text)
    except RoomError as err:
        raise argparse.ArgumentTypeError(str(err)) from None


def _check_name(text: str) -> Path:
    if "\x00" in text:
        raise argparse.ArgumentTypeError(f"{text!r}: a path cannot contain a NUL character")
    if not text:
        raise argparse.ArgumentTypeError("an empty path")
    path = Path(text)
    limit = _name_max(path)
    for part in path.parts:
        if len(os.fsencode(part)) > limit:
            raise argparse.ArgumentTypeError(f"{text[:60]}...: the name {part[:40]}... is "
                                             f"{len(os.fsencode(part))} bytes; names may be at most {limit}")
    if len(os.fsencode(text)) > 4000:
        raise argparse.ArgumentTypeError(f"{text[:60]}...: the path is longer than 4000 bytes")
    return path


def _name_max(path: Path) -> int:
    probe = path.parent
    while not probe.is_dir() and probe != probe.parent:
        probe = probe.parent
    try:
        return os.pathconf(probe if probe.is_dir() else ".", "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def _first_blocking_file(path: Path) -> Path | None:
    """The first ancestor of ``path`` that exists and is not a folder (None if none)."""
    for parent in reversed(path.parents):
        if parent.exists() and not parent.is_dir():
            return parent
    return None


def _output_place(text: str, check, what: str, folder: bool) -> Path:
    """The checks a file and a folder to write share: a usable name, no file standing where a
    folder must be (for a ``folder``, the path itself too), then ``check(path, what)`` from
    :mod:`gpvac.outputs`, its refusal turned into argparse's."""
    from gpvac.errors import OutputError

    path = _check_name(text)
    blocker = path if folder and path.exists() and not path.is_dir() else _first_blocking_file(path)
    if blocker is not None:
        raise argparse.ArgumentTypeError(f"{text}: {blocker} is a file, not a folder")
    if not folder:  # a file: its folder must exist, and it must not be a folder itself
        if not path.parent.is_dir():
            raise argparse.ArgumentTypeError(f"{text}: the folder {path.parent} does not exist; create it first")
        if path.is_dir():
            raise argparse.ArgumentTypeError(f"{text}: is a folder; give a file name")
    try:
        check(path, what)
    except OutputError as err:
        raise argparse.ArgumentTypeError(str(err)) from None
    return path


def check_output_file(text: str, option: str = "") -> Path:
    """A file to write: its folder exists and is writable storage, and the file is absent or a
    regular file (no folder, device, FIFO or link there); see :mod:`gpvac.outputs`."""
    from gpvac.outputs import check_output

    return _output_place(text, check_output, "output", folder=False)


def output_file(text: str) -> str:
    """argparse type: a file the command will write (see :func:`check_output_file`)."""
    check_output_file(text)
    return text


def output_png(text: str) -> str:
    """argparse type: a PNG picture to write; its name ends in .png (gpvac writes PNG only)."""
    if not text.lower().endswith(".png"):
        raise argparse.ArgumentTypeError(f"{text}: gpvac draws PNG pictures only; give a name ending "
                                         f"in .png (e.g. {Path(text).stem or 'picture'}.png)")
    return output_file(text)


def output_dir(text: str) -> str:
    """argparse type: a folder the command will create or fill; no file may stand in its way,
    and it must be on writable storage (not /proc, /sys, a read-only disk)."""
    from gpvac.outputs import check_folder

    _output_place(text, check_folder, "output folder", folder=True)
    return text


def input_files(*specs) -> list[str]:
    """The files among a command's inputs (program files, room files, configs): a room spec
    ``PLAN.png#room=K`` names ``PLAN.png``; names that are no file (built-in rooms) drop out."""
    found = []
    for spec in specs:
        if spec is None:
            continue
        text = str(spec).split("#", 1)[0]
        if text and os.path.isfile(text):
            found.append(text)
    return found


def check_outputs(outputs: dict, inputs) -> None:
    """Refuse (OutputError) an output (``{option: path}``) that is one of ``inputs`` (after
    resolving links) or another output of the same command."""
    from gpvac.errors import OutputError
    from gpvac.outputs import check_output, same_file

    seen: list[tuple[str, str]] = []
    for option, path in outputs.items():
        if path is None:
            continue
        try:
            check_output(path, f"{option} file", inputs=input_files(*inputs))
        except OutputError as err:
            raise OutputError(f"{option} {err}") from None
        for other, other_path in seen:
            if os.path.realpath(other_path) == os.path.realpath(path) or same_file(other_path, path):
                raise OutputError(f"{option} {path}: is also the {other} file; give each output its own name")
        seen.append((option, str(path)))


# -- the options several commands share: one definition each (type, metavar, default) --

def add_room(p, help: str, default: str | None = "empty_rectangle") -> None:
    """``--room ROOM``: a built-in room name, a room file or a room spec."""
    shown = f" (default: {default})" if default is not None else ""
    p.add_argument("--room", default=default, metavar="ROOM", help=help + shown)


def add_start(p, help: str = "start pose number in the room", default: int | None = 0) -> None:
    """``--start K``: a start-pose number (checked against the room when it is loaded)."""
    shown = f" (default: {default})" if default is not None else ""
    p.add_argument("--start", type=start(), default=default, metavar="K", help=help + shown)


def add_seed(p, help: str, default: int | None = 0) -> None:
    """``--seed S``: a seed from 0 to SEED_MAX."""
    shown = f" (default: {default})" if default is not None else ""
    p.add_argument("--seed", type=seed(), default=default, metavar="S", help=help + shown)


def add_json(p, help: str = "print one JSON object instead of text") -> None:
    """``--json``: machine-readable output on stdout."""
    p.add_argument("--json", action="store_true", help=help)


def add_model(p, help: str = "robot model") -> None:
    """``--model M``: a robot model by its command-line name (gpvac.robot.pioneer.models)."""
    from gpvac.robot.pioneer.models import DEFAULT_MODEL, MODELS

    p.add_argument("--model", default=DEFAULT_MODEL, choices=sorted(MODELS),
                   help=f"{help} (default: {DEFAULT_MODEL})")


def add_sonar_cone(p, help: str) -> None:
    """``--sonar-cone DEG``: a sonar beam's half-angle in degrees (None: the model's)."""
    p.add_argument("--sonar-cone", type=number(0, 90, hi_open=True, what="a half-angle in degrees"), default=None,
                   metavar="DEG", help=help + " (default: the model's beam, +-15 degrees; 0: one ray per transducer)")


def sonar_cone_rad(degrees: float | None) -> float | None:
    """``--sonar-cone``'s value in radians (None stays None: the model's beam)."""
    return None if degrees is None else math.radians(degrees)
