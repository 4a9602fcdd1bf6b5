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
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    base = tmp_path_factory.mktemp("wheel")
    dist = base / "dist"
    build = subprocess.run([sys.executable, "-m", "pip", "wheel", str(ROOT), "--no-deps", "--no-index",
                            "--no-build-isolation", "-q", "-w", str(dist)],
                           capture_output=True, text=True, timeout=300, cwd=base)
    assert build.returncode == 0, build.stderr
    wheels = list(dist.glob("gpvac-*.whl"))
    assert len(wheels) == 1, wheels
    env_dir = base / "venv"
    venv.EnvBuilder(system_site_packages=True, with_pip=False, symlinks=True).create(env_dir)
    py = env_dir / "bin" / "python"
    # the dependencies come from the test environment's site-packages (a plain path line in a
    # .pth file: that folder's own .pth files, e.g. an editable gpvac, are not run)
    inner = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                           capture_output=True, text=True, timeout=60).stdout.strip()
    outer = [p for p in sys.path if p.endswith("site-packages") and Path(p).is_dir() and p != inner]
    (Path(inner) / "gpvac_test_deps.pth").write_text("\n".join(outer) + "\n", encoding="utf-8")
    install = subprocess.run([str(py), "-m", "pip", "install", "--no-deps", "--no-index", "-q",
                              "--ignore-installed", str(wheels[0])],
                             capture_output=True, text=True, timeout=300)
    assert install.returncode == 0, install.stderr
    empty = base / "empty"
    empty.mkdir()
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "GPVAC_EXPERIMENTS", "GPVAC_IPA_MAPS")}
    env["MPLBACKEND"] = "Agg"

    def gpvac(*args, timeout=240):
        return subprocess.run([str(env_dir / "bin" / "gpvac"), *map(str, args)], capture_output=True,
                              text=True, timeout=timeout, cwd=empty, env=env)

    return py, gpvac, empty, env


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
    shipped = gpvac("run", "north_south.txt", "--room", "bedroom")
    assert shipped.returncode == 2 and "gpvac: error:" in shipped.stderr  # not a file here
