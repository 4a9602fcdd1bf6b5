"""The two resolvers, as pure functions of the behaviors' desires.

Priority resolver (ARIA's ``ArPriorityResolver``, see ``shared/reference/pioneer-p2os.md``
section 8.1). Per averaging channel, groups in falling priority order:

- a group's wants average by strength, ``G = (sum v_i s_i / sum s_i, min(sum s_i, 1))``;
- the group only gets the strength still free, ``g' = min(G.s, 1 - R.s)``, and is merged as
  ``R.v = (R.s R.v + g' G.v) / (R.s + g')``, ``R.s += g'``.

So a strength-1 group locks the channel; equal priorities blend; lower ones fill what is left.
Override (limit) channels take the most restrictive value (the minimum) of every group that
commands them, whatever strength is left. One deliberate difference from ARIA: inside one
priority group ARIA's code lets the earliest-added limit win (a quirk of ``addAverage``);
here the minimum wins there too, unless ``same_priority_limits="aria"``.

Fuzzy resolver (Saphira's context-dependent blending, section 8.2): every want is a
triangular fuzzy set (centre ``value``, half-width ``spread``) weighted by its context degree
(the want's strength); ``Des(c) = max_i ctx_i (x) tri_i(c)`` with (x) = product or min, and one
centroid over the blend gives the control.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np

from gpvac.robot.behaviors._desire import (AVERAGING_CHANNELS, MIN_STRENGTH, OVERRIDE_CHANNELS,
                                           Desire, Want)


def _average_channel(groups, channel: str) -> Want | None:
    r_value, r_strength = 0.0, 0.0
    for _priority, desires in groups:
        total = 0.0
        weighted = 0.0
        for d in desires:
            w = d.get(channel)
            if w is None or w.strength <= 0.0:
                continue
            total += w.strength
            weighted += w.value * w.strength
        if total < MIN_STRENGTH:
            continue
        g_value = weighted / total
        g_share = min(min(total, 1.0), 1.0 - r_strength)
        if r_strength + g_share >= MIN_STRENGTH:
            r_value = (r_strength * r_value + g_share * g_value) / (r_strength + g_share)
            r_strength = r_strength + g_share
    if r_strength < MIN_STRENGTH:
        return None
    return Want(r_value, min(r_strength, 1.0))


def _override_channel(groups, channel: str, same_priority: str) -> Want | None:
    best: Want | None = None
    for _priority, desires in groups:
        wants = [w for d in desires if (w := d.get(channel)) is not None and w.strength > 0.0]
        if not wants:
            continue
        if same_priority == "aria":
            g = wants[0]  # earliest added wins inside a group (ARIA's addAverage quirk)
        else:
            g = min(wants, key=lambda w: w.value)
        if best is None:
            best = Want(g.value, g.strength)
        else:
            best = Want(min(best.value, g.value), max(best.strength, g.strength))
    return best


def resolve_priority(groups: Iterable[tuple[int, Sequence[Desire]]],
                     same_priority_limits: str = "min") -> Desire:
    """Resolve ``(priority, [desires in insertion order])`` groups into one :class:`Desire`.

    Groups may come in any order; equal priorities given as separate groups are merged.
    A channel nobody commands is ``None`` in the result.
    """
    if same_priority_limits not in ("min", "aria"):
        raise ValueError(f"same_priority_limits must be 'min' or 'aria', got {same_priority_limits!r}")
    merged: dict[int, list[Desire]] = {}
    for priority, desires in groups:
        merged.setdefault(int(priority), []).extend(desires)
    ordered = sorted(merged.items(), key=lambda kv: -kv[0])
    out = {c: _average_channel(ordered, c) for c in AVERAGING_CHANNELS}
    out.update({c: _override_channel(ordered, c, same_priority_limits) for c in OVERRIDE_CHANNELS})
    return Desire(**out)


def fuzzy_blend(terms: Iterable[tuple[float, float, float]], controls: Sequence[float],
                tnorm: str = "product") -> tuple[float, float] | None:
    """Blend triangular fuzzy sets ``(centre, half_width, context)`` over the ``controls``.

    Returns ``(centroid, total desirability)``, or ``None`` when nothing is desired anywhere.
    ``tnorm``: ``"product"`` (context scales the set) or ``"min"`` (context clips it).
    """
    if tnorm not in ("product", "min"):
        raise ValueError(f"tnorm must be 'product' or 'min', got {tnorm!r}")
    c = np.asarray(controls, dtype=float)
    des = np.zeros_like(c)
    for centre, half_width, context in terms:
        if half_width <= 0:
            raise ValueError(f"a fuzzy set's half-width must be positive, got {half_width!r}")
        tri = np.clip(1.0 - np.abs(c - centre) / half_width, 0.0, 1.0)
        part = tri * context if tnorm == "product" else np.minimum(tri, context)
        np.maximum(des, part, out=des)
    mass = float(des.sum())
    if mass <= 0.0:
        return None
    return float((c * des).sum() / mass), mass


def resolve_fuzzy(desires: Iterable[Desire], controls: dict[str, Sequence[float]],
                  spreads: dict[str, float], tnorm: str = "product") -> Desire:
    """Context-dependent blending of averaging channels; limits still take the minimum."""
    desires = list(desires)
    out = {}
    for channel in AVERAGING_CHANNELS:
        terms = []
        top = 0.0
        for d in desires:
            w = d.get(channel)
            if w is None or w.strength <= 0.0:
                continue
            terms.append((w.value, w.spread if w.spread else spreads[channel], w.strength))
            top = max(top, w.strength)
        blended = fuzzy_blend(terms, controls[channel], tnorm) if terms else None
        out[channel] = None if blended is None else Want(blended[0], top)
    for channel in OVERRIDE_CHANNELS:
        out[channel] = _override_channel([(0, desires)], channel, "min")
    return Desire(**out)
