"""Room-level statistics (gpvac.science.stats) against values worked out by hand."""

import math

import pytest

from gpvac.science import stats as S
from gpvac.science.compare import paired_vs


def test_wilcoxon_exact_p_values():
    assert S.paired_wilcoxon([0.1, 0.2, 0.3, 0.4, 0.5], [0] * 5) == pytest.approx(2 / 32)  # one sign, n = 5
    assert S.paired_wilcoxon([0.3, 0.3], [0.3, 0.3]) == 1.0                           # every pair ties
    assert S.paired_wilcoxon([0.1, -0.1, 0.2, -0.2], [0] * 4) == pytest.approx(1.0)   # symmetric
    # n = 6, W+ = 1 (the smallest difference is the only negative one): 2 * 2/64
    assert S.paired_wilcoxon([-0.01, 0.2, 0.3, 0.4, 0.5, 0.6], [0] * 6) == pytest.approx(4 / 64)
    # one-sided: half of it
    assert S.paired_wilcoxon([0.1, 0.2, 0.3, 0.4, 0.5], [0] * 5, "greater") == pytest.approx(1 / 32)


def test_holm_step_down():
    # sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1 -> 0.02, 0.03, 0.06, then max(0.04, 0.06)
    assert S.holm([0.01, 0.04, 0.03, None, 0.005]) == pytest.approx([0.03, 0.06, 0.06, None, 0.02])
    assert S.holm([0.5, 0.9]) == pytest.approx([1.0, 1.0])  # capped at 1
    assert S.holm([]) == []


def test_a12_known_values():
    assert S.a12([1, 2, 3], [1, 2, 3]) == 0.5
    assert S.a12([4, 5], [1, 2]) == 1.0
    assert S.a12([1, 2], [2, 3]) == pytest.approx(0.125)  # of 4 pairs: one tie, the rest lose
    assert S.a12_label(0.5) == "negligible" and S.a12_label(0.6) == "small"
    assert S.a12_label(0.3) == "medium" and S.a12_label(0.9) == "large"


def test_bootstrap_interval_holds_the_median_difference():
    x = [0.91, 0.88, 0.93, 0.85, 0.90, 0.87, 0.92, 0.89]
    y = [v - 0.02 for v in x]
    assert S.median_difference_ci(x, y) == pytest.approx((0.02, 0.02))  # every difference the same
    y = [0.90, 0.86, 0.90, 0.84, 0.89, 0.85, 0.89, 0.86]
    low, high = S.median_difference_ci(x, y, seed=3)
    d = sorted(a - b for a, b in zip(x, y))
    assert d[0] <= low <= (d[3] + d[4]) / 2 <= high <= d[-1]
    assert S.median_difference_ci(x, y, seed=3) == (low, high)  # seeded


def test_tost_says_level_only_within_the_margin():
    base = [0.80, 0.85, 0.90, 0.88, 0.83, 0.86, 0.91, 0.84, 0.87, 0.89]
    close = [b + e for b, e in zip(base, (0.002, -0.001, 0.001, -0.002, 0.0015, -0.0005, 0.001, -0.001,
                                           0.0005, -0.0015))]
    assert S.tost_paired(close, base) < 0.01          # within +-1 point in every room: level
    far = [b + 0.03 for b in base]
    assert S.tost_paired(far, base) > 0.5            # 3 points ahead everywhere: not level
    assert S.paired_wilcoxon(far, base) < 0.01


def test_room_is_the_unit_of_the_compare_test():
    # two rooms x five seeds: a room x seed test would see ten pairs, the room test sees two
    runs = []
    for room, gain in (("a", 0.05), ("b", 0.04)):
        for seed in range(5):
            runs.append({"strategy": "x", "room": room, "seed": seed, "coverage": 0.8 + gain + seed * 1e-3})
            runs.append({"strategy": "y", "room": room, "seed": seed, "coverage": 0.8 + seed * 1e-3})
    assert S.room_means(runs, "x") == pytest.approx({"a": 0.852, "b": 0.842})
    row = paired_vs(runs, "y", "x")
    assert row["pairs"] == 2 and row["vs_best_diff"] == pytest.approx(-0.045)
    assert row["vs_best_p"] == pytest.approx(0.5)   # exact, n = 2, both one sign: 2 / 4
    assert row["vs_best_a12"] == 0.0
    assert not math.isnan(row["vs_best_tost_p"])


def test_verdicts():
    assert S.verdict({"p_holm": 0.001, "median_diff": 0.02, "tost_p": 0.9}) == "ahead"
    assert S.verdict({"p_holm": 0.001, "median_diff": -0.02, "tost_p": 0.9}) == "behind"
    assert S.verdict({"p_holm": 0.4, "median_diff": 0.001, "tost_p": 0.01}).startswith("level")
    assert S.verdict({"p_holm": 0.4, "median_diff": 0.001, "tost_p": 0.3}) == "undecided"
