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


def config_kind(path: Path) -> str:
    """What a config file is for: ``"compare"`` ([compare]), ``"study"`` ([study]) or ``"run"``."""
    head = "\n" + path.read_text(encoding="utf-8", errors="replace")
    return "compare" if "\n[compare]" in head else "study" if "\n[study]" in head else "run"


def builtin_config_names(kind: str = "run") -> list[str]:
    """Names of the built-in configs of one kind: run configs (``gpvac evolve quickstart``),
    ``"study"`` configs (``gpvac study study-quickstart``) or ``"compare"`` configs."""
    folder = experiments_dir()
    if not folder.is_dir():
        return []
    return sorted(p.stem for p in folder.glob("*.toml") if config_kind(p) == kind)


def builtin_config_path(name: str) -> Path | None:
    """The built-in config called ``name`` (``quickstart`` or ``quickstart.toml``), or None."""
    stem = name[:-5] if name.endswith(".toml") else name
    if not stem or "/" in stem or "\\" in stem or stem.startswith("."):
        return None
    path = experiments_dir() / f"{stem}.toml"
    return path if path.is_file() else None


def resolve_config(spec: str, kind: str = "run", command: str = "evolve") -> str:
    """A config file, or the name of a built-in config of ``kind`` (``quickstart``:
    experiments/quickstart.toml). A missing ``experiments/NAME.toml`` outside the project
    folder, where a built-in NAME exists, is a ConfigError that says how to run the built-in."""
    from gpvac.errors import ConfigError

    if os.path.exists(spec):
        return spec
    builtin = builtin_config_path(spec)
    if builtin is not None:
        other = config_kind(builtin)
        if other == kind:
            return str(builtin)
        use = {"run": "gpvac evolve", "study": "gpvac study", "compare": "gpvac compare"}[other]
        raise ConfigError(f"{spec!r} is a built-in {other} config, not a {kind} config: {use} {builtin.stem}")
    names = builtin_config_names(kind)
    if "/" not in spec and not spec.endswith(".toml"):
        raise ConfigError(f"{spec!r}: no such config file and no built-in {kind} config of that name "
                          f"(built-in: {', '.join(names)})")
    stem = os.path.splitext(os.path.basename(spec))[0]
    if stem in names:  # e.g. experiments/quickstart.toml outside the project folder
        raise ConfigError(f"{spec}: no such config file here; the built-in one of that name runs "
                          f"from any folder: gpvac {command} {stem}")
    return spec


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
