"""A cold start compiles each numba kernel once, in one process, while the others work.

Numba compiles a kernel on its first call and saves it in its on-disk cache (``cache=True``);
every later process loads it from there in milliseconds. On a cold cache (a fresh install, a
new numba) a run with workers used to compile the evaluation kernels twice at once (the
parent evaluating generation 0 itself while its worker prepared), and then the variation
and selection kernels after that, serially. Now, when the evaluation kernels are not cached
(:func:`gpvac.evolve.evaluation.evaluation_kernels_cached`):

* the worker compiles the evaluation kernels and evaluates generation 0 alone (the pool sends
  it every chunk), and saves them to the cache, where the parent finds them later;
* meanwhile the parent compiles the run's variation and selection kernels by breeding two
  generations of a tiny population of its own (:func:`warm_variation`: the run's primitive
  set and operators, made-up fitness; it touches neither the run's random state nor its files).

A warm cache changes nothing: the same generations, the same bytes.
"""

from __future__ import annotations

import numpy as np

#: Programs in the warm-up population (at least the tournament size, more than the elites).
WARM_POPULATION = 24


def warm_variation(config) -> None:
    """Breed two tiny generations with ``config``'s operators so numba compiles (or loads)
    their kernels here; grid and robot runs (a staged run's two-stage tell is skipped)."""
    from gpvac.evolve.run.evolver import Evolver

    if config.fitness.world == "staged":
        return
    size = max(WARM_POPULATION, config.selection.tournament_size, config.elitism.elites + 2)
    if size >= config.population.size:
        return  # a population this small compiles as fast by itself
    small = config.replace("population", size=size).replace("run", generations=2, target_fitness=None)
    evolver = Evolver(small)
    made_up = np.random.default_rng(0)
    for _ in range(2):
        programs = evolver.ask()
        evolver.tell(made_up.random(len(programs)))
