"""A robot run's cold start: a numba cache warm for the grid kernels alone is cold for the
situated kernel, so the workers compile it while the parent stays free (and a Ctrl-C in
that first minute ends the run at once, instead of after the parent's own compile)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

ASK = """
from gpvac.evolve.evaluation.worker_tasks import evaluation_kernels_cached
print(evaluation_kernels_cached("vacuum"), evaluation_kernels_cached("vacuum", robot=True))
"""


def _index(kernel) -> Path:
    return Path(kernel._cache._cache_file._index_path)


def test_a_cache_warm_for_the_grid_alone_is_a_cold_start_for_a_robot_run(tmp_path):
    from numba.core import config

    from gpvac.evolve.evaluation.worker_tasks import evaluation_kernels_cached, prepare
    from gpvac.robot.situated import SITUATED_KERNELS
    from gpvac.sim.evaluate import NOISE_FREE_KERNELS

    prepare(None)  # the grid kernels are in this process's cache now
    assert evaluation_kernels_cached("vacuum")
    # a cache folder holding the grid kernels' index files and nothing else
    cache = Path(config.CACHE_DIR)
    for kernel in NOISE_FREE_KERNELS:
        assert _index(kernel).is_file()
        target = tmp_path / _index(kernel).relative_to(cache)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(_index(kernel), target)
    assert not (tmp_path / _index(SITUATED_KERNELS[0]).relative_to(cache)).exists()
    env = {k: v for k, v in os.environ.items() if k != "GPVAC_NUMBA_CACHE_DIR"}
    env["NUMBA_CACHE_DIR"] = str(tmp_path)  # a folder the user names is used as it is
    done = subprocess.run([sys.executable, "-c", ASK], capture_output=True, text=True, timeout=300, env=env)
    assert done.returncode == 0, done.stderr[-800:]
    assert done.stdout.split() == ["True", "False"]
