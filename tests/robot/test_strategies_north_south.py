"""North/South's passed-object trigger must not fire on walls (a wider trigger, tried and not
kept, did while the robot turned north off the south wall: docs/history.md)."""

from gpvac.robot.simulation import simulate
from gpvac.sim.rooms import load_room


def test_north_south_turning_off_a_wall_is_no_passed_object():
    """Start 2 faces west in the south-east corner: the robot turns north with the south wall
    sweeping past its left, which is no object passed on a North leg."""
    for seed in (0, 1):
        _, _, ns, _ = simulate("north-south", load_room("empty_rectangle"), minutes=4.0, seed=seed, start=2)
        assert "TraverseObstacle" not in ns.main.history, seed
        assert ns.main.triggers == [], seed
