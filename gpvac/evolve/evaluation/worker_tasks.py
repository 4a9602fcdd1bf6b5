"""What runs in an evaluation worker (a loky process or a dask worker).

The evaluator is built from the spec once per worker process and kept, keyed by the spec's
digest; every later chunk reuses it (rooms are unpacked once per worker, not per call).
``prepare`` does that ahead of the first chunk, and loads the numba kernels.
"""

from __future__ import annotations

import numpy as np

from gpvac.evolve.evaluation.orphan import watch_parent

_BUILT: dict = {}


def evaluate_chunk(spec, batch, seed: int, world: str = "grid") -> np.ndarray:
    """Fitness of every program of ``batch`` (an EncodedBatch) under ``spec``, in ``world``."""
    fitness = _BUILT.get(spec.digest)
    if fitness is None:
        watch_parent()
        if len(_BUILT) > 4:
            _BUILT.clear()
        fitness = _BUILT[spec.digest] = spec.build()
    return fitness.fitness(batch, seed, world)


def prepare(spec, kind: str = "vacuum") -> None:
    """Load ``kind``'s numba kernels (from their on-disk cache) and build ``spec``'s evaluator,
    so that the first chunk finds the worker ready. ``spec`` may be None (kernels only)."""
    watch_parent()  # this is the worker's first call now: it starts watching its run here
    from gpvac.primitives import get_primitive_set, parse_program
    from gpvac.sim.evaluate import GridEvaluator, LawnEvaluator, cases_for
    from gpvac.sim.room import DEFAULT_CELL_SIZE, Pose, Room

    if kind == "lawnmower":
        LawnEvaluator(2, 2, 1, 1).evaluate([parse_program("mow", get_primitive_set("lawnmower"))])
    else:
        tiny = Room("warm-up", np.zeros((2, 2), dtype=bool), (Pose(0, 0, 0),), DEFAULT_CELL_SIZE, source="warm-up")
        GridEvaluator(cases_for([tiny])).evaluate([parse_program("forward", get_primitive_set("vacuum"))])
    if spec is not None and spec.digest not in _BUILT:
        if len(_BUILT) > 4:
            _BUILT.clear()
        _BUILT[spec.digest] = spec.build()
