"""The behavior lifecycle and its compositions.

Rules:
- ``initialize(state)`` runs once before the first ``update``; ``update(state) -> Desire``
  every control cycle (100 ms, one robot state update); ``is_finished()`` is polled right
  after each ``update``; ``end(interrupted)`` runs once, with ``interrupted=False`` when the
  behavior finished by itself and ``True`` when it was stopped from outside.
- A behavior reads the state it is given and returns a desire; it never touches the robot.
- Compositions are behaviors too: ``Sequence(a, b)`` (``a.and_then(b)``), ``Timeout(a, s)``
  (``a.with_timeout(s)``), ``Parallel(a, b)`` (the desires of both, resolved by priority inside).
"""

from __future__ import annotations

from gpvac.robot.behaviors._desire import NOTHING, Desire


class Behavior:
    """Base class: override what you need. A plain Behavior never finishes and wants nothing."""

    #: Shown in logs; defaults to the class name.
    name: str = ""

    def initialize(self, state) -> None:
        """Called once, with the first state it will see."""

    def update(self, state) -> Desire:
        """One control cycle: what this behavior wants now."""
        return NOTHING

    def is_finished(self) -> bool:
        return False

    def end(self, interrupted: bool) -> None:
        """Called once when the behavior stops (``interrupted``: stopped from outside)."""

    # ------------------------------------------------------------ compositions
    def with_timeout(self, seconds: float) -> "Timeout":
        return Timeout(self, seconds)

    def and_then(self, *others: "Behavior") -> "Sequence":
        return Sequence(self, *others)

    @property
    def label(self) -> str:
        return self.name or type(self).__name__

    def __repr__(self) -> str:
        return f"<{self.label}>"


class Sequence(Behavior):
    """Run children one after another; finished when the last one is."""

    def __init__(self, *children: Behavior, name: str = ""):
        if not children:
            raise ValueError("Sequence needs at least one behavior")
        self.children = list(children)
        self.name = name
        self.index = 0
        self._done = False

    @property
    def current(self) -> Behavior | None:
        return None if self._done else self.children[self.index]

    def initialize(self, state) -> None:
        self.index = 0
        self._done = False
        self.children[0].initialize(state)

    def update(self, state) -> Desire:
        desire = NOTHING
        # a child that finishes hands over to the next one in the same cycle
        for _ in range(len(self.children)):
            child = self.children[self.index]
            desire = child.update(state)
            if not child.is_finished():
                return desire
            child.end(False)
            if self.index + 1 >= len(self.children):
                self._done = True
                return desire
            self.index += 1
            self.children[self.index].initialize(state)
        return desire

    def is_finished(self) -> bool:
        return self._done

    def end(self, interrupted: bool) -> None:
        if not self._done and interrupted:
            self.children[self.index].end(True)


class Timeout(Behavior):
    """Run ``inner`` for at most ``seconds`` of robot time (then end it as interrupted)."""

    def __init__(self, inner: Behavior, seconds: float):
        if not seconds > 0:
            raise ValueError(f"timeout must be a positive number of seconds, got {seconds!r}")
        self.inner = inner
        self.seconds = float(seconds)
        self.name = f"{inner.label}(timeout {seconds:g}s)"
        self._t0 = 0.0
        self._timed_out = False
        self._inner_done = False

    def initialize(self, state) -> None:
        self._t0 = state.time
        self._timed_out = False
        self._inner_done = False
        self.inner.initialize(state)

    def update(self, state) -> Desire:
        if state.time - self._t0 >= self.seconds:
            self._timed_out = True
            return NOTHING
        desire = self.inner.update(state)
        self._inner_done = self.inner.is_finished()
        return desire

    @property
    def timed_out(self) -> bool:
        return self._timed_out

    def is_finished(self) -> bool:
        return self._timed_out or self._inner_done

    def end(self, interrupted: bool) -> None:
        self.inner.end(interrupted or not self._inner_done)


class Parallel(Behavior):
    """Several behaviors as one, each with a priority; finished when all are.

    Its desire is the children's desires resolved by priority, so it can sit at one place in
    an outer arbiter.
    """

    def __init__(self, *entries: tuple[Behavior, int], name: str = ""):
        self.entries = list(entries)
        self.name = name
        self._finished: set[int] = set()

    def initialize(self, state) -> None:
        self._finished.clear()
        for b, _ in self.entries:
            b.initialize(state)

    def update(self, state) -> Desire:
        from gpvac.robot.behaviors._resolve import resolve_priority

        groups = []
        for k, (b, p) in enumerate(self.entries):
            if k in self._finished:
                continue
            groups.append((p, [b.update(state)]))
            if b.is_finished():
                b.end(False)
                self._finished.add(k)
        return resolve_priority(groups)

    def is_finished(self) -> bool:
        return len(self._finished) == len(self.entries)

    def end(self, interrupted: bool) -> None:
        for k, (b, _) in enumerate(self.entries):
            if k not in self._finished:
                b.end(interrupted)
