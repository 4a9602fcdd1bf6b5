"""The numba pose corrector (gpvac.robot._localize_kernel, behind Localizer) against its
plain-Python twin (gpvac.robot._localize_reference): the same corrections, to the last few
bits, on the states of real SimRobot runs -- wall lines, map matching, touches and scan
matching -- and the pieces (line fit, scan shift) on their own."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gpvac.primitives.files import load_any_program
from gpvac.robot import _localize_kernel as LK
from gpvac.robot import _localize_reference as REF
from gpvac.robot._scan_match import SCAN_RES, best_shift, distance_field
from gpvac.robot.control import run_loop
from gpvac.robot.interface import SimRobot
from gpvac.robot.localize import KernelLocalizer, fit_line
from gpvac.robot.strategies import build_strategy, program_localizer_settings
from gpvac.robot.strategies.boustrophedon import LOCALIZER
from gpvac.sim.rooms import load_room


def _states(what, room, minutes, seed=0, cone=None):
    """The raw states a corrector saw in a SimRobot run of ``what`` (its own corrector on;
    ``cone``: the sonar beam's half-angle, default the world's single ray)."""
    robot = SimRobot(room, seed=seed, **({} if cone is None else {"sonar_cone": cone}))
    plan = build_strategy(what, room=room, start_pose=robot.start_pose, seed=seed)
    seen = []
    loc = plan.localizer

    class Recording:
        def correct(self, state):
            seen.append(state)
            return loc.correct(state)

    run_loop(robot, plan.arbiter, duration=minutes * 60.0, localizer=Recording())
    return seen


CONE = math.radians(15)


@pytest.mark.parametrize("what,room,settings,minutes,kinds,cone", [
    ("experiments/programs/situated_vacuum3_best.json", "living_room", "program", 3.0, {"heading", "x", "y"}, None),
    ("boustrophedon", "bedroom", LOCALIZER, 3.0, {"heading", "scan"}, None),
    ("boustrophedon", "living_room", LOCALIZER, 2.0, {"heading", "scan"}, CONE),  # cone echoes on the map
    ("north-south", None, {}, 2.0, {"heading"}, CONE),  # ... and by the room axes, without a map
])
def test_the_kernel_corrects_as_its_python_twin_does(what, room, settings, minutes, kinds, cone):
    state_room = load_room(room or "living_room")
    room = None if room is None else state_room
    states = _states(what, state_room, minutes, cone=cone)
    assert all(s.sonar_cone == (cone or 0.0) for s in states)
    if settings == "program":
        settings = program_localizer_settings(load_any_program(what), room)
        assert settings.get("contact")  # the map program's corrector: touches too
    fast, slow = KernelLocalizer(room, **settings), REF.ReferenceLocalizer(room, **settings)
    a = np.array([fast.correct(s).pose for s in states])
    b = np.array([slow.correct(s).pose for s in states])
    assert np.abs(a - b).max() < 1e-9
    assert [c[1] for c in fast.corrections] == [c[1] for c in slow.corrections]
    assert np.allclose([c[2] for c in fast.corrections], [c[2] for c in slow.corrections], rtol=0, atol=1e-9)
    # the runs exercised what they are meant to: the corrector moved the estimate, by each means
    assert kinds <= {c[1] for c in fast.corrections}
    assert np.abs(a - np.array([s.pose for s in states])).max() > 0.01


def test_fit_line_agrees_with_the_python_fit():
    rng = np.random.default_rng(3)
    for _ in range(200):
        n = int(rng.integers(8, 61))
        x = np.sort(rng.uniform(0, 2, n))
        slope = rng.uniform(-0.2, 0.2)
        pts = np.column_stack((x, 0.5 + slope * x + rng.normal(0, 0.004, n)))
        k = rng.integers(0, n, 3)
        pts[k, 1] += rng.uniform(-0.3, 0.3, 3)
        got, want = fit_line(pts, 0.006, 0.75), REF.fit_line(pts, 0.006, 0.75)
        assert (got is None) == (want is None)
        if got is not None:
            assert len(got[2]) == len(want[2])
            assert np.allclose(got[0], want[0], atol=1e-12) and np.allclose(got[1], want[1], atol=1e-12)
            assert np.array_equal(got[2], want[2])


def test_scan_shift_agrees_with_the_python_search():
    """Echo points along two walls of a room, displaced by a known shift (and turn): both
    searches find the same shift back, and say none when the points fit nowhere."""
    room = load_room("bedroom")
    field, res = distance_field(room, SCAN_RES)
    rng = np.random.default_rng(5)
    h, w = room.rows * room.cell_size, room.cols * room.cell_size
    cs = room.cell_size
    angles = np.linspace(-0.15, 0.15, 2 * int(round(0.15 / 0.02)) + 1)
    for trial in range(20):
        ys = rng.uniform(1.0, h - 1.0, 40)
        xs = rng.uniform(1.0, w - 1.0, 40)
        pts = np.vstack((np.column_stack((np.full(40, cs), ys)), np.column_stack((xs, np.full(40, cs)))))
        d = rng.uniform(-0.25, 0.25, 2)
        moved = pts + d
        centre = np.array([w / 2, h / 2])
        for turn in (0.0, 0.15):
            want = best_shift((field, res), moved.copy(), 0.4, centre, turn)
            work = moved.copy()
            found, sx, sy, ang = LK.best_shift(field, res, work, len(work), 0.4, centre[0], centre[1],
                                               angles if turn else np.zeros(0), np.empty_like(work))
            assert found == (want is not None)
            if found:
                assert np.allclose((sx, sy), want[0], atol=1e-12) and ang == want[1]
                if not turn:
                    assert np.allclose((sx, sy), -d, atol=0.03)  # (the pull toward no shift)
    noise = rng.uniform(1.0, 3.0, (60, 2))
    assert best_shift((field, res), noise, 0.4) is None
    assert not LK.best_shift(field, res, noise.copy(), 60, 0.4, 0.0, 0.0, np.zeros(0), np.empty_like(noise))[0]


def test_the_kernel_pieces_wrap_and_rotate_like_the_python_ones():
    from gpvac.robot.behaviors import wrap

    for a in (-math.pi, math.pi, -math.pi + 1e-13, 3.5, -7.0, 0.0):
        assert LK.wrap(a) == wrap(a)
    vec = np.zeros(LK.VEC_SIZE)
    LK._rotate_about(vec, 0.1, 1.0, 2.0)
    ref = REF.ReferenceLocalizer(None)
    ref._rotate_about(0.1, 1.0, 2.0)
    assert vec[LK.V_A] == ref.a and np.allclose(vec[LK.V_TX:LK.V_TY + 1], ref.t, atol=1e-15)


def test_localizer_is_the_python_reference_unless_the_kernel_is_asked_for(monkeypatch):
    """SimRobot's figures of record were measured with the Python corrector: it stays the
    default; GPVAC_CORRECTOR=numba gives the kernel's; anything else is refused, naming both."""
    from gpvac.errors import ConfigError
    from gpvac.robot._localize_reference import ReferenceLocalizer
    from gpvac.robot.localize import KernelLocalizer, Localizer
    from gpvac.sim.rooms import load_room

    room = load_room("bedroom")
    monkeypatch.delenv("GPVAC_CORRECTOR", raising=False)
    assert isinstance(Localizer(room, scan=True), ReferenceLocalizer)
    monkeypatch.setenv("GPVAC_CORRECTOR", "numba")
    assert isinstance(Localizer(room, scan=True), KernelLocalizer)
    monkeypatch.setenv("GPVAC_CORRECTOR", "fast")
    with pytest.raises(ConfigError, match="GPVAC_CORRECTOR='fast'.*python, numba"):
        Localizer(room)
