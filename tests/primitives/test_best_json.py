"""best.json: one versioned schema, one writer, one reader; older files still read."""

import json

import pytest

from gpvac.cli import main
from gpvac.errors import CheckpointError, ProgramError
from gpvac.primitives import parse_program
from gpvac.primitives.best_json import SCHEMA_VERSION, best_json_text, program_of, read_best_json
from gpvac.primitives.files import load_any_program

TEXT = "if_obstacle_ahead(turn_right, forward)"


def test_what_the_writer_writes_the_reader_reads(tmp_path):
    record = {"program": TEXT, "primitive_set": {"name": "vacuum", "version": 1, "id": "vacuum-1"},
              "fitness": 0.5}
    path = tmp_path / "best.json"
    path.write_text(best_json_text(record))
    data = read_best_json(path)
    assert data["schema_version"] == SCHEMA_VERSION == 1
    assert list(json.loads(path.read_text()))[0] == "schema_version"
    assert {k: data[k] for k in record} == record
    assert str(program_of(data, path)) == str(parse_program(TEXT, "vacuum-1"))


@pytest.mark.parametrize("shape", [
    {"primitive_set": "vacuum"},
    {"primitive_set": "vacuum-1"},
    {"primitive_set": "vacuum", "primitive_set_version": 1},
    {"primitive_set": {"name": "vacuum", "version": 1}},
    {"primitive_set": {"name": "vacuum", "version": 1, "id": "vacuum-1"}},
    {},
])
def test_version_less_files_of_every_shape_still_read(tmp_path, shape):
    path = tmp_path / "old.json"
    path.write_text(json.dumps({"program": TEXT, **shape}))
    program = load_any_program(path)
    assert program.pset.name == "vacuum" and len(program) == 3
    if "1" in json.dumps(shape):  # a version named: that version
        assert program.pset.id == "vacuum-1"


def test_a_newer_schema_is_one_clear_error(tmp_path, capsys):
    path = tmp_path / "future.json"
    path.write_text(json.dumps({"schema_version": SCHEMA_VERSION + 1, "program": TEXT}))
    with pytest.raises(ProgramError, match="schema_version 2 is newer than this gpvac reads"):
        read_best_json(path)
    with pytest.raises(CheckpointError, match=str(path)):
        read_best_json(path, CheckpointError)
    assert main(["run", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gpvac: error: ") and str(path) in err and "upgrade gpvac" in err


@pytest.mark.parametrize("version", ["1", -1, 1.5, True])
def test_a_schema_version_that_is_not_a_whole_number_is_refused(tmp_path, version):
    path = tmp_path / "odd.json"
    path.write_text(json.dumps({"schema_version": version, "program": TEXT}))
    with pytest.raises(ProgramError, match="schema_version"):
        read_best_json(path)
