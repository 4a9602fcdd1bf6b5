"""Never lose a run or a user's file: checkpoints proven before a resume trusts them, one
process per run folder, a full disk, workers that outlive a killed run, foreign files kept."""

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gpvac.errors import CheckpointError, ConfigError, OutputError
from gpvac.evolve import evolve, list_checkpoints, resume
from gpvac.evolve.run.lock import run_lock

from _tiny import BASE, edit_newest, tiny_config

ROOT = Path(__file__).resolve().parents[2]


def tiny(tmp_path, *overrides):
    return tiny_config(tmp_path, "run.seed=4", "run.generations=3", "population.size=20", *overrides)


def gpvac(*args, cwd=None, **kw):
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    return subprocess.run([sys.executable, "-m", "gpvac", *map(str, args)], cwd=cwd or ROOT, env=env,
                          capture_output=True, text=True, timeout=240, **kw)


def best_of(run):
    record = json.loads((run / "best.json").read_text())
    return record["program"], record["fitness"]


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """A finished tiny run (checkpoints 1, 2, 3) and its best program and fitness."""
    base = tmp_path_factory.mktemp("finished")
    run = base / "run"
    evolve(tiny(base), run, quiet=True)
    assert [int(p.stem.split("-")[1]) for p in list_checkpoints(run)] == [3, 2, 1]
    return run, best_of(run)


def _copy(finished, tmp_path):
    run, best = finished
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    (copy / "best.json").unlink()
    return copy, best


def _bump_first(data):
    data["population"][0][1] += 0.123


def _nan_best(data):
    data["population"][0][1] = float("nan")


def _drop_one(data):
    data["population"].pop()


def _bad_python_state(data):
    data["random_state"]["python"] = [3, [1, 2, 3], None]


def _bad_numpy_state(data):
    data["random_state"]["numpy"] = {"bit_generator": "PCG64", "state": {"state": "x", "inc": 1}}


def _bad_program(data):
    data["population"][0][0] = "fly_to_the_moon"


@pytest.mark.parametrize("change", [_bump_first, _nan_best, _drop_one, _bad_python_state, _bad_numpy_state,
                                    _bad_program],
                         ids=["fitness+0.123", "fitness-nan", "size", "python-random", "numpy-random", "program"])
def test_a_bad_newest_checkpoint_is_skipped_and_the_run_ends_as_left_alone(finished, tmp_path, change):
    run, best = _copy(finished, tmp_path)
    edit_newest(run, change, compact=True)
    with pytest.warns(RuntimeWarning, match=r"skipping .*checkpoint-000003"):
        outcome = resume(run, quiet=True)
    assert outcome.generation == 3
    assert best_of(run) == best  # generation 3 evaluated again from checkpoint 2: the same run


def test_no_valid_checkpoint_is_a_clear_error(finished, tmp_path):
    run, _ = _copy(finished, tmp_path)
    for path in list_checkpoints(run):
        data = json.loads(path.read_text())
        data["hall_of_fame"][0][1] -= 0.5
        path.write_text(json.dumps(data))
    with pytest.warns(RuntimeWarning), pytest.raises(CheckpointError, match=r"no valid checkpoint.*hall_of_fame"):
        resume(run, quiet=True)
    assert not (run / "best.json").exists()


def test_a_second_resume_of_one_folder_refuses_naming_the_holder(finished, tmp_path):
    run, _ = _copy(finished, tmp_path)
    with run_lock(run):
        proc = gpvac("resume", run, "--quiet")
    assert proc.returncode == 2, proc.stderr
    assert f"in use by another gpvac run (process {os.getpid()})" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert list_checkpoints(run)  # nothing of the run was touched
    assert gpvac("resume", run, "--quiet").returncode == 0  # the lock goes with its holder


def _small_disk(path: Path) -> bool:
    """A 2 MiB tmpfs at ``path`` (True), or False where mounting is not allowed."""
    path.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=2m", "tmpfs", str(path)],
                          capture_output=True, text=True)
    return proc.returncode == 0


def _fill(folder: Path) -> Path:
    filler = folder / "filler"
    with open(filler, "wb") as fh:
        try:
            while True:
                fh.write(b"\0" * 65536)
                fh.flush()
        except OSError as err:
            assert err.errno == errno.ENOSPC
    return filler


def test_a_full_disk_is_a_clear_error_and_resume_works_once_there_is_space(finished, tmp_path, monkeypatch):
    run, best = _copy(finished, tmp_path)
    for path in list_checkpoints(run)[:2]:  # back to generation 1
        path.unlink()
    disk = tmp_path / "disk"
    if _small_disk(disk):  # a real full disk
        try:
            shutil.copytree(run, disk / "run")
            run = disk / "run"
            filler = _fill(disk)
            proc = gpvac("resume", run, "--quiet")
            assert proc.returncode == 2, proc.stderr
            assert "gpvac: error: the disk is full" in proc.stderr and "Traceback" not in proc.stderr
            assert not [p.name for p in run.iterdir() if ".tmp" in p.name]
            filler.unlink()
            proc = gpvac("resume", run, "--quiet")
            assert proc.returncode == 0, proc.stderr
            assert best_of(run) == best
        finally:
            subprocess.run(["umount", "-l", str(disk)], capture_output=True)
        return
    # no mount here: the fault injected at the write call (the charter's exception)
    from gpvac import outputs
    from gpvac.cli import main

    real_fsync = outputs.os.fsync

    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(outputs.os, "fsync", full)
    assert main(["resume", str(run), "--quiet"]) == 2
    assert not [p.name for p in run.iterdir() if ".tmp" in p.name]
    monkeypatch.setattr(outputs.os, "fsync", real_fsync)
    assert main(["resume", str(run), "--quiet"]) == 0
    assert best_of(run) == best


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_workers_exit_soon_after_their_run_is_killed(tmp_path):
    config = tmp_path / "long.toml"
    config.write_text(BASE)
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    sets = [f"--set={k}" for k in ("run.seed=4", "run.generations=500", "population.size=80", "parallel.workers=2")]
    proc = subprocess.Popen([sys.executable, "-m", "gpvac", "evolve", str(config), "--out", str(tmp_path / "r"),
                             "--quiet", *sets], cwd=tmp_path, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and len(list_checkpoints(tmp_path / "r")) < 2:
            assert proc.poll() is None, proc.stderr.read()
            time.sleep(0.05)
        workers = _children(proc.pid)
        assert len(workers) >= 2, workers  # the loky workers (and loky's resource tracker)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    deadline = time.monotonic() + 5
    while time.monotonic() < deadline and any(_alive(p) for p in workers):
        time.sleep(0.1)
    left = [p for p in workers if _alive(p)]
    for p in left:
        os.kill(p, signal.SIGKILL)
    assert not left, f"workers still alive 5 s after their run was killed: {left}"


def _sigint_is_ignored() -> bool:
    return signal.getsignal(signal.SIGINT) is signal.SIG_IGN


def test_local_workers_leave_a_ctrl_c_to_the_command_that_started_them():
    """A Ctrl-C at the terminal reaches every process of the command. Its local workers
    (evolve's pool, compare's and effort's Parallel, the network runs') ignore it, so that the
    parent alone reacts (checkpoint, end the workers) and no worker prints a KeyboardInterrupt
    traceback under the command's one line (the help test's `gpvac compare`, round 16)."""
    from joblib import Parallel, delayed

    from gpvac.evolve.evaluation.worker_processes import local_executor, loky_backend, release_workers

    try:
        assert local_executor(2).submit(_sigint_is_ignored).result(timeout=120)
        assert all(Parallel(n_jobs=2, backend=loky_backend())(delayed(_sigint_is_ignored)() for _ in range(4)))
    finally:
        release_workers()
    assert not _sigint_is_ignored()  # the command itself still stops on Ctrl-C


def test_force_removes_only_what_gpvac_wrote(tmp_path):
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "run.generations=1"), run, quiet=True)
    assert (run / "best_bedroom.png").is_file()
    (run / "best_my_holiday.png").write_bytes(b"my picture")
    (run / "notes.txt").write_text("mine")
    with pytest.raises(ConfigError, match="--force"):
        evolve(tiny(tmp_path, "run.generations=1", "population.size=22"), run, quiet=True)
    evolve(tiny(tmp_path, "run.generations=1", "population.size=22", 'rooms.held_out=["narrow_gap"]'),
           run, force=True, quiet=True)
    assert (run / "best_my_holiday.png").read_bytes() == b"my picture"
    assert (run / "notes.txt").read_text() == "mine"
    assert not (run / "best_bedroom.png").exists() and (run / "best_narrow_gap.png").is_file()


def test_a_config_toml_gpvac_did_not_write_is_never_replaced(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "config.toml").write_text("# my own notes\n[run]\nname = 'x'\n")
    with pytest.raises(ConfigError, match="not written by gpvac"):
        evolve(tiny(tmp_path, "run.generations=1"), run, force=True, quiet=True)
    assert (run / "config.toml").read_text().startswith("# my own notes")


def test_simulate_png_writes_only_the_picture(tmp_path):
    (tmp_path / "best.json").write_text('{"program": "forward"}')
    proc = gpvac("simulate", "north-south", "--minutes", "0.2", "--png", tmp_path / "best.png")
    assert proc.returncode == 0, proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["best.json", "best.png"]
    assert (tmp_path / "best.json").read_text() == '{"program": "forward"}'


def test_deploy_refuses_to_overwrite_a_log(tmp_path):
    log = tmp_path / "run.jsonl"
    log.write_text("my log\n")
    proc = gpvac("deploy", "north-south", "--port", "/nonexistent/tty", "--log", log)
    assert proc.returncode == 2 and "--log" in proc.stderr and "--force" in proc.stderr
    assert log.read_text() == "my log\n"


# ---- checkpoints verified as a whole (issue 23): every field resume or effort relies on
def _py_state(data):
    data["random_state"]["python"][1][5] ^= 1  # a state the generator still accepts


def _np_state(data):
    data["random_state"]["numpy"]["state"]["state"] += 2


FIELD_EDITS = {
    "generation": lambda d: d.update(generation=d["generation"] - 1),
    "solved_generation": lambda d: d.update(solved_generation=1),
    "logbook": lambda d: d["logbook"].pop(1),
    "evaluations": lambda d: d.update(evaluations=d["evaluations"] + 7),
    "random_state": _py_state,
    "best": lambda d: d["best"].update(generation=d["best"]["generation"] + 1),
    "population": lambda d: d["population"].reverse(),
    "hall_of_fame": lambda d: d["hall_of_fame"][0].__setitem__(1, d["hall_of_fame"][0][1] - 1e-9),
    "config": lambda d: d["config"]["run"].update(seed=5),
    "problem_digest": lambda d: d.update(problem_digest="0" * 16),
}


@pytest.mark.parametrize("field", sorted(FIELD_EDITS))
def test_an_edited_field_is_refused_by_its_digest(finished, tmp_path, field):
    from gpvac.evolve.run.checkpoint import read_checkpoint

    run, _ = _copy(finished, tmp_path)
    edit_newest(run, FIELD_EDITS[field], compact=True, redigest=False)
    with pytest.raises(CheckpointError, match=f"field '{field}' does not match the digest"):
        read_checkpoint(list_checkpoints(run)[0])


RECOMPUTED = {  # the same edits with the digests rewritten, as a forger would: recomputed
    "generation": "holds generation 2 but its logbook has rows",
    "solved_generation": "solved generation 1",
    "logbook": "logbook has rows",
    "evaluations": "logbook sums",
    "best": "first reaches it in generation",
}


@pytest.mark.parametrize("field", sorted(RECOMPUTED))
def test_a_forged_field_is_refused_by_recomputing_it(finished, tmp_path, field):
    from gpvac.evolve.run.checkpoint import read_checkpoint

    run, _ = _copy(finished, tmp_path)
    edit_newest(run, FIELD_EDITS[field], compact=True)
    with pytest.raises(CheckpointError, match=RECOMPUTED[field]):
        read_checkpoint(list_checkpoints(run)[0])


def test_a_forged_random_state_or_best_fitness_never_continues_the_run(finished, tmp_path):
    """What cannot be recomputed from the checkpoint alone is caught when resuming: a forged
    random state (digest rewritten) is invisible, so the digest is what guards it; a forged
    best fitness is re-scored."""
    run, best = _copy(finished, tmp_path)
    edit_newest(run, lambda d: d["best"].update(fitness=d["best"]["fitness"] + 0.01), compact=True)
    with pytest.warns(RuntimeWarning, match=r"skipping .*checkpoint-000003"):
        outcome = resume(run, quiet=True)
    assert outcome.generation == 3 and best_of(run) == best


def test_effort_refuses_a_run_whose_logbook_was_edited(finished, tmp_path, capsys):
    """A false success written into logbook.csv is not counted: the checkpoint disagrees."""
    from gpvac.cli import main

    run, _ = _copy(finished, tmp_path)
    shutil.copy(finished[0] / "best.json", run / "best.json")
    assert main(["effort", str(run), "--target", "5.0", "--bootstrap", "0"]) == 0  # as written: no success
    capsys.readouterr()
    head, *rows = (run / "logbook.csv").read_text().splitlines()
    col = head.split(",").index("best_so_far")
    forged = [",".join("9.0" if k == col else v for k, v in enumerate(r.split(","))) for r in rows]
    (run / "logbook.csv").write_text("\n".join([head, *forged]) + "\n")
    assert main(["effort", str(run), "--target", "5.0", "--bootstrap", "0"]) == 2
    err = capsys.readouterr().err
    assert "gpvac: error:" in err and "checkpoint" in err and "edited" in err, err


def test_a_finished_run_leaves_no_lock(finished):
    run, _ = finished
    assert not (run / ".gpvac-lock").exists()


def test_resume_of_a_folder_that_is_no_run_leaves_nothing(tmp_path):
    from gpvac.cli import main

    empty = tmp_path / "empty"
    empty.mkdir()
    assert main(["resume", str(empty)]) == 2
    assert list(empty.iterdir()) == []


def test_force_keeps_a_file_whose_record_was_edited_to_name_it(tmp_path):
    """The record is checked against what is there: naming a user's file (or one outside
    the folder) in .gpvac-files does not make gpvac delete or replace it."""
    run = tmp_path / "run"
    evolve(tiny(tmp_path, "run.generations=1"), run, quiet=True)
    (run / "notes.txt").write_text("mine")
    outside = tmp_path / "outside.txt"
    outside.write_text("not in the run folder")
    record = json.loads((run / ".gpvac-files").read_text())
    record["files"].update({"notes.txt": None, "../outside.txt": None})
    (run / ".gpvac-files").write_text(json.dumps(record))
    evolve(tiny(tmp_path, "run.generations=1", "population.size=22"), run, force=True, quiet=True)
    assert (run / "notes.txt").read_text() == "mine" and outside.read_text() == "not in the run folder"


def test_a_user_file_in_out_is_never_replaced(tmp_path):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "best.json").write_text('{"my": "notes"}')
    for force in (False, True):
        with pytest.raises(OutputError, match="not written by gpvac"):
            evolve(tiny(tmp_path, "run.generations=1"), out, force=force, quiet=True)
    assert (out / "best.json").read_text() == '{"my": "notes"}'
    assert sorted(p.name for p in out.iterdir()) == ["best.json"]


def test_worker_counts_are_bounded_by_the_machine(tmp_path):
    from gpvac.inputs import worker_limit

    n = worker_limit() + 1
    with pytest.raises(ConfigError, match=rf"\[parallel\] workers = {n}: this machine runs at most {n - 1}"):
        tiny(tmp_path, f"parallel.workers={n}")
    assert tiny(tmp_path, f"parallel.workers={n - 1}").parallel.workers == n - 1
