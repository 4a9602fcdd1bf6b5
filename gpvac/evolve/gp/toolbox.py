"""A DEAP toolbox built from a run config.

Rules:
- The static limits (height, Koza's 17; optional size) wrap the variation operators where
  they are defined (DEAP's ``staticLimit`` twice, in one wrapper), not through
  ``toolbox.decorate``.
- Mutation picks one of the configured operators uniformly at random, each limited.
- ``fitness_proportionate`` is Koza's selection with greedy over-selection (``_koza_select``).
- ``tournament`` and ``double_tournament`` are DEAP's ``selTournament`` and
  ``selDoubleTournament`` written out (:func:`_tournament`, :func:`_double_tournament`): the
  same draws from ``random`` and the same choices, in one numba pass over Python's
  Mersenne Twister state where that is CPython's (``_select``), else without Python calls
  per aspirant.
- Crossover, uniform mutation and shrink mutation are DEAP's, written out in
  :mod:`gpvac.evolve.gp.variation` (the same draws and trees, one numba pass per tree instead
  of Python per node); the crossover and its limits are one step there
  (``limited_crossover``: the same draws, children and sharing as ``limited``).
- No ``evaluate`` or ``map`` is registered: evaluation happens outside DEAP (ask/tell).
"""

from __future__ import annotations

import random
from functools import partial

from deap import base, gp, tools

from gpvac.evolve.gp.deap_types import DeapSet, Individual, _copy_individual, deap_set
from gpvac.evolve.gp.koza_selection import overselection, select_fitness_proportionate
from gpvac.evolve.gp.tournament import FITNESS_FIRST, SIZE_FIRST, TOURNAMENT, select_indices
from gpvac.evolve.gp.variation import limited, limited_crossover, mut_shrink, mut_uniform, untyped


def _fittest(below, n, keys, size):
    """One draw of ``max(tools.selRandom(individuals, size), key=fitness)``, as an index.

    Where ``random`` is CPython's Mersenne Twister, whose ``_randbelow(n)`` draws
    ``getrandbits(n.bit_length())`` until the value is below n, those draws are made here
    without a call per aspirant."""
    rng = below.__self__
    if type(rng)._randbelow is not random.Random._randbelow_with_getrandbits:
        def fittest():
            best = below(n)
            best_key = keys[best]
            for _ in range(size - 1):
                j = below(n)
                if keys[j] > best_key:
                    best, best_key = j, keys[j]
            return best
        return fittest
    getrandbits, bits = rng.getrandbits, n.bit_length()

    def fittest():
        best = getrandbits(bits)
        while best >= n:
            best = getrandbits(bits)
        best_key = keys[best]
        for _ in range(size - 1):
            j = getrandbits(bits)
            while j >= n:
                j = getrandbits(bits)
            if keys[j] > best_key:
                best, best_key = j, keys[j]
        return best
    return fittest


def _tournament(individuals, k, tournsize):
    """``tools.selTournament(individuals, k, tournsize)``, the same draws and choices (see
    :func:`_double_tournament`)."""
    if not individuals:
        raise IndexError("Cannot choose from an empty sequence")
    picks = select_indices(individuals, k, TOURNAMENT, tournsize)
    if picks is not None:
        return [individuals[i] for i in picks.tolist()]
    fittest = _fittest(random.choice.__self__._randbelow, len(individuals),
                       [ind.fitness.wvalues for ind in individuals], tournsize)
    return [individuals[fittest()] for _ in range(k)]


def _double_tournament(individuals, k, fitness_size, parsimony_size, fitness_first):
    """``tools.selDoubleTournament(individuals, k, fitness_size, parsimony_size, fitness_first)``:
    the same draws in the same order (``random.choice`` is ``seq[_randbelow(len(seq))]``, and
    ``random.random``), the same choices (``max`` keeps the first of equal fitnesses; comparing
    ``wvalues`` is how gpvac's fitness classes compare), a third of the time (a fifth of ``ask``
    at paper scale went to DEAP's Python calls per aspirant)."""
    assert 1 <= parsimony_size <= 2, "Parsimony tournament size has to be in the range [1, 2]."
    n = len(individuals)
    if not n:
        raise IndexError("Cannot choose from an empty sequence")
    picks = select_indices(individuals, k, FITNESS_FIRST if fitness_first else SIZE_FIRST, fitness_size,
                           parsimony_size)
    if picks is not None:
        return [individuals[i] for i in picks.tolist()]
    below = random.choice.__self__._randbelow  # what random.choice draws with
    uniform = random.random
    keys = [ind.fitness.wvalues for ind in individuals]
    sizes = [len(ind) for ind in individuals]
    half = parsimony_size / 2.
    fittest = _fittest(below, n, keys, fitness_size)

    def smaller(first, second):  # Luke & Panait's size tournament of two
        a, b = first(), second()
        prob = half
        if sizes[a] > sizes[b]:
            a, b = b, a
        elif sizes[a] == sizes[b]:
            prob = 0.5
        return a if uniform() < prob else b

    if fitness_first:
        return [individuals[smaller(fittest, fittest)] for _ in range(k)]
    chosen = []
    for _ in range(k):
        best = smaller(lambda: below(n), lambda: below(n))
        for _ in range(fitness_size - 1):
            j = smaller(lambda: below(n), lambda: below(n))
            if keys[j] > keys[best]:
                best = j
        chosen.append(individuals[best])
    return chosen


def _mutate_one_of(individual, operators):
    return random.choice(operators)(individual)


def _register_select(tb: base.Toolbox, config) -> None:
    sel = config.selection
    if sel.method == "tournament":
        tb.register("select", _tournament, tournsize=sel.tournament_size)
    elif sel.method == "fitness_proportionate":
        tb.register("select", select_fitness_proportionate, **overselection(config))
    elif sel.method == "nsga2":  # the Evolver breeds from nsga2.parents and keeps nsga2.survivors
        from gpvac.evolve.gp.nsga2 import survivors

        tb.register("select", survivors)
    else:
        tb.register("select", _double_tournament, fitness_size=sel.tournament_size,
                    parsimony_size=sel.parsimony_size, fitness_first=sel.fitness_first)


def _operators(pset) -> dict:
    """DEAP's uniform and shrink mutations for DEAP set ``pset``: gpvac's versions
    (:mod:`gpvac.evolve.gp.variation`, the same draws and trees) for an untyped set."""
    if untyped(pset):
        return {"uniform": mut_uniform, "shrink": mut_shrink}
    return {"uniform": gp.mutUniform, "shrink": gp.mutShrink}


def _limited_crossover(pset, config):
    """The configured crossover for DEAP set ``pset`` inside the static limits (two trees in,
    two out): :func:`~gpvac.evolve.gp.variation.limited_crossover` for an untyped set, else
    DEAP's crossover in :func:`~gpvac.evolve.gp.variation.limited`."""
    var = config.variation
    termpb = None if var.crossover == "one_point" else var.leaf_probability
    if untyped(pset):
        return limited_crossover(termpb, var.max_height, var.max_size)
    op = gp.cxOnePoint if termpb is None else partial(gp.cxOnePointLeafBiased, termpb=termpb)
    return limited(op, var.max_height, var.max_size)


def _mutation_table(ds: DeapSet, config) -> dict:
    pset = ds.deap
    ops = _operators(pset)
    sub_expr = partial(gp.genFull, min_=0, max_=config.variation.mutation_max_height)
    return {
        "uniform": partial(ops["uniform"], expr=sub_expr, pset=pset),
        "node_replacement": partial(gp.mutNodeReplacement, pset=pset),
        "shrink": ops["shrink"],
        "insert": partial(gp.mutInsert, pset=pset),
        "ephemeral": partial(gp.mutEphemeral, mode="one"),
    }


def build_toolbox(config) -> tuple[base.Toolbox, DeapSet]:
    """The toolbox (expr, individual, population, select, mate, mutate) and the DEAP set.
    With [branches] (ADFs) both come from ``_adf``, built from the same pieces."""
    var = config.variation
    if config.branches:
        from gpvac.evolve.gp.adf_trees import build_adf_toolbox

        return build_adf_toolbox(config, lambda op: limited(op, var.max_height, var.max_size),
                                 lambda tb: _register_select(tb, config),
                                 lambda ds: _mutation_table(ds, config),
                                 lambda ds: _limited_crossover(ds.deap, config))
    ds = deap_set(config.primitive_set)
    pset = ds.deap
    pop = config.population
    tb = base.Toolbox()
    tb.register("expr", gp.genHalfAndHalf, pset=pset, min_=pop.init_min_height, max_=pop.init_max_height)
    tb.register("individual", tools.initIterate, Individual, tb.expr)
    tb.register("population", tools.initRepeat, list, tb.individual)
    _register_select(tb, config)
    tb.register("mate", _limited_crossover(pset, config))
    table = _mutation_table(ds, config)
    operators = tuple(limited(table[name], var.max_height, var.max_size) for name in var.mutation)
    tb.register("mutate", _mutate_one_of, operators=operators)
    tb.register("clone", _copy_individual)  # = copy.deepcopy of an individual, minus its dispatch cost
    return tb, ds
