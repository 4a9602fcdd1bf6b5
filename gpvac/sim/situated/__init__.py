"""Situated evaluation: vacuum programs scored on the simulated Pioneer (the continuous world).

:class:`SituatedEvaluator` runs a batch of programs x cases (room, start pose, world seed);
:func:`reference_run` is its Python twin, ``gpvac simulate PROGRAM --no-localize``'s run.
"""

from gpvac.sim.situated._cases import SituatedCase, SituatedResults, situated_cases
from gpvac.sim.situated._evaluator import SituatedEvaluator
from gpvac.sim.situated._reference import reference_run

__all__ = ["SituatedCase", "SituatedEvaluator", "SituatedResults", "reference_run", "situated_cases"]
