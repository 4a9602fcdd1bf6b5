"""What runs in an evaluation worker (a loky process or a dask worker).

The evaluator is built from the spec once per worker process and kept, keyed by the spec's
digest; every later chunk reuses it (rooms are unpacked once per worker, not per call).
"""

from __future__ import annotations

import numpy as np

_BUILT: dict = {}


def evaluate_chunk(spec, batch, seed: int, world: str = "grid") -> np.ndarray:
    """Fitness of every program of ``batch`` (an EncodedBatch) under ``spec``, in ``world``."""
    fitness = _BUILT.get(spec.digest)
    if fitness is None:
        if len(_BUILT) > 4:
            _BUILT.clear()
        fitness = _BUILT[spec.digest] = spec.build()
    return fitness.fitness(batch, seed, world)
