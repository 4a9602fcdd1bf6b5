"""A user's install: build the wheel, install it into a fresh venv, run gpvac from an empty folder.

The venv sees the test environment's packages (through a .pth file) but not this
checkout: the wheel is installed with ``--no-deps --no-index``, so the test is offline and
the installed gpvac must find its built-in rooms, programs and configs in the wheel itself.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_the_installed_package_is_the_wheel_not_the_checkout(installed):
    py, _, empty, env = installed
    out = subprocess.run([str(py), "-c", "import gpvac, gpvac.paths as p; print(gpvac.__file__); "
                          "print(p.PROJECT_ROOT); print(p.experiments_dir())"],
                         capture_output=True, text=True, cwd=empty, env=env, timeout=60)
    assert out.returncode == 0, out.stderr
    module, root, experiments = out.stdout.split("\n")[:3]
    assert "site-packages" in module and not module.startswith(str(ROOT))
    assert root == "None"
    assert experiments.endswith("gpvac/experiments") and "site-packages" in experiments


def test_rooms_evolve_and_run_work_from_an_empty_folder(installed):
    _, gpvac, empty, _ = installed
    listed = gpvac("rooms", "list", "--json")
    assert listed.returncode == 0, listed.stderr
    names = {row["room"] for row in json.loads(listed.stdout)}
    assert {"living_room", "bedroom", "empty_rectangle"} <= names

    evolved = gpvac("evolve", "quickstart", "--quiet", "--workers", "1", "--set", "run.generations=2",
                    "--set", "population.size=20", "--set", 'rooms.held_out=["bedroom"]')
    assert evolved.returncode == 0, evolved.stderr
    best = empty / "checkpoints" / "quickstart" / "best.json"
    assert best.is_file() and "best fitness" in evolved.stdout

    ran = gpvac("run", best, "--room", "living_room", "--json")
    assert ran.returncode == 0, ran.stderr
    assert 0 < json.loads(ran.stdout)["coverage"] <= 1
    shipped = gpvac("run", "north_south.txt", "--room", "bedroom")  # no such file here: the built-in program
    assert shipped.returncode == 0 and "vacuumed" in shipped.stdout, shipped.stderr
    missing = gpvac("run", "no_such_program.txt", "--room", "bedroom")
    assert missing.returncode == 2 and "gpvac: error:" in missing.stderr
