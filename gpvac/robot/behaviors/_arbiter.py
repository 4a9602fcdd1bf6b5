"""Arbiters: own the behaviors and their priorities, run them each cycle, resolve the desires.

One arbiter object per run, passed explicitly (no global scheduler). ``step(state)`` per
control cycle: a behavior added since the last cycle is initialized with this state; every
running behavior is updated; one that reports ``is_finished()`` is ended (``interrupted=False``)
and dropped; the desires are resolved into one :class:`Command`. ``stop()`` ends everything
still running with ``interrupted=True``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from gpvac.body import MAX_SPEED
from gpvac.robot.behaviors._behavior import Behavior
from gpvac.robot.behaviors._desire import Desire
from gpvac.robot.behaviors._resolve import resolve_fuzzy, resolve_priority


@dataclass(frozen=True)
class Command:
    """The resolved output of one cycle: velocities to send and how they came about."""

    v: float
    w: float
    resolved: Desire
    desires: tuple[tuple[str, Desire], ...] = ()

    @classmethod
    def from_desire(cls, resolved: Desire, desires=()) -> "Command":
        v = resolved.speed.value if resolved.speed is not None else 0.0
        w = resolved.turn.value if resolved.turn is not None else 0.0
        if resolved.max_speed is not None:  # forward speed only, like ARIA's maxVel
            v = min(v, max(resolved.max_speed.value, 0.0))
        if resolved.max_turn is not None:
            lim = max(resolved.max_turn.value, 0.0)
            w = min(max(w, -lim), lim)
        return cls(float(v), float(w), resolved, tuple(desires))


class Arbiter:
    """Base arbiter: the behavior list and the lifecycle; subclasses resolve."""

    def __init__(self, entries: Iterable[tuple[Behavior, int]] = ()):
        self._entries: list[list] = []  # [behavior, priority, started]
        for behavior, priority in entries:
            self.add(behavior, priority)

    def add(self, behavior: Behavior, priority: int = 0) -> Behavior:
        if not isinstance(behavior, Behavior):
            raise TypeError(f"an arbiter runs Behavior objects, got {behavior!r}")
        if any(e[0] is behavior for e in self._entries):
            raise ValueError(f"{behavior!r} is already in this arbiter")
        self._entries.append([behavior, int(priority), False])
        return behavior

    def remove(self, behavior: Behavior, interrupted: bool = True) -> None:
        for k, e in enumerate(self._entries):
            if e[0] is behavior:
                if e[2]:
                    behavior.end(interrupted)
                del self._entries[k]
                return
        raise ValueError(f"{behavior!r} is not in this arbiter")

    @property
    def behaviors(self) -> list[tuple[Behavior, int]]:
        return [(e[0], e[1]) for e in self._entries]

    def __len__(self) -> int:
        return len(self._entries)

    def step(self, state) -> Command:
        fired: list[tuple[Behavior, int, Desire]] = []
        for e in list(self._entries):
            behavior = e[0]
            if not e[2]:
                behavior.initialize(state)
                e[2] = True
            desire = behavior.update(state)
            fired.append((behavior, e[1], desire))
            if behavior.is_finished():
                behavior.end(False)
                self._entries.remove(e)
        resolved = self.resolve(fired)
        return Command.from_desire(resolved, tuple((b.label, d) for b, _, d in fired))

    def resolve(self, fired: list[tuple[Behavior, int, Desire]]) -> Desire:
        raise NotImplementedError

    def stop(self) -> None:
        """End every running behavior as interrupted and empty the arbiter."""
        entries, self._entries = self._entries, []
        for behavior, _, started in entries:
            if started:
                behavior.end(True)


class PriorityArbiter(Arbiter):
    """ARIA's priority resolver (see :func:`resolve_priority`)."""

    def __init__(self, entries: Iterable[tuple[Behavior, int]] = (), *,
                 same_priority_limits: str = "min"):
        self.same_priority_limits = same_priority_limits
        super().__init__(entries)

    def resolve(self, fired):
        groups = [(p, [d]) for _, p, d in fired]
        return resolve_priority(groups, self.same_priority_limits)


class FuzzyArbiter(Arbiter):
    """Saphira's context-dependent blending (see :func:`resolve_fuzzy`); priorities unused.

    ``controls``: the candidate values per averaging channel (default: the Pioneer 1's
    limits in steps of 5 mm/s and 0.01 rad/s); ``spreads``: default half-widths.
    """

    def __init__(self, entries: Iterable[tuple[Behavior, int]] = (), *, tnorm: str = "product",
                 max_speed: float = MAX_SPEED, max_turn: float = 1.75,
                 spreads: dict[str, float] | None = None):
        self.tnorm = tnorm
        self.controls = {
            "speed": np.linspace(-max_speed, max_speed, int(round(2 * max_speed / 0.005)) + 1),
            "turn": np.linspace(-max_turn, max_turn, int(round(2 * max_turn / 0.01)) + 1),
        }
        self.spreads = {"speed": 0.10, "turn": 0.30, **(spreads or {})}
        super().__init__(entries)

    def resolve(self, fired):
        return resolve_fuzzy([d for _, _, d in fired], self.controls, self.spreads, self.tnorm)
