"""The DEAP-standard baseline the benchmarks compare against, as DEAP's ant example does it:
``gp.compile`` turns a tree into nested Python closures that drive a Python grid world, and
a stock toolbox (``eaSimple``'s) evolves them.

This is the benchmarks' one Python grid world: ``bench_grid`` scores programs with it,
``bench_evolve`` runs DEAP's whole stock stack on it. Only for benchmarks, and only ever fed
trees we built ourselves (gp.compile runs eval).
"""

from __future__ import annotations

import operator
from functools import partial

from deap import base, creator, gp, tools

_DR = (-1, 0, 1, 0)
_DC = (0, 1, 0, -1)


class _Spent(Exception):
    pass


def padded(grid) -> list[list[bool]]:
    """A room grid (rows of 0/1, 1 = obstacle) as lists with one ring of obstacle around it,
    so that a look past the edge is a plain lookup (as in the kernel)."""
    cols = len(grid[0])
    return [[True] * (cols + 2)] + [[True] + [bool(v) for v in row] + [True] for row in grid] + [[True] * (cols + 2)]


class GridWorld:
    """One robot on a padded grid (:func:`padded`); positions are padded coordinates."""

    def __init__(self, grid, row, col, heading, budget):
        self.grid, self.budget = grid, budget
        self.reset(row, col, heading)

    def reset(self, row, col, heading):
        self.row, self.col, self.heading = row, col, heading
        self.cleaned = {(row, col)}
        self.actions = self.bumps = self.turns = 0
        self.auc = 0  # the cleaned count summed over the budget's actions (spent or not)
        self.moved = False

    def _blocked(self, r, c):
        return self.grid[r][c]

    def _act(self):
        if self.actions >= self.budget:
            raise _Spent
        self.actions += 1
        self.moved = True

    def forward(self):
        self._act()
        r, c = self.row + _DR[self.heading], self.col + _DC[self.heading]
        if self._blocked(r, c):
            self.bumps += 1
        else:
            self.row, self.col = r, c
            self.cleaned.add((r, c))
        self.auc += len(self.cleaned)

    def turn_left(self):
        self._act()
        self.heading = (self.heading - 1) % 4
        self.turns += 1
        self.auc += len(self.cleaned)

    def turn_right(self):
        self._act()
        self.heading = (self.heading + 1) % 4
        self.turns += 1
        self.auc += len(self.cleaned)

    def _ahead(self, h):
        return self.row + _DR[h], self.col + _DC[h]

    def obstacle_ahead(self):
        return self._blocked(*self._ahead(self.heading))

    def obstacle_left(self):
        return self._blocked(*self._ahead((self.heading - 1) % 4))

    def obstacle_right(self):
        return self._blocked(*self._ahead((self.heading + 1) % 4))

    def cleaned_ahead(self):
        return self._ahead(self.heading) in self.cleaned

    def passed_obstacle_left(self):
        lr, lc = self._ahead((self.heading - 1) % 4)
        b = (self.heading + 2) % 4
        return not self._blocked(lr, lc) and self._blocked(lr + _DR[b], lc + _DC[b])

    def facing_north(self):
        return self.heading == 0

    def run(self, routine):
        try:
            while self.actions < self.budget:
                self.moved = False
                routine()
                if not self.moved:
                    break
        except _Spent:
            pass
        self.auc += (self.budget - self.actions) * len(self.cleaned)
        return len(self.cleaned)

    def set_case(self, grid, row, col, heading, budget):
        """A new case: a :func:`padded` grid, an unpadded start cell and heading, a budget."""
        self.grid, self.budget = grid, int(budget)
        self.reset(row + 1, col + 1, heading)


def _progn(*outs):
    for out in outs:
        out()


def _if_then_else(condition, out1, out2):
    out1() if condition() else out2()


def make_deap_pset(world: GridWorld, name: str = "VACUUM_DEAP_BENCH") -> gp.PrimitiveSet:
    pset = gp.PrimitiveSet(name, 0)
    sensors = {
        "if_obstacle_ahead": world.obstacle_ahead, "if_obstacle_left": world.obstacle_left,
        "if_obstacle_right": world.obstacle_right, "if_cleaned_ahead": world.cleaned_ahead,
        "if_passed_obstacle_left": world.passed_obstacle_left, "if_facing_north": world.facing_north,
    }
    for name, sense in sensors.items():
        pset.addPrimitive(lambda a, b, s=sense: partial(_if_then_else, s, a, b), 2, name=name)
    pset.addPrimitive(lambda a, b: partial(_progn, a, b), 2, name="prog2")
    pset.addPrimitive(lambda a, b, c: partial(_progn, a, b, c), 3, name="prog3")
    pset.addTerminal(world.forward, name="forward")
    pset.addTerminal(world.turn_left, name="turn_left")
    pset.addTerminal(world.turn_right, name="turn_right")
    return pset


def tree_from_program(program, pset) -> gp.PrimitiveTree:
    """Our Program -> a DEAP tree, node by node (no from_string)."""
    return gp.PrimitiveTree([pset.mapping[node.name] for node in program.nodes])


def deap_evaluate(programs, cases, budgets):
    """Cells cleaned per (program, case), the DEAP way: compile each tree, run each case."""
    grids = [padded(c.room.grid.tolist()) for c in cases]
    world = GridWorld(grids[0], 1, 1, 0, 1)
    pset = make_deap_pset(world)
    out = []
    for prog in programs:
        routine = gp.compile(tree_from_program(prog, pset), pset)
        row = []
        for case, grid, budget in zip(cases, grids, budgets):
            p = case.pose
            world.set_case(grid, p.row, p.col, p.heading, budget)
            row.append(world.run(routine))
        out.append(row)
    return out


def stock_toolbox(config, cases, budgets):
    """DEAP's stock toolbox for ``config`` (the operators ``eaSimple`` calls, DEAP's own
    copies and heights), whose ``evaluate`` compiles a tree and runs it on every case of the
    one Python world, scoring it with the config's fitness function and bump penalty.
    Returns (toolbox, DEAP primitive set)."""
    plain = [(padded(c.room.grid.tolist()), c.pose, int(b), c.reachable) for c, b in zip(cases, budgets)]
    world = GridWorld(plain[0][0], 1, 1, 0, 1)
    pset = make_deap_pset(world, "STOCK")
    if not hasattr(creator, "StockFitness"):
        creator.create("StockFitness", base.Fitness, weights=(1.0,))
        creator.create("StockIndividual", gp.PrimitiveTree, fitness=creator.StockFitness)
    pop, sel, var, fit = config.population, config.selection, config.variation, config.fitness
    tb = base.Toolbox()
    tb.register("expr", gp.genHalfAndHalf, pset=pset, min_=pop.init_min_height, max_=pop.init_max_height)
    tb.register("individual", tools.initIterate, creator.StockIndividual, tb.expr)
    tb.register("population", tools.initRepeat, list, tb.individual)
    if sel.method == "tournament":
        tb.register("select", tools.selTournament, tournsize=sel.tournament_size)
    else:
        tb.register("select", tools.selDoubleTournament, fitness_size=sel.tournament_size,
                    parsimony_size=sel.parsimony_size, fitness_first=sel.fitness_first)
    if var.crossover == "one_point":
        tb.register("mate", gp.cxOnePoint)
    else:
        tb.register("mate", gp.cxOnePointLeafBiased, termpb=var.leaf_probability)
    tb.register("expr_mut", gp.genFull, min_=0, max_=var.mutation_max_height)
    tb.register("mutate", gp.mutUniform, expr=tb.expr_mut, pset=pset)
    limit = gp.staticLimit(key=operator.attrgetter("height"), max_value=var.max_height)
    tb.decorate("mate", limit)
    tb.decorate("mutate", limit)

    def evaluate(individual):
        routine = gp.compile(individual, pset)
        total = 0.0
        for grid, p, budget, reach in plain:
            world.set_case(grid, p.row, p.col, p.heading, budget)
            cleaned = world.run(routine)
            value = cleaned / reach if fit.function == "coverage" else world.auc / (budget * reach)
            total += value - fit.bump_penalty * world.bumps / reach
        return (total / len(plain),)

    tb.register("evaluate", evaluate)
    return tb, pset
