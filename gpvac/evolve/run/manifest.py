"""Which files of a run folder gpvac wrote, so a run replaces and ``--force`` removes only those.

A run folder keeps ``.gpvac-files`` (JSON: ``{"format": "gpvac-files", "files": {name:
sha256 or null}}``; older folders have a plain list of names). Before a run writes anything it
records the names it will write; once an output is final (best.json, the pictures) its
SHA-256 is recorded too.

The record is a claim, checked against what is really there before anything is replaced or
deleted (:func:`ours`):

* a name is only a plain file name inside the folder (no ``/``, no ``..``), and only a regular
  file (not a link, not a folder) of that name can be gpvac's;
* a file with a recorded digest is gpvac's while its content still has that digest;
* otherwise its content must be what gpvac writes under that name: a checkpoint's JSON head,
  the logbook's header row, a config.toml's ``written by gpvac`` line, a best.json that names
  its gpvac version, a PNG whose ``Software`` text names gpvac.

A fresh run refuses, even with ``--force``, to replace a file that is not gpvac's
(:func:`check_replaceable`); ``--force`` deletes exactly the files that are gpvac's
(:func:`clear`). Folders from before the record existed: their config.toml (if gpvac's)
vouches for the outputs and the route pictures of its held-out rooms, still checked by content.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import stat
from pathlib import Path

from gpvac.errors import ConfigError, OutputError
from gpvac.evolve.run.checkpoint import NAME_RE, list_checkpoints, write_atomic
from gpvac.outputs import remove

RECORD = ".gpvac-files"
RECORD_FORMAT = "gpvac-files"
#: The digest of a name listed in the first record format (names only, no digests).
LEGACY = "legacy"
CONFIG_FILE = "config.toml"
LOGBOOK = "logbook.csv"
OUTPUTS = (LOGBOOK, "best.json", "fitness.png", CONFIG_FILE)
CHECKPOINT_MARK = b'{"format":"gpvac-checkpoint"'
CHECKPOINT_HEAD = re.compile(rb'^\s*\{\s*"format"\s*:\s*"gpvac-checkpoint"')
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_HEAD = 4096


def _plain_name(name) -> bool:
    return (isinstance(name, str) and name not in ("", ".", "..") and "/" not in name
            and "\\" not in name and "\x00" not in name and name != RECORD)


def recorded_digests(run_dir: Path) -> dict[str, str | None]:
    """name -> sha256 (None: name only) of what the record says gpvac wrote in ``run_dir``."""
    path = Path(run_dir) / RECORD
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode) or os.lstat(path).st_size > 1 << 20:
            return {}
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return {}
    if isinstance(data, list):  # the first record format: names only
        return {n: LEGACY for n in data if _plain_name(n)}
    if not isinstance(data, dict) or not isinstance(data.get("files"), dict):
        return {}
    return {n: (d if isinstance(d, str) and (len(d) == 64 or d == LEGACY) else None)
            for n, d in data["files"].items() if _plain_name(n)}


def recorded(run_dir: Path) -> set[str]:
    return set(recorded_digests(run_dir))


def _write_record(run_dir: Path, files: dict) -> None:
    write_atomic(Path(run_dir) / RECORD, json.dumps({"format": RECORD_FORMAT, "files": dict(sorted(files.items()))},
                                                   separators=(",", ":")))


def record(run_dir: Path, names) -> None:
    """Add ``names`` (files of ``run_dir`` this run will write) to the record."""
    run_dir = Path(run_dir)
    have = recorded_digests(run_dir)
    new = dict(have)
    for n in names:
        if _plain_name(str(n)):
            new.setdefault(str(n), None)
    if new != have:
        _write_record(run_dir, new)


def sha256(path: Path) -> str | None:
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def record_written(run_dir: Path, paths) -> None:
    """Record the digests of outputs just written (their final content)."""
    run_dir = Path(run_dir)
    files = recorded_digests(run_dir)
    for p in paths:
        p = Path(p)
        if _plain_name(p.name) and p.parent.resolve() == run_dir.resolve():
            files[p.name] = sha256(p)
    _write_record(run_dir, files)


def _head(path: Path) -> bytes:
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
    except OSError:
        return b""
    try:
        return os.read(fd, _HEAD)
    except OSError:
        return b""
    finally:
        os.close(fd)


def _png_by_gpvac(head: bytes) -> bool:
    if not head.startswith(PNG_SIGNATURE):
        return False
    return b"tEXtSoftware\x00gpvac" in head


def _best_json_by_gpvac(path: Path) -> bool:
    from gpvac.inputs import TEXT_LIMIT

    try:
        if os.lstat(path).st_size > TEXT_LIMIT:
            return False
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return False
    return isinstance(data, dict) and isinstance(data.get("program"), str) and "gpvac_version" in data


def shaped_like_gpvac(path: Path) -> bool:
    """Whether ``path``'s content is what gpvac writes under its name (see the module rules)."""
    name, head = path.name, _head(path)
    if NAME_RE.match(name):
        return bool(CHECKPOINT_HEAD.match(head))
    if name == LOGBOOK:
        return head.startswith(b"gen,evals,")
    if name == CONFIG_FILE:
        return b"written by gpvac" in head.split(b"\n", 1)[0]
    if name.endswith(".json"):
        return _best_json_by_gpvac(path) if head.lstrip().startswith(b"{") else False
    if name.endswith(".png"):
        return _png_by_gpvac(head)
    return False


def ours(run_dir: Path, name: str, digests: dict | None = None) -> bool:
    """Whether ``run_dir/name`` is a regular file that gpvac wrote and nobody changed since."""
    path = Path(run_dir) / name
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):
            return False
    except OSError:
        return False
    digests = recorded_digests(run_dir) if digests is None else digests
    digest = digests.get(name)
    if digest not in (None, LEGACY) and sha256(path) == digest:
        return True
    if digest == LEGACY and name.endswith(".png") and _head(path).startswith(PNG_SIGNATURE):
        return True  # a picture of a run from before pictures carried gpvac's name, listed then
    return shaped_like_gpvac(path)


def gpvac_config(path: Path) -> bool:
    """Whether ``path`` is a config.toml that gpvac wrote (its header says so)."""
    return Path(path).name == CONFIG_FILE and ours(Path(path).parent, CONFIG_FILE, {})


def gpvac_checkpoint(path: Path) -> bool:
    return bool(CHECKPOINT_HEAD.match(_head(Path(path))))


def _legacy(run_dir: Path) -> set[str]:
    """What a folder without a record evidently got from gpvac: vouched for by its config."""
    config = run_dir / CONFIG_FILE
    if not gpvac_config(config):
        return set()
    names = set(OUTPUTS)
    try:
        from gpvac.evolve.config.run_config import load_config
        from gpvac.evolve.evaluation.problem import room_specs
        from gpvac.evolve.run.report import _safe

        old = load_config(config)
        names |= {f"best_{_safe(spec)}.png" for spec in room_specs(old, 1)}
    except Exception:  # noqa: BLE001 - an old config that no longer loads vouches for its outputs only
        pass
    return names


def check_config_is_ours(run_dir: Path) -> None:
    """Refuse to replace a config.toml that gpvac did not write (even with --force)."""
    config = Path(run_dir) / CONFIG_FILE
    if os.path.lexists(config) and not ours(run_dir, CONFIG_FILE):
        raise ConfigError(f"{config}: this config.toml was not written by gpvac, and a run would replace "
                          f"it; move it away or give the run another folder (--out DIR)")


def check_replaceable(run_dir: Path, names) -> None:
    """Refuse (even with --force) a run that would replace a file gpvac did not write: any of
    ``names`` that exists in ``run_dir`` and is not gpvac's, and any entry named like a
    checkpoint that is not a gpvac checkpoint file (a folder, a link, someone's file): a run
    replaces and deletes checkpoints as it goes."""
    run_dir = Path(run_dir)
    digests = recorded_digests(run_dir)
    for name in names:
        path = run_dir / name
        if os.path.lexists(path) and not ours(run_dir, name, digests):
            raise OutputError(f"{path}: this file was not written by gpvac (or was changed since), and this run "
                              f"would replace it; move it away or give the run another folder (--out DIR)")
    for entry in _entries(run_dir):
        if NAME_RE.match(entry) and not ours(run_dir, entry, digests):
            raise OutputError(f"{run_dir / entry}: is named like a checkpoint but is not one gpvac wrote (a "
                              f"folder, a link or another file); move it away or give the run another folder")


def _entries(run_dir: Path) -> list[str]:
    try:
        return sorted(os.listdir(run_dir))
    except OSError:
        return []


def clear(run_dir: Path) -> list[str]:
    """Delete the files earlier runs wrote in ``run_dir`` that are still theirs; the names of
    the other files kept."""
    run_dir = Path(run_dir)
    digests = recorded_digests(run_dir)
    names = set(digests) | _legacy(run_dir)
    for path in list_checkpoints(run_dir):
        if ours(run_dir, path.name, digests):
            remove(path)
    for name in sorted(names):
        if ours(run_dir, name, digests):
            remove(run_dir / name)
    try:
        remove(run_dir / RECORD)
    except OutputError:
        pass
    return [n for n in _entries(run_dir) if not n.startswith(".")]
