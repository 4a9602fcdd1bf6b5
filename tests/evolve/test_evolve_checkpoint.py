"""Checkpoints: JSON text, rotation, corrupt files skipped, incompatible ones and foreign runs refused."""

import json

import pytest

from gpvac.errors import CheckpointError, ConfigError
from gpvac.evolve import evolve, latest_checkpoint, list_checkpoints, resume

from _tiny import edit_newest, tiny_config


def tiny(tmp_path, *overrides):
    return tiny_config(tmp_path, "run.seed=2", "run.generations=6", "population.size=30", *overrides)


def gens(run_dir):
    return [int(p.stem.split("-")[1]) for p in list_checkpoints(run_dir)]


def test_checkpoints_rotate_and_are_plain_json(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path), run, quiet=True)
    assert gens(run) == [6, 5, 4]
    data = json.loads((run / "checkpoint-000006.json").read_text())
    assert data["format"] == "gpvac-checkpoint" and data["version"] == 1
    assert data["generation"] == 6 and data["primitive_set"] == "vacuum-1"
    assert len(data["population"]) == 30 and all(isinstance(t, str) for t, _ in data["population"])
    assert data["hall_of_fame"] and len(data["logbook"]) == 7
    assert set(data["random_state"]) == {"python", "numpy"}
    assert data["config"]["population"]["size"] == 30
    assert not list(run.glob(".*tmp*"))


def test_every_n_generations_and_always_the_last(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "checkpoint.every=4", "checkpoint.keep=5"), run, quiet=True)
    assert gens(run) == [6, 4, 0]


def test_corrupt_newest_checkpoint_is_skipped_with_a_warning(tmp_path):
    ref, run = tmp_path / "ref", tmp_path / "run"
    evolve(tiny(tmp_path), ref, quiet=True)
    evolve(tiny(tmp_path, "run.generations=4"), run, quiet=True)
    newest = run / "checkpoint-000004.json"
    newest.write_bytes(newest.read_bytes()[: len(newest.read_bytes()) // 2])  # truncated
    with pytest.warns(RuntimeWarning, match="checkpoint-000004.json"):
        ck = latest_checkpoint(run)
    assert ck.state.generation == 3
    with pytest.warns(RuntimeWarning):
        resume(run, generations=6, quiet=True)
    assert json.loads((run / "best.json").read_text()) == json.loads((ref / "best.json").read_text())


def test_no_valid_checkpoint_is_an_error(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "run.generations=1"), run, quiet=True)
    for p in list_checkpoints(run):
        p.write_text("{not json")
    with pytest.warns(RuntimeWarning), pytest.raises(CheckpointError, match="no valid checkpoint"):
        resume(run, quiet=True)
    with pytest.raises(CheckpointError, match="no checkpoint"):
        resume(tmp_path, quiet=True)


def test_incompatible_checkpoint_version_is_refused(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "run.generations=1"), run, quiet=True)
    edit_newest(run, lambda d: d.update(version=99))
    with pytest.raises(CheckpointError, match="format version 99"):
        resume(run, quiet=True)


def test_other_primitive_set_is_refused(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "run.generations=1"), run, quiet=True)
    edit_newest(run, lambda d: d.update(primitive_set="vacuum-2"))
    with pytest.raises(CheckpointError, match="written for primitive set vacuum-2"):
        resume(run, generations=3, quiet=True)


def test_changed_settings_in_the_run_folder_are_refused(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "run.generations=1"), run, quiet=True)
    saved = run / "config.toml"
    saved.write_text(saved.read_text().replace("size = 30", "size = 31"))
    with pytest.raises(CheckpointError, match="population.size"):
        resume(run, generations=3, quiet=True)
    # settings that do not change results may change
    saved.write_text(saved.read_text().replace("size = 31", "size = 30").replace("workers = 1", "workers = 2"))
    assert resume(run, generations=2, quiet=True).generation == 2


def test_program_text_in_a_checkpoint_is_parsed_never_run(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "run.generations=1"), run, quiet=True)
    edit_newest(run, lambda d: d["population"].__setitem__(0, ["__import__('os').system('touch pwned')", 0.5]))
    # the bad checkpoint is skipped for the older valid one (generation 0)
    with pytest.warns(RuntimeWarning, match="do not parse"):
        assert resume(run, generations=3, quiet=True).generation == 3
    assert not (tmp_path / "pwned").exists()


def test_a_folder_holding_a_different_run_is_refused(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "run.generations=1"), run, quiet=True)
    with pytest.raises(ConfigError, match=r"holds a different run.*population\.size.*--force"):
        evolve(tiny(tmp_path, "run.generations=1", "population.size=20"), run, quiet=True)
    # the same settings start the same run again; --force overwrites a different one
    assert evolve(tiny(tmp_path, "run.generations=1", "parallel.workers=2"), run, quiet=True).generation == 1
    evolve(tiny(tmp_path, "run.generations=1", "population.size=20"), run, force=True, quiet=True)
    assert json.loads(list_checkpoints(run)[0].read_text())["config"]["population"]["size"] == 20
    assert gens(run) == [1, 0]


def test_resume_of_a_finished_run_extends_it(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "run.generations=2"), run, quiet=True)
    assert resume(run, quiet=True).generation == 2  # nothing left to do: outputs rewritten
    with pytest.raises(ConfigError, match="already reached generation 2"):
        resume(run, generations=1, quiet=True)
    assert resume(run, generations=4, quiet=True).generation == 4
    assert "generations = 4" in (run / "config.toml").read_text()
