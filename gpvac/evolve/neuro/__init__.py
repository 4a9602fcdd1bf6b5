"""Neuroevolution runs (``[genome] kind = "network"``): CMA-ES (the ``cma`` package) over the
weights of the network controller of :mod:`gpvac.robot.network`, on the same training rooms,
world and fitness as a GP run on the robot, with checkpoints and exact resume.

- :mod:`.run` -- :func:`evolve_network`, :func:`resume_network`: the generation loop, checkpoints
- :mod:`.cmaes` -- the seeded, replayable CMA-ES
- :mod:`.evaluator` -- :class:`NetworkEvaluator`: genomes x situated cases (the drive loop)
- :mod:`.evaluation` -- scoring genomes in this process or in loky workers
- :mod:`.best` -- best.json and the closing table

``gpvac evolve`` and ``gpvac resume`` send a network run here (:func:`is_network_run`).
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "run": ("NeuroOutcome", "evolve_network", "list_checkpoints", "resume_network", "shape_of", "is_network_run",
            "holds_run"),
    "evaluation": ("NeuroPool", "NeuroSpec"),
    "best": ("best_record",),
    "evaluator": ("NetworkEvaluator", "prepare_case"),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
