"""The run metrics (overlap, IPA rotations, minutes to 90 %); the statistics are in test_stats.py."""

import math

import numpy as np
import pytest

from gpvac.robot.metrics import minutes_to, overlap_fraction, rotation_metrics


def _line(x0, x1, y, step=0.03):
    n = int(round(abs(x1 - x0) / step)) + 1
    return np.column_stack((np.linspace(x0, x1, n), np.full(n, y)))


def test_one_straight_pass_has_no_overlap_and_there_and_back_is_all_overlap():
    assert overlap_fraction(_line(0.0, 3.0, 1.0), 0.22) == 0.0
    there_back = np.vstack((_line(0.0, 3.0, 1.0), _line(3.0, 0.0, 1.0)))
    assert overlap_fraction(there_back, 0.22) > 0.7  # all but the turn-round end (one pass under the disc)
    # two lanes 0.40 m apart overlap only in the 4 cm the 0.44 m disc sticks out (plus the join)
    lanes = np.vstack((_line(0.0, 3.0, 1.0), _line(3.0, 0.0, 1.4)))
    assert 0.0 < overlap_fraction(lanes, 0.22) < 0.15


def test_rotations_count_turns_over_30_degrees_once_each():
    still = np.zeros(50)
    quarter = np.linspace(0.0, math.pi / 2, 20)  # one 90 degree turn in place
    wiggle = 0.2 * np.sin(np.linspace(0, 6 * math.pi, 60))  # heading servo wobble, under 30 degrees
    total, count = rotation_metrics(np.concatenate((still, quarter, np.full(30, math.pi / 2))))
    assert count == 1 and total == pytest.approx(math.pi / 2, abs=1e-9)
    assert rotation_metrics(wiggle)[1] == 0


def test_minutes_to_90_is_none_when_never_reached():
    curve = [(0.0, 0.0), (60.0, 0.5), (120.0, 0.91), (180.0, 0.95)]
    assert minutes_to(curve, 0.9) == 2.0
    assert minutes_to(curve[:2], 0.9) is None
