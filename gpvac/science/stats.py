"""Room-level statistics for comparisons and studies, with SciPy doing the arithmetic.

The unit is the ROOM: seeds and start poses inside a room are repeated measures, so every
test here takes one number per room and method (:func:`room_means` averages the runs of a
room first). Counting room x seed pairs as independent would inflate significance.

- :func:`paired_wilcoxon`: two-sided paired Wilcoxon signed-rank test (``scipy.stats.wilcoxon``;
  the exact null distribution where SciPy has it, zero differences dropped as Wilcoxon did).
- :func:`holm`: Holm's step-down adjusted p-values over the comparisons made
  (``scipy.stats.false_discovery_control`` has only BH/BY, so the step-down is a few lines).
- :func:`a12`: Vargha and Delaney's A12 = P(X > Y) + 0.5 P(X = Y), from the Mann-Whitney U
  statistic ``scipy.stats.mannwhitneyu`` returns.
- :func:`median_difference_ci`: a percentile bootstrap interval over rooms
  (``scipy.stats.bootstrap``, paired, seeded) of the median paired difference.
- :func:`tost_paired`: two one-sided Wilcoxon tests against a margin (+-1 coverage point by
  default): p < alpha says the two are equivalent within the margin, which a large p of the
  plain test never says.
- :func:`compare_paired`: all of it for one pair of methods, as a dict.
"""

from __future__ import annotations

import math
from collections import defaultdict
from typing import Iterable, Sequence

import numpy as np

#: The margin of a "level" claim: 1 coverage point.
EQUIVALENCE_MARGIN = 0.01
#: Bootstrap resamples of a confidence interval.
BOOTSTRAP_RESAMPLES = 9999
#: Vargha-Delaney thresholds for small, medium and large effects.
A12_THRESHOLDS = (0.56, 0.64, 0.71)


def room_means(runs: Iterable[dict], strategy: str, key: str = "coverage") -> dict[str, float]:
    """{room: mean of ``key`` over that room's runs of ``strategy``} (seeds, starts, ...)."""
    cells: dict[str, list[float]] = defaultdict(list)
    for r in runs:
        if r["strategy"] == strategy and r.get(key) is not None:
            cells[r["room"]].append(float(r[key]))
    return {room: float(np.mean(v)) for room, v in cells.items()}


def _pairs(x: dict[str, float], y: dict[str, float]) -> tuple[list[str], np.ndarray, np.ndarray]:
    rooms = sorted(set(x) & set(y))
    return rooms, np.array([x[r] for r in rooms], dtype=float), np.array([y[r] for r in rooms], dtype=float)


def paired_wilcoxon(x: Sequence[float], y: Sequence[float], alternative: str = "two-sided") -> float:
    """p-value of the paired Wilcoxon signed-rank test of ``x - y`` (1.0 when all pairs tie)."""
    from scipy import stats

    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    d = d[np.abs(d) > 1e-12]
    if len(d) == 0:
        return 1.0
    return float(stats.wilcoxon(d, alternative=alternative, zero_method="wilcox").pvalue)


def holm(pvalues: Sequence[float | None]) -> list[float | None]:
    """Holm's step-down adjusted p-values (None entries are skipped and stay None): the k-th
    smallest of m is multiplied by m - k + 1, and the adjusted values are made monotone."""
    idx = [i for i, p in enumerate(pvalues) if p is not None]
    order = sorted(idx, key=lambda i: pvalues[i])
    m = len(order)
    out: list[float | None] = [None] * len(pvalues)
    running = 0.0
    for k, i in enumerate(order):
        running = max(running, min(1.0, (m - k) * float(pvalues[i])))
        out[i] = running
    return out


def a12(x: Sequence[float], y: Sequence[float]) -> float:
    """Vargha-Delaney A12: the probability that a draw of ``x`` beats one of ``y`` (ties half)."""
    from scipy import stats

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if len(x) == 0 or len(y) == 0:
        raise ValueError("A12 needs at least one value on each side")
    u = stats.mannwhitneyu(x, y, alternative="two-sided", method="asymptotic").statistic
    return float(u) / (len(x) * len(y))


def a12_label(value: float) -> str:
    """negligible / small / medium / large, by the distance of A12 from 0.5."""
    d = max(value, 1 - value)
    small, medium, large = A12_THRESHOLDS
    return "large" if d >= large else "medium" if d >= medium else "small" if d >= small else "negligible"


def median_difference_ci(x: Sequence[float], y: Sequence[float], level: float = 0.95,
                         seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval (over rooms, paired) of the median of ``x - y``."""
    from scipy import stats

    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    if len(d) < 2 or np.all(d == d[0]):
        return (float(np.median(d)), float(np.median(d))) if len(d) else (math.nan, math.nan)
    res = stats.bootstrap((d,), np.median, confidence_level=level, n_resamples=BOOTSTRAP_RESAMPLES,
                          method="percentile", random_state=np.random.default_rng(seed))
    return float(res.confidence_interval.low), float(res.confidence_interval.high)


def tost_paired(x: Sequence[float], y: Sequence[float], margin: float = EQUIVALENCE_MARGIN) -> float:
    """p-value of equivalence within +-``margin`` (two one-sided Wilcoxon tests on the paired
    differences: d + margin > 0 and d - margin < 0); the larger of the two."""
    d = np.asarray(x, dtype=float) - np.asarray(y, dtype=float)
    if len(d) == 0:
        return 1.0
    zero = np.zeros_like(d)
    above = paired_wilcoxon(d + margin, zero, alternative="greater")
    below = paired_wilcoxon(d - margin, zero, alternative="less")
    return max(above, below)


def compare_paired(x: dict[str, float], y: dict[str, float], margin: float = EQUIVALENCE_MARGIN,
                   seed: int = 0) -> dict:
    """Method ``x`` against ``y``, one value per room each: rooms paired, mean and median
    difference, Wilcoxon p, A12, the bootstrap CI of the median difference, TOST p."""
    rooms, a, b = _pairs(x, y)
    n = len(rooms)
    if n == 0:
        return {"rooms": 0, "mean_diff": None, "median_diff": None, "p": None, "a12": None,
                "ci_low": None, "ci_high": None, "tost_p": None}
    low, high = median_difference_ci(a, b, seed=seed)
    return {"rooms": n, "mean_diff": float(np.mean(a - b)), "median_diff": float(np.median(a - b)),
            "p": paired_wilcoxon(a, b), "a12": a12(a, b), "ci_low": low, "ci_high": high,
            "tost_p": tost_paired(a, b, margin)}


def verdict(row: dict, alpha: float = 0.05, margin: float = EQUIVALENCE_MARGIN) -> str:
    """"ahead" / "behind" (Holm-adjusted p < alpha), "level" (TOST p < alpha, within +-margin)
    or "undecided" (neither: a large p is not a level claim)."""
    p = row.get("p_holm", row.get("p"))
    if p is None:
        return "-"
    if p < alpha:
        return "ahead" if row["median_diff"] > 0 else "behind"
    if row.get("tost_p") is not None and row["tost_p"] < alpha:
        return f"level (+-{margin:.0%})"
    return "undecided"
