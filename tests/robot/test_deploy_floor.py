"""The deploy path's floor raster and start pose (no world built) are the simulator's."""

import numpy as np
import pytest

from gpvac.robot.interface import default_start_pose
from gpvac.robot.pioneer.models import get_model
from gpvac.robot.runlog import CoverageEstimate
from gpvac.sim.continuous import ContinuousWorld
from gpvac.sim.rooms import load_room


@pytest.mark.parametrize("name, start", [("living_room", 0), ("narrow_gap", 0), ("l_shaped", 1)])
def test_the_estimate_and_the_start_pose_match_the_world(name, start):
    room = load_room(name)
    if start >= len(room.starts):
        start = 0
    for model in ("pioneer1", "p3dx"):
        body = get_model(model).body()
        world = ContinuousWorld(room, body, start=start)
        est = CoverageEstimate(room, body, start)
        assert est.start_pose == world.start_pose
        assert np.array_equal(est.floor, world.reachable_floor[::-1]) and est.res == world.resolution
    assert default_start_pose(room, start) == ContinuousWorld(room, start=start).start_pose
