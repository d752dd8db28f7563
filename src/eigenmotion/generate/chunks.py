"""Large batches computed in chunks of motions.

A batch of 10,000 motions of 101 frames x 24 parameters is 190 MB; every temporary of that
size is a pass through main memory. Computed in chunks of a few megabytes, each step's
temporaries stay in the processor's cache and their memory is reused (``benchmarks/
bench_generate.py`` prints the batch's time).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

#: Motions per chunk: 128 motions of 101 x 24 float64 values are 2.5 MB.
MOTIONS_PER_CHUNK = 128


def in_chunks(
    fn: Callable[..., np.ndarray],
    arrays: tuple[np.ndarray | None, ...],
    size: int = MOTIONS_PER_CHUNK,
) -> np.ndarray:
    """``fn(*arrays)`` computed on consecutive chunks of ``size`` motions.

    Args:
        fn: maps ``(b, ...)`` arrays (or ``None``) to a new ``(b, ...)`` array.
        arrays: the inputs, each ``(B, ...)`` or ``None`` (passed on as ``None``).
        size: motions per chunk; a batch of at most ``size`` motions is one call.

    Returns:
        ``(B, ...)``: the chunks' results in order.
    """
    b = next(a for a in arrays if a is not None).shape[0]
    if b <= size:
        return fn(*arrays)
    out: np.ndarray | None = None
    for lo in range(0, b, size):
        sl = slice(lo, lo + size)
        part = fn(*(None if a is None else a[sl] for a in arrays))
        if out is None:
            out = np.empty((b, *part.shape[1:]), dtype=part.dtype)
        out[sl] = part
    assert out is not None
    return out
