"""Each strategy on SimRobot in every built-in room reaches its stated coverage.

The table states, per room, the true fraction of the reachable floor each strategy sweeps in
the first 4 simulated minutes: 5 points below the worst of seeds 0-4, rounded down to 5 %
(the test runs seed 0; the margin keeps it steady when the code changes a little, as the
runs are chaotic -- a small change acts like another seed). ``gpvac simulate`` prints the same
numbers. The paper's requirement: North/South vacuums at least 85% of the empty rectangle in
its time (5 minutes here). The long simulations here are marked ``slow`` (``-m "not slow"`` skips them).
"""

import pytest

from gpvac.cli._simulate import simulate
from gpvac.sim.rooms import builtin_room_names, load_room

MINUTES = 4.0
#: room: (north-south, concentric-squares, random-bounce) coverage after 4 minutes
STATED = {
    "bedroom": (0.60, 0.55, 0.45),
    "cluttered_office": (0.40, 0.45, 0.15),
    "corridor_offices": (0.15, 0.20, 0.05),
    "empty_rectangle": (0.80, 0.90, 0.55),
    "kitchen_island": (0.50, 0.70, 0.35),
    "l_shaped": (0.40, 0.30, 0.30),
    "living_room": (0.45, 0.35, 0.25),
    "narrow_gap": (0.80, 0.80, 0.70),
    "two_rooms_door": (0.40, 0.30, 0.25),
    "unreachable_closet": (0.75, 0.70, 0.50),
}
STRATEGIES = ("north-south", "concentric-squares", "random-bounce")


def test_every_built_in_room_has_a_stated_coverage():
    assert set(STATED) == set(builtin_room_names())


@pytest.mark.slow
@pytest.mark.parametrize("room", sorted(STATED))
@pytest.mark.parametrize("k", range(3), ids=STRATEGIES)
def test_strategy_reaches_its_stated_coverage(room, k):
    result, robot, plan, stats = simulate(STRATEGIES[k], load_room(room), minutes=MINUTES, seed=0)
    assert result["coverage"] >= STATED[room][k], (STRATEGIES[k], room, result["coverage"])
    assert result["minutes"] == pytest.approx(MINUTES)
    curve = [c for _, c in result["coverage_curve"]]
    assert curve == sorted(curve)  # coverage never goes down


@pytest.mark.slow
def test_north_south_vacuums_85_percent_of_the_empty_rectangle_in_5_minutes():
    result, robot, plan, stats = simulate("north-south", load_room("empty_rectangle"), minutes=5.0, seed=0)
    assert result["coverage"] >= 0.85
    assert result["collisions"] <= 2
    assert "Shift" in plan.main.history and plan.main.history[0] == "North"


def test_same_seed_same_run_other_seed_other_run():
    room = load_room("bedroom")
    a = simulate("random-bounce", room, minutes=1.0, seed=3)[0]
    b = simulate("random-bounce", room, minutes=1.0, seed=3)[0]
    c = simulate("random-bounce", room, minutes=1.0, seed=4)[0]
    assert a == b
    assert a["coverage_curve"] != c["coverage_curve"]


@pytest.mark.slow
def test_concentric_squares_turns_before_contact_under_either_arbiter():
    """Avoid's short memory (sonar lost within a foot, nothing looking at the front diagonals)
    keeps Concentric Squares off the furniture; the fuzzy variant blends the same behaviors."""
    from gpvac.robot.behaviors import FuzzyArbiter, PriorityArbiter

    room = load_room("living_room")
    for what, kind in (("concentric-squares", PriorityArbiter), ("concentric-squares-fuzzy", FuzzyArbiter)):
        result, robot, plan, stats = simulate(what, room, minutes=3.0, seed=0)
        assert isinstance(plan.arbiter, kind)
        assert result["collisions"] <= 2, (what, result["collisions"])
        assert result["coverage"] >= 0.30, (what, result["coverage"])
