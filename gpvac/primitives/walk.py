"""The program walk: one resumable Python interpreter of a vacuum program's prefix nodes.

Both Python executors of a vacuum program run it -- the grid reference world
(``gpvac.sim.reference``) and the robot's ``ProgramBehavior``
(``gpvac.robot.strategies.evolved``) -- so a program means the same on both by
construction. The numba kernels (``gpvac.sim._kernels``, ``gpvac.robot.situated``) are its
twins and are tested against it.

Koza's semantics: the root runs again and again; a control node runs its children in order;
an ``if_*`` node reads its sensor when the walk reaches it and runs one branch; every leaf
is a motor primitive. The walk stops at each motor node and hands it to the executor, which
carries it out and asks for the next one.
"""

from __future__ import annotations

from typing import Callable, Collection

from gpvac.primitives.text import Program

CONTROLS = ("prog2", "prog3")


def subtree_ends(nodes) -> list[int]:
    """For every node, the index one past the end of its subtree (prefix order)."""
    ends = [0] * len(nodes)
    stack: list[int] = []
    for i in range(len(nodes) - 1, -1, -1):
        a = nodes[i].arity
        ends[i] = i + 1 if a == 0 else stack[-a]
        if a:
            del stack[-a:]
        stack.append(ends[i])
    return ends


class Walk:
    """The program walk with an explicit stack.

    The stack holds the node indices still to run, the next on top. :meth:`next` pops until a
    motor node (pushing a control node's children, reading a sensor node's sensor when it is
    reached and pushing the chosen branch) and returns its name; when the stack runs dry the
    root starts again. :meth:`try_next` does the same on a copy and keeps it only when the
    motor node is reached without reading any sensor outside ``allowed``.
    """

    def __init__(self, program: Program):
        self.nodes = program.nodes
        self.ends = subtree_ends(self.nodes)
        self.stack: list[int] = []

    def _run(self, stack: list[int], sense: Callable[[str], bool], allowed) -> str | None:
        """Pop to the next motor node; None when a sensor outside ``allowed`` (a collection,
        or None for every sensor) is reached first."""
        nodes, ends = self.nodes, self.ends
        while True:
            if not stack:
                stack.append(0)
            i = stack.pop()
            node = nodes[i]
            if node.arity == 0:
                return node.name
            if node.name in CONTROLS:
                child = i + 1
                kids = []
                for _ in range(node.arity):
                    kids.append(child)
                    child = ends[child]
                stack.extend(reversed(kids))
                continue
            if allowed is not None and node.name not in allowed:
                return None
            stack.append(i + 1 if sense(node.name) else ends[i + 1])

    def next(self, sense: Callable[[str], bool]) -> str:
        """The next motor primitive's name; ``sense(name) -> bool`` reads each sensor reached."""
        return self._run(self.stack, sense, None)

    def try_next(self, sense: Callable[[str], bool], allowed: Collection[str] | None = (),
                 want: str | None = None) -> str | None:
        """The next motor node if it is reached reading only sensors in ``allowed`` (None: any
        sensor) and, with ``want``, only when it is that one; the walk moves on only then."""
        trial = list(self.stack)
        name = self._run(trial, sense, allowed)
        if name is None or want is not None and name != want:
            return None
        self.stack = trial
        return name


def actions(program: Program, sense: Callable[[str], bool]):
    """Yield the program's motor primitives in execution order, forever (root repeated).

    ``sense(name) -> bool`` is called when the walk reaches a sensor node.
    """
    walk = Walk(program)
    while True:
        yield walk.next(sense)
