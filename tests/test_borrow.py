"""gpvac._borrow: a borrowed view is the same array to numba code, and the array itself in Python."""

import numpy as np
from numba import njit

from gpvac._borrow import borrow, keep


@njit(cache=False)
def _fill_through_borrowed(a, value):
    b = borrow(a)
    for i in range(b.shape[0]):
        for j in range(b.shape[1]):
            b[i, j] = value * (i + 1) + j
    return b.sum(), b.shape[0], b.strides[0]


@njit(cache=False)
def _sum_of_owned(n):
    raw = np.arange(n, dtype=np.float64)
    owned = (raw,)
    view = borrow(raw)
    total = 0.0
    for _ in range(3):
        tmp = np.ones(1000)  # allocations that could reuse freed memory, were raw freed early
        total += view.sum() + tmp[0] - 1.0
    keep(owned)
    return total


def test_a_borrowed_view_writes_and_reads_the_array_itself():
    a = np.zeros((3, 4))
    total, rows, stride = _fill_through_borrowed(a, 10.0)
    assert rows == 3 and stride == a.strides[0]
    assert a[2, 3] == 33.0 and total == a.sum()


def test_a_borrowed_slice_keeps_its_strides():
    a = np.zeros((4, 6))
    _fill_through_borrowed(a[:, ::2], 1.0)
    assert a[3, 4] == 4 + 2 and a[3, 5] == 0.0


def test_an_array_held_by_keep_stays_valid_to_the_end():
    assert _sum_of_owned(100) == 3 * 4950.0


def test_in_python_borrow_is_the_array_itself():
    a = np.zeros(3)
    assert borrow(a) is a
    assert keep((a, a)) == 2
