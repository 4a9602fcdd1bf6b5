"""Reading TOML files with errors that name the file (run configs, comparison configs)."""

from __future__ import annotations

import tomllib
from pathlib import Path

from gpvac.errors import ConfigError


def read_toml(path: str | Path, what: str = "config") -> dict:
    """The parsed TOML of ``path``; a :class:`ConfigError` naming the file otherwise."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as err:
        raise ConfigError(f"{path}: cannot read the {what}: {err.strerror or err}") from None
    except UnicodeDecodeError:
        raise ConfigError(f"{path}: not a UTF-8 text file") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise ConfigError(f"{path}: not valid TOML: {err}") from None
