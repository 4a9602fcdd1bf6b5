"""numba's cache folder follows the kernels' sources, so a changed callee cannot leave stale code."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from gpvac._numba_cache import sources_digest

SCRIPT = """
import os
import numpy as np
import gpvac
from gpvac.primitives.encode import tree_height  # a small cached kernel
print(os.environ.get("NUMBA_CACHE_DIR"))
tree_height(np.zeros(1, dtype=np.int64), np.zeros(1, dtype=np.int64))
"""


def _tree(root: Path) -> None:
    for rel in ("body.py", "sim/kernel.py", "robot/behaviors/constants.py", "cli/main.py"):
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text("X = 1\n")


def test_a_change_to_any_source_a_kernel_reaches_moves_the_cache_folder(tmp_path):
    _tree(tmp_path)
    before = sources_digest(tmp_path)
    assert sources_digest(tmp_path) == before
    later = time.time() + 5
    os.utime(tmp_path / "cli" / "main.py", (later, later))  # the CLI holds no kernel
    assert sources_digest(tmp_path) == before
    for rel in ("robot/behaviors/constants.py", "body.py", "sim/kernel.py"):
        os.utime(tmp_path / rel, (later, later))
        assert sources_digest(tmp_path) != before, rel
        before = sources_digest(tmp_path)
    (tmp_path / "sim" / "kernel.py").write_text("X = 22\n")  # same time, other size
    os.utime(tmp_path / "sim" / "kernel.py", (later, later))
    assert sources_digest(tmp_path) != before


def _run(env):
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-800:]
    return done.stdout.strip().splitlines()[-1]


def test_the_kernels_compile_into_the_folder_of_their_sources(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "GPVAC_NUMBA_CACHE_DIR")}
    env["XDG_CACHE_HOME"] = str(tmp_path)
    folder = Path(_run(env))
    assert folder.parent == tmp_path / "gpvac" / "numba" and folder.name == sources_digest()
    assert list(folder.rglob("*.nbi")), "numba wrote no cache index into the keyed folder"
    # a folder the user names is theirs; one a gpvac parent set is recomputed for this tree
    mine = tmp_path / "mine"
    assert _run(dict(env, NUMBA_CACHE_DIR=str(mine))) == str(mine)
    inherited = dict(env, NUMBA_CACHE_DIR="/elsewhere", GPVAC_NUMBA_CACHE_DIR="/elsewhere")
    assert _run(inherited) == str(folder)
