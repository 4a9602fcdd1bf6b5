"""``best.json``: the best program of a run, its schema, and the one writer and reader of it.

Schema, version 1 (``schema_version``; ``gpvac evolve`` writes it, everything that reads a
best.json -- ``gpvac run``, ``simulate``, ``deploy``, ``compare``, ``effort`` -- reads it
through :func:`read_best_json`). A JSON object:

- ``schema_version``: 1.
- ``program`` (string, required): the program text, as ``gpvac.primitives.text`` writes it.
- ``primitive_set``: ``{"name", "version", "id"}`` of the set the program is written in.
- ``fitness`` (number), ``fitness_function`` (``coverage``, ``auc``, ``mowed``) and ``world``
  (``grid`` or ``robot``: where ``fitness`` was measured); ``robot_fitness`` (robot and staged
  runs: minutes, seeds, starts, noise, bump_penalty, staged_k).
- ``generation_found``, ``generations_run``, ``solved_generation`` (when the run met its
  target), ``size``, ``height``, ``run``, ``seed``, ``gpvac_version``.
- ``training`` / ``held_out``: ``{"mean_coverage", "rooms": {room: {"coverage", "starts",
  "bumps"}}}`` (vacuum), or ``lawn``: ``{rows, cols, squares, mowed, moves, turns}``.

Older files have no ``schema_version`` (version 0) and name their set in one of three ways:
``"primitive_set": "vacuum"`` (or ``"vacuum-1"``), ``"primitive_set": "vacuum"`` with
``"primitive_set_version": 1``, or the object above; all three still read. A file of a newer
version than this gpvac knows is refused with an error that says so.
"""

from __future__ import annotations

import json
from pathlib import Path

from gpvac.errors import GpvacError, ProgramError
from gpvac.primitives.text import Program, parse_program

#: The schema version this gpvac writes; it reads 0 (no ``schema_version``) up to this one.
SCHEMA_VERSION = 1

__all__ = ["SCHEMA_VERSION", "best_json_text", "program_of", "read_best_json"]


def best_json_text(record: dict) -> str:
    """The text of a best.json holding ``record`` (its ``schema_version`` set, first)."""
    if not isinstance(record.get("program"), str):
        raise ValueError("a best.json record needs its program text under 'program'")
    body = {k: v for k, v in record.items() if k != "schema_version"}
    return json.dumps({"schema_version": SCHEMA_VERSION, **body}, indent=2) + "\n"


def read_best_json(path: str | Path, error: type[GpvacError] = ProgramError) -> dict:
    """The checked content of a best.json; ``error`` (a GpvacError) naming the file otherwise."""
    from gpvac.inputs import load_json

    path = Path(path)
    data = load_json(path, "best.json", error)
    if not isinstance(data, dict) or not isinstance(data.get("program"), str):
        raise error(f"{path}: expected a JSON object with a 'program' text (a best.json from gpvac evolve)")
    version = data.get("schema_version", 0)
    if isinstance(version, bool) or not isinstance(version, int) or version < 0:
        raise error(f"{path}: schema_version = {json.dumps(version)}: expected a whole number "
                    f"from 0 to {SCHEMA_VERSION}")
    if version > SCHEMA_VERSION:
        raise error(f"{path}: best.json schema_version {version} is newer than this gpvac reads "
                    f"(0 to {SCHEMA_VERSION}); upgrade gpvac to read it")
    return data


def _set_id(data: dict) -> str:
    """The primitive-set id a best.json names, in any of its three shapes."""
    pset = data.get("primitive_set", "vacuum")
    if isinstance(pset, dict):
        pset = pset.get("id") or f"{pset.get('name')}-{pset.get('version')}"
    version = data.get("primitive_set_version")
    if version is not None and "-" not in str(pset):
        pset = f"{pset}-{version}"
    return str(pset)


def program_of(data: dict, path: str | Path = "best.json") -> Program:
    """The program a best.json's content (from :func:`read_best_json`) holds, parsed (no eval)."""
    try:
        return parse_program(data["program"], _set_id(data))
    except ProgramError as err:
        raise ProgramError(f"{path}: {err}") from None
