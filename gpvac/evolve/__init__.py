"""Evolution runs (the only gpvac package that imports DEAP).

The subpackages follow a run from its config to its folder:

- :mod:`~gpvac.evolve.config` -- ``experiments/*.toml`` -> a frozen, checked :class:`EvolveConfig`
- :mod:`~gpvac.evolve.gp` -- the GP machinery: the DEAP boundary (creator classes, primitive
  sets, tree <-> Program), variation, selection (tournaments, Koza's over-selection, picking
  programs out of a batch), ADF individuals, the toolbox
- :mod:`~gpvac.evolve.evaluation` -- the fitness problem (training and held-out cases, the
  picklable spec) and the pool of worker processes (joblib's loky, or dask) that scores it
- :mod:`~gpvac.evolve.run` -- the run: the generation loop (:class:`Evolver`), its state,
  checkpoints (JSON, atomic, resumable bit for bit), the run lock, the manifest of written
  files, progress, and what a run leaves (``best.json``, ``logbook.csv``, ``fitness.png``)

Names load on first use (PEP 562), so an evaluation worker that unpickles a spec imports
only the evaluation modules, not DEAP, matplotlib or the run driver.
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "run.checkpoint": ("latest_checkpoint", "list_checkpoints", "read_checkpoint", "save_checkpoint"),
    "config.run_config": ("EvolveConfig", "config_from_dict", "describe_keys", "load_config"),
    "run.evolver": ("LOG_COLUMNS", "Evolver", "RunState"),
    "evaluation.pool": ("EvaluationPool",),
    "evaluation.problem": ("EvalSpec", "Problem"),
    "run.state": ("RunOutcome",),
    "run.driver": ("default_run_dir", "evolve", "resume"),
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
