"""Neuroevolution runs ([genome] kind = "network"): config checks, the same bytes with any
worker count, and a real run killed with SIGKILL then resumed ends as if left alone."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gpvac.errors import ConfigError
from gpvac.evolve import load_config
from gpvac.evolve.neuro import evolve_network, list_checkpoints

ROOT = Path(__file__).resolve().parents[2]
TINY = """
[run]
name = "tiny-neuro"
seed = 3
generations = {generations}
[checkpoint]
keep = 2
[population]
size = 6
[selection]
tournament_size = 2
[genome]
kind = "network"
hidden = 3
[fitness]
primitive_set = "vacuum-3"
function = "auc"
world = "robot"
robot_minutes = {minutes}
robot_bump_penalty = 0.01
[rooms]
train = ["empty_rectangle", "living_room"]
held_out = ["bedroom"]
[parallel]
workers = 1
"""


def config_file(tmp_path, generations=3, minutes=0.3) -> Path:
    path = tmp_path / "tiny.toml"
    path.write_text(TINY.format(generations=generations, minutes=minutes))
    return path


def gpvac(*args, wait=True, **env_vars):
    env = dict(os.environ, PYTHONPATH=str(ROOT), **env_vars)
    cmd = [sys.executable, "-m", "gpvac", *args]
    if wait:
        return subprocess.run(cmd, cwd=str(ROOT), env=env, capture_output=True, text=True, timeout=300)
    return subprocess.Popen(cmd, cwd=str(ROOT), env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_a_network_genome_needs_the_robot_world(tmp_path):
    path = config_file(tmp_path)
    with pytest.raises(ConfigError, match=r'\[genome\] kind = "network" .* needs \[fitness\] world = "robot"'):
        load_config(path, ["fitness.world=grid"])
    with pytest.raises(ConfigError, match=r"\[genome\] kind = 'neat'|kind"):
        load_config(path, ["genome.kind=neat"])


def test_gp_configs_read_as_before():
    text = load_config(ROOT / "experiments" / "situated-vacuum3.toml").toml_text()
    assert "[genome]" not in text  # a GP run's config.toml and checkpoints are unchanged


def test_same_seed_same_bytes_with_one_or_two_workers(tmp_path):
    cfg = load_config(config_file(tmp_path))
    one = evolve_network(cfg, tmp_path / "one", quiet=True)
    two = evolve_network(cfg.replace("parallel", workers=2), tmp_path / "two", quiet=True)
    assert one.best == two.best and len(one.best["weights"]) == 18 * 3 + 3 + 9 + 2 * 3 + 2
    assert (tmp_path / "one" / "best.json").read_bytes() == (tmp_path / "two" / "best.json").read_bytes()
    last = list_checkpoints(tmp_path / "one")[0].name
    assert (tmp_path / "one" / last).read_bytes() == (tmp_path / "two" / last).read_bytes()


def test_same_bytes_with_one_or_two_blas_threads(tmp_path):
    # With two OpenBLAS threads the covariance's eigendecomposition rounds otherwise than with
    # one: a run's floats followed the machine's cores (and a dask LocalCluster, which sets
    # OPENBLAS_NUM_THREADS=1 in the process that starts it, made a resumed run differ).
    path = config_file(tmp_path, generations=10, minutes=0.2)
    evolve_network(load_config(path), tmp_path / "here", quiet=True)
    for threads in ("1", "2"):
        res = gpvac("evolve", str(path), "--out", str(tmp_path / threads), "--quiet", OPENBLAS_NUM_THREADS=threads)
        assert res.returncode == 0, res.stderr
        assert (tmp_path / threads / "best.json").read_bytes() == (tmp_path / "here" / "best.json").read_bytes()


def timeless(run_dir: Path):
    return [line.rsplit(",", 1)[0] for line in (run_dir / "logbook.csv").read_text().splitlines()]


def test_sigkill_then_resume_ends_as_the_run_left_alone(tmp_path):
    path = config_file(tmp_path, generations=40, minutes=0.5)
    ref = tmp_path / "ref"
    evolve_network(load_config(path), ref, quiet=True)
    run = tmp_path / "run"
    proc = gpvac("evolve", str(path), "--out", str(run), "--quiet", wait=False)
    end = time.monotonic() + 120
    while time.monotonic() < end:
        found = list_checkpoints(run) if run.is_dir() else []
        if found and int(found[0].stem.split("-")[1]) >= 3:
            break
        if proc.poll() is not None:
            pytest.fail(f"run ended before it could be killed: {proc.communicate()}")
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    killed_at = int(list_checkpoints(run)[0].stem.split("-")[1])
    assert killed_at < 40
    res = gpvac("resume", str(run), "--quiet")
    assert res.returncode == 0, res.stderr
    assert (run / "best.json").read_bytes() == (ref / "best.json").read_bytes()
    name = list_checkpoints(ref)[0].name
    assert (run / name).read_bytes() == (ref / name).read_bytes()
    assert timeless(run) == timeless(ref)


def test_resume_refuses_a_result_deciding_change(tmp_path):
    path = config_file(tmp_path, generations=1, minutes=0.2)
    run = tmp_path / "run"
    evolve_network(load_config(path), run, quiet=True)
    res = gpvac("resume", str(run), "--set", "genome.hidden=5", "--generations", "2")
    assert res.returncode == 2 and "Traceback" not in res.stderr
    assert res.stderr.startswith("gpvac: error: --set genome.hidden=5: only [parallel] and [checkpoint]")
    res = gpvac("resume", str(run), "--generations", "2", "--quiet")
    assert res.returncode == 0, res.stderr
    assert list_checkpoints(run)[0].name == "network-000002.json"
