"""Where gpvac finds its shipped experiments, rooms and programs, and the shared IPA maps.

The built-in configs, rooms and programs are package data of ``gpvac.experiments`` (the
top-level ``experiments/`` folder of the project, mapped into the package by setup.py) and
are found through :mod:`importlib.resources`, so an installed wheel works from any folder.
In a source checkout run without installing (``PYTHONPATH=checkout``) that package is not
importable; then the checkout's own ``experiments/`` folder is used: the folder beside the
``gpvac`` package that has a ``pyproject.toml`` next to it.
"""

from __future__ import annotations

import os
from functools import lru_cache
from importlib import resources
from pathlib import Path

#: The folder of the gpvac package itself (never a folder outside it).
PACKAGE_DIR = Path(__file__).resolve().parent
#: The project checkout holding this package, or None when gpvac is installed.
PROJECT_ROOT: Path | None = (PACKAGE_DIR.parent if (PACKAGE_DIR.parent / "pyproject.toml").is_file()
                             and (PACKAGE_DIR.parent / "experiments" / "__init__.py").is_file() else None)


@lru_cache(maxsize=1)
def _shipped_experiments() -> Path:
    if PROJECT_ROOT is not None:  # a checkout: its own files, even if another copy is installed
        return PROJECT_ROOT / "experiments"
    try:
        return Path(str(resources.files("gpvac.experiments")))
    except ModuleNotFoundError:  # pragma: no cover - a broken install
        return PACKAGE_DIR / "experiments"


def experiments_dir() -> Path:
    """The built-in experiments folder (override with ``GPVAC_EXPERIMENTS``)."""
    env = os.environ.get("GPVAC_EXPERIMENTS")
    return Path(env) if env else _shipped_experiments()


def rooms_dir() -> Path:
    return experiments_dir() / "rooms"


def programs_dir() -> Path:
    return experiments_dir() / "programs"


def builtin_config_names() -> list[str]:
    """Names of the built-in run configs (``gpvac evolve quickstart``)."""
    folder = experiments_dir()
    if not folder.is_dir():
        return []
    return sorted(p.stem for p in folder.glob("*.toml")
                  if "\n[compare]" not in "\n" + p.read_text(encoding="utf-8", errors="replace"))


def builtin_config_path(name: str) -> Path | None:
    """The built-in config called ``name`` (``quickstart`` or ``quickstart.toml``), or None."""
    stem = name[:-5] if name.endswith(".toml") else name
    if not stem or "/" in stem or "\\" in stem or stem.startswith("."):
        return None
    path = experiments_dir() / f"{stem}.toml"
    return path if path.is_file() else None


def shared_maps_dir() -> Path | None:
    """``GPVAC_IPA_MAPS``, else ``../shared/maps/ipa`` beside a checkout; None if absent."""
    env = os.environ.get("GPVAC_IPA_MAPS")
    if env:
        path = Path(env)
    elif PROJECT_ROOT is not None:
        path = PROJECT_ROOT.parent / "shared" / "maps" / "ipa"
    else:
        return None
    return path if path.is_dir() else None
