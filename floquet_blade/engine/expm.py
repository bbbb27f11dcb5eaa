"""Batched matrix exponential for the fixed-step integrators.

Taylor polynomial of degree 16 evaluated with the Paterson-Stockmeyer scheme (6 batched
matrix products), with per-matrix scaling and squaring so that ``||X / 2^s||_1 <= 0.8``;
the truncation error is then below ``0.8**17 / 17! = 6e-17`` relative. The steps of a
Floquet integration have small, similar norms, so most matrices need no squaring at all
and the whole batch costs a handful of ``numpy.matmul`` calls.

A diagonal similarity ``D`` (``scale``, powers of two from
:func:`scipy.linalg.matrix_balance`, so that applying it is exact) can be given:
``exp(X) = D exp(D^-1 X D) D^-1``. For the state ``[q, dq/dpsi]`` of a blade with a stiff
torsion mode it lowers the norm, and so the squarings, by a factor of about ten.
"""

from __future__ import annotations

import math

import numpy as np

from . import fused

__all__ = ["expm_batch"]

_DEGREE = 16
_THETA = 0.8
_COEF = np.array([1.0 / math.factorial(k) for k in range(_DEGREE + 1)])


def expm_batch(X: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """``exp(X[k])`` for every matrix of a stack ``X`` of shape ``(..., n, n)``.

    ``scale`` (optional, broadcastable to ``X.shape[:-1]``): the diagonal of a balancing
    similarity ``D``; the exponential is computed as ``D exp(D^-1 X D) D^-1``. Use powers
    of two (then the similarity itself adds no round-off).

    Examples
    --------
    >>> import numpy as np
    >>> from scipy.linalg import expm
    >>> X = np.random.default_rng(0).normal(size=(5, 3, 3))
    >>> bool(np.allclose(expm_batch(X), expm(X), rtol=1e-13, atol=1e-13))
    True
    >>> d = np.array([1.0, 8.0, 0.25])
    >>> bool(np.allclose(expm_batch(X, scale=d), expm(X), rtol=1e-13, atol=1e-13))
    True
    """
    X = np.asarray(X)
    shape = X.shape
    n = shape[-1]
    if X.ndim < 2 or shape[-2] != n:
        raise ValueError(f"expm_batch needs (..., n, n) arrays, got {shape}")
    if scale is not None:
        d = np.asarray(scale, dtype=float)
        ratio = d[..., None, :] / d[..., :, None]       # D^-1 X D: X_ij d_j / d_i
        return expm_batch(X * ratio) / ratio
    X = X.reshape((-1, n, n))
    norms = np.abs(X).sum(axis=-2).max(axis=-1)
    with np.errstate(divide="ignore"):
        s = np.where(norms > _THETA, np.ceil(np.log2(np.maximum(norms, 1e-300) / _THETA)), 0)
    s = s.astype(int)
    if s.any():
        X = X / (2.0 ** s)[:, None, None]
    X2 = X @ X
    X3 = X2 @ X
    X4 = X2 @ X2
    c = _COEF
    tmp = np.empty_like(X)

    def add_block(Y, j):
        """``Y += c0 I + c1 X + c2 X^2 + c3 X^3`` for block ``j``, in place."""
        for k, P in ((1, X), (2, X2), (3, X3)):
            np.multiply(P, c[4 * j + k], out=tmp)
            Y += tmp
        Y[..., np.arange(n), np.arange(n)] += c[4 * j]
        return Y

    def fused_block(Z, j):
        """:func:`add_block` in one pass (numba; bitwise the same result)."""
        return fused.taylor_block(Z, X, X2, X3, c[4 * j:4 * j + 4])

    block = fused_block if fused.enabled(X) else add_block
    Y = block(c[16] * X4, 3)
    Y = block(X4 @ Y, 2)
    Y = block(X4 @ Y, 1)
    Y = block(X4 @ Y, 0)
    smax = int(s.max()) if s.size else 0
    for j in range(smax):
        idx = np.nonzero(s > j)[0]
        if idx.size == Y.shape[0]:
            Y = Y @ Y
        else:
            Y[idx] = Y[idx] @ Y[idx]
    return Y.reshape(shape)
