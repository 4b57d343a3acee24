"""Array plumbing between numpy and the native module.

Every array handed to ``fiberlut._native`` is a C-contiguous, aligned ``float32`` array that
this module created or checked, kept alive by the caller until the native call returns; the
native side receives ``(address, length)`` pairs. Outputs are allocated here with
``np.empty`` and filled natively.
"""

from __future__ import annotations

import numpy as np

F32 = np.dtype(np.float32)


def as_f32(name, x):
    """``x`` as a float32 array: numpy arrays must already be float32; Python numbers and
    (nested) lists of numbers are converted."""
    if isinstance(x, np.ndarray):
        if x.dtype != F32:
            raise ValueError(
                f"{name}: expected a float32 array, got dtype {x.dtype} "
                f"(convert with .astype(numpy.float32))"
            )
        return x
    if isinstance(x, (bool, np.bool_)):
        raise ValueError(f"{name}: expected a number or a float32 array, got a bool")
    try:
        a = np.asarray(x, dtype=F32)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{name}: expected a number or a float32 array ({e})") from None
    return a


def broadcast(names, arrays, vec=()):
    """Broadcast scalar-per-element arrays (and, for the names in ``vec``, arrays whose last
    axis has length 3) to one shape. Returns (shape, contiguous flat arrays)."""
    parts = []
    for n, a in zip(names, arrays):
        if n in vec:
            if a.ndim == 0 or a.shape[-1] != 3:
                raise ValueError(f"{n}: expected shape (..., 3), got {a.shape}")
            parts.append(a[..., 0])
        else:
            parts.append(a)
    try:
        shape = np.broadcast_shapes(*(p.shape for p in parts))
    except ValueError:
        shapes = ", ".join(f"{n} {a.shape}" for n, a in zip(names, arrays))
        raise ValueError(f"shapes do not broadcast: {shapes}") from None
    flat = []
    for n, a in zip(names, arrays):
        target = shape + (3,) if n in vec else shape
        b = np.ascontiguousarray(np.broadcast_to(a, target), dtype=F32)
        flat.append(b.reshape(-1))
    return shape, flat


def ref(a):
    """(address, length) of a contiguous array."""
    assert a.flags["C_CONTIGUOUS"] and a.flags["ALIGNED"]
    return (a.ctypes.data, a.size)


def addr(a):
    assert a.flags["C_CONTIGUOUS"] and a.flags["ALIGNED"] and a.flags["WRITEABLE"]
    return a.ctypes.data


def empty(*shape, dtype=F32):
    return np.empty(shape, dtype=dtype)
