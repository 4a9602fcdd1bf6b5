"""Koza's selection: fitness-proportionate, with greedy over-selection for large populations.

Rules (Koza 1992, Genetic Programming I; the group size as the reference notes read it):
- Fitness is Koza's adjusted fitness a = 1 / (1 + s), s the standardized fitness (0 best):
  s = run.target_fitness - raw when a target is set (the lawnmower: 64 - squares mowed),
  otherwise s = (best raw fitness in the population) - raw. Each selection draws an
  individual with probability proportional to a, with replacement.
- Greedy over-selection: the population, best first, is split into group I, the best
  ``over_selection_top`` individuals (320: 32 % at M = 1000, 16 % at M = 2000, 8 % at M = 4000,
  the rule "group I holds 320 individuals whatever M is"), and group II, the rest. A share
  ``over_selection_share`` (80 %) of the selections draws from group I, the others from group
  II, each fitness-proportionately within its group.
- ``over_selection = "auto"`` turns it on for M >= 1000 (Koza used it for his populations
  of 1000 and more) and off below; ``"on"``/``"off"`` force it. Off, or when group II is empty,
  it is plain fitness-proportionate selection.
- Draws come from Python's ``random`` (two per selection), inside the Evolver's own state.
"""

from __future__ import annotations

import random
from bisect import bisect_right
from itertools import accumulate

#: Populations of at least this size use over-selection under ``over_selection = "auto"``.
AUTO_MIN_POPULATION = 1000


def overselection(config) -> dict:
    """The keyword arguments of :func:`select_fitness_proportionate` for a config."""
    sel = config.selection
    on = sel.over_selection == "on" or (sel.over_selection == "auto"
                                        and config.population.size >= AUTO_MIN_POPULATION)
    return {"target": config.run.target_fitness, "top": sel.over_selection_top if on else 0,
            "share": sel.over_selection_share}


def _pick(members, cumulative):
    x = random.random() * cumulative[-1]
    return members[min(bisect_right(cumulative, x), len(members) - 1)]


def select_fitness_proportionate(individuals, k, target=None, top=0, share=0.8):
    """``k`` individuals, fitness-proportionate on adjusted fitness, with over-selection when
    ``top`` > 0 (group I = the best ``top``; ``share`` of the draws from it)."""
    raw = [ind.fitness.values[0] for ind in individuals]
    ceiling = target if target is not None else max(raw)
    adjusted = [1.0 / (1.0 + max(0.0, ceiling - f)) for f in raw]
    order = sorted(range(len(individuals)), key=lambda i: -raw[i])  # stable: ties keep their order
    groups = [order[:top], order[top:]] if 0 < top < len(order) else [order]
    cums = [list(accumulate(adjusted[i] for i in g)) for g in groups]
    chosen = []
    for _ in range(k):
        g = 0 if len(groups) == 1 or random.random() < share else 1
        chosen.append(individuals[_pick(groups[g], cums[g])])
    return chosen
