"""Arrays handed to compiled code by address: one ``(n, 4)`` int table instead of n arrays.

A numba call types and unboxes each array argument (about 0.1 µs each); a control step whose
arrays stay the same step after step (the plant's MuJoCo views and buffers, a schedule, output
buffers) passes their addresses and shapes once, in an :class:`ArrayTable`, and the compiled code
views them again with :func:`f64`, :func:`i64` (1 to 3 dimensions, C order). The table keeps
the arrays alive; they must not be reallocated while it is in use (MuJoCo's ``MjData`` arrays
live in one buffer allocated with the data; NumPy buffers given here are written in place).

Row ``i`` of the table is ``(address, n0, n1, n2)``: the array viewed with the shape of its
non-zero leading sizes; a row with address 0 holds up to three integers instead (:func:`ints`).
"""

from __future__ import annotations

import numpy as np

from eigenmotion.errors import InputError
from eigenmotion.robot.tree import njit

try:  # pragma: no cover - exercised by the environment, not by a test
    from numba import carray, types
    from numba.extending import intrinsic

    def _pointer_to(element):
        @intrinsic
        def pointer(typingctx, address):
            if not isinstance(address, types.Integer):
                return None
            kind = types.CPointer(element)

            def codegen(context, builder, signature, args):
                return builder.inttoptr(args[0], context.get_value_type(kind))

            return kind(address), codegen

        return pointer

    _f64_pointer = _pointer_to(types.float64)
    _i64_pointer = _pointer_to(types.int64)
except ImportError:  # pragma: no cover
    pass

_KINDS = {"f": np.dtype(np.float64), "i": np.dtype(np.int64)}


class ArrayTable:
    """The table of ``entries``, each described by its item of ``layout`` (words separated by
    spaces): ``f1``, ``f2``, ``f3`` a C-contiguous float64 array of that many dimensions (read
    with :func:`f64`, :func:`f64_2`, :func:`f64_3`), ``i1``, ``i2`` an int64 one (:func:`i64`,
    :func:`i64_2`), ``n`` a tuple of up to three ints (:func:`ints`).

    Attributes:
        table: ``(n, 4)`` int64 rows for the compiled code.
    Raises:
        InputError: an entry that does not match its layout item (a bug of the caller).
    """

    def __init__(self, entries: list, layout: str) -> None:
        kinds = layout.split()
        if len(kinds) != len(entries):
            raise InputError(f"array table: {len(entries)} entries for {len(kinds)} layout items")
        rows, self._keep = [], []
        for k, (entry, kind) in enumerate(zip(entries, kinds, strict=True)):
            if kind == "n":
                if not isinstance(entry, tuple) or len(entry) > 3:
                    raise InputError(f"array table entry {k} is not up to three ints")
                rows.append([0, *[int(x) for x in entry], *[0] * (3 - len(entry))])
                continue
            a = entry
            ok = (
                isinstance(a, np.ndarray)
                and kind in {"f1", "f2", "f3", "i1", "i2"}
                and a.dtype == _KINDS[kind[0]]
                and a.ndim == int(kind[1])
                and a.flags.c_contiguous
            )
            if not ok:
                raise InputError(f"array table entry {k} is not a C-contiguous {kind} array")
            self._keep.append(a)
            rows.append([a.ctypes.data, *a.shape, *[0] * (3 - a.ndim)])
        self.table = np.array(rows, dtype=np.int64).reshape(-1, 4)


@njit(cache=True)
def ints(table, i):
    """The three integers of row ``i``."""
    return table[i, 1], table[i, 2], table[i, 3]


@njit(cache=True)
def f64(table, i):
    """Row ``i`` as a 1-D float64 array of its first size."""
    return carray(_f64_pointer(table[i, 0]), table[i, 1])


@njit(cache=True)
def f64_2(table, i):
    """Row ``i`` as a 2-D float64 array."""
    return carray(_f64_pointer(table[i, 0]), (table[i, 1], table[i, 2]))


@njit(cache=True)
def f64_3(table, i):
    """Row ``i`` as a 3-D float64 array."""
    return carray(_f64_pointer(table[i, 0]), (table[i, 1], table[i, 2], table[i, 3]))


@njit(cache=True)
def i64(table, i):
    """Row ``i`` as a 1-D int64 array."""
    return carray(_i64_pointer(table[i, 0]), table[i, 1])


@njit(cache=True)
def i64_2(table, i):
    """Row ``i`` as a 2-D int64 array."""
    return carray(_i64_pointer(table[i, 0]), (table[i, 1], table[i, 2]))
