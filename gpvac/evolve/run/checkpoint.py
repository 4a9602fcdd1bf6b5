"""Checkpoints: the run state as JSON text, written atomically, the newest K kept.

Rules:
- A checkpoint is ``checkpoint-GGGGGG.json`` in the run folder, written as a temporary file,
  flushed and fsynced, then renamed over the final name (and the folder fsynced): a
  ``kill -9`` at any instant leaves every earlier checkpoint intact.
- JSON only, no pickle: programs are text read by gpvac's own parser, so a checkpoint from
  someone else cannot run code.
- A checkpoint holds generation G *finished*; resuming continues with generation G + 1
  (DEAP's recipe restarts at G and repeats it).
- Loading skips a corrupt or truncated file with a warning and takes the next newest one.
"""

from __future__ import annotations

import json
import os
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

from gpvac import __version__
from gpvac.errors import CheckpointError
from gpvac.evolve.run.evolver import RunState

FORMAT = "gpvac-checkpoint"
VERSION = 1
NAME_RE = re.compile(r"^checkpoint-(\d{6,})\.json$")


def checkpoint_name(generation: int) -> str:
    return f"checkpoint-{generation:06d}.json"


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that a crash leaves either the old or the new file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:  # disk full, Ctrl-C: leave the old file and no half-written one
        try:
            tmp.unlink()
        except OSError:
            pass
        raise
    try:
        fd = os.open(path.parent, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_atomic_with(path: Path, write) -> None:
    """``write(tmp_path)`` (e.g. a picture's ``save``), then rename over ``path``; no half file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}{path.suffix}")
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        try:
            tmp.unlink()
        except OSError:
            pass
        raise


@dataclass(frozen=True)
class Checkpoint:
    path: Path
    state: RunState
    config: dict
    primitive_set: str
    problem_digest: str
    gpvac_version: str


def checkpoint_payload(state: RunState, config, problem_digest: str) -> dict:
    return {"format": FORMAT, "version": VERSION, "gpvac_version": __version__,
            "primitive_set": config.primitive_set.id, "problem_digest": problem_digest,
            "config": config.to_dict(), **state.to_json()}


def save_checkpoint(run_dir: Path, state: RunState, config, problem_digest: str, keep: int = 3) -> Path:
    """Write the checkpoint of ``state`` and delete all but the newest ``keep``."""
    run_dir = Path(run_dir)
    path = run_dir / checkpoint_name(state.generation)
    text = json.dumps(checkpoint_payload(state, config, problem_digest), separators=(",", ":"))
    write_atomic(path, text)
    for old in list_checkpoints(run_dir)[keep:]:
        try:
            old.unlink()
        except OSError:
            pass
    for stale in run_dir.glob(".checkpoint-*.json.tmp-*"):  # left by a killed writer
        try:
            stale.unlink()
        except OSError:
            pass
    return path


def list_checkpoints(run_dir: Path) -> list[Path]:
    """Checkpoint files of a run folder, newest generation first."""
    found = []
    for p in Path(run_dir).iterdir() if Path(run_dir).is_dir() else ():
        m = NAME_RE.match(p.name)
        if m:
            found.append((int(m.group(1)), p))
    return [p for _, p in sorted(found, reverse=True)]


def read_checkpoint(path: Path) -> Checkpoint:
    """Read and check one checkpoint; CheckpointError says what is wrong with it."""
    from gpvac.inputs import CHECKPOINT_LIMIT, load_json

    path = Path(path)
    data = load_json(path, "checkpoint", CheckpointError, CHECKPOINT_LIMIT)
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise CheckpointError(f"{path}: not a gpvac checkpoint")
    if data.get("version") != VERSION:
        raise CheckpointError(f"{path}: checkpoint format version {data.get('version')!r}; this gpvac "
                              f"{__version__} reads version {VERSION} only (resume it with the gpvac "
                              f"version that wrote it, {data.get('gpvac_version', 'unknown')})")
    try:
        state = RunState.from_json(data)
        config, pset = dict(data["config"]), str(data["primitive_set"])
        digest = str(data["problem_digest"])
    except (KeyError, TypeError, CheckpointError) as err:
        raise CheckpointError(f"{path}: incomplete checkpoint ({err})") from None
    m = NAME_RE.match(path.name)
    if m and int(m.group(1)) != state.generation:
        raise CheckpointError(f"{path}: holds generation {state.generation}, not the one its name says")
    return Checkpoint(path, state, config, pset, digest, str(data.get("gpvac_version", "")))


def readable_checkpoints(run_dir: Path, problems: list[str]):
    """The checkpoints of ``run_dir`` that read, newest first; a corrupt one is skipped with a
    warning and its reason appended to ``problems``. A checkpoint of another format version
    is refused at once, and a folder with no checkpoint at all is refused too."""
    paths = list_checkpoints(run_dir)
    if not paths:
        raise CheckpointError(f"{run_dir}: no checkpoint-*.json here; is it a run folder "
                              f"(checkpoints/<run name>)?")
    for path in paths:
        try:
            ck = read_checkpoint(path)
        except CheckpointError as err:
            if "format version" in str(err):
                raise
            warnings.warn(f"skipping {err}", RuntimeWarning, stacklevel=3)
            problems.append(str(err))
            continue
        yield ck


def latest_checkpoint(run_dir: Path) -> Checkpoint:
    """The newest checkpoint that reads; corrupt ones are skipped with a warning."""
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise CheckpointError(f"{run_dir}: no such run folder")
    problems: list[str] = []
    for ck in readable_checkpoints(run_dir, problems):
        return ck
    raise CheckpointError(f"{run_dir}: no valid checkpoint: " + "; ".join(problems))
