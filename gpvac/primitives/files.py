"""Loading a program from whatever a user points at: program text files or a run's best.json."""

from __future__ import annotations

from pathlib import Path

from gpvac.errors import ProgramError
from gpvac.primitives.text import Program, load_program_file, parse_program


def load_any_program(path: str | Path) -> Program:
    """A program from a text file (with an optional primitive-set header) or a best.json.

    A best.json names its primitive set (``primitive_set``: a name or ``name-version``, or
    ``primitive_set`` + ``primitive_set_version``) and holds the text under ``program``.
    """
    path = Path(path)
    if path.suffix.lower() != ".json":
        return load_program_file(path)
    from gpvac.inputs import load_json

    data = load_json(path, "best.json", ProgramError)
    if not isinstance(data, dict) or not isinstance(data.get("program"), str):
        raise ProgramError(f"{path}: expected a JSON object with a 'program' text (a best.json from gpvac evolve)")
    pset = data.get("primitive_set", "vacuum")
    if isinstance(pset, dict):
        pset = pset.get("id") or f"{pset.get('name')}-{pset.get('version')}"
    version = data.get("primitive_set_version")
    if version is not None and "-" not in str(pset):
        pset = f"{pset}-{version}"
    try:
        return parse_program(data["program"], str(pset))
    except ProgramError as err:
        raise ProgramError(f"{path}: {err}") from None
