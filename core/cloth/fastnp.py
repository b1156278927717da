"""numpy entry points without their Python layers, for the draping's hot loops.

A draping makes thousands of numpy calls on arrays of a few hundred elements, where the Python wrapper
of ``np.einsum``, ``ndarray.any`` or ``np.flatnonzero`` costs about as much as the operation itself
(measured: ``np.einsum`` 5-7 us against 2.5-2.9 us for the C function it calls; ``mask.any()`` 2.2-3
against 0.3-0.7 us for counting). The same results, bit for bit.
"""

from __future__ import annotations

import numpy as np

try:  # numpy >= 2
    from numpy._core.multiarray import c_einsum as _c_einsum, count_nonzero as _count_nonzero
except ImportError:
    try:  # numpy 1.x
        from numpy.core.multiarray import c_einsum as _c_einsum, count_nonzero as _count_nonzero
    except ImportError:  # pragma: no cover - a numpy without them: the public functions
        _c_einsum, _count_nonzero = np.einsum, np.count_nonzero

einsum = _c_einsum
"""``np.einsum(subscripts, *operands)`` without optimisation (its default): the C function it calls."""


def count(mask: np.ndarray) -> int:
    """Number of true (non-zero) elements of ``mask``."""
    return int(_count_nonzero(mask))


def any_true(mask: np.ndarray) -> bool:
    """``bool(mask.any())``."""
    return _count_nonzero(mask) > 0


def all_true(mask: np.ndarray) -> bool:
    """``bool(mask.all())``."""
    return _count_nonzero(mask) == mask.size


def true_indices(mask: np.ndarray) -> np.ndarray:
    """``np.flatnonzero(mask)``: (n,) indices of the true elements of ``mask`` flattened (C order)."""
    return (mask if mask.ndim == 1 else mask.reshape(-1)).nonzero()[0]
