"""Program text: round trips, rejections with positions, and no way to reach Python."""

import numpy as np
import pytest

from gpvac.errors import ProgramError
from gpvac.primitives import LAWNMOWER, VACUUM, VACUUM2, format_program, load_program_file, parse_program, program_file_text
from gpvac.primitives.random_programs import random_program


@pytest.mark.parametrize("pset", [VACUUM, VACUUM2, LAWNMOWER], ids=lambda p: p.id)
def test_random_programs_round_trip_exactly(pset):
    rng = np.random.default_rng(7)
    for _ in range(500):
        prog = random_program(pset, rng, max_height=7)
        text = format_program(prog)
        again = parse_program(text, pset)
        assert again == prog
        assert format_program(again) == text


def test_deap_style_text_parses_and_prints_identically():
    text = "prog2(if_obstacle_ahead(turn_right, forward), forward)"
    prog = parse_program(text, "vacuum")
    assert str(prog) == text
    assert len(prog) == 5 and prog.height == 2


def test_whitespace_newlines_and_comments_are_ignored():
    text = "prog2( ; first\n  turn_left ,\n\tforward )  ; done\n"
    assert str(parse_program(text, VACUUM)) == "prog2(turn_left, forward)"


@pytest.mark.parametrize("text, message, column", [
    ("foo", "unknown primitive 'foo'", 1),
    ("prog2(forward, jump)", "unknown primitive 'jump'", 16),
    ("prog2(forward)", "prog2 takes 2 arguments, got 1", 14),
    ("prog2(forward, forward, forward)", "takes 2 arguments, got more", 23),
    ("forward(turn_left)", "forward is a terminal", 8),
    ("if_obstacle_ahead", "needs 2 arguments", 1),
    ("forward forward", "unexpected text after the program", 9),
    ("prog2(forward, forward", "text ended", 23),
    ("", "empty program text", 1),
    ("prog2(forward; turn_left)", "text ended", 26),
])
def test_bad_text_is_refused_with_the_position(text, message, column):
    with pytest.raises(ProgramError) as info:
        parse_program(text, VACUUM)
    assert message in str(info.value)
    assert f"column {column}" in str(info.value)


def test_nesting_deeper_than_200_is_refused_but_200_is_fine():
    ok = "prog2(turn_left, " * 200 + "forward" + ")" * 200
    assert parse_program(ok, VACUUM).height == 200
    deep = "prog2(turn_left, " * 201 + "forward" + ")" * 201
    with pytest.raises(ProgramError, match="deeper than 200"):
        parse_program(deep, VACUUM)


@pytest.mark.parametrize("attack", [
    "__import__('os').system('touch /tmp/gpvac_pwned')",
    "prog2(forward, __import__)",
    "prog2(forward, (1+2))",
    "exec",
    "eval(forward)",
    "prog2(forward, open)",
])
def test_text_that_tries_to_run_python_is_refused(attack, tmp_path):
    with pytest.raises(ProgramError):
        parse_program(attack, VACUUM)


def test_constants_are_checked_for_range_and_shape():
    assert str(parse_program("frog(vec(7,0))", LAWNMOWER)) == "frog(vec(7,0))"
    with pytest.raises(ProgramError, match="outside 0..7"):
        parse_program("frog(vec(8,0))", LAWNMOWER)
    with pytest.raises(ProgramError, match="expected ','"):
        parse_program("frog(vec(1))", LAWNMOWER)
    with pytest.raises(ProgramError, match="unknown primitive 'vec'"):
        parse_program("vec(1,2)", VACUUM)


def test_program_file_header_names_the_set(tmp_path):
    prog = parse_program("progn2(mow, left)", LAWNMOWER)
    path = tmp_path / "p.txt"
    path.write_text(program_file_text(prog, comment="a test"))
    assert load_program_file(path) == prog
    with pytest.raises(ProgramError, match="written for lawnmower-1"):
        load_program_file(path, pset="vacuum")
    bad = tmp_path / "bad.txt"
    bad.write_text("; primitive-set: vacuum-9\nforward\n")
    with pytest.raises(ProgramError, match="unknown primitive set"):
        load_program_file(bad)
    err = tmp_path / "err.txt"
    err.write_text("; primitive-set: vacuum-1\nprog2(forward,\n  junk)\n")
    with pytest.raises(ProgramError, match=r"err.txt: unknown primitive 'junk' .*line 3, column 3"):
        load_program_file(err)


def test_shipped_baseline_programs_load():
    from gpvac.paths import programs_dir

    for name in ("north_south", "random_walk", "wall_bounce"):
        prog = load_program_file(programs_dir() / f"{name}.txt")
        assert prog.pset.id == "vacuum-1"
