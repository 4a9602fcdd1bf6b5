"""The same evaluation on a dask.distributed LocalCluster (loopback only) gives the same run."""

import os

import pytest

from gpvac.evolve import evolve, load_config

distributed = pytest.importorskip("distributed")

TINY = """
[run]
name = "tiny"
seed = 8
generations = 3

[population]
size = 40
init_max_height = 4

[rooms]
train = ["empty_rectangle", "bedroom"]
held_out = ["narrow_gap"]

[fitness]
sensor_noise = 0.03

[parallel]
workers = 2
"""


def rows(run_dir):
    return [line.rsplit(",", 1)[0] for line in (run_dir / "logbook.csv").read_text().splitlines()]


@pytest.fixture
def environ_kept():
    """A LocalCluster writes OPENBLAS_NUM_THREADS=1, PYTHONHASHSEED and more into the
    environment of the process that starts it; later tests' subprocesses must not inherit them."""
    saved = dict(os.environ)
    yield
    os.environ.clear()
    os.environ.update(saved)


def test_dask_local_cluster_equals_the_local_run(tmp_path, environ_kept):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY)
    local = evolve(load_config(path, ["parallel.workers=1"]), tmp_path / "local", quiet=True)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        address = cluster.scheduler_address
        assert address.startswith("tcp://127.0.0.1:")
        remote = evolve(load_config(path, ["parallel.backend=dask", f"parallel.address={address}"]),
                        tmp_path / "dask", quiet=True)
    assert rows(tmp_path / "local") == rows(tmp_path / "dask")
    assert remote.best == local.best
    assert (tmp_path / "local" / "best.json").read_bytes() == (tmp_path / "dask" / "best.json").read_bytes()


def test_unreachable_scheduler_is_a_clear_error(tmp_path, monkeypatch):
    from gpvac.errors import GpvacError
    from gpvac.evolve.evaluation import pool as parallel

    monkeypatch.setattr(parallel, "DASK_CONNECT_TIMEOUT", 1)  # nothing listens on port 9

    path = tmp_path / "tiny.toml"
    path.write_text(TINY.replace("generations = 3", "generations = 0"))
    cfg = load_config(path, ["parallel.backend=dask", "parallel.address=tcp://127.0.0.1:9"])
    with pytest.raises(GpvacError, match="cannot reach the dask scheduler"):
        evolve(cfg, tmp_path / "x", quiet=True)
