"""Shared test settings: where the shared maps are, Ctrl-C for the processes the tests start,
and a helper to run the CLI."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# A suite started in the background of a non-interactive shell (``cmd &``, nohup, some CI
# runners) inherits SIGINT ignored, and so would every process it starts: the tests that
# press Ctrl-C on a real gpvac (a run that checkpoints, an emulator that stops) would then
# wait for nothing. A handler (unlike "ignored") is reset to the default at exec, so the
# processes started below get an ordinary Ctrl-C whatever shell started the suite.
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def run_cli():
    """Run ``python -m gpvac ...`` in a real subprocess; returns CompletedProcess."""

    def run(*args, timeout=120, cwd=None, check=False):
        env = dict(os.environ)
        env.setdefault("PYTHONUNBUFFERED", "1")
        proc = subprocess.run([sys.executable, "-m", "gpvac", *map(str, args)], capture_output=True,
                              text=True, timeout=timeout, cwd=cwd or ROOT, env=env)
        if check and proc.returncode != 0:
            raise AssertionError(f"gpvac {' '.join(map(str, args))} failed ({proc.returncode}):\n{proc.stderr}")
        return proc

    return run
