"""Reading TOML files with errors that name the file (run configs, comparison configs)."""

from __future__ import annotations

from pathlib import Path

from gpvac.errors import ConfigError


def read_toml(path: str | Path, what: str = "config") -> dict:
    """The parsed TOML of ``path``; a :class:`ConfigError` naming the file otherwise."""
    from gpvac.inputs import parse_toml, read_text

    path = Path(path)
    return parse_toml(read_text(path, what, ConfigError), str(path), what, ConfigError)
