"""What any Pioneer must do for the driver: the virtual one always, a real one on request.

Set ``GPVAC_ROBOT_URL`` (e.g. ``/dev/ttyUSB0`` or ``socket://127.0.0.1:8101`` for MobileSim) and
optionally ``GPVAC_ROBOT_MODEL`` (default pioneer1) to run the same checks against it. They
never move the robot.
"""

import math
import os

import pytest

from gpvac.robot.pioneer.driver import Pioneer
from gpvac.robot.pioneer.emulator import VirtualPioneer
from gpvac.sim.ascii_room import parse_ascii_room

ROOM = parse_ascii_room("""
#######
#.....#
#.>...#
#.....#
#######
""", name="contract")


@pytest.fixture(params=["virtual", "env"])
def target(request):
    if request.param == "env":
        url = os.environ.get("GPVAC_ROBOT_URL")
        if not url:
            pytest.skip("set GPVAC_ROBOT_URL to run the contract against a real robot or MobileSim")
        yield url, os.environ.get("GPVAC_ROBOT_MODEL", "pioneer1"), False
        return
    emu = VirtualPioneer(ROOM, model="pioneer1", speed=10)
    yield emu.start_tcp(port=0), "pioneer1", True
    emu.shutdown()


def test_contract_connect_read_close(target):
    url, model, virtual = target
    with Pioneer(url, model=model) as robot:
        assert robot.subclass and robot.robot_class
        first = robot.wait_sip(timeout=2.0)
        for _ in range(20):
            s = robot.wait_sip(timeout=2.0)
        assert s.sip_count >= first.sip_count + 20
        assert 5.0 < s.battery < 30.0
        assert len(s.sonar) == robot.model.sonar_count == len(robot.sonar_poses)
        assert all(math.isfinite(v) for v in (s.x, s.y, s.theta, s.v, s.w))
        # nothing was commanded: the robot stood still, and its odometry says so
        assert s.v == first.v == 0.0 and s.w == 0.0
        assert math.hypot(s.x - first.x, s.y - first.y) < 0.005 and abs(s.theta - first.theta) < 0.01
        if virtual:
            assert s.digital_inputs == 0  # the virtual robot stands 0.38 m from every wall: no light module (4 in) sees one
        robot.stop()
    assert not robot.is_open
