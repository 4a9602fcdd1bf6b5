"""The sonar beam across the robot link: the virtual Pioneer senses with the model's beam, the
driver's states report it to the pose corrector, and either can be set (real pty, real
emulator, no mocks)."""

import math
import subprocess
import sys

import pytest

from gpvac.body import SONAR_BEAM
from gpvac.robot.interface import PioneerRobot, default_start_pose
from gpvac.robot.pioneer.emulator import VirtualPioneer
from gpvac.robot.pioneer.models import MODELS
from gpvac.sim.rooms import load_room


def test_every_model_has_the_polaroid_beam():
    assert SONAR_BEAM == pytest.approx(math.radians(15))
    assert {m.sonar_beam for m in MODELS.values()} == {SONAR_BEAM}


@pytest.mark.parametrize("cone", [None, 0.0, math.radians(10)])
def test_the_emulator_senses_with_the_beam_the_driver_reports(cone):
    room = load_room("empty_rectangle")
    emu = VirtualPioneer(room, "pioneer1", seed=0, speed=10, sonar_cone=cone)
    try:
        url = emu.start_pty()
        with PioneerRobot(url, start_pose=default_start_pose(room), sonar_cone=cone) as robot:
            state = robot.state()
    finally:
        emu.shutdown()
    want = SONAR_BEAM if cone is None else cone
    assert emu.world.sonar_cone == pytest.approx(want)
    assert state.sonar_cone == pytest.approx(want)
    assert len(state.sonar) == 7


def test_a_cone_sees_a_wall_the_axis_ray_misses_through_the_emulator():
    """The beam changes what the emulator serves: from the start pose in a corner the diagonal
    sonars see the near walls sooner through a cone than along their axis."""
    room = load_room("empty_rectangle")
    ranges = {}
    for cone in (0.0, SONAR_BEAM):
        emu = VirtualPioneer(room, "pioneer1", seed=0, speed=10, sonar_cone=cone)
        try:
            url = emu.start_pty()
            with PioneerRobot(url, start_pose=default_start_pose(room), sonar_cone=cone) as robot:
                robot.state()
                ranges[cone] = [robot.state().sonar.copy() for _ in range(3)][-1]
        finally:
            emu.shutdown()
    narrow, wide = ranges[0.0], ranges[SONAR_BEAM]
    assert (wide <= narrow + 0.02).all()  # a cone's echo is the nearest surface within it
    assert (wide < narrow - 0.05).any()


@pytest.mark.parametrize("bad", [-0.1, math.pi / 2, math.nan, "wide"])
def test_a_bad_beam_is_refused_before_connecting(bad):
    with pytest.raises(ValueError, match="sonar_cone must be a half-angle"):
        PioneerRobot("/dev/null-not-a-robot", sonar_cone=bad)


def test_the_commands_refuse_a_bad_beam_naming_the_option():
    for cmd in (["emulate", "empty_rectangle", "--pty", "--sonar-cone", "95"],
                ["deploy", "north-south", "--port", "/dev/null", "--sonar-cone", "-3"]):
        out = subprocess.run([sys.executable, "-m", "gpvac", *cmd], check=False, capture_output=True, text=True,
                             timeout=60)
        assert out.returncode == 2, out
        assert "--sonar-cone" in out.stderr and "half-angle in degrees" in out.stderr
