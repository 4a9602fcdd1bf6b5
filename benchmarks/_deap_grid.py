"""The DEAP-standard way to evaluate vacuum programs, as DEAP's ant example does it:
``gp.compile`` turns a tree into nested Python closures that drive a Python grid world.

Only for benchmarks, and only ever fed trees we built ourselves (gp.compile runs eval).
"""

from __future__ import annotations

from functools import partial

from deap import gp

_DR = (-1, 0, 1, 0)
_DC = (0, 1, 0, -1)


class _Spent(Exception):
    pass


class GridWorld:
    def __init__(self, grid, row, col, heading, budget):
        self.grid, self.budget = grid, budget
        self.rows, self.cols = len(grid), len(grid[0])
        self.reset(row, col, heading)

    def reset(self, row, col, heading):
        self.row, self.col, self.heading = row, col, heading
        self.cleaned = {(row, col)}
        self.actions = self.bumps = 0
        self.moved = False

    def _blocked(self, r, c):
        return r < 0 or c < 0 or r >= self.rows or c >= self.cols or self.grid[r][c]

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

    def turn_left(self):
        self._act()
        self.heading = (self.heading - 1) % 4

    def turn_right(self):
        self._act()
        self.heading = (self.heading + 1) % 4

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
        return len(self.cleaned)


def _progn(*outs):
    for out in outs:
        out()


def _if_then_else(condition, out1, out2):
    out1() if condition() else out2()


def make_deap_pset(world: GridWorld) -> gp.PrimitiveSet:
    pset = gp.PrimitiveSet("VACUUM_DEAP_BENCH", 0)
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
    first = cases[0]
    world = GridWorld(first.room.grid.tolist(), 0, 0, 0, 1)
    pset = make_deap_pset(world)
    grids = [c.room.grid.tolist() for c in cases]
    out = []
    for prog in programs:
        routine = gp.compile(tree_from_program(prog, pset), pset)
        row = []
        for case, grid, budget in zip(cases, grids, budgets):
            p = case.pose
            world.grid, world.rows, world.cols, world.budget = grid, len(grid), len(grid[0]), int(budget)
            world.reset(p.row, p.col, p.heading)
            row.append(world.run(routine))
        out.append(row)
    return out
