"""Situated evaluation: vacuum programs (``vacuum-1`` and ``vacuum-2``) scored on the
simulated Pioneer (the continuous world).

:class:`SituatedEvaluator` runs a batch of programs x cases (room, start pose, world seed) in
the numba kernel (``_kernel.py``); :func:`reference_run` is its Python twin -- ProgramBehavior
under ``program_strategy``'s arbiter, through the control loop, on SimRobot, which is what
``gpvac simulate PROGRAM --no-localize`` runs. The two give the same floats: the kernel
repeats every operation of the Python path in the same order, and draws its sonar noise,
odometry noise, Escape's coin flips and ``turn_random``'s angles from the very
``numpy.random.Generator`` objects SimRobot and ``program_strategy`` seed (numba draws from a Generator bit for bit as numpy
does). ``tests/sim/test_situated_twin.py`` checks equality on random programs.

Dead reckoning: the kernel does not run the sonar-line pose corrector
(``gpvac.robot.localize``), so ``localize=False`` is the default here, and its twin is a
SimRobot run with the localizer off (``gpvac simulate --no-localize``). Measured on SimRobot
(stop-and-go execution, 10 simulated minutes, living_room / bedroom / kitchen_island x seeds
0-1): the quickstart's evolved best covers 73.5 % with the corrector and 69.9 % without;
the grid North/South program 68.2 % and 65.9 %. Half of the runs are the same
either way (the corrector never fires); where the drift matters it costs a few points, so a
program evolved here is scored slightly pessimistically against what ``gpvac simulate`` and
``gpvac deploy`` (corrector on) give. ``SituatedEvaluator(localize=True)`` runs the Python
twin with the corrector instead of the kernel (slow; for checks).

Names load on first use (gpvac._lazy).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "SituatedCase": "_cases", "SituatedResults": "_cases", "situated_cases": "_cases",
    "SituatedEvaluator": "_evaluator",
    "reference_run": "_reference",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
