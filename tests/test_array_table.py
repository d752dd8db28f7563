"""Arrays viewed by address in compiled code: the same values, writes reach the arrays."""

from __future__ import annotations

import numpy as np
import pytest

from eigenmotion.errors import InputError
from eigenmotion.robot.tree import njit, numba_available
from eigenmotion.sim.array_table import ArrayTable, f64, f64_2, f64_3, i64, i64_2, ints

pytestmark = pytest.mark.skipif(not numba_available(), reason="compiled code only")


@njit(cache=True)
def _read_and_write(table):
    a, b, c, d, e = f64(table, 0), f64_2(table, 1), f64_3(table, 2), i64(table, 3), i64_2(table, 4)
    copies = (a.copy(), b.copy(), c.copy(), d.copy(), e.copy())
    b[1, 2] = -1.0  # written through to the array
    e[0, 1] = 99
    return copies, ints(table, 5)


def test_the_views_are_the_arrays():
    rng = np.random.default_rng(0)
    a, b, c = rng.normal(size=5), rng.normal(size=(2, 3)), rng.normal(size=(2, 3, 4))
    d, e = np.arange(4, dtype=np.int64), np.arange(6, dtype=np.int64).reshape(3, 2)
    arrays = [a, b, c, d, e]
    before = [x.copy() for x in arrays]
    table = ArrayTable([*arrays, (7, -2)], "f1 f2 f3 i1 i2 n")
    copies, numbers = _read_and_write(table.table)
    for copy, array in zip(copies, before, strict=True):
        assert copy.shape == array.shape and copy.dtype == array.dtype
        np.testing.assert_array_equal(copy, array)
    assert numbers == (7, -2, 0)
    before[1][1, 2], before[4][0, 1] = -1.0, 99  # the writes, and nothing else
    for array, expected in zip(arrays, before, strict=True):
        np.testing.assert_array_equal(array, expected)


@pytest.mark.parametrize(
    ("entry", "layout"),
    [
        (np.zeros(3, dtype=np.float32), "f1"),
        (np.zeros((3, 2)), "f1"),
        (np.zeros((4, 4))[:, 0], "f1"),
        (np.zeros(3), "i1"),
        ((1, 2, 3, 4), "n"),
        (np.zeros(3), "x1"),
    ],
)
def test_an_entry_unlike_its_layout_is_refused(entry, layout):
    with pytest.raises(InputError, match="array table entry 0"):
        ArrayTable([entry], layout)
    with pytest.raises(InputError, match="2 entries for 1"):
        ArrayTable([np.zeros(1), np.zeros(1)], "f1")
