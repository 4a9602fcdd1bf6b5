"""The behavior lifecycle.

Rules:
- ``initialize(state)`` runs once before the first ``update``; ``update(state) -> Desire``
  every control cycle (100 ms, one robot state update); ``is_finished()`` is polled right
  after each ``update``; ``end(interrupted)`` runs once, with ``interrupted=False`` when the
  behavior finished by itself and ``True`` when it was stopped from outside.
- A behavior reads the state it is given and returns a desire; it never touches the robot.
- Strategies compose behaviors by priority in one arbiter and by the modes of their main
  behavior; there are no composition objects (sequence, timeout, parallel).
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

    @property
    def label(self) -> str:
        return self.name or type(self).__name__

    def __repr__(self) -> str:
        return f"<{self.label}>"
