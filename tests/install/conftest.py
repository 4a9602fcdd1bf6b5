"""The installed wheel, built once per session and shared by the install tests."""

from __future__ import annotations

import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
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

    def gpvac(*args, timeout=240, cwd=empty):
        return subprocess.run([str(env_dir / "bin" / "gpvac"), *map(str, args)], capture_output=True,
                              text=True, timeout=timeout, cwd=cwd, env=env)

    return py, gpvac, empty, env
