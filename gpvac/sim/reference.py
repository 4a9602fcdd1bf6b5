"""A slow, plain-Python reference interpreter and world for the grid kernels.

Written independently of the kernels (the program walk is ``gpvac.primitives.walk``, the
one Python interpreter that the robot's program executor runs too; a set of cleaned cells,
no padding) so that the tests comparing the two catch mistakes in either.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

from gpvac.primitives.text import Program
from gpvac.primitives.vacuum import RUN_CELLS
from gpvac.primitives.walk import Walk

_DR = (-1, 0, 1, 0)
_DC = (0, 1, 0, -1)
_MASK = 0xFFFFFFFF


def _xorshift32(x: int) -> int:
    x ^= (x << 13) & _MASK
    x ^= x >> 17
    x ^= (x << 5) & _MASK
    return x


def reference_case_seed(seed: int, case: int) -> int:
    z = (seed * 0x9E3779B1 + case * 0x85EBCA77 + 0x165667B1) & _MASK
    z ^= z >> 15
    z = (z * 0x2C1B3C6D) & _MASK
    z ^= z >> 12
    z = (z * 0x297A2D39) & _MASK
    z ^= z >> 15
    return z or 0x6D2B79F5


@dataclass
class ReferenceWorld:
    """The vacuum world: a bool grid (True = obstacle), the robot cell and heading."""

    grid: list
    row: int
    col: int
    heading: int
    budget: int
    noise: float = 0.0
    rng: int = 1
    cleaned: set = field(default_factory=set)
    actions: int = 0
    bumps: int = 0
    turns: int = 0
    auc: int = 0
    path: list = field(default_factory=list)
    flag: bool = False  # vacuum-7's bit of memory

    def __post_init__(self):
        self.cleaned.add((self.row, self.col))
        self.path.append((self.row, self.col))

    def blocked(self, r: int, c: int) -> bool:
        if r < 0 or c < 0 or r >= len(self.grid) or c >= len(self.grid[0]):
            return True
        return bool(self.grid[r][c])

    def ahead(self, heading: int) -> tuple[int, int]:
        return self.row + _DR[heading], self.col + _DC[heading]

    def _step(self) -> None:
        self.actions += 1
        r, c = self.ahead(self.heading)
        if self.blocked(r, c):
            self.bumps += 1
        else:
            self.row, self.col = r, c
            self.cleaned.add((r, c))
        self.auc += len(self.cleaned)
        self.path.append((self.row, self.col))

    def _turn(self, by: int) -> None:
        self.actions += 1
        self.heading = (self.heading + by) % 4
        self.turns += 1
        self.auc += len(self.cleaned)
        self.path.append((self.row, self.col))

    def _goto_uncleaned(self) -> None:
        """vacuum-3: a breadth-first search (ties: ahead, left, right, back) to the nearest
        uncleaned free cell; turn to the path's first move, drive its straight first leg (on
        through uncleaned free cells when the path is that one leg), at most RUN_CELLS."""
        h = self.heading
        turns = (0, -1, 1, 2)  # ahead, left, right, back
        came = {(self.row, self.col): None}
        todo = deque([(self.row, self.col)])
        target = None
        while todo and target is None:
            r, c = todo.popleft()
            for t in turns:
                d = (h + t) % 4
                n = (r + _DR[d], c + _DC[d])
                if n in came or self.blocked(*n):
                    continue
                came[n] = (r, c, d)
                if n not in self.cleaned:
                    target = n
                    break
                todo.append(n)
        if target is None:
            self._step()  # nothing left: a forward
            return
        moves = []
        n = target
        while came[n] is not None:
            r, c, d = came[n]
            moves.append(d)
            n = (r, c)
        moves.reverse()
        d = moves[0]
        leg = next((i for i, m in enumerate(moves) if m != d), len(moves))
        if leg == len(moves):
            r, c = target
            while leg < RUN_CELLS and not self.blocked(r + _DR[d], c + _DC[d]) and (r + _DR[d], c + _DC[d]) not in self.cleaned:
                r, c = r + _DR[d], c + _DC[d]
                leg += 1
        t = (d - h) % 4  # 0 ahead, 1 right, 2 back, 3 left
        for by in {0: (), 1: (1,), 2: (1, 1), 3: (-1,)}[t]:
            if self.actions >= self.budget:
                return
            self._turn(by)
        for _ in range(min(leg, RUN_CELLS)):
            if self.actions >= self.budget:
                return
            self._step()

    def act(self, name: str) -> None:
        """Carry out motor primitive ``name``: one action, or (``forward_until_obstacle``)
        one action per cell moved (``lane_forward`` and ``forward_to_opening`` too), or
        (``goto_uncleaned``) its turns and moves, never past the budget."""
        if name == "forward":
            self._step()
            return
        if name == "goto_uncleaned":
            self._goto_uncleaned()
            return
        if name == "lane_forward":  # vacuum-4: on while the cell ahead is free and not cleaned
            self._step()  # into an obstacle: a bump, as forward
            moved = 1
            while (self.actions < self.budget and moved < RUN_CELLS
                   and not self.blocked(*self.ahead(self.heading)) and self.ahead(self.heading) not in self.cleaned):
                self._step()
                moved += 1
            return
        if name == "forward_to_opening":  # vacuum-7: ... or beside an opening in a wall passed
            h = self.heading
            sides = ((h - 1) % 4, (h + 1) % 4)
            walls = [False, False]
            moved = 0
            while True:
                if not self.blocked(*self.ahead(h)):
                    walls = [w or self.blocked(*self.ahead(d)) for w, d in zip(walls, sides)]
                self._step()  # into an obstacle: a bump, as forward
                moved += 1
                if (self.actions >= self.budget or moved >= RUN_CELLS or self.blocked(*self.ahead(h))
                        or any(w and not self.blocked(*self.ahead(d)) for w, d in zip(walls, sides))):
                    return
        if name == "forward_until_obstacle":
            self._step()  # into an obstacle: a bump, as forward
            moved = 1
            while (self.actions < self.budget and moved < RUN_CELLS
                   and not self.blocked(*self.ahead(self.heading))):
                self._step()
                moved += 1
            return
        self.actions += 1
        if name == "flip":  # vacuum-7: one action, no move, no turn
            self.flag = not self.flag
            self.auc += len(self.cleaned)
            self.path.append((self.row, self.col))
            return
        if name == "turn_left":
            self.heading = (self.heading - 1) % 4
        elif name == "turn_right":
            self.heading = (self.heading + 1) % 4
        elif name == "turn_random":
            self.rng = _xorshift32(self.rng)
            self.heading = (self.heading + (-1, 1, 2)[(self.rng * 3) >> 32]) % 4
        else:
            raise ValueError(f"not a motor primitive: {name}")
        self.turns += 1
        self.auc += len(self.cleaned)
        self.path.append((self.row, self.col))

    def sense(self, name: str) -> bool:
        if name == "if_flag":  # vacuum-7: memory, never flipped by noise
            return self.flag
        h = self.heading
        if name == "if_obstacle_ahead":
            value = self.blocked(*self.ahead(h))
        elif name == "if_obstacle_left":
            value = self.blocked(*self.ahead((h - 1) % 4))
        elif name == "if_obstacle_right":
            value = self.blocked(*self.ahead((h + 1) % 4))
        elif name == "if_cleaned_ahead":
            value = self.ahead(h) in self.cleaned
        elif name == "if_passed_obstacle_left":
            left = (h - 1) % 4
            back = (h + 2) % 4
            lr, lc = self.ahead(left)
            value = (not self.blocked(lr, lc)) and self.blocked(lr + _DR[back], lc + _DC[back])
        elif name == "if_facing_north":
            value = h == 0
        elif name == "if_cleaned_left":  # vacuum-4
            value = self.ahead((h - 1) % 4) in self.cleaned
        elif name == "if_cleaned_right":
            value = self.ahead((h + 1) % 4) in self.cleaned
        else:
            raise ValueError(f"not a sensor: {name}")
        if self.noise > 0.0:
            self.rng = _xorshift32(self.rng)
            if self.rng / 2.0**32 < self.noise:
                value = not value
        return value


def reference_run(program: Program, grid, row: int, col: int, heading: int, budget: int,
                  noise: float = 0.0, seed: int = 0, case: int = 0) -> ReferenceWorld:
    """Run a vacuum program with Koza's semantics: repeat the root until the budget is spent
    (every leaf is a motor primitive, so every pass moves)."""
    world = ReferenceWorld([list(r) for r in grid], row, col, heading, budget, noise,
                           reference_case_seed(seed & _MASK, case))
    walk = Walk(program)
    while world.actions < budget:
        world.act(walk.next(world.sense))
    world.auc += (budget - world.actions) * len(world.cleaned)
    return world


def reference_lawnmower(program: Program, rows: int = 8, cols: int = 8, max_moves: int = 100,
                        max_turns: int = 100) -> tuple[int, int, int]:
    """Koza's lawnmower, evaluated recursively; ADF calls (a ``branches`` root) recurse into the
    called body with the argument values. Returns (mowed, moves, turns)."""
    state = {"r": rows // 2, "c": cols // 2, "h": 0, "moves": 0, "turns": 0}
    mowed = {(state["r"], state["c"])}
    nodes = program.nodes

    def stopped() -> bool:
        return state["moves"] >= max_moves or state["turns"] >= max_turns

    def skip(i: int) -> int:
        need = 1
        while need:
            need += nodes[i].arity - 1
            i += 1
        return i

    bodies: dict[str, int] = {}  # a program with ADFs: where each ADF's body starts
    args: list[tuple] = [()]      # the arguments of the ADF calls being run, innermost last
    root = 0
    if nodes and nodes[0].name == "branches":
        starts, i = [], 1
        while i < len(nodes):
            starts.append(i)
            i = skip(i)
        bodies = {f"adf{k}": s for k, s in enumerate(starts[:-1])}
        root = starts[-1]

    def ev(i: int):
        node = nodes[i]
        if node.value is not None:
            return i + 1, node.value
        if node.name in bodies:  # an ADF call: arguments by value, then the body
            j, values = i + 1, []
            for _ in range(node.arity):
                j, v = ev(j)
                values.append(v)
            args.append(tuple(values))
            _, out = ev(bodies[node.name])
            args.pop()
            return j, out
        if node.name.startswith("arg") and node.name[3:].isdigit():
            return i + 1, args[-1][int(node.name[3:])]
        if node.name == "left":
            if not stopped():
                state["h"] = (state["h"] - 1) % 4
                state["turns"] += 1
            return i + 1, (0, 0)
        if node.name == "mow":
            if not stopped():
                state["r"] = (state["r"] + _DR[state["h"]]) % rows
                state["c"] = (state["c"] + _DC[state["h"]]) % cols
                state["moves"] += 1
                mowed.add((state["r"], state["c"]))
            return i + 1, (0, 0)
        if node.name == "frog":
            j, (x, y) = ev(i + 1)
            if not stopped():
                h, hr = state["h"], (state["h"] + 1) % 4
                state["r"] = (state["r"] + y * _DR[h] + x * _DR[hr]) % rows
                state["c"] = (state["c"] + y * _DC[h] + x * _DC[hr]) % cols
                state["moves"] += 1
                mowed.add((state["r"], state["c"]))
            return j, (x, y)
        j, a = ev(i + 1)
        j, b = ev(j)
        if node.name == "v8a":
            return j, ((a[0] + b[0]) % 8, (a[1] + b[1]) % 8)
        return j, b  # progn2

    ev(root)
    return len(mowed), state["moves"], state["turns"]
