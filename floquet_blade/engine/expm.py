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

With ``tol`` (:func:`floquet` passes a share of its ``rtol`` per step) the degree (8, 12 or
16: 4, 5 or 6 products) and the squarings are the cheapest whose truncation error is below
``tol`` relative to the exponential, from a bound that uses the norm of ``X^4`` (which the
evaluation needs anyway) as well as that of ``X``, ``||X^k|| <= ||X^4||^q ||X||^r`` for
``k = 4 q + r`` (Al-Mohy and Higham's observation that ``||X^k||^(1/k)`` is often far
below ``||X||``), one choice for the stack from its largest norms: on the 80-state damped
benchmark (``||X||_1 = 1.5``, ``||X^4||_1^(1/4) = 0.57``) degree 12 and no squaring, 5
products instead of 7.
"""

from __future__ import annotations

import math

import numpy as np

from . import fused

__all__ = ["expm_batch"]

_DEGREE = 16
_THETA = 0.8
_COEF = np.array([1.0 / math.factorial(k) for k in range(_DEGREE + 1)])


def expm_batch(X: np.ndarray, scale: np.ndarray | None = None,
               tol: float | None = None) -> np.ndarray:
    """``exp(X[k])`` for every matrix of a stack ``X`` of shape ``(..., n, n)``.

    ``scale`` (optional, broadcastable to ``X.shape[:-1]``): the diagonal of a balancing
    similarity ``D``; the exponential is computed as ``D exp(D^-1 X D) D^-1``. Use powers
    of two (then the similarity itself adds no round-off).
    ``tol`` (optional): the truncation error allowed relative to each exponential; the
    degree and the squarings are then chosen from it (:func:`_expm_tol`). Without it the
    degree is 16 and ``||X / 2^s||_1 <= 0.8`` (round-off).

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
        return expm_batch(X * ratio, tol=tol) / ratio
    X = X.reshape((-1, n, n))
    norms = np.abs(X).sum(axis=-2).max(axis=-1)
    if tol is not None and n >= TOL_FROM and X.shape[0] and norms.max() > _THETA:
        return _expm_tol(X, float(tol), norms).reshape(shape)
    with np.errstate(divide="ignore"):
        s = np.where(norms > _THETA, np.ceil(np.log2(np.maximum(norms, 1e-300) / _THETA)), 0)
    s = s.astype(int)
    if s.any():
        X = X / (2.0 ** s)[:, None, None]
    X2 = X @ X
    X3 = X2 @ X
    X4 = X2 @ X2
    Y = _taylor(X, X2, X3, X4, _DEGREE)
    smax = int(s.max()) if s.size else 0
    for j in range(smax):
        idx = np.nonzero(s > j)[0]
        if idx.size == Y.shape[0]:
            Y = Y @ Y
        else:
            Y[idx] = Y[idx] @ Y[idx]
    return Y.reshape(shape)


def _taylor(X, X2, X3, X4, m: int) -> np.ndarray:
    """The degree-``m`` Taylor polynomial of ``exp`` (``m`` a multiple of 4) at the stack
    ``X`` by Paterson-Stockmeyer with the powers ``X^2, X^3, X^4``: ``m / 4 - 1`` more
    products, ``Y = c_m X^4 + (block m/4 - 1)``, then ``Y <- X^4 Y + (block j)``."""
    n = X.shape[-1]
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
    b = m // 4
    Y = block(c[m] * X4, b - 1)
    for j in range(b - 2, -1, -1):
        Y = block(X4 @ Y, j)
    return Y


#: ``tol`` is used from this many states on (above the compiled kernels' sizes, so that the
#: numpy twin of a kernel stays bitwise the same) and only when some matrix would need a
#: squaring at degree 16 (``||X||_1 > 0.8``); otherwise the degree-16 polynomial alone, as
#: without ``tol``: the norm of ``X^4`` costs about one product a matrix, which is all a
#: lower degree saves when no squaring is avoided
TOL_FROM = 17
#: degrees of :func:`_expm_tol` (Paterson-Stockmeyer with ``X^2, X^3, X^4``: ``m / 4 + 2``
#: products)
TOL_DEGREES = (8, 12, 16)
#: largest 1-norm a Taylor polynomial of :func:`_expm_tol` is evaluated at (its round-off
#: relative to the exponential is then at most about ``eps exp(2 * 1.6) = 25 eps``)
THETA_MAX = 1.6


_INV_FACT = [1.0 / math.factorial(k) for k in range(60)]


def _tail_bound(n1: float, n4: float, m: int) -> float:
    """A bound on ``||sum_{k > m} X^k / k!||_1`` (``m`` a multiple of 4) from the 1-norms
    ``n1`` of ``X`` and ``n4`` of ``X^4``: ``||X^(4q + r)|| <= ||X^4||^q ||X||^r``, 24 terms
    (for ``||X|| <= THETA_MAX`` the rest is below ``1e-30`` of the first)."""
    pw = (1.0, n1, n1 * n1, n1 * n1 * n1)
    total = 0.0
    for k in range(m + 1, m + 25):
        total += n4 ** (k // 4) * pw[k % 4] * _INV_FACT[k]
    return total


def _choose(n1: float, n4: float, tol: float) -> tuple[int, int]:
    """The cheapest ``(degree, squarings)`` of :func:`_expm_tol` for the norms ``n1`` of
    ``X`` and ``n4`` of ``X^4`` (the largest of a stack: the bound grows with both)."""
    if not (math.isfinite(n1) and math.isfinite(n4)):
        return 16, 0
    s_min = max(0, math.ceil(math.log2(n1 / THETA_MAX))) if n1 > THETA_MAX else 0
    best = None
    for m in TOL_DEGREES:
        for s in range(s_min, s_min + 64):
            f = 2.0 ** s
            if f * _tail_bound(n1 / f, n4 / f ** 4, m) <= tol * math.exp(-n1 / f):
                break
        if best is None or m // 4 + 2 + s < best[0]:
            best = (m // 4 + 2 + s, m, s)
        if s == s_min:
            break                                 # a higher degree cannot need fewer squarings
    return best[1], best[2]


def _expm_tol(X: np.ndarray, tol: float, n1: np.ndarray) -> np.ndarray:
    """:func:`expm_batch` of ``X (B, n, n)`` (1-norms ``n1``) at the cheapest degree and
    squarings, common to the stack (:func:`_choose` on its largest norms), whose truncation
    error bound, amplified by the squarings, is below ``tol`` times ``exp(-||X / 2^s||_1)``
    (a lower bound on the norm of the scaled exponential), with ``||X / 2^s||_1 <=
    THETA_MAX``."""
    n = X.shape[-1]
    top = float(np.max(n1))
    s0 = max(0, math.ceil(math.log2(top / THETA_MAX))) if THETA_MAX < top < np.inf else 0
    if s0:                       # the squarings THETA_MAX asks for anyway, first (exact)
        X, top = X / 2.0 ** s0, top / 2.0 ** s0
    X2 = X @ X
    X3 = X2 @ X
    X4 = X2 @ X2
    # (the s0 squarings amplify the polynomial's relative error 2^s0 times as well)
    m, sq = _choose(top, float(np.max(np.abs(X4).sum(axis=-2).max(axis=-1))), tol / 2.0 ** s0)
    if sq:
        f = 2.0 ** sq                                   # powers of two: exact scalings
        X, X2, X3, X4 = X / f, X2 / f ** 2, X3 / f ** 3, X4 / f ** 4
    Y = _taylor(X, X2, X3, X4, m)
    for _ in range(s0 + sq):
        Y = Y @ Y
    return Y
