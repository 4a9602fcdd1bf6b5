"""The situated kernel against its Python twin (ProgramBehavior under program_strategy's
arbiter, through the control loop, on SimRobot): the same floats for random programs."""

from __future__ import annotations

import numpy as np
import pytest

from gpvac.primitives import VACUUM, VACUUM2, VACUUM3, VACUUM4, VACUUM7, parse_program
from gpvac.primitives.files import load_any_program
from gpvac.primitives.random_programs import random_program
from gpvac.sim.ascii_room import parse_ascii_room
from gpvac.sim.rooms import load_room
from gpvac.robot.situated import SituatedCase, SituatedEvaluator, reference_run, situated_cases

FIELDS = ("coverage", "auc", "collisions", "distance", "actions")
# small rooms, so that short runs reach walls and furniture (bumps, Escape, dropouts)
BOX = """
#########
#^......#
#..##...#
#..##..<#
#.......#
#v......#
#########
"""
CORNERS = """
########
#>.#...#
#..#...#
#......#
#...#..#
#..^#..#
########
"""
# a room small enough that goto_uncleaned vacuums all of its floor within minutes
TINY = """
######
#^...#
#....#
#....#
######
"""


def _rooms():
    return [parse_ascii_room(BOX, "box"), parse_ascii_room(CORNERS, "corners"), load_room("bedroom")]


def _programs(n: int, seed: int, pset=VACUUM):
    rng = np.random.default_rng(seed)
    return [random_program(pset, rng, max_height=6, min_height=2) for _ in range(n)]


def assert_kernel_is_twin(programs, minutes: float, **options):
    """The kernel and SimRobot on ``programs`` x the small rooms (two world seeds each, starts
    alternating): every field the same; returns (cases, the kernel's results)."""
    cases = [SituatedCase(r, k % 2, seed) for k, r in enumerate(_rooms()) for seed in (0, 11)]
    ev = SituatedEvaluator(cases, minutes=minutes, **options)
    kernel = ev.evaluate(programs)
    twin = ev.evaluate_reference(programs)
    for f in FIELDS:
        assert np.array_equal(getattr(kernel, f), getattr(twin, f)), f
    return cases, kernel


@pytest.mark.parametrize("pset", [VACUUM, VACUUM2, VACUUM3, VACUUM4, VACUUM7], ids=lambda p: p.id)
def test_kernel_equals_python_twin_on_random_programs(pset):
    _, kernel = assert_kernel_is_twin(_programs(20, 8, pset), 0.25)
    # the runs did what the comparison needs to mean something: moves, turns, bumps
    assert kernel.coverage.max() > 0.05 and kernel.actions.min() >= 1
    assert kernel.collisions.sum() > 0


@pytest.mark.parametrize("lighting,noise,flow,predict", [("standard", True, True, True),
                                                          ("half", False, True, False),
                                                          ("standard", True, False, False)])
def test_kernel_equals_twin_over_minutes(lighting, noise, flow, predict):
    """A longer run of the paper's hand-made program: Escape, drift and the maps come into
    play; every execution (flow with and without predict, stop-and-go)."""
    program = load_any_program("experiments/programs/north_south.txt")
    case = SituatedCase(load_room("living_room"), 1, 3)
    opts = {"lighting": lighting, "noise": noise, "flow": flow, "predict": predict}
    k = SituatedEvaluator([case], minutes=1.0, **opts).evaluate([program])
    ref = reference_run(program, case, 1.0, **opts)
    for f in FIELDS:
        assert getattr(k, f)[0, 0] == ref[f], f


#: random bounce and a lane sweep written in vacuum-2
BOUNCE = "prog2(forward_until_obstacle, turn_random)"
LANES = ("prog2(forward_until_obstacle, if_facing_north(prog3(turn_right, forward, turn_right), "
         "prog3(turn_left, forward, turn_left)))")


@pytest.mark.parametrize("text,flow", [(BOUNCE, True), (LANES, True), (LANES, False)])
def test_vacuum2_kernel_equals_twin_over_minutes(text, flow):
    program = parse_program(text, VACUUM2)
    case = SituatedCase(load_room("living_room"), 0, 5)
    k = SituatedEvaluator([case], minutes=1.5, flow=flow).evaluate([program])
    ref = reference_run(program, case, 1.5, flow=flow)
    for f in FIELDS:
        assert getattr(k, f)[0, 0] == ref[f], f
    assert ref["distance"] > 5.0 and ref["actions"] > 10  # long straight runs, each many cells


#: vacuum-7: runs that end beside openings, turning through them (and bouncing otherwise)
DOORS = ("prog2(forward_to_opening, if_obstacle_ahead(turn_random, if_obstacle_left(turn_right, "
         "if_obstacle_right(turn_left, turn_random))))")


#: two rooms joined by a door, along a corridor (the run ends beside the door in either
#: direction); bedroom's run ends beside an opening once in the two minutes, too
TWO_ROOMS = """
##############
#............#
#............#
######..######
#............#
#>...........#
##############
"""


#: vacuum-7's bit of memory: lanes whose U-turns alternate by the bit (a flip after each)
FLAG_LANES = ("prog2(forward_until_obstacle, if_flag(prog3(turn_left, forward, prog2(turn_left, flip)), "
              "prog3(turn_right, forward, prog2(turn_right, flip))))")


@pytest.mark.parametrize("room,noise,text", [("two_rooms", True, DOORS), ("bedroom", False, DOORS),
                                             ("bedroom", True, FLAG_LANES)])
def test_vacuum7_kernel_equals_twin_over_minutes(room, noise, text):
    program = parse_program(text, VACUUM7)
    case = SituatedCase(parse_ascii_room(TWO_ROOMS, room) if room == "two_rooms" else load_room(room), 0, 2)
    k = SituatedEvaluator([case], minutes=2.0, noise=noise).evaluate([program])
    ref = reference_run(program, case, 2.0, noise=noise)
    for f in FIELDS:
        assert getattr(k, f)[0, 0] == ref[f], f
    assert ref["distance"] > 5.0 and ref["actions"] > 10


#: vacuum-3: the map-based move alone, and under a reactive bounce
GOTO = "goto_uncleaned"
GOTO_BOUNCE = "prog2(goto_uncleaned, if_obstacle_ahead(turn_random, forward_until_obstacle))"


@pytest.mark.parametrize("text,room,minutes", [(GOTO, "living_room", 4.0), (GOTO, "box", 6.0),
                                               (GOTO_BOUNCE, "two_rooms_door", 3.0)])
def test_vacuum3_kernel_equals_twin_over_minutes(text, room, minutes):
    """goto_uncleaned's plans, turns, drives, blocked cells and (in the small box, where every
    cell is soon cleaned) new passes: the same floats in the kernel and on SimRobot."""
    program = parse_program(text, VACUUM3)
    r = parse_ascii_room(BOX, "box") if room == "box" else load_room(room)
    case = SituatedCase(r, 0, 5)
    k = SituatedEvaluator([case], minutes=minutes).evaluate([program])
    ref = reference_run(program, case, minutes)
    for f in FIELDS:
        assert getattr(k, f)[0, 0] == ref[f], f
    assert ref["coverage"] > 0.3 and ref["actions"] > 20


#: vacuum-4: the hand-written compositions (lanes, U-turns, the map move) and a lane bounce
LANE_BOUNCE = "prog2(lane_forward, if_cleaned_right(turn_left, if_obstacle_ahead(turn_random, turn_right)))"


@pytest.mark.parametrize("source,room,minutes,flow", [
    ("experiments/programs/lane_goto_vacuum4.txt", "living_room", 4.0, True),
    ("experiments/programs/lane_sweep_vacuum4.txt", "two_rooms_door", 3.0, True),
    ("experiments/programs/sweep_vacuum4.txt", "box", 5.0, True),
    (LANE_BOUNCE, "living_room", 2.0, False),
])
def test_vacuum4_kernel_equals_twin_over_minutes(source, room, minutes, flow):
    """lane_forward's targets from the cleaned map, its lane steering, the cleaned-side
    sensors read during a flow (and stop-and-go), beside goto_uncleaned's plans and new
    passes (the small box): the same floats in the kernel and on SimRobot."""
    program = load_any_program(source) if source.endswith(".txt") else parse_program(source, VACUUM4)
    assert program.pset.id == "vacuum-4"
    r = parse_ascii_room(BOX, "box") if room == "box" else load_room(room)
    case = SituatedCase(r, 0, 7)
    k = SituatedEvaluator([case], minutes=minutes, flow=flow).evaluate([program])
    ref = reference_run(program, case, minutes, flow=flow)
    for f in FIELDS:
        assert getattr(k, f)[0, 0] == ref[f], f
    assert ref["coverage"] > 0.15 and ref["actions"] > 20


def test_cases_and_fitness():
    rooms = [load_room("bedroom"), load_room("empty_rectangle")]
    cases = situated_cases(rooms, seeds=2, starts=1, base_seed=4)
    assert [c.label.split("@")[0] for c in cases] == ["bedroom#0", "bedroom#0", "empty_rectangle#0",
                                                      "empty_rectangle#0"]
    assert len({c.seed for c in cases}) == 4
    assert [c.seed for c in cases] == [c.seed for c in situated_cases(rooms, seeds=2, starts=1, base_seed=4)]
    with pytest.raises(ValueError, match="seeds"):
        situated_cases(rooms, seeds=0)
    with pytest.raises(ValueError, match="minutes"):
        SituatedEvaluator(cases, minutes=0)
    r = SituatedEvaluator(cases[:2], minutes=0.2).evaluate(_programs(2, 1))
    assert r.coverage.shape == (2, 2)
    base = r.fitness()
    assert np.allclose(base, r.coverage.mean(axis=1))
    assert np.all(r.fitness(bump_penalty=0.01) <= base)
    assert np.all(r.fitness("auc") <= base + 1e-12)


def test_an_evaluator_for_other_minutes_gives_a_fresh_ones_floats_on_the_same_prepared_rooms():
    """for_minutes (the screen's 10 and 20 minutes): the rooms are built once, the results are
    those of an evaluator made for that duration, and a bad duration is refused."""
    cases = situated_cases([load_room("living_room")], seeds=2, starts=1)
    programs = _programs(3, 4, VACUUM3)
    long = SituatedEvaluator(cases, minutes=0.6, localize=True)
    short = long.for_minutes(0.3)
    assert short.prepared is long.prepared and (short.minutes, long.minutes) == (0.3, 0.6)
    for ev, minutes in ((short, 0.3), (long, 0.6)):
        got, want = ev.evaluate(programs), SituatedEvaluator(cases, minutes=minutes, localize=True).evaluate(programs)
        for f in FIELDS:
            np.testing.assert_array_equal(getattr(got, f), getattr(want, f), f)
    with pytest.raises(ValueError, match="minutes"):
        long.for_minutes(0)


def test_an_early_stop_fills_in_the_curve_with_the_floats_of_the_full_run():
    """A program that turns in place vacuums nothing after its first turn: the window stops it
    there, and the rest of its curve, filled in as if the coverage held, gives the very area
    under the curve of the full run (and its coverage), as does any stopped case that would
    have found no more floor. Saturation (all floor vacuumed) stops nothing here: in 3 minutes even this
    small room is not vacuumed to its last fine cell, so its results are the full run's."""
    programs = [parse_program("turn_left", VACUUM3), parse_program("goto_uncleaned", VACUUM3)]
    cases = [SituatedCase(parse_ascii_room(TINY, "tiny"), 0, s) for s in (0, 1)]
    full = SituatedEvaluator(cases, minutes=3.0).evaluate(programs)
    win = SituatedEvaluator(cases, minutes=3.0, early_stop="window", stop_window=20.0).evaluate(programs)
    assert (full.cycles == 1800).all() and (win.cycles[0] < 400).all()
    held = win.coverage == full.coverage  # nothing more was vacuumed after the stop
    assert held[0].all()
    assert np.array_equal(win.auc[held], full.auc[held])
    sat = SituatedEvaluator(cases, minutes=3.0, early_stop="saturated").evaluate(programs)
    for f in FIELDS:
        assert np.array_equal(getattr(sat, f), getattr(full, f)), f


@pytest.mark.parametrize("kwargs,match", [
    ({"early_stop": "sometimes"}, "early_stop must be one of"),
    ({"early_stop": "window", "stop_window": 0.0}, "more than 0 s and at most"),
    ({"early_stop": "window", "stop_window": 61.0}, "at most the case's 60 s"),
])
def test_a_bad_early_stop_is_refused_naming_the_fix(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SituatedEvaluator([SituatedCase(load_room("bedroom"))], minutes=1.0, **kwargs)


@pytest.mark.parametrize("pset", [VACUUM, VACUUM3], ids=lambda p: p.id)
def test_kernel_with_the_pose_corrector_equals_simrobot_with_it(pset, monkeypatch):
    """localize=True: the corrector runs inside the kernel as Localizer runs on SimRobot (the
    settings gpvac simulate gives each program; SimRobot on the kernel's corrector,
    GPVAC_CORRECTOR=numba): the same floats on random programs."""
    monkeypatch.setenv("GPVAC_CORRECTOR", "numba")
    _, kernel = assert_kernel_is_twin(_programs(10, 21, pset), 0.5, localize=True)
    assert kernel.coverage.max() > 0.05 and kernel.collisions.sum() > 0


@pytest.mark.parametrize("source,room,minutes", [
    ("experiments/programs/situated_vacuum3_best.json", "living_room", 4.0),
    ("experiments/programs/north_south.txt", "bedroom", 3.0),
])
def test_kernel_with_the_pose_corrector_over_minutes(source, room, minutes, monkeypatch):
    """Minutes of drift, wall fits, map matches and (for the map program) touches: the kernel
    with the corrector gives SimRobot's floats (on the kernel's corrector), and the corrector
    changed the run."""
    monkeypatch.setenv("GPVAC_CORRECTOR", "numba")
    program = load_any_program(source)
    case = SituatedCase(load_room(room), 0, 2)
    k = SituatedEvaluator([case], minutes=minutes, localize=True).evaluate([program])
    ref = reference_run(program, case, minutes, localize=True)
    for f in FIELDS:
        assert getattr(k, f)[0, 0] == ref[f], f
    off = SituatedEvaluator([case], minutes=minutes).evaluate([program])
    assert (off.distance[0, 0], off.coverage[0, 0]) != (k.distance[0, 0], k.coverage[0, 0])
