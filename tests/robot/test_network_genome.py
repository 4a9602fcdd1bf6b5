"""The network genome: its shape, its checks, and a best.json that gpvac simulate runs or refuses."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gpvac.errors import GpvacError
from gpvac.robot.network import NetworkShape, genome_dict, genome_from_dict
from gpvac.robot.strategies import build_strategy
from gpvac.sim.continuous import PIONEER1_BODY

ROOT = Path(__file__).resolve().parents[2]


def test_pioneer_network_has_the_documented_inputs_and_weights():
    shape = NetworkShape.for_body(PIONEER1_BODY, 8, True)
    assert shape.inputs == 7 + 8 + 3
    assert shape.n_weights == 8 * 18 + 8 + 8 * 8 + 2 * 8 + 2 == 234
    assert NetworkShape.for_body(PIONEER1_BODY, 8, False).n_weights == 234 - 64


def test_genome_round_trips_exactly_and_wrong_lengths_are_refused():
    shape = NetworkShape(18, 4, True)
    w = np.random.default_rng(0).normal(size=shape.n_weights)
    back_shape, back = genome_from_dict(json.loads(json.dumps(genome_dict(shape, w))))
    assert back_shape == shape and np.array_equal(back, w)
    entry = genome_dict(shape, w)
    entry["weights"] = entry["weights"][:-1]
    with pytest.raises(GpvacError, match=r"best.json: genome: 101 weights, but a recurrent 18-4-2 network needs 102"):
        genome_from_dict(entry, "best.json: genome")
    entry = genome_dict(shape, w)
    entry["weights"][3] = float("nan")
    with pytest.raises(GpvacError, match="finite"):
        genome_from_dict(entry)


def write_best(path: Path, shape: NetworkShape, weights) -> Path:
    path.write_text(json.dumps({"format": "gpvac-best", "version": 1, "genome": genome_dict(shape, weights)}))
    return path


def test_a_network_best_json_is_a_strategy(tmp_path):
    shape = NetworkShape.for_body(PIONEER1_BODY, 3, False)
    path = write_best(tmp_path / "best.json", shape, np.zeros(shape.n_weights))
    plan = build_strategy(str(path))
    assert plan.localizer is None and "feed-forward 18-3-2" in plan.label


def gpvac(*args):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "gpvac", *args], cwd=str(ROOT), env=env,
                          capture_output=True, text=True, timeout=120)


def test_simulate_runs_a_network_and_refuses_a_short_genome(tmp_path):
    shape = NetworkShape.for_body(PIONEER1_BODY, 4, True)
    w = np.random.default_rng(5).normal(0, 0.7, shape.n_weights)
    good = write_best(tmp_path / "best.json", shape, w)
    res = gpvac("simulate", str(good), "--room", "bedroom", "--minutes", "0.5", "--json")
    assert res.returncode == 0, res.stderr
    assert json.loads(res.stdout)["coverage"] > 0
    bad = tmp_path / "short.json"
    data = json.loads(good.read_text())
    data["genome"]["weights"] = data["genome"]["weights"][:50]
    bad.write_text(json.dumps(data))
    res = gpvac("simulate", str(bad), "--room", "bedroom", "--minutes", "0.5")
    assert res.returncode == 2
    err = res.stderr.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gpvac: error: ") and "50 weights" in err[0] and "needs 102" in err[0]
    assert "Traceback" not in res.stderr
