"""What runs in an evaluation worker (a loky process or a dask worker).

The evaluator is built from the spec once per worker process and kept, keyed by the spec's
digest; every later chunk reuses it (rooms are unpacked once per worker, not per call).
``prepare`` does that ahead of the first chunk, and loads the numba kernels.
"""

from __future__ import annotations

import numpy as np

from gpvac.evolve.evaluation.orphan import watch_parent

_BUILT: dict = {}


def evaluation_kernels_cached(kind: str = "vacuum", robot: bool = False) -> bool:
    """Whether numba's on-disk cache holds ``kind``'s evaluation kernels, and with ``robot``
    the situated kernel too (False: the first process that calls them compiles them, seconds
    to tens of seconds). Asks numba's cache index, without compiling or loading anything."""
    import os

    if kind != "vacuum":
        return True
    from gpvac.sim.evaluate import NOISE_FREE_KERNELS

    kernels = NOISE_FREE_KERNELS
    if robot:
        from gpvac.robot.situated import SITUATED_KERNELS

        kernels = kernels + SITUATED_KERNELS
    for kernel in kernels:
        cache = getattr(kernel, "_cache", None)
        index = getattr(getattr(cache, "_cache_file", None), "_index_path", None)
        if index is None:
            return True  # numba without this cache layout: assume warm (the old schedule)
        if not os.path.exists(index):
            return False
    return True


def evaluate_chunk(spec, batch, seed: int, world: str = "grid", cases=None) -> np.ndarray:
    """Fitness of every program of ``batch`` (an EncodedBatch) under ``spec``, in ``world``
    (with ``cases``: the scores of those robot cases, ``SpecScorer.fitness``)."""
    fitness = _BUILT.get(spec.digest)
    if fitness is None:
        watch_parent()
        if len(_BUILT) > 4:
            _BUILT.clear()
        fitness = _BUILT[spec.digest] = spec.build()
    return fitness.fitness(batch, seed, world, cases)


def prepare(spec, kind: str = "vacuum") -> None:
    """Load ``kind``'s numba kernels (from their on-disk cache; with robot fitness the
    situated kernel too) and build ``spec``'s evaluator, so that the first chunk finds the
    worker ready. ``spec`` may be None (kernels only)."""
    watch_parent()  # this is the worker's first call now: it starts watching its run here
    from gpvac.primitives import get_primitive_set, parse_program
    from gpvac.sim.evaluate import GridEvaluator, LawnEvaluator, cases_for
    from gpvac.sim.room import DEFAULT_CELL_SIZE, Pose, Room

    if kind == "lawnmower":
        LawnEvaluator(2, 2, 1, 1).evaluate([parse_program("mow", get_primitive_set("lawnmower"))])
    else:
        tiny = Room("warm-up", np.zeros((2, 2), dtype=bool), (Pose(0, 0, 0),), DEFAULT_CELL_SIZE, source="warm-up")
        GridEvaluator(cases_for([tiny])).evaluate([parse_program("forward", get_primitive_set("vacuum"))])
    if spec is not None and spec.robot is not None:
        _warm_situated(spec)
    if spec is not None and spec.digest not in _BUILT:
        if len(_BUILT) > 4:
            _BUILT.clear()
        _BUILT[spec.digest] = spec.build()


def _warm_situated(spec) -> None:
    """Load (on a cold cache, compile) the situated kernel as ``spec``'s robot fitness calls
    it: one program for a few cycles of its first training case."""
    from gpvac.primitives import get_primitive_set, parse_program
    from gpvac.robot.situated import SituatedEvaluator

    r = spec.robot
    cases = r.cases([spec.rooms[0].unpack()])[:1]
    SituatedEvaluator(cases, minutes=0.01, noise=r.noise, localize=r.localize, guard=r.guard).evaluate(
        [parse_program("forward", get_primitive_set("vacuum"))])


def prepare_report(robot: bool = True) -> None:
    """Load (compiling on a cold cache) the kernels a run's end uses: the grid run with its
    path (route pictures, best.json) and, with ``robot``, the simulated robot of the closing
    table's robot column. Nothing is kept; the kernels land in numba's cache for the parent."""
    from gpvac.primitives import get_primitive_set, parse_program
    from gpvac.sim.evaluate import run_program
    from gpvac.sim.room import Pose, Room

    room = Room("warm-up", np.zeros((3, 3), dtype=bool), (Pose(1, 1, 0),), 0.4, source="warm-up")
    run_program(parse_program("forward", get_primitive_set("vacuum")), room, 0)
    if robot:
        from gpvac.robot.simulation import simulate

        walled = np.ones((6, 6), dtype=bool)
        walled[1:-1, 1:-1] = False
        simulate("north-south", Room("warm-up", walled, (Pose(4, 1, 0),), 0.4, source="warm-up"),
                 minutes=0.05, seed=0, start=0)
