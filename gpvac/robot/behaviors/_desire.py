"""What a behavior wants in one control cycle: a value and a strength on each channel.

Channels (SI units, robot frame):

- ``speed`` -- translational velocity, m/s (forward positive).        averaging channel
- ``turn``  -- rotational velocity, rad/s (counter-clockwise positive). averaging channel
- ``max_speed`` -- a limit on forward speed, m/s (ARIA's maxVel).    override channel (min wins)
- ``max_turn``  -- a limit on |turn|, rad/s.                           override channel (min wins)

A channel left ``None`` is not commanded. Strengths follow ARIA's ``ArActionDesired``: a
strength above 1 is clamped to 1, one below ``MIN_STRENGTH`` (1e-6) counts as 0.
``Want.spread`` is used only by the fuzzy resolver (the half-width of the behavior's
triangular preference around ``value``); the priority resolver ignores it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

MIN_STRENGTH = 1e-6
MAX_STRENGTH = 1.0

AVERAGING_CHANNELS = ("speed", "turn")
OVERRIDE_CHANNELS = ("max_speed", "max_turn")
CHANNELS = AVERAGING_CHANNELS + OVERRIDE_CHANNELS


def clamp_strength(strength: float) -> float:
    """ARIA's rule: above 1 -> 1, below 1e-6 -> 0."""
    s = float(strength)
    if not math.isfinite(s) or s < MIN_STRENGTH:
        return 0.0
    return MAX_STRENGTH if s > MAX_STRENGTH else s


class Want(NamedTuple):
    """One channel's request: ``value`` with ``strength`` in [0, 1] (``spread``: fuzzy only)."""

    value: float
    strength: float = 1.0
    spread: float | None = None


def _want(item) -> Want | None:
    if item is None:
        return None
    if type(item) is Want and (item.strength == 0.0 or MIN_STRENGTH <= item.strength <= MAX_STRENGTH) \
            and math.isfinite(item.value):
        return item  # already clean: the common case, kept cheap
    if isinstance(item, Want):
        w = item
    elif isinstance(item, (tuple, list)):
        w = Want(*item)
    else:
        w = Want(float(item), 1.0)
    value = float(w.value)
    if not math.isfinite(value):
        raise ValueError(f"a desire's value must be finite, got {w.value!r}")
    return Want(value, clamp_strength(w.strength), w.spread)


@dataclass(frozen=True)
class Desire:
    """Per-channel wants of one behavior in one cycle; ``None`` = channel not commanded.

    Each field accepts a :class:`Want`, a ``(value, strength)`` tuple or a bare number
    (strength 1): ``Desire(speed=(0.3, 0.5), turn=0.0)``.
    """

    speed: Want | None = None
    turn: Want | None = None
    max_speed: Want | None = None
    max_turn: Want | None = None

    def __post_init__(self):
        for name in CHANNELS:
            item = getattr(self, name)
            if item is not None:
                object.__setattr__(self, name, _want(item))

    def get(self, channel: str) -> Want | None:
        return getattr(self, channel)

    def channels(self) -> tuple[str, ...]:
        """The channels this desire commands with a non-zero strength."""
        return tuple(c for c in CHANNELS if (w := getattr(self, c)) is not None and w.strength > 0)

    def as_dict(self) -> dict:
        return {c: [round(w.value, 6), round(w.strength, 6)] for c in CHANNELS
                if (w := getattr(self, c)) is not None}


NOTHING = Desire()
