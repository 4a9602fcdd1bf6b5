"""Config machinery shared by every TOML config gpvac reads (run configs, comparison configs).

A config section is a frozen dataclass whose fields are made by :func:`key`: each carries its
default, its doc and what values it allows. :func:`check_value` checks one value against its
field and names the file, section and key on any error; :func:`nearest` suggests the valid
key nearest to a misspelt one; :func:`read_toml` reads a file through the bounded reader;
:func:`resolve_room` makes a room file path absolute against the config's folder;
:func:`toml_value` writes a value back as TOML. ``gpvac.evolve.config.run_config`` and
``gpvac.science`` both build on these; the key tables themselves stay with their packages.
"""

from __future__ import annotations

import dataclasses
import json
import math
import typing
from dataclasses import field
from difflib import get_close_matches
from pathlib import Path
from typing import Any, Iterable

from gpvac.errors import ConfigError

__all__ = ["check_value", "fields_of", "flat_keys", "key", "nearest", "read_toml", "resolve_room", "toml_value"]


def key(default, doc: str, *, low=None, high=None, high_open: bool = False, choices=None,
        items=None, optional: bool = False):
    """A config key: default, doc, and what values are allowed."""
    return field(default=default, metadata={
        "doc": doc, "low": low, "high": high, "high_open": high_open, "choices": choices,
        "items": items, "optional": optional})


def flat_keys(d: dict, prefix: str = "") -> dict:
    """A nested dict (a config's identity, a TOML table) flattened to dotted keys:
    ``{"a": {"b": 1}}`` -> ``{"a.b": 1}``; what a "key: old -> new" difference list compares."""
    out = {}
    for k, v in d.items():
        if isinstance(v, dict):
            out.update(flat_keys(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def read_toml(path: str | Path, what: str = "config") -> dict:
    """The parsed TOML of ``path``; a :class:`ConfigError` naming the file otherwise."""
    from gpvac.inputs import parse_toml, read_text

    path = Path(path)
    return parse_toml(read_text(path, what, ConfigError), str(path), what, ConfigError)


def nearest(word: str, options: Iterable[str]) -> str:
    """``"; did you mean 'x'? (valid: a, b, c)"`` for an unknown ``word``."""
    options = list(options)
    near = get_close_matches(word, options, n=1, cutoff=0.5)
    hint = f"; did you mean {near[0]!r}?" if near else ""
    return f"{hint} (valid: {', '.join(options)})"


def fields_of(section_cls) -> dict[str, dataclasses.Field]:
    """A section's fields by name."""
    return {f.name: f for f in dataclasses.fields(section_cls)}


_TYPE_NAMES = {int: "an integer", float: "a number", str: "a string", bool: "true or false",
               tuple: "a list"}


def check_value(where: str, section_cls, name: str, value: Any):
    """The checked (and normalised) value of key ``name`` of ``section_cls``; ConfigError otherwise."""
    f = fields_of(section_cls)[name]
    hints = typing.get_type_hints(section_cls)
    typ = hints[name]
    meta = f.metadata
    shown = json.dumps(value) if isinstance(value, (str, list, bool, int, float)) else repr(value)
    if meta["optional"] and (value is None or (isinstance(value, str) and value.lower() == "none")):
        return None
    bad = f"{where}: {name} = {shown}: expected {_TYPE_NAMES[typ]}"
    if typ is bool:
        if not isinstance(value, bool):
            raise ConfigError(bad)
        return value
    if typ is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(bad)
    elif typ is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(bad)
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{where}: {name} = {shown}: must be a finite number")
    elif typ is str:
        if not isinstance(value, str):
            raise ConfigError(bad)
    elif typ is tuple:
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{bad} (e.g. {name} = [\"a\", \"b\"])")
        items = meta["items"]
        for x in value:
            if not isinstance(x, str):
                raise ConfigError(f"{where}: {name}: every item must be a string, got {json.dumps(x)}")
            if isinstance(items, tuple) and x not in items:
                raise ConfigError(f"{where}: {name}: unknown item {x!r}{nearest(x, items)}")
        value = tuple(value)
    low, high = meta["low"], meta["high"]
    if low is not None and value < low:
        raise ConfigError(f"{where}: {name} = {shown}: must be at least {low}")
    if high is not None and (value >= high if meta["high_open"] else value > high):
        raise ConfigError(f"{where}: {name} = {shown}: must be {'below' if meta['high_open'] else 'at most'} {high}")
    if meta["choices"] is not None and value not in meta["choices"]:
        near = get_close_matches(value, meta["choices"], n=1, cutoff=0.5)
        raise ConfigError(f"{where}: {name} = {shown}: must be one of {', '.join(meta['choices'])}"
                          + (f"; did you mean {near[0]!r}?" if near else ""))
    return value


def resolve_room(spec: str, base: Path | None) -> str:
    """A room file path is made absolute against the config's folder; names and specs stay."""
    if spec.startswith(("gen:", "ipa:")) or ("/" not in spec and not Path(spec).suffix):
        return spec
    path_part, sep, cut = spec.partition("#")
    path = Path(path_part).expanduser()
    if not path.is_absolute() and base is not None:
        path = base / path
    return str(path.resolve()) + (sep + cut)


def toml_value(v) -> str:
    """``v`` (bool, int, float, str or a list of them) as TOML text."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a valid TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {v!r} as TOML")
