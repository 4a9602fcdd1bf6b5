"""Reading what a user points at, within bounds: the one reader every loader uses.

Rules:

* Only **regular files** are read. A folder, a FIFO, a socket or a device (``/dev/zero``)
  is refused before it is opened, so nothing blocks and nothing is read without end.
* A file is read up to a **size limit** per kind (``TEXT_LIMIT`` for configs, programs,
  rooms and best.json; a larger one for checkpoints); a larger file is refused, naming the
  limit. The limit is checked on the size the file reports and again on what was read.
* **JSON and TOML** are parsed with a nesting bound: text nested deeper than
  ``MAX_NESTING`` is refused (Python's parsers would recurse until ``RecursionError``).
* **Memory guards**: :func:`check_memory` refuses work whose estimated memory exceeds the
  budget (``GPVAC_MEMORY_LIMIT`` in GiB, default the smaller of 4 GiB and half the machine),
  saying what needs it, how much, and what to change.

Every refusal is the caller's :class:`~gpvac.errors.GpvacError` subclass, naming the file.
"""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

from gpvac.errors import GpvacError
from gpvac.outputs import file_kind, named_path

MiB = 1 << 20
GiB = 1 << 30
#: Largest text input (config, program, room, best.json, map YAML): 16 MiB.
TEXT_LIMIT = 16 * MiB
#: Largest checkpoint: 512 MiB (a ten-million-program population would still fit).
CHECKPOINT_LIMIT = 512 * MiB
#: Deepest nesting of brackets/braces accepted in JSON and TOML input.
MAX_NESTING = 200


def _size_text(n: int) -> str:
    return f"{n / GiB:.1f} GiB" if n >= GiB else f"{n / MiB:.1f} MiB" if n >= MiB else f"{n} bytes"


def check_regular_file(path: str | Path, what: str, error: type[GpvacError], limit: int | None = TEXT_LIMIT) -> int:
    """Refuse unless ``path`` is a regular file of at most ``limit`` bytes; its size."""
    path = named_path(path, error)
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise error(f"{path}: no such {what}") from None
    except OSError as err:
        raise error(f"{path}: cannot read the {what}: {err.strerror or err}") from None
    if not stat.S_ISREG(st.st_mode):
        raise error(f"{path}: is {file_kind(st.st_mode)}, not a {what} file; give a regular file")
    if limit is not None and st.st_size > limit:
        raise error(f"{path}: is {_size_text(st.st_size)}; a {what} may be at most {_size_text(limit)}")
    return st.st_size


def read_bytes(path: str | Path, what: str, error: type[GpvacError], limit: int = TEXT_LIMIT) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes (see the module rules)."""
    path = Path(path)
    check_regular_file(path, what, error, limit)
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as fh:
            if not stat.S_ISREG(os.fstat(fh.fileno()).st_mode):  # swapped since the check
                raise error(f"{path}: is not a regular {what} file")
            data = fh.read(limit + 1)
    except OSError as err:
        raise error(f"{path}: cannot read the {what}: {err.strerror or err}") from None
    if len(data) > limit:
        raise error(f"{path}: is larger than {_size_text(limit)}, the most a {what} may be")
    return data


def read_text(path: str | Path, what: str, error: type[GpvacError], limit: int = TEXT_LIMIT) -> str:
    """The UTF-8 text of a regular file of at most ``limit`` bytes."""
    data = read_bytes(path, what, error, limit)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise error(f"{path}: not a UTF-8 text {what} (byte {err.start} is not UTF-8)") from None


def nesting_depth(text: str) -> int:
    """The deepest bracket/brace nesting of JSON/TOML text, strings skipped (an upper bound)."""
    depth = deepest = 0
    in_str = None
    escaped = False
    for ch in text:
        if in_str:
            if escaped:
                escaped = False
            elif ch == "\\" and in_str == '"':
                escaped = True
            elif ch == in_str:
                in_str = None
        elif ch in "\"'":
            in_str = ch
        elif ch in "[{":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > MAX_NESTING:
                    return deepest
        elif ch in "]}":
            depth -= 1
        elif ch == "\n" and in_str is None:
            pass
    return deepest


def _check_nesting(text: str, source: str, what: str, error: type[GpvacError]) -> None:
    if text.count("[") + text.count("{") > MAX_NESTING and nesting_depth(text) > MAX_NESTING:
        raise error(f"{source}: the {what} is nested more than {MAX_NESTING} levels deep "
                    f"(brackets/braces); gpvac files are nested only a few levels")


def parse_json(text: str, source: str, what: str, error: type[GpvacError]):
    """``json.loads`` with the nesting bound; every failure is ``error`` naming ``source``."""
    _check_nesting(text, source, what, error)
    try:
        return json.loads(text)
    except RecursionError:
        raise error(f"{source}: the {what} is nested too deeply") from None
    except ValueError as err:
        raise error(f"{source}: not valid JSON ({err})") from None


def load_json(path: str | Path, what: str, error: type[GpvacError], limit: int = TEXT_LIMIT):
    """The parsed JSON of a bounded regular file."""
    return parse_json(read_text(path, what, error, limit), str(path), what, error)


def parse_toml(text: str, source: str, what: str, error: type[GpvacError]) -> dict:
    import tomllib

    _check_nesting(text, source, what, error)
    try:
        return tomllib.loads(text)
    except RecursionError:
        raise error(f"{source}: the {what} is nested too deeply") from None
    except tomllib.TOMLDecodeError as err:
        raise error(f"{source}: not valid TOML: {err}") from None


# ---------------------------------------------------------------------- memory guards
def memory_budget() -> int:
    """Bytes one gpvac command may plan to use: ``GPVAC_MEMORY_LIMIT`` GiB, else
    min(4 GiB, half of the machine's memory)."""
    env = os.environ.get("GPVAC_MEMORY_LIMIT")
    if env:
        try:
            value = float(env)
        except ValueError:
            value = float("nan")
        if value > 0 and value < 1e6:
            return int(value * GiB)
        raise GpvacError(f"GPVAC_MEMORY_LIMIT={env!r}: must be a positive number of GiB, e.g. 8")
    try:
        phys = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # pragma: no cover - non-POSIX
        phys = 8 * GiB
    return int(min(4 * GiB, phys // 2))


def check_memory(need: float, what: str, advice: str, error: type[GpvacError]) -> None:
    """Refuse when ``need`` bytes (an estimate) exceed :func:`memory_budget`."""
    budget = memory_budget()
    if need > budget:
        raise error(f"{what} would need about {_size_text(int(min(need, 2**62)))} of memory, more than "
                    f"the {_size_text(budget)} gpvac allows itself (GPVAC_MEMORY_LIMIT=GiB raises it); {advice}")


# ---------------------------------------------------------------------- worker counts
#: Memory a local worker process is planned with (Python, numpy, numba and its kernels, rooms).
WORKER_MEMORY = 256 * MiB
#: Local processes per core at most: more only queue for the same cores.
WORKERS_PER_CORE = 4


def machine_cores() -> int:
    """The cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # pragma: no cover - non-Linux
        return max(1, os.cpu_count() or 1)


def worker_limit() -> int:
    """The most local processes one gpvac command starts: ``WORKERS_PER_CORE`` per core, and
    no more than the memory budget (:func:`memory_budget`) holds at ``WORKER_MEMORY`` each.
    The one bound for ``[parallel] workers``, ``--workers`` and ``--jobs``."""
    return max(1, min(WORKERS_PER_CORE * machine_cores(), memory_budget() // WORKER_MEMORY))


def worker_limit_reason() -> str:
    """Why :func:`worker_limit` is what it is, in words (for refusals)."""
    cores, by_memory = machine_cores(), memory_budget() // WORKER_MEMORY
    if WORKERS_PER_CORE * cores <= by_memory:
        return f"{WORKERS_PER_CORE} per core on this machine's {cores} cores"
    return (f"what {_size_text(memory_budget())} of memory holds at {_size_text(WORKER_MEMORY)} a process "
            f"(GPVAC_MEMORY_LIMIT=GiB raises it)")
