"""A DEAP toolbox built from a run config.

Rules:
- The static limits (height, Koza's 17; optional size) wrap the variation operators where
  they are defined, ``staticLimit(...)(operator)``, not through ``toolbox.decorate``.
- Mutation picks one of the configured operators uniformly at random, each limited.
- No ``evaluate`` or ``map`` is registered: evaluation happens outside DEAP (ask/tell).
"""

from __future__ import annotations

import operator
import random
from functools import partial

from deap import base, gp, tools

from gpvac.evolve._deap import DeapSet, Individual, _copy_individual, deap_set


def _limited(op, max_height: int, max_size: int):
    op = gp.staticLimit(key=operator.attrgetter("height"), max_value=max_height)(op)
    if max_size:
        op = gp.staticLimit(key=len, max_value=max_size)(op)
    return op


def _mutate_one_of(individual, operators):
    return random.choice(operators)(individual)


def build_toolbox(config) -> tuple[base.Toolbox, DeapSet]:
    """The toolbox (expr, individual, population, select, mate, mutate) and the DEAP set."""
    ds = deap_set(config.primitive_set)
    pset = ds.deap
    pop, sel, var = config.population, config.selection, config.variation
    tb = base.Toolbox()
    tb.register("expr", gp.genHalfAndHalf, pset=pset, min_=pop.init_min_height, max_=pop.init_max_height)
    tb.register("individual", tools.initIterate, Individual, tb.expr)
    tb.register("population", tools.initRepeat, list, tb.individual)
    if sel.method == "tournament":
        tb.register("select", tools.selTournament, tournsize=sel.tournament_size)
    else:
        tb.register("select", tools.selDoubleTournament, fitness_size=sel.tournament_size,
                    parsimony_size=sel.parsimony_size, fitness_first=sel.fitness_first)
    if var.crossover == "one_point":
        mate = gp.cxOnePoint
    else:
        mate = partial(gp.cxOnePointLeafBiased, termpb=var.leaf_probability)
    tb.register("mate", _limited(mate, var.max_height, var.max_size))
    sub_expr = partial(gp.genFull, min_=0, max_=var.mutation_max_height)
    table = {
        "uniform": partial(gp.mutUniform, expr=sub_expr, pset=pset),
        "node_replacement": partial(gp.mutNodeReplacement, pset=pset),
        "shrink": gp.mutShrink,
        "insert": partial(gp.mutInsert, pset=pset),
        "ephemeral": partial(gp.mutEphemeral, mode="one"),
    }
    operators = tuple(_limited(table[name], var.max_height, var.max_size) for name in var.mutation)
    tb.register("mutate", _mutate_one_of, operators=operators)
    tb.register("clone", _copy_individual)  # = copy.deepcopy of an individual, minus its dispatch cost
    return tb, ds
