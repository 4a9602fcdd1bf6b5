"""Evolution runs (the only gpvac package that imports DEAP).

Config (``experiments/*.toml``) -> :class:`Evolver` (ask/tell, elitism, hall of fame) ->
:class:`EvaluationPool` (joblib's loky processes or dask) -> checkpoints (JSON, atomic,
resumable bit for bit) -> ``best.json``, ``logbook.csv``, ``fitness.png``. See ``run.py``.

Names load on first use (PEP 562), so an evaluation worker that unpickles a spec imports
only the evaluation modules, not DEAP, matplotlib or the run driver.
"""

from __future__ import annotations

from gpvac._lazy import lazy_names

_NAMES = {
    "latest_checkpoint": "checkpoint", "list_checkpoints": "checkpoint", "read_checkpoint": "checkpoint",
    "save_checkpoint": "checkpoint",
    "EvolveConfig": "config", "config_from_dict": "config", "describe_keys": "config", "load_config": "config",
    "Effort": "effort", "computational_effort": "effort", "runs_needed": "effort", "first_success": "effort",
    "LOG_COLUMNS": "evolver", "Evolver": "evolver", "RunState": "evolver",
    "EvaluationPool": "parallel", "EvalSpec": "problem", "Problem": "problem",
    "RunOutcome": "run", "default_run_dir": "run", "evolve": "run", "resume": "run",
}

__getattr__, __dir__, __all__ = lazy_names(__name__, _NAMES)
