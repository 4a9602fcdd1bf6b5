"""Which files of a run folder gpvac wrote, so ``evolve --force`` removes only those.

A run folder keeps ``.gpvac-files`` (JSON: the names of the files runs wrote there). Before
a run writes anything it records the names it will write: its outputs, the route picture of
each held-out room; checkpoints are known by their name *and* their content. ``--force``
deletes exactly the recorded files and gpvac checkpoints, nothing else: a picture, a note or a
config the user put there stays. A ``config.toml`` that gpvac did not write is never replaced.
Folders from before the record existed: their ``config.toml`` (if gpvac's) vouches for the
outputs and the route pictures of its held-out rooms.
"""

from __future__ import annotations

import json
from pathlib import Path

from gpvac.errors import ConfigError
from gpvac.evolve.run.checkpoint import list_checkpoints, write_atomic

RECORD = ".gpvac-files"
CONFIG_FILE = "config.toml"
OUTPUTS = ("logbook.csv", "best.json", "fitness.png", CONFIG_FILE)
CHECKPOINT_MARK = b'{"format":"gpvac-checkpoint"'


def recorded(run_dir: Path) -> set[str]:
    try:
        names = json.loads((Path(run_dir) / RECORD).read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return set()
    return {n for n in names if isinstance(n, str) and "/" not in n and n not in ("", ".", "..")} \
        if isinstance(names, list) else set()


def record(run_dir: Path, names) -> None:
    """Add ``names`` (files of ``run_dir``) to the record of what gpvac wrote there."""
    run_dir = Path(run_dir)
    have = recorded(run_dir)
    new = have | {str(n) for n in names}
    if new != have:
        write_atomic(run_dir / RECORD, json.dumps(sorted(new)))


def gpvac_config(path: Path) -> bool:
    """Whether ``path`` is a config.toml that gpvac wrote (its header says so)."""
    try:
        with open(path, encoding="utf-8", errors="replace") as fh:
            head = fh.read(400)
    except OSError:
        return False
    return "written by gpvac" in head.split("\n", 1)[0]


def gpvac_checkpoint(path: Path) -> bool:
    try:
        with open(path, "rb") as fh:
            return fh.read(len(CHECKPOINT_MARK)) == CHECKPOINT_MARK
    except OSError:
        return False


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
    if config.exists() and CONFIG_FILE not in recorded(run_dir) and not gpvac_config(config):
        raise ConfigError(f"{config}: this config.toml was not written by gpvac, and a run would replace "
                          f"it; move it away or give the run another folder (--out DIR)")


def clear(run_dir: Path) -> list[str]:
    """Delete the files earlier runs wrote in ``run_dir``; the names of the other files kept."""
    run_dir = Path(run_dir)
    ours = recorded(run_dir) | _legacy(run_dir)
    for path in list_checkpoints(run_dir):
        if gpvac_checkpoint(path):
            path.unlink(missing_ok=True)
    for name in ours:
        path = run_dir / name
        if path.is_file() and not path.is_symlink():
            path.unlink()
    (run_dir / RECORD).unlink(missing_ok=True)
    return sorted(p.name for p in run_dir.iterdir() if not p.name.startswith("."))
