"""Every example of every ``--help``, run from the installed wheel in an empty folder.

The examples are read from the help texts themselves (each line ``  gpvac ...`` of an
``examples:`` section), so a new example is tested the day it is written. The Quick start's
``gpvac evolve quickstart`` and a small ``gpvac effort`` run first, in one empty folder, whose
run folders later examples read; then every other example runs in a copy of that folder of its
own, ``WORKERS`` at a time (the robot examples last, when no emulator of an example is serving
the port they must find unserved). Each one must either finish with exit 0
or, if it is a long job (a paper-scale run, an emulator that serves until Ctrl-C), still be
running without an error line after ``BUDGET_S`` seconds, and then stop within ``STOP_S``
seconds of a Ctrl-C. Examples that talk to a robot on a
port no empty folder has (a serial device, a pty of an emulator started elsewhere, a TCP
port nobody serves) must give the one-line error that names the port (``robot drive``, which
needs a keyboard, says that it needs a terminal).
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import time
from concurrent.futures import ThreadPoolExecutor

import pytest

pytestmark = pytest.mark.slow

#: Seconds an example may run before a long one counts as started well (and is stopped).
BUDGET_S = 12
#: Examples run at once (each in its own folder): most of the time goes to long examples that
#: wait out BUDGET_S, and three of them at a time keep two cores busy.
WORKERS = 3
#: Seconds a long example may take to stop after Ctrl-C (a run writes its checkpoint first).
STOP_S = 30
#: Commands whose examples connect to a robot (real, MobileSim, or an emulator elsewhere).
ROBOT_COMMANDS = ("robot", "deploy")
#: Examples run to their end before the others, which read the folders they write.
PREPARE = ("gpvac evolve quickstart", "gpvac effort --runs 4 lawnmower --out checkpoints/lawnmower-runs --jobs 2")
#: Every command and sub-command with a --help of its own.
COMMANDS = ("", "rooms", "rooms list", "rooms show", "run", "evolve", "resume", "robot", "robot info",
            "robot drive", "emulate", "simulate", "deploy", "compare", "effort", "study")


def _examples(gpvac) -> list[str]:
    found: list[str] = []
    for command in COMMANDS:
        out = gpvac(*command.split(), "--help").stdout
        for line in out.splitlines():
            if line.startswith("  gpvac "):
                example = re.split(r"\s{2,}", line.strip())[0]  # drop the comment beside it
                if example not in found:
                    found.append(example)
    return found


def _run(example: str, cwd, env) -> tuple[int | None | str, str]:
    """(exit code, or None if still running after BUDGET_S, or "killed" if it then did not stop
    on Ctrl-C; stderr) of one example in a shell."""
    proc = subprocess.Popen(["bash", "-c", example], cwd=cwd, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        _, err = proc.communicate(timeout=BUDGET_S)
        return proc.returncode, err
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGINT)  # Ctrl-C: a run checkpoints, an emulator stops
        try:
            _, err = proc.communicate(timeout=STOP_S)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            _, err = proc.communicate()
            return "killed", err
        return None, err


def test_every_help_example_works_from_the_wheel(installed, tmp_path):
    py, gpvac, _, env = installed
    empty = tmp_path / "prepared"  # a folder of its own: the other install tests start from an empty one too
    empty.mkdir()
    env = dict(env, PATH=f"{py.parent}{os.pathsep}{env.get('PATH', '')}")
    examples = _examples(gpvac)
    assert len(examples) >= 40, examples
    for first in PREPARE:  # the examples whose folders later ones read: run to the end first
        assert first in examples, first
        done = gpvac(*first.split()[1:], timeout=600, cwd=empty)
        assert done.returncode == 0, f"{first}: {done.stderr[-600:]}"
        examples.remove(first)
    t0 = time.monotonic()
    robot = [e for e in examples if e.split()[1] in ROBOT_COMMANDS]
    others = [e for e in examples if e not in robot]
    folders = {}
    for i, example in enumerate(examples):  # each example starts from the prepared folder
        folders[example] = shutil.copytree(empty, tmp_path / f"example-{i:02d}")
    with ThreadPoolExecutor(WORKERS) as pool:
        results = list(pool.map(lambda e: (e, *_run(e, folders[e], env)), others))
        results += list(pool.map(lambda e: (e, *_run(e, folders[e], env)), robot))  # emulators stopped
    failures = []
    for example, code, err in results:
        errors = [line for line in err.splitlines() if line.startswith("gpvac: error:")]
        if code == "killed":
            failures.append(f"{example}: still running {STOP_S} s after Ctrl-C\n{err[-400:]}")
        elif "Traceback" in err:
            failures.append(f"{example}: traceback\n{err[-600:]}")
        elif example in robot:
            port = example.split("--port ")[1].split()[0]
            if not (code == 2 and len(errors) == 1 and (port in errors[0] or "terminal" in errors[0])):
                failures.append(f"{example}: wanted the one error line naming {port}, got exit {code}: {err[-300:]}")
        elif errors or code not in (0, None):
            failures.append(f"{example}: exit {code}: {err.strip()[-400:]}")
    assert not failures, "\n\n".join(failures)
    assert time.monotonic() - t0 < 60 * 15
