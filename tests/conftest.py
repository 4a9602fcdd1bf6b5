"""Shared test settings: where the shared maps are, and a helper to run the CLI."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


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
