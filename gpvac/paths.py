"""Where gpvac finds its shipped experiments, rooms and programs, and where it caches."""

from __future__ import annotations

import os
from pathlib import Path

PROJECT_ROOT = Path(__file__).resolve().parent.parent


def experiments_dir() -> Path:
    """The ``experiments/`` folder (override with ``GPVAC_EXPERIMENTS``)."""
    return Path(os.environ.get("GPVAC_EXPERIMENTS", PROJECT_ROOT / "experiments"))


def rooms_dir() -> Path:
    return experiments_dir() / "rooms"


def programs_dir() -> Path:
    return experiments_dir() / "programs"


def shared_maps_dir() -> Path | None:
    """``../shared/maps/ipa`` beside the project, or ``GPVAC_IPA_MAPS``; None if absent."""
    env = os.environ.get("GPVAC_IPA_MAPS")
    path = Path(env) if env else PROJECT_ROOT.parent / "shared" / "maps" / "ipa"
    return path if path.is_dir() else None
