"""Loading a program from whatever a user points at: program text files or a run's best.json."""

from __future__ import annotations

from pathlib import Path

from gpvac.primitives.text import Program, load_program_file


def load_any_program(path: str | Path) -> Program:
    """A program from a text file (with an optional primitive-set header) or a best.json
    (read by :mod:`gpvac.primitives.best_json`, every schema version it knows)."""
    path = Path(path)
    if path.suffix.lower() != ".json":
        return load_program_file(path)
    from gpvac.primitives.best_json import program_of, read_best_json

    return program_of(read_best_json(path), path)
