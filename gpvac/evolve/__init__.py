"""Evolution runs (the only gpvac package that imports DEAP).

Config (``experiments/*.toml``) -> :class:`Evolver` (ask/tell, elitism, hall of fame) ->
:class:`EvaluationPool` (joblib/loky or dask) -> checkpoints (JSON, atomic, resumable bit for
bit) -> ``best.json``, ``logbook.csv``, ``fitness.png``. See ``run.py`` for whole runs.
"""

from gpvac.evolve.checkpoint import latest_checkpoint, list_checkpoints, read_checkpoint, save_checkpoint
from gpvac.evolve.config import EvolveConfig, config_from_dict, describe_keys, load_config
from gpvac.evolve.effort import Effort, computational_effort, runs_needed
from gpvac.evolve.evolver import LOG_COLUMNS, Evolver, RunState
from gpvac.evolve.parallel import EvaluationPool
from gpvac.evolve.problem import EvalSpec, Problem
from gpvac.evolve.run import RunOutcome, default_run_dir, evolve, resume

__all__ = [
    "latest_checkpoint", "list_checkpoints", "read_checkpoint", "save_checkpoint",
    "EvolveConfig", "config_from_dict", "describe_keys", "load_config",
    "Effort", "computational_effort", "runs_needed",
    "LOG_COLUMNS", "Evolver", "RunState", "EvaluationPool", "EvalSpec", "Problem",
    "RunOutcome", "default_run_dir", "evolve", "resume",
]
