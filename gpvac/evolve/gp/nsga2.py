"""NSGA-II (Deb et al. 2002) with DEAP's operators: ``tools.selNSGA2`` keeps the best mu of
parents and offspring by non-dominated rank and crowding distance, ``tools.selTournamentDCD``
picks the parents of the next offspring (binary tournaments on rank, then crowding).

A program's fitness is (fitness, collisions per simulated minute): the first maximised, the
second minimised (:class:`ParetoFitness`). Crowding distances are recomputed on the
survivors alone after every selection, and on a restored population the same way, so a
resumed run draws the very tournaments the uninterrupted run draws.
"""

from __future__ import annotations

from deap import base, tools

#: Weights of the two objectives: fitness up, collisions down.
WEIGHTS = (1.0, -1.0)


class ParetoFitness(base.Fitness):
    """(fitness, collisions per minute); DEAP's dominance reads ``wvalues``."""

    weights = WEIGHTS


def set_values(ind, values) -> None:
    if type(ind.fitness) is not ParetoFitness:
        ind.fitness = ParetoFitness()
    ind.fitness.values = tuple(float(v) for v in values)


def assign_crowding(population: list) -> None:
    """Rank the population into fronts and give every member its crowding distance there."""
    for front in tools.sortNondominated(population, len(population)):
        tools.emo.assignCrowdingDist(front)


def survivors(population: list, mu: int) -> list:
    """The next population: the best ``mu`` by rank and crowding, crowding then recomputed on them."""
    chosen = tools.selNSGA2(population, mu)
    assign_crowding(chosen)
    return chosen


def parents(population: list, k: int) -> list:
    """``k`` parents by crowded binary tournaments (DEAP's selTournamentDCD: k a multiple of 4)."""
    return tools.selTournamentDCD(population, k)


def first_front(population: list) -> list:
    """The non-dominated members (distinct objects), best fitness first."""
    front = tools.sortNondominated(population, len(population), first_front_only=True)[0]
    return sorted(front, key=lambda ind: -ind.fitness.values[0])
