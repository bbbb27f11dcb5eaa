"""The elementwise work of the numpy Magnus-6 step and of its exponential, fused (numba).

For systems above :data:`~floquet_blade.engine.kernels.MAX_STATES` states the Magnus-6
factors are built with ``numpy.matmul`` (OpenBLAS beats the compiled tiles there), and the
elementwise work between the products -- the Magnus moments ``a1, a2, a3``, the
combinations that feed the commutators, the exponent, and the four Paterson-Stockmeyer
blocks of the Taylor polynomial -- took about 17 of the 55 ms of the factors of an
80-state system at 89 steps (one pass over the arrays per numpy operation, 30 or so in
all). Here each of those groups is one pass.

Every function computes exactly the operations of the numpy code it replaces, in the
same order and without contraction into fused multiply-adds, so the factors are the same
bit for bit with the kernels on or off (``FLOQUET_BLADE_NUMBA=0``; tested). Each element is
computed on its own: a factor does not depend on its batch.
"""

from __future__ import annotations

import math

import numpy as np

try:  # pragma: no cover - exercised by both CI configurations
    import numba as _numba
except ImportError:  # pragma: no cover
    _numba = None

__all__ = ["enabled", "moments", "commutator_inputs", "exponent", "taylor_block"]

_R15 = math.sqrt(15.0) / 3.0


def enabled(A: np.ndarray) -> bool:
    """Whether the fused passes are used for real float64 samples ``A`` (numba on)."""
    from . import kernels  # (kernels imports expm, which imports this module)

    return _numba is not None and kernels.enabled() and A.dtype == np.float64


def _moments_body(A1, A2, A3, h, r15h, c3h, a1, a2, a3):
    """``a1 = h A2``, ``a2 = (r15 h) (A3 - A1)``, ``a3 = (10/3 h) ((A3 - 2 A2) + A1)``, per step
    (rows ``(N, m)`` with ``m = n * n``)."""
    N, m = a1.shape
    for q in range(N):
        hq, rq, cq = h[q], r15h[q], c3h[q]
        for e in range(m):
            x1, x2, x3 = A1[q, e], A2[q, e], A3[q, e]
            a1[q, e] = hq * x2
            a2[q, e] = rq * (x3 - x1)
            a3[q, e] = cq * ((x3 - 2.0 * x2) + x1)


def _inputs_body(a1, a2, a3, c1, w, Z, Y):
    """``c2 = -(1/60) w``; ``Z = ((-20 a1) - a3) + c1``; ``Y = a2 + c2``."""
    N, m = a1.shape
    k = -(1.0 / 60.0)
    for q in range(N):
        for e in range(m):
            c2 = k * w[q, e]
            Z[q, e] = ((-20.0 * a1[q, e]) - a3[q, e]) + c1[q, e]
            Y[q, e] = a2[q, e] + c2


def _exponent_body(a1, a3, X, out):
    """``omega = (a1 + a3 / 12) + (1/240) X``."""
    N, m = a1.shape
    k = 1.0 / 240.0
    for q in range(N):
        for e in range(m):
            out[q, e] = (a1[q, e] + a3[q, e] / 12.0) + k * X[q, e]


def _block_body(Z, X, X2, X3, c0, c1, c2, c3, n, Y):
    """``Y = ((Z + X c1) + X2 c2) + X3 c3``, then ``c0`` added on the diagonal."""
    N, m = Z.shape
    for q in range(N):
        for e in range(m):
            Y[q, e] = ((Z[q, e] + X[q, e] * c1) + X2[q, e] * c2) + X3[q, e] * c3
        for i in range(n):
            Y[q, i * n + i] += c0


def _compile(cache: bool):
    jit = _numba.njit(nogil=True, cache=cache)
    return tuple(jit(f) for f in (_moments_body, _inputs_body, _exponent_body, _block_body))


if _numba is not None:  # pragma: no branch
    try:
        _moments_k, _inputs_k, _exponent_k, _block_k = _compile(cache=True)
    except RuntimeError:  # no writable cache directory (numba: "no locator available")
        _moments_k, _inputs_k, _exponent_k, _block_k = _compile(cache=False)


def _rows(X: np.ndarray) -> np.ndarray:
    """``X (..., n, n)`` as C-contiguous rows ``(M, n * n)`` (a view when it can be)."""
    X = np.ascontiguousarray(X, dtype=np.float64)
    return X.reshape(-1, X.shape[-1] * X.shape[-2])


def moments(A: np.ndarray, h: np.ndarray):
    """``a1, a2, a3`` of ``methods._magnus6`` from samples ``A (..., N, 3, n, n)``."""
    lead, n = A.shape[:-3], A.shape[-1]          # lead = (..., N)
    reps = int(np.prod(lead[:-1], dtype=np.int64))
    hh = np.tile(np.asarray(h, dtype=np.float64), reps)
    r15h = np.tile(_R15 * np.asarray(h, dtype=np.float64), reps)
    c3h = np.tile((10.0 / 3.0) * np.asarray(h, dtype=np.float64), reps)
    A = np.ascontiguousarray(A, dtype=np.float64).reshape(-1, 3, n * n)
    out = [np.empty((A.shape[0], n * n)) for _ in range(3)]
    _moments_k(A[:, 0], A[:, 1], A[:, 2], hh, r15h, c3h, *out)
    return tuple(o.reshape(lead + (n, n)) for o in out)


def commutator_inputs(a1, a2, a3, c1, w):
    """``Z = -20 a1 - a3 + c1`` and ``Y = a2 + c2`` with ``c2 = -[a1, 2 a3 + c1] / 60``
    (``w`` the commutator)."""
    Z, Y = np.empty(a1.shape), np.empty(a1.shape)
    _inputs_k(_rows(a1), _rows(a2), _rows(a3), _rows(c1), _rows(w), _rows(Z), _rows(Y))
    return Z, Y


def exponent(a1, a3, X):
    """The Magnus-6 exponent ``a1 + a3 / 12 + X / 240``."""
    out = np.empty(a1.shape)
    _exponent_k(_rows(a1), _rows(a3), _rows(X), _rows(out))
    return out


def taylor_block(Z, X, X2, X3, c):
    """``Z + c[1] X + c[2] X^2 + c[3] X^3 + c[0] I`` (a Paterson-Stockmeyer block)."""
    n = X.shape[-1]
    Y = np.empty(X.shape)
    _block_k(_rows(Z), _rows(X), _rows(X2), _rows(X3), float(c[0]), float(c[1]), float(c[2]),
             float(c[3]), n, _rows(Y))
    return Y
