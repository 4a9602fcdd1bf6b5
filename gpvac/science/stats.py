"""Small exact statistics for the comparison tables (no SciPy needed).

:func:`wilcoxon_signed_rank`: the paired Wilcoxon signed-rank test, two-sided, with its exact
null distribution (zero differences dropped, as Wilcoxon did; tied absolute differences get
their mean rank, and the distribution is computed for those very ranks, so ties are exact too).
"""

from __future__ import annotations


def _ranks(values: list[float]) -> list[float]:
    order = sorted(range(len(values)), key=lambda i: values[i])
    ranks = [0.0] * len(values)
    k = 0
    while k < len(order):
        m = k
        while m + 1 < len(order) and values[order[m + 1]] == values[order[k]]:
            m += 1
        mean = (k + m) / 2 + 1
        for i in range(k, m + 1):
            ranks[order[i]] = mean
        k = m + 1
    return ranks


def wilcoxon_signed_rank(diffs, tolerance: float = 1e-12) -> float:
    """Two-sided exact p-value of the Wilcoxon signed-rank test of paired differences
    ``diffs`` (H0: symmetric about 0). 1.0 when every difference is zero."""
    d = [float(x) for x in diffs if abs(float(x)) > tolerance]
    n = len(d)
    if n == 0:
        return 1.0
    ranks = _ranks([abs(x) for x in d])
    doubled = [int(round(2 * r)) for r in ranks]  # mean ranks are halves: count in half-units
    w_plus = sum(r for r, x in zip(doubled, d) if x > 0)
    total = sum(doubled)
    counts = [0] * (total + 1)  # number of sign patterns giving each W+ (in half-units)
    counts[0] = 1
    top = 0
    for r in doubled:
        for s in range(top, -1, -1):
            if counts[s]:
                counts[s + r] += counts[s]
        top += r
    patterns = 2 ** n
    low = sum(counts[: w_plus + 1])
    high = sum(counts[w_plus:])
    return min(1.0, 2 * min(low, high) / patterns)
