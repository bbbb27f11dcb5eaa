"""Compiled kernels (numba) for the hot loops of the fixed-step engine and of a map.

* :func:`magnus6_factors`: the step factors of the sixth-order Magnus method, from the
  samples of ``A`` at the three Gauss nodes of every step: the Magnus exponent, its
  balancing, and its exponential (the degree-16 Taylor polynomial with scaling and
  squaring of :mod:`floquet_blade.engine.expm`), fused in one pass;
* :func:`ordered_product`: ``F[N-1] @ ... @ F[0]`` by the same pairwise (tree) reduction
  as ``methods._ordered_product``;
* :func:`first_order`: ``[[0, I], [L[p] @ R[p, q]]]`` for every sample ``q`` of system
  ``p`` (the blade's ``A = [[0, I], [M^-1 [K, C]]]``, once per sample);
* :func:`trajectory`: ``X_0, G_0 X_0, G_1 G_0 X_0, ...`` (Floquet modes through a period);
* :func:`balance`: LAPACK ``dgebal``'s radix-2 scaling loop for a stack of matrices (the
  balancing of the step exponentials, without a LAPACK call per system).

The Magnus-6 kernel takes its tiles across the systems of a batch (32 consecutive
``(system, step)`` pairs): a map's systems have 8 to 32 steps each, and a tile of one
system's steps left most lanes empty (161 -> 80 us a 12-state system at 16 steps).

Why compiled: the map of a blade is made of millions of products of 10 x 10 matrices.
``numpy.matmul`` does them one OpenBLAS ``dgemm`` call each; that is fast on one thread,
but two threads of one process calling ``dgemm`` on small matrices at the same time run
slower together than one alone (measured: 0.45-0.55x; ``matmul`` itself releases the GIL),
so threads gained little. The
kernels release the GIL, call no BLAS, and compute a tile of ``TILE`` matrices at a time
with the tile as the innermost (vectorized) loop; every matrix is computed on its own, so
a result does not depend on the other matrices of the tile or batch.

The kernels compute exactly the formulas of the numpy code they replace
(``methods._magnus6`` with ``expm.expm_batch``, ``methods._ordered_product``, ``matmul``)
and agree with it to rounding (tests compare them). They are used for systems of up to
:data:`MAX_STATES` states when numba can be imported (a dependency of the package) and
``FLOQUET_BLADE_NUMBA`` is not ``0``; otherwise the numpy code runs (CI runs the test suite
both ways). Compiled code is cached on disk by numba (``cache=True``), so only the first
run of a fresh install pays the compilation (about 10 s).
"""

from __future__ import annotations

import math
import os

import numpy as np

__all__ = ["available", "enabled", "magnus6_factors", "ordered_product", "first_order",
           "trajectory", "balance", "TILE"]

#: matrices computed together, innermost loop (a multiple of the SIMD width)
TILE = 32
#: numba is used unless this environment variable is "0"
ENV = "FLOQUET_BLADE_NUMBA"

try:  # pragma: no cover - exercised by both CI configurations
    import numba as _numba
except ImportError:  # pragma: no cover
    _numba = None

# the Taylor coefficients and the scaling threshold of expm.expm_batch (the same method)
from .expm import _COEF, _THETA  # noqa: E402

_R15 = math.sqrt(15.0) / 3.0


def available() -> bool:
    """Whether numba could be imported."""
    return _numba is not None


#: the largest state count the kernels are used for: their tiles of small matrices beat
#: one OpenBLAS call per matrix up to about 16 states for the Magnus steps (3x at 8, 1.3x
#: at 16, 0.6x at 32 on one thread) and up to about 10 for plain products; larger
#: matrices go to numpy/OpenBLAS, which then also contends less between threads
MAX_STATES = 16
MAX_STATES_PRODUCT = 10
#: balancing (O(n^2) per sweep) is compiled for any size up to this one
MAX_STATES_BALANCE = 256


def enabled(n: int | None = None, limit: int = MAX_STATES) -> bool:
    """Whether the compiled kernels are used (numba present and not switched off), for
    systems of ``n`` states when given (``n <= limit``)."""
    if _numba is None or os.environ.get(ENV, "1").strip() == "0":
        return False
    return n is None or n <= limit


# -------------------------------------------------------------------------------------------
# kernel bodies (plain Python; compiled by numba below when it is available)
# -------------------------------------------------------------------------------------------
def _mm(X, Y, C, n, L):
    """``C[:, :, t] = X[:, :, t] @ Y[:, :, t]`` for the ``L`` lanes of a tile.

    Each element is the sum over ``j`` in ascending order, one multiply-add at a time;
    four ``j`` are taken per pass over a row of ``C`` (the same operations in the same
    order as one at a time, so the same bits, with a quarter of the loads and stores of
    ``C``: 1.27x at 12 states, 1.38x at 16)."""
    for i in range(n):
        for k in range(n):
            for t in range(L):
                C[i, k, t] = 0.0
        j = 0
        while j + 3 < n:
            for k in range(n):
                for t in range(L):
                    C[i, k, t] = ((((C[i, k, t] + X[i, j, t] * Y[j, k, t])
                                    + X[i, j + 1, t] * Y[j + 1, k, t])
                                   + X[i, j + 2, t] * Y[j + 2, k, t])
                                  + X[i, j + 3, t] * Y[j + 3, k, t])
            j += 4
        while j < n:
            for k in range(n):
                for t in range(L):
                    C[i, k, t] += X[i, j, t] * Y[j, k, t]
            j += 1


def _comm(X, Y, C, W, n, L):
    """``C = [X, Y] = X Y - Y X`` per lane (``W`` scratch)."""
    _mm(X, Y, C, n, L)
    _mm(Y, X, W, n, L)
    for i in range(n):
        for k in range(n):
            for t in range(L):
                C[i, k, t] -= W[i, k, t]


def _magnus6_body(A, h, d, out, coef):
    """Step factors of Magnus-6: ``A (P, N, 3, n, n)`` samples at the Gauss nodes, ``h (N,)``
    step lengths, ``d (P, n)`` balancing diagonals, into ``out (P, N, n, n)``."""
    P, N, n = A.shape[0], A.shape[1], A.shape[3]
    T = TILE
    a1 = np.empty((n, n, T))
    a2 = np.empty((n, n, T))
    a3 = np.empty((n, n, T))
    c1 = np.empty((n, n, T))
    c2 = np.empty((n, n, T))
    W = np.empty((n, n, T))
    X2 = np.empty((n, n, T))
    X3 = np.empty((n, n, T))
    X4 = np.empty((n, n, T))
    Y = np.empty((n, n, T))
    Z = np.empty((n, n, T))
    s = np.zeros(T, np.int64)
    pl = np.zeros(T, np.int64)
    ql = np.zeros(T, np.int64)
    r15 = _R15
    # the steps of all systems, TILE at a time (a tile may hold steps of several systems:
    # each lane is computed on its own, so a factor does not depend on its neighbours)
    total = P * N
    for r0 in range(0, total, T):
        L = min(T, total - r0)
        for t in range(L):
            pl[t] = (r0 + t) // N
            ql[t] = (r0 + t) - pl[t] * N
        # balanced samples D^-1 A D (exact: d holds powers of two), Magnus' a1, a2, a3
        for i in range(n):
            for k in range(n):
                for t in range(L):
                    p, q = pl[t], ql[t]
                    rat = d[p, k] / d[p, i]
                    hh = h[q]
                    x1 = A[p, q, 0, i, k] * rat
                    x2 = A[p, q, 1, i, k] * rat
                    x3 = A[p, q, 2, i, k] * rat
                    a1[i, k, t] = hh * x2
                    a2[i, k, t] = r15 * hh * (x3 - x1)
                    a3[i, k, t] = (10.0 / 3.0) * hh * (x3 - 2.0 * x2 + x1)
        _comm(a1, a2, c1, W, n, L)
        for i in range(n):
            for k in range(n):
                for t in range(L):
                    Z[i, k, t] = 2.0 * a3[i, k, t] + c1[i, k, t]
        _comm(a1, Z, c2, W, n, L)                      # c2 = -[a1, 2 a3 + c1] / 60
        for i in range(n):
            for k in range(n):
                for t in range(L):
                    c2[i, k, t] = -(1.0 / 60.0) * c2[i, k, t]
                    Z[i, k, t] = -20.0 * a1[i, k, t] - a3[i, k, t] + c1[i, k, t]
                    Y[i, k, t] = a2[i, k, t] + c2[i, k, t]
        _comm(Z, Y, X2, W, n, L)
        X = a2                                         # omega, in a2's storage
        for i in range(n):
            for k in range(n):
                for t in range(L):
                    X[i, k, t] = (a1[i, k, t] + a3[i, k, t] / 12.0
                                  + (1.0 / 240.0) * X2[i, k, t])
        # scaling: ||X / 2^s||_1 <= theta, per lane
        smax = 0
        for t in range(L):
            nrm = 0.0
            for k in range(n):
                col = 0.0
                for i in range(n):
                    col += abs(X[i, k, t])
                if col > nrm or col != col:
                    nrm = col
            st = 0
            if nrm > _THETA and nrm < 1e300:
                st = int(math.ceil(math.log2(nrm / _THETA)))
            s[t] = st
            if st > smax:
                smax = st
            if st > 0:
                f = 2.0 ** (-st)
                for i in range(n):
                    for k in range(n):
                        X[i, k, t] = X[i, k, t] * f
        _mm(X, X, X2, n, L)
        _mm(X2, X, X3, n, L)
        _mm(X2, X2, X4, n, L)
        # Paterson-Stockmeyer: Y = c16 X4 + (c12 I + c13 X + c14 X2 + c15 X3), then
        # Y <- X4 Y + (c_4j I + c_4j+1 X + c_4j+2 X2 + c_4j+3 X3) for j = 2, 1, 0
        for i in range(n):
            for k in range(n):
                for t in range(L):
                    Y[i, k, t] = (coef[16] * X4[i, k, t] + coef[13] * X[i, k, t]
                                  + coef[14] * X2[i, k, t] + coef[15] * X3[i, k, t])
            for t in range(L):
                Y[i, i, t] += coef[12]
        for blk in range(2, -1, -1):
            _mm(X4, Y, Z, n, L)
            for i in range(n):
                for k in range(n):
                    for t in range(L):
                        Y[i, k, t] = (Z[i, k, t] + coef[4 * blk + 1] * X[i, k, t]
                                      + coef[4 * blk + 2] * X2[i, k, t]
                                      + coef[4 * blk + 3] * X3[i, k, t])
                for t in range(L):
                    Y[i, i, t] += coef[4 * blk]
        for j in range(smax):                          # squarings, per lane
            _mm(Y, Y, Z, n, L)
            for i in range(n):
                for k in range(n):
                    for t in range(L):
                        if s[t] > j:
                            Y[i, k, t] = Z[i, k, t]
        for i in range(n):                             # undo the balancing: D Y D^-1
            for k in range(n):
                for t in range(L):
                    p, q = pl[t], ql[t]
                    out[p, q, i, k] = Y[i, k, t] * (d[p, i] / d[p, k])
    return out


def _product_body(F, out, work):
    """``out[p] = F[p, N-1] @ ... @ F[p, 0]`` by pairwise reduction, level by level, the
    pairs of all ``P`` products of a level sharing the tiles (``work (P, N, n, n)``)."""
    P, N, n = F.shape[0], F.shape[1], F.shape[3]
    T = TILE
    X = np.empty((n, n, T))
    Y = np.empty((n, n, T))
    C = np.empty((n, n, T))
    src = F
    m = N
    while m > 1:
        half = m // 2
        pairs = P * half
        for r0 in range(0, pairs, T):            # work[p, q] = src[p, 2q+1] @ src[p, 2q]
            L = min(T, pairs - r0)
            for t in range(L):
                p, q = (r0 + t) // half, (r0 + t) % half
                for i in range(n):
                    for k in range(n):
                        X[i, k, t] = src[p, 2 * q + 1, i, k]
                        Y[i, k, t] = src[p, 2 * q, i, k]
            _mm(X, Y, C, n, L)
            for t in range(L):
                p, q = (r0 + t) // half, (r0 + t) % half
                for i in range(n):
                    for k in range(n):
                        work[p, q, i, k] = C[i, k, t]
        if m % 2:                                # an odd factor out moves up a level
            for p in range(P):
                for i in range(n):
                    for k in range(n):
                        work[p, half, i, k] = src[p, m - 1, i, k]
        src = work
        m = half + m % 2
    for p in range(P):
        for i in range(n):
            for k in range(n):
                out[p, i, k] = src[p, 0, i, k]
    return out


def _first_order_body(L, R, out):
    """``out[p, q] = [[0, I], [L[p] @ R[p, q]]]`` (``out`` C-contiguous)."""
    P, m = R.shape[0], R.shape[1]
    a, b, c = L.shape[1], L.shape[2], R.shape[3]
    for p in range(P):
        for q in range(m):
            for i in range(a):
                for k in range(c):
                    out[p, q, i, k] = 0.0
                out[p, q, i, a + i] = 1.0
                for k in range(c):
                    out[p, q, a + i, k] = 0.0
                for j in range(b):
                    lij = L[p, i, j]
                    for k in range(c):
                        out[p, q, a + i, k] += lij * R[p, q, j, k]
    return out


def _trajectory_body(G, X0, out):
    """``out[p, 0] = X0[p]``, ``out[p, i + 1] = G[p, i] @ out[p, i]``.

    Each element is summed over ``j`` in ascending order in a local accumulator (the same
    operations as accumulating into ``out``, so the same bits; 7.0 -> 2.1 us for 16 steps
    of a 12-state system's two modes)."""
    P, m, n, c = out.shape[0], out.shape[1], out.shape[2], out.shape[3]
    for p in range(P):
        for i in range(n):
            for k in range(c):
                out[p, 0, i, k] = X0[p, i, k]
        for s in range(m - 1):
            for i in range(n):
                for k in range(c):
                    acc = 0.0
                    for j in range(n):
                        acc += G[p, s, i, j] * out[p, s, j, k]
                    out[p, s + 1, i, k] = acc
    return out


def _balance_body(M, out):
    """Radix-2 balancing diagonals of ``M (P, n, n)`` into ``out (P, n)`` (LAPACK ``dgebal``'s
    scaling loop without permutation: column and row 2-norms, factor 0.95 stopping rule)."""
    P, n = M.shape[0], M.shape[1]
    A = np.empty((n, n))
    sfmin1 = 2.2250738585072014e-308 / 2.220446049250313e-16 * 2.0
    sfmax1 = 1.0 / sfmin1
    sfmin2 = sfmin1 * 2.0
    sfmax2 = 1.0 / sfmin2
    for p in range(P):
        nz = False
        for i in range(n):
            out[p, i] = 1.0
            for k in range(n):
                A[i, k] = M[p, i, k]
                if A[i, k] != 0.0:
                    nz = True
        if not nz:
            continue
        noconv = True
        while noconv:
            noconv = False
            for i in range(n):
                c = 0.0
                r = 0.0
                ca = 0.0
                ra = 0.0
                for k in range(n):
                    c += A[k, i] * A[k, i]
                    r += A[i, k] * A[i, k]
                    if abs(A[k, i]) > ca:
                        ca = abs(A[k, i])
                    if abs(A[i, k]) > ra:
                        ra = abs(A[i, k])
                c = math.sqrt(c)
                r = math.sqrt(r)
                if c == 0.0 or r == 0.0:
                    continue
                g = r / 2.0
                f = 1.0
                s = c + r
                while not (c >= g or max(f, c, ca) >= sfmax2 or min(r, g, ra) <= sfmin2):
                    f *= 2.0
                    c *= 2.0
                    ca *= 2.0
                    r /= 2.0
                    g /= 2.0
                    ra /= 2.0
                g = c / 2.0
                while not (g < r or max(r, ra) >= sfmax2 or min(f, c, g, ca) <= sfmin2):
                    f /= 2.0
                    c /= 2.0
                    g /= 2.0
                    ca /= 2.0
                    r *= 2.0
                    ra *= 2.0
                if c + r >= 0.95 * s:
                    continue
                if f < 1.0 and out[p, i] < 1.0 and f * out[p, i] <= sfmin1:
                    continue
                if f > 1.0 and out[p, i] > 1.0 and out[p, i] >= sfmax1 / f:
                    continue
                out[p, i] *= f
                noconv = True
                for k in range(n):
                    A[i, k] /= f
                    A[k, i] *= f
    return out


def _compile(cache: bool) -> None:
    """Wrap the kernel bodies with numba (lazily compiled at their first call)."""
    global _mm, _comm, _magnus6_kernel, _product_kernel, _first_order_kernel, _trajectory_kernel
    global _balance_kernel
    opts = dict(nogil=True, cache=cache, fastmath={"contract"})
    _mm = _numba.njit(inline="always", **opts)(_mm_py)
    _comm = _numba.njit(inline="always", **opts)(_comm_py)
    jit = _numba.njit(**opts)
    _magnus6_kernel = jit(_magnus6_body)
    _product_kernel = jit(_product_body)
    _first_order_kernel = jit(_first_order_body)
    _trajectory_kernel = jit(_trajectory_body)
    _balance_kernel = jit(_balance_body)


_mm_py, _comm_py = _mm, _comm
if _numba is not None:  # pragma: no branch
    try:
        _compile(cache=True)
    except RuntimeError:  # no writable cache directory (numba: "no locator available")
        _compile(cache=False)


def _ro(X: np.ndarray) -> np.ndarray:
    """A read-only view of a C-contiguous float64 ``X``: every call then has the same
    argument types, so numba compiles (and caches) each kernel once."""
    X = np.ascontiguousarray(X, dtype=np.float64).view()
    X.flags.writeable = False
    return X


def _need_numba() -> None:
    if _numba is None:
        raise RuntimeError("the compiled kernels need numba (pip install numba)")


def magnus6_factors(A: np.ndarray, h: np.ndarray, scale: np.ndarray | None = None) -> np.ndarray:
    """Sixth-order Magnus step factors from samples at the three Gauss nodes per step.

    Parameters
    ----------
    A : ndarray, shape ``(..., N, 3, n, n)``, real
        ``A`` at ``t_k + c_j h_k`` with the Gauss-Legendre nodes
        ``c = 1/2 - sqrt(15)/10, 1/2, 1/2 + sqrt(15)/10``.
    h : ndarray, shape ``(N,)``
        Step lengths.
    scale : ndarray, broadcastable to ``(..., 1, n)``, optional
        Balancing diagonal (powers of two) for the exponentials, one per system, as in
        :func:`floquet_blade.engine.expm.expm_batch`.

    Returns
    -------
    ndarray, shape ``(..., N, n, n)``
        ``exp(Omega_k)`` per step, ``Omega_k`` the Blanes-Casas-Ros sixth-order exponent.

    Examples
    --------
    For a constant ``A`` the factor is ``exp(h A)``:

    >>> import numpy as np
    >>> from scipy.linalg import expm
    >>> A = np.array([[0.0, 1.0], [-4.0, -0.1]])
    >>> S = np.broadcast_to(A, (3, 3, 2, 2))          # 3 steps, 3 nodes each
    >>> F = magnus6_factors(S, np.full(3, 0.25))
    >>> bool(np.allclose(F[1], expm(0.25 * A), rtol=1e-14, atol=1e-15))
    True
    """
    A = np.asarray(A)
    lead, (N, three, n, n2) = A.shape[:-4], A.shape[-4:]
    if three != 3 or n != n2:
        raise ValueError(f"magnus6_factors needs (..., N, 3, n, n) samples, got {A.shape}")
    _need_numba()
    P = int(np.prod(lead, dtype=np.int64))
    A5 = _ro(np.asarray(A, dtype=np.float64).reshape((P, N, 3, n, n)))
    hh = _ro(np.broadcast_to(np.asarray(h, dtype=np.float64), (N,)))
    if scale is None:
        d = _ro(np.ones((P, n)))
    else:
        d = _ro(np.broadcast_to(np.asarray(scale, dtype=np.float64),
                                lead + (1, n)).reshape((P, n)))
    out = np.empty((P, N, n, n))
    if P and N:
        _magnus6_kernel(A5, hh, d, out, _ro(_COEF))
    return out.reshape(lead + (N, n, n))


def ordered_product(F: np.ndarray) -> np.ndarray:
    """``F[..., N-1, :, :] @ ... @ F[..., 0, :, :]`` by pairwise (tree) reduction.

    Examples
    --------
    >>> import numpy as np
    >>> F = np.random.default_rng(1).normal(size=(4, 5, 3, 3))
    >>> Q = ordered_product(F)
    >>> bool(np.allclose(Q[2], F[2, 4] @ F[2, 3] @ F[2, 2] @ F[2, 1] @ F[2, 0]))
    True
    """
    F = np.asarray(F)
    lead, (N, n, n2) = F.shape[:-3], F.shape[-3:]
    if n != n2 or N == 0:
        raise ValueError(f"ordered_product needs (..., N >= 1, n, n) factors, got {F.shape}")
    _need_numba()
    P = int(np.prod(lead, dtype=np.int64))
    F4 = _ro(np.asarray(F, dtype=np.float64).reshape((P, N, n, n)))
    out = np.empty((P, n, n))
    if P:
        _product_kernel(F4, out, np.empty((P, (N + 1) // 2, n, n)))
    return out.reshape(lead + (n, n))


def first_order(L: np.ndarray, R: np.ndarray) -> np.ndarray:
    """First-order form ``[[0, I], [L[p] @ R[p, q]]]`` of second-order systems.

    ``L (P, a, b)`` (the inverse mass matrices, say) and ``R (P, m, b, 2a)`` (``[K, C]`` at
    ``m`` instants, say) give ``(P, m, 2a, 2a)``: the state matrices of
    ``x = [q, q']``, ``x' = A x``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> L, R = rng.normal(size=(2, 3, 3)), rng.normal(size=(2, 5, 3, 6))
    >>> A = first_order(L, R)
    >>> bool(np.allclose(A[:, :, 3:, :], L[:, None] @ R)), A[1, 4, :3, 3:].tolist() == np.eye(3).tolist()
    (True, True)
    """
    _need_numba()
    L, R = np.asarray(L, dtype=np.float64), np.asarray(R, dtype=np.float64)
    if (L.ndim != 3 or R.ndim != 4 or R.shape[0] != L.shape[0]
            or R.shape[2] != L.shape[2] or R.shape[3] != 2 * L.shape[1]):
        raise ValueError(f"first_order needs L (P, a, b) and R (P, m, b, 2a), got "
                         f"{L.shape} and {R.shape}")
    out = np.empty((R.shape[0], R.shape[1], R.shape[3], R.shape[3]))
    _first_order_kernel(_ro(L), _ro(R), out)
    return out


def trajectory(G: np.ndarray, X0: np.ndarray, m: int) -> np.ndarray:
    """``m`` states of a sequence of maps: ``X_0``, ``G_0 X_0``, ``G_1 G_0 X_0``, ...

    ``G (P, >= m - 1, n, n)``, ``X0 (P, n, c)``; returns ``(P, m, n, c)``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> G, X0 = rng.normal(size=(2, 3, 4, 4)), rng.normal(size=(2, 4, 2))
    >>> X = trajectory(G, X0, 3)
    >>> bool(np.allclose(X[:, 2], G[:, 1] @ G[:, 0] @ X0))
    True
    """
    _need_numba()
    G, X0 = np.asarray(G, dtype=np.float64), np.asarray(X0, dtype=np.float64)
    P, n, c = X0.shape
    if G.ndim != 4 or G.shape[0] != P or G.shape[2:] != (n, n) or G.shape[1] < m - 1 or m < 1:
        raise ValueError(f"trajectory needs G (P, >= m - 1, n, n), X0 (P, n, c) and m >= 1, "
                         f"got {G.shape}, {X0.shape} and m = {m}")
    out = np.empty((P, m, n, c))
    _trajectory_kernel(_ro(G), _ro(X0), out)
    return out


def balance(M: np.ndarray) -> np.ndarray:
    """Balancing diagonals (powers of two) of a stack ``M (P, n, n)``: ``(P, n)``.

    LAPACK ``dgebal``'s scaling (``job="S"``, no permutation), per matrix; a zero matrix
    gets ones.

    Examples
    --------
    >>> import numpy as np

    An off-diagonal imbalance of ``2^20`` is reduced to the radix step (``D^-1 M D``):

    >>> M = np.array([[[1.0, 1024.0], [1.0 / 1024.0, 1.0]]])
    >>> d = balance(M)[0]
    >>> (M[0] * d[None, :] / d[:, None]).tolist()
    [[1.0, 2.0], [0.5, 1.0]]
    """
    _need_numba()
    M = np.asarray(M, dtype=np.float64)
    if M.ndim != 3 or M.shape[1] != M.shape[2]:
        raise ValueError(f"balance needs (P, n, n) matrices, got {M.shape}")
    out = np.empty(M.shape[:2])
    if M.size:
        _balance_kernel(_ro(M), out)
    return out
