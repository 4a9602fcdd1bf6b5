"""Every strategy and every evolved program of record runs unchanged on the Pioneer in MuJoCo.

Two rooms (the paper's empty rectangle and the furnished living room), two simulated minutes
each, seed 0, through ``simulate(world="mujoco")`` -- the behaviour layer, the arbiter, the
pose corrector and the control loop a real Pioneer gets. The stated coverage is 5 points
below what seed 0 measured when the test was written, rounded down to 5 %
(tests/robot/test_strategies_sim.py states SimRobot's the same way).
"""

import pytest

pytest.importorskip("mujoco")

from gpvac.paths import programs_dir  # noqa: E402
from gpvac.robot.simulation import simulate  # noqa: E402
from gpvac.robot.strategies import STRATEGY_NAMES  # noqa: E402
from gpvac.sim.rooms import load_room  # noqa: E402

MINUTES = 2.0
PROGRAMS = sorted(p.name for p in programs_dir().glob("*.json"))
#: (room, strategy or program file) -> coverage after 2 minutes, seed 0
STATED = {
    ("empty_rectangle", "north-south"): 0.45, ("living_room", "north-south"): 0.35,
    ("empty_rectangle", "concentric-squares"): 0.30, ("living_room", "concentric-squares"): 0.20,
    ("empty_rectangle", "concentric-squares-fuzzy"): 0.30, ("living_room", "concentric-squares-fuzzy"): 0.35,
    ("empty_rectangle", "boustrophedon"): 0.35, ("living_room", "boustrophedon"): 0.30,
    ("empty_rectangle", "random-bounce"): 0.30, ("living_room", "random-bounce"): 0.15,
    ("empty_rectangle", "situated_best.json"): 0.35, ("living_room", "situated_best.json"): 0.25,
    ("empty_rectangle", "situated_drift_best.json"): 0.35, ("living_room", "situated_drift_best.json"): 0.20,
    ("empty_rectangle", "situated_vacuum1_best.json"): 0.30, ("living_room", "situated_vacuum1_best.json"): 0.30,
    ("empty_rectangle", "situated_vacuum3_best.json"): 0.45, ("living_room", "situated_vacuum3_best.json"): 0.30,
    ("empty_rectangle", "situated_vacuum4_best.json"): 0.45, ("living_room", "situated_vacuum4_best.json"): 0.35,
    ("empty_rectangle", "evolved_reactive_round6.json"): 0.30, ("living_room", "evolved_reactive_round6.json"): 0.20,
    ("empty_rectangle", "evolved_reactive_record.json"): 0.45, ("living_room", "evolved_reactive_record.json"): 0.25,
    ("empty_rectangle", "evolved_record.json"): 0.50, ("living_room", "evolved_record.json"): 0.30,
    ("empty_rectangle", "neuro_best.json"): 0.0, ("living_room", "neuro_best.json"): 0.0,
}
#: What does not transfer yet, measured (seed 0, 2 min): the evolved network stands still in
#: MuJoCo (0.04 m driven; 51 % of unseen rooms in 10 min on SimRobot). Strict: a fix shows here.
#: (The vacuum-4 program's estimate drifted 0.98 m in living_room while the pose corrector put
#: every echo of MuJoCo's sonar cone on the transducer's axis; placed where the cone saw them,
#: it stays within 0.01 m and covers 40.7 %.)
#: Why the network stands still: it commands full reverse and a full turn from its first cycle,
#: backs into the corner behind its start pose within 0.3 s, and keeps pushing; in MuJoCo both
#: wheels then push the chassis into the walls and wall friction holds it (0.04 m in 2 min),
#: while the continuous world lets a blocked disc turn freely ("rotation is always free") and
#: the turn frees it. With frictionless walls MuJoCo lets it go (and becomes unstable). The
#: network relies on our world's contact model; our code scales its inputs and outputs right.
NETWORK_PINNED = "the evolved network reverses into a corner and is pinned there by wall friction in MuJoCo"
KNOWN_MISSES = {
    ("empty_rectangle", "neuro_best.json"): NETWORK_PINNED,
    ("living_room", "neuro_best.json"): NETWORK_PINNED,
}


def _cases():
    for what in list(STRATEGY_NAMES) + PROGRAMS:
        for room in ("empty_rectangle", "living_room"):
            why = KNOWN_MISSES.get((room, what))
            marks = [pytest.mark.xfail(reason=why, strict=True)] if why else []
            yield pytest.param(room, what, marks=marks, id=f"{what}-{room}")


def test_the_programs_of_record_are_here_and_stated():
    assert len(PROGRAMS) >= 4
    assert set(STATED) == {(r, w) for r in ("empty_rectangle", "living_room") for w in list(STRATEGY_NAMES) + PROGRAMS}


@pytest.mark.parametrize("room, what", list(_cases()))
def test_runs_unchanged_in_mujoco(room, what):
    path = programs_dir() / what
    result, robot, plan, stats = simulate(str(path) if path.is_file() else what, load_room(room),
                                          minutes=MINUTES, seed=0, world="mujoco")
    assert result["minutes"] == pytest.approx(MINUTES) and stats.reason == "time"
    curve = [c for _, c in result["coverage_curve"]]
    assert curve == sorted(curve) and curve[-1] == result["coverage"]
    assert result["coverage"] >= STATED[room, what], (room, what, result["coverage"])
    assert result["pose_error_mean_m"] < 0.5
    assert robot.world.distance > 5.0  # it drove: more than 5 m in two minutes
