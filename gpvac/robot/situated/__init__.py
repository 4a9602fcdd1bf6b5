"""Situated evaluation: vacuum programs (``vacuum-1`` to ``vacuum-7``) scored on the simulated
Pioneer (the continuous world).

:class:`SituatedEvaluator` runs a batch of programs x cases (room, start pose, world seed) in
the numba kernel (``_kernel.py``); :func:`reference_run` is its Python twin -- ProgramBehavior
under ``program_strategy``'s arbiter, through the control loop, on SimRobot, which is what
``gpvac simulate PROGRAM --no-localize`` runs. The two give the same floats: the kernel
repeats every operation of the Python path in the same order, and draws its sonar noise,
odometry noise, Escape's coin flips and ``turn_random``'s angles from the very
``numpy.random.Generator`` objects SimRobot and ``program_strategy`` seed (numba draws from a Generator bit for bit as numpy
does). ``tests/robot/test_situated_twin.py`` checks equality on random programs. The kernel
takes the world's frozen records (``ContinuousWorld.arrays()``, ``.sensors()``) and its own
(``_steps``: ProgramParams, Clock, StartState, Generators), never the world's private state;
``SituatedEvaluator(early_stop=...)`` ends cases early (exactly at saturation).

Dead reckoning: with ``SituatedEvaluator(localize=True)`` (``[fitness] robot_localize =
true``) the kernel runs the sonar-line pose corrector every cycle, the very numba functions
behind SimRobot's ``Localizer`` (``gpvac.robot._localize_kernel``), with the settings ``gpvac
simulate`` gives the program (``strategies.program_localizer_settings``: touches too for a
program that plans on the map); its twin is then a SimRobot run with the corrector on
(``reference_run(..., localize=True)``, what ``gpvac simulate PROGRAM`` runs), float for float.
``localize=False`` stays the default, and its twin is ``gpvac simulate --no-localize``. A
program that plans on the map (vacuum-3's ``goto_uncleaned``) leans on the pose estimate, so
it scores far lower where drift goes uncorrected; what the corrector is worth in the fitness
world is measured in docs/speed.md and docs/study.md.

Names load on first use (gpvac._lazy).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "_cases": ("SituatedCase", "SituatedResults", "situated_cases"),
    "_evaluator": ("SituatedEvaluator", "SITUATED_KERNELS"),
    "_reference": ("reference_run", "check_minutes", "world_options", "MAX_MINUTES"),
}


__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
