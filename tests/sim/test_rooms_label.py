"""The numba component labeller agrees with its plain-Python twin."""

import numpy as np
import pytest

from gpvac.sim._map_label import label_components, label_components_py, largest_component


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("eight", [False, True])
def test_kernel_matches_reference(seed, eight):
    rng = np.random.default_rng(seed)
    mask = rng.random((int(rng.integers(1, 40)), int(rng.integers(1, 40)))) < rng.uniform(0.2, 0.8)
    got, n = label_components(mask, eight)
    want, m = label_components_py(mask, eight)
    assert n == m
    np.testing.assert_array_equal(got, want)


def test_largest_component():
    mask = np.array([[1, 0, 1, 1], [1, 0, 0, 1], [0, 0, 1, 1]], dtype=bool)
    np.testing.assert_array_equal(largest_component(mask),
                                  [[0, 0, 1, 1], [0, 0, 0, 1], [0, 0, 1, 1]])
