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
- **Verified as a whole**: a checkpoint carries ``digests``, the SHA-256 of every other field
  (generation, population, hall of fame, logbook, random state, evaluations, best, solved
  generation, config, ...), and reading it recomputes them: an edited or damaged field is
  refused naming the field. What can be recomputed is checked too
  (:func:`check_consistency`): the logbook has one row per generation 0..G, the evaluation
  counts are its sums, best so far never falls and ends at the best, the best's generation
  and the solved generation are where the logbook says. (The fitness values themselves are
  re-scored by :mod:`gpvac.evolve.run.verify` before a resume trusts them.)
"""

from __future__ import annotations

import hashlib
import json
import re
import warnings
from dataclasses import dataclass
from pathlib import Path

from gpvac import __version__
from gpvac.errors import CheckpointError, OutputError
from gpvac.evolve.run.evolver import RunState
from gpvac.outputs import remove, write_text, write_with

FORMAT = "gpvac-checkpoint"
VERSION = 1
NAME_RE = re.compile(r"^checkpoint-(\d{6,})\.json$")
#: The field holding the SHA-256 of every other field.
DIGESTS = "digests"


def checkpoint_name(generation: int) -> str:
    return f"checkpoint-{generation:06d}.json"


def write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` so that a crash leaves either the old or the new file (flushed,
    fsynced, renamed, the folder fsynced); never through a link or over a folder
    (:mod:`gpvac.outputs`)."""
    write_text(path, text, f"run file {Path(path).name}", OutputError, sync=True)


def write_atomic_with(path: Path, write) -> None:
    """``write(tmp_path)`` (e.g. a picture's ``save``), then rename over ``path``; no half file."""
    write_with(path, write, f"run file {Path(path).name}", OutputError)


@dataclass(frozen=True)
class Checkpoint:
    path: Path
    state: RunState
    config: dict
    primitive_set: str
    problem_digest: str
    gpvac_version: str


def field_digest(value) -> str:
    """SHA-256 of one checkpoint field's canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(value, sort_keys=True, separators=(",", ":"), allow_nan=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def checkpoint_payload(state: RunState, config, problem_digest: str) -> dict:
    payload = {"format": FORMAT, "version": VERSION, "gpvac_version": __version__,
               "primitive_set": config.primitive_set.id, "problem_digest": problem_digest,
               "config": config.to_dict(), **state.to_json()}
    payload[DIGESTS] = {k: field_digest(v) for k, v in payload.items() if k not in ("format",)}
    return payload


def check_digests(data: dict, path: Path) -> None:
    """Refuse a checkpoint any of whose fields differs from the digest written with it."""
    digests = data.get(DIGESTS)
    if digests is None:
        warnings.warn(f"{path}: written before checkpoints carried digests; only its recomputable "
                      f"fields are checked", RuntimeWarning, stacklevel=3)
        return
    if not isinstance(digests, dict):
        raise CheckpointError(f"{path}: its {DIGESTS!r} record is malformed")
    fields = {k for k in data if k not in ("format", DIGESTS)}
    for name in sorted(fields | set(digests)):
        if name not in digests:
            raise CheckpointError(f"{path}: its field {name!r} has no digest (the checkpoint was edited)")
        if name not in data:
            raise CheckpointError(f"{path}: its field {name!r} is missing (the checkpoint was edited)")
        if field_digest(data[name]) != digests[name]:
            raise CheckpointError(f"{path}: its field {name!r} does not match the digest written with it "
                                  f"(the checkpoint was edited or damaged)")


def check_consistency(state: RunState, target: float | None, path: Path, world: str = "grid") -> None:
    """Refuse a run state whose recomputable fields disagree: the logbook's rows and sums, the
    best so far, the best's generation and the solved generation (see the module rules)."""
    rows = state.logbook
    if state.generation < 0:
        return
    try:
        gens = [int(r["gen"]) for r in rows]
        evals = sum(int(r["evals"]) for r in rows)
        so_far = [float(r["best_so_far"]) for r in rows]
        robot_evals = sum(int(r.get("robot_evals", 0)) for r in rows)
    except (KeyError, TypeError, ValueError) as err:
        raise CheckpointError(f"{path}: its logbook rows are malformed ({err!r})") from None
    if gens != list(range(state.generation + 1)):
        raise CheckpointError(f"{path}: holds generation {state.generation} but its logbook has rows for "
                              f"generations {gens[:3]}{'...' if len(gens) > 3 else ''} ({len(gens)} rows)")
    if evals != state.evaluations:
        raise CheckpointError(f"{path}: records {state.evaluations} evaluations but its logbook sums to {evals}")
    if world == "staged" and robot_evals != state.robot_evaluations:
        raise CheckpointError(f"{path}: records {state.robot_evaluations} robot evaluations but its logbook "
                              f"sums to {robot_evals}")
    if any(b < a for a, b in zip(so_far, so_far[1:])):
        raise CheckpointError(f"{path}: its logbook's best_so_far falls somewhere; it never does")
    best = state.best or {}
    try:
        fitness, found = float(best["fitness"]), int(best["generation"])
    except (KeyError, TypeError, ValueError):
        raise CheckpointError(f"{path}: its 'best' record is malformed") from None
    if fitness != so_far[-1]:
        raise CheckpointError(f"{path}: its best has fitness {fitness!r} but the logbook's best so far "
                              f"ends at {so_far[-1]!r}")
    first = so_far.index(so_far[-1])
    if found != first:
        raise CheckpointError(f"{path}: its best is said to be found in generation {found}, but the logbook "
                              f"first reaches it in generation {first}")
    solved = next((g for g, v in zip(gens, so_far) if target is not None and v >= target), None)
    if state.solved_generation != solved:
        raise CheckpointError(f"{path}: records solved generation {state.solved_generation!r}, but by its "
                              f"logbook and target {target!r} the run "
                              + (f"was solved in generation {solved}" if solved is not None else "was not solved"))


def save_checkpoint(run_dir: Path, state: RunState, config, problem_digest: str, keep: int = 3) -> Path:
    """Write the checkpoint of ``state`` and delete all but the newest ``keep``."""
    run_dir = Path(run_dir)
    path = run_dir / checkpoint_name(state.generation)
    text = json.dumps(checkpoint_payload(state, config, problem_digest), separators=(",", ":"))
    write_atomic(path, text)
    for old in list_checkpoints(run_dir)[keep:]:
        try:
            remove(old)
        except OutputError:  # a folder of that name: not ours to delete
            pass
    for stale in run_dir.glob(".checkpoint-*.json.tmp-*"):  # left by a killed writer
        try:
            remove(stale)
        except OutputError:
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
    check_digests(data, path)
    try:
        state = RunState.from_json(data)
        config, pset = dict(data["config"]), str(data["primitive_set"])
        digest = str(data["problem_digest"])
        run = dict(config.get("run", {}))
        target = run.get("target_fitness")
        target = None if target is None or (isinstance(target, str) and target.lower() == "none") else float(target)
        world = str(dict(config.get("fitness", {})).get("world", "grid"))
    except (KeyError, TypeError, ValueError, CheckpointError) as err:
        raise CheckpointError(f"{path}: incomplete checkpoint ({err})") from None
    check_consistency(state, target, path, world)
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
