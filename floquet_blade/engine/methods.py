"""The fixed-step methods of :func:`~floquet_blade.engine.floquet.floquet`: their registry,
the step factors they build, and the ordered products of those factors.

``"magnus4"``
    4th-order Magnus integrator, 2 Gauss-Legendre nodes per step.
``"magnus6"``
    6th-order Magnus integrator, 3 Gauss-Legendre nodes per step (the default).
``"rk4"``
    classic Runge-Kutta, 4th order (the step map is a matrix polynomial).
``"hsu"``
    Hsu's piecewise-constant exponential, ``A`` frozen at each step's midpoint, 2nd order.
``"scipy"``
    adaptive :func:`scipy.integrate.solve_ivp` (DOP853 by default), the reference (run by
    :mod:`~floquet_blade.engine.floquet` itself).

Each step map takes ``(sampler, grid, scale)`` and returns ``(factors (..., N, n, n), nfev)``;
:func:`monodromy_factors` builds them a block of steps at a time, :func:`_ordered_product`
multiplies them in a batched tree.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from . import fused, kernels
from .expm import expm_batch
from .periodic import step_grid

__all__ = ["METHODS", "DEFAULT_METHOD", "monodromy_factors"]

#: the default method of :func:`floquet` and :func:`floquet_batch`
DEFAULT_METHOD = "magnus6"

_GL2 = np.array([0.5 - math.sqrt(3) / 6, 0.5 + math.sqrt(3) / 6])
_GL3 = np.array([0.5 - math.sqrt(15) / 10, 0.5, 0.5 + math.sqrt(15) / 10])


def _comm(X, Y):
    return X @ Y - Y @ X


# -------------------------------------------------------------------------------------------
# step maps: each takes (sampler, grid, scale, tol) and returns (factors (..., N, n, n), nfev)
# `sampler(t)` returns A at the 1-D array t with shape (..., len(t), n, n); `scale`
# (..., 1, n) or None is a balancing diagonal for the exponentials (see `_balance`); `tol`
# the truncation error allowed in each exponential (None: round-off; see `expm_batch`).
# -------------------------------------------------------------------------------------------
def _nodes(grid: np.ndarray, c: np.ndarray) -> np.ndarray:
    h = np.diff(grid)
    return (grid[:-1, None] + h[:, None] * c[None, :]).ravel()


def _magnus4(sampler, grid, scale=None, tol=None):
    h = np.diff(grid)
    N = h.size
    A = sampler(_nodes(grid, _GL2))
    A = A.reshape(A.shape[:-3] + (N, 2) + A.shape[-2:])
    A1, A2 = A[..., 0, :, :], A[..., 1, :, :]
    hh = h[:, None, None]
    omega = 0.5 * hh * (A1 + A2) + (math.sqrt(3) / 12) * hh ** 2 * _comm(A2, A1)
    return expm_batch(omega, scale, tol), 2 * N


def _magnus6(sampler, grid, scale=None, tol=None):
    # Blanes, Casas & Ros (2000) sixth-order Magnus with 3 Gauss-Legendre nodes
    h = np.diff(grid)
    N = h.size
    A = sampler(_nodes(grid, _GL3))
    A = A.reshape(A.shape[:-3] + (N, 3) + A.shape[-2:])
    if kernels.enabled(A.shape[-1]) and np.isrealobj(A):  # the same formulas, compiled
        return kernels.magnus6_factors(A, h, scale), 3 * N
    if fused.enabled(A):  # the elementwise passes fused; bitwise the same as below
        a1, a2, a3 = fused.moments(A, h)
        c1 = _comm(a1, a2)
        Z, Y = fused.commutator_inputs(a1, a2, a3, c1, _comm(a1, 2.0 * a3 + c1))
        return expm_batch(fused.exponent(a1, a3, _comm(Z, Y)), scale, tol), 3 * N
    A1, A2, A3 = A[..., 0, :, :], A[..., 1, :, :], A[..., 2, :, :]
    hh = h[:, None, None]
    a1 = hh * A2
    a2 = (math.sqrt(15) / 3) * hh * (A3 - A1)
    a3 = (10.0 / 3.0) * hh * (A3 - 2.0 * A2 + A1)
    c1 = _comm(a1, a2)
    c2 = -(1.0 / 60.0) * _comm(a1, 2.0 * a3 + c1)
    omega = a1 + a3 / 12.0 + (1.0 / 240.0) * _comm(-20.0 * a1 - a3 + c1, a2 + c2)
    return expm_batch(omega, scale, tol), 3 * N


def _rk4(sampler, grid, scale=None, tol=None):  # a polynomial step map: no scaling needed
    h = np.diff(grid)
    N = h.size
    t = np.concatenate([grid[:-1, None], (grid[:-1] + 0.5 * h)[:, None], grid[1:, None]], axis=1)
    A = sampler(t.ravel())
    A = A.reshape(A.shape[:-3] + (N, 3) + A.shape[-2:])
    A0, Am, A1 = A[..., 0, :, :], A[..., 1, :, :], A[..., 2, :, :]
    n = A.shape[-1]
    eye = np.eye(n)
    hh = h[:, None, None]
    K1 = A0
    K2 = Am @ (eye + 0.5 * hh * K1)
    K3 = Am @ (eye + 0.5 * hh * K2)
    K4 = A1 @ (eye + hh * K3)
    return eye + (hh / 6.0) * (K1 + 2.0 * K2 + 2.0 * K3 + K4), 3 * N


def _hsu(sampler, grid, scale=None, tol=None):
    h = np.diff(grid)
    A = sampler(0.5 * (grid[:-1] + grid[1:]))
    return expm_batch(h[:, None, None] * A, scale, tol), h.size


# Dormand & Prince's 8th-order pair (Hairer, Norsett & Wanner, Solving ODEs I, sec. II.10):
# the 12 stages and weights of its 8th-order solution, as scipy's DOP853 uses them
from scipy.integrate._ivp import dop853_coefficients as _dop853  # noqa: E402

_RK8_STAGES = 12
_RK8_A = np.array(_dop853.A[:_RK8_STAGES, :_RK8_STAGES], dtype=float)
_RK8_B = np.array(_dop853.B[:_RK8_STAGES], dtype=float)
_RK8_C = np.array(_dop853.C[:_RK8_STAGES], dtype=float)


def _rk8(sampler, grid, scale=None, tol=None):  # a polynomial step map: no scaling needed
    """One explicit 8th-order Runge-Kutta step from ``Y = I`` per step (12 samples of A)."""
    h = np.diff(grid)
    N = h.size
    S = _RK8_STAGES
    A = sampler((grid[:-1, None] + h[:, None] * _RK8_C[None, :]).ravel())
    A = A.reshape(A.shape[:-3] + (N, S) + A.shape[-2:])
    n = A.shape[-1]
    hh = h[:, None, None]
    diag = np.arange(n)
    K = np.empty((S,) + A.shape[:-4] + (N, n, n), dtype=A.dtype)
    K[0] = A[..., 0, :, :]                                   # Y_0 = I
    for i in range(1, S):
        Y = np.tensordot(_RK8_A[i, :i], K[:i], axes=(0, 0))  # sum_j a_ij K_j
        Y *= hh
        Y[..., diag, diag] += 1.0
        np.matmul(A[..., i, :, :], Y, out=K[i])
    F = np.tensordot(_RK8_B, K, axes=(0, 0))
    F *= hh
    F[..., diag, diag] += 1.0
    return F, S * N


@dataclass(frozen=True)
class _Method:
    name: str
    order: int
    step: Callable | None
    description: str
    h_rho: float  # initial step guess: h * spectral radius of A


#: the method registry: name -> description (``order``, ``description``)
METHODS: dict[str, _Method] = {
    "magnus4": _Method("magnus4", 4, _magnus4, "4th-order Magnus, 2 Gauss nodes", 0.3),
    "magnus6": _Method("magnus6", 6, _magnus6, "6th-order Magnus, 3 Gauss nodes", 0.3),
    "rk4": _Method("rk4", 4, _rk4, "classic Runge-Kutta 4", 0.1),
    "hsu": _Method("hsu", 2, _hsu, "Hsu's piecewise-constant exponential (midpoint)", 0.01),
    "rk8": _Method("rk8", 8, _rk8, "8th-order Runge-Kutta (Dormand-Prince), fixed steps", 1.0),
    "scipy": _Method("scipy", 0, None, "adaptive scipy.integrate.solve_ivp (reference)", 0.0),
}


# -------------------------------------------------------------------------------------------
# products and spectra
# -------------------------------------------------------------------------------------------
def _ordered_product(F: np.ndarray) -> np.ndarray:
    """``F[..., N-1] @ ... @ F[..., 0]`` by pairwise (tree) reduction, batched."""
    if (kernels.enabled(F.shape[-1], kernels.MAX_STATES_PRODUCT) and np.isrealobj(F)
            and F.shape[-3] > 1):
        return kernels.ordered_product(F)
    while F.shape[-3] > 1:
        N = F.shape[-3]
        if N % 2:
            last = F[..., -1:, :, :]
            F = F[..., :-1, :, :]
        else:
            last = None
        F = F[..., 1::2, :, :] @ F[..., 0::2, :, :]
        if last is not None:
            F = np.concatenate([F, last], axis=-3)
    return F[..., 0, :, :]


def _chunk_products(F: np.ndarray, chunks: int) -> np.ndarray:
    """Group the N factors (last three axes) into ``chunks`` consecutive products.

    The groups hold ``L`` or ``L + 1`` factors; each length is reduced in one batched tree
    product.
    """
    N, n = F.shape[-3], F.shape[-1]
    chunks = max(1, min(chunks, N))
    bounds = np.linspace(0, N, chunks + 1).round().astype(int)
    starts, lengths = bounds[:-1], np.diff(bounds)
    out = np.empty(F.shape[:-3] + (chunks, n, n), dtype=F.dtype)
    for L in np.unique(lengths):
        sel = np.nonzero(lengths == L)[0]
        idx = starts[sel][:, None] + np.arange(L)[None, :]
        seg = F[..., idx, :, :]
        out[..., sel, :, :] = _ordered_product(seg) if L > 1 else seg[..., 0, :, :]
    return out


#: steps whose factors are built at once: bounds the temporaries of the step maps
#: (about 10 arrays of ``block x n x n``) independently of the total step count. After the
#: first block of FACTOR_MIN_BLOCK steps, each array of a block holds about
#: FACTOR_BLOCK_BYTES (the temporaries then stay in cache: 13 % faster for 101 blade
#: systems of 10 states, 15 % for one system of 80 states, than 256 steps at once), at
#: least FACTOR_MIN_BLOCK and at most FACTOR_BLOCK steps. The blocking changes no factor.
FACTOR_BLOCK = 256
FACTOR_BLOCK_BYTES = 1 << 20
FACTOR_MIN_BLOCK = 16


def _balance(sample: np.ndarray) -> np.ndarray | None:
    """Balancing diagonal for the step exponentials, from samples ``(..., m, n, n)`` of A.

    Per system: LAPACK's balancing (``scipy.linalg.matrix_balance``, powers of two, no
    permutation) of the mean of ``|A|`` over the samples; shape ``(..., 1, n)``. For the
    blade state ``[q, dq/dpsi]`` it scales each ``q`` by about its own frequency.
    """
    mean = np.mean(np.abs(sample), axis=-3)
    if not np.all(np.isfinite(mean)):
        return None
    flat = mean.reshape((-1,) + mean.shape[-2:])
    if kernels.enabled(flat.shape[-1], kernels.MAX_STATES_BALANCE):
        # the same scaling loop compiled, without a LAPACK call per system
        return kernels.balance(flat).reshape(mean.shape[:-2] + (1, mean.shape[-1]))
    out = np.ones(flat.shape[:-1])
    # LAPACK's gebal directly (what scipy.linalg.matrix_balance calls; with permute=False
    # its scaling vector is the diagonal), without the wrapper's per-call overhead
    gebal = scipy.linalg.get_lapack_funcs("gebal", (flat,))
    for i, M in enumerate(flat):
        if M.any():
            _B, _lo, _hi, d, info = gebal(M, scale=1, permute=0)
            if info == 0:
                out[i] = d
    return out.reshape(mean.shape[:-2] + (1, mean.shape[-1]))


def monodromy_factors(sampler, period: float, steps: int, method: str, edges=(), t0=0.0,
                      scale=None, block: int | None = None, expm_tol: float | None = None):
    """Step factors of a fixed-step method: ``(factors (..., N, n, n), grid, nfev)``.

    The factors are built a block of steps at a time into one preallocated array, so the
    memory peak stays near that of the stored factors themselves. ``scale``: a balancing
    diagonal ``(..., 1, n)`` for the exponentials (:func:`_balance`), or None.
    ``block``: steps per block if known (:func:`_block_steps`); otherwise the first block
    has FACTOR_MIN_BLOCK steps and sizes the others. ``expm_tol``: the truncation error
    allowed in each step exponential (``expm_batch``'s ``tol``; None: degree 16, round-off;
    the compiled Magnus-6 kernel of small systems always uses the latter).
    """
    grid = step_grid(period, steps, tuple(edges), t0)
    step = METHODS[method].step
    N = grid.size - 1
    F = None
    nfev = 0
    a, known = 0, block is not None
    block = min(N, block if known else FACTOR_MIN_BLOCK)
    while a < N:
        b = min(N, a + block)
        Fb, k = (step(sampler, grid[a:b + 1], scale) if expm_tol is None else
                 step(sampler, grid[a:b + 1], scale, expm_tol))
        nfev += k
        if F is None:
            if b == N:
                return Fb, grid, nfev
            F = np.empty(Fb.shape[:-3] + (N,) + Fb.shape[-2:], dtype=Fb.dtype)
            if not known:  # later blocks hold about FACTOR_BLOCK_BYTES per array
                block = _block_steps(int(np.prod(Fb.shape[:-3], dtype=np.int64)), Fb.shape[-1])
        F[..., a:b, :, :] = Fb
        a = b
    return F, grid, nfev


def _block_steps(systems: int, n: int) -> int:
    """Steps per block for ``systems`` systems of ``n`` states (see FACTOR_BLOCK_BYTES)."""
    per_step = max(1, int(systems) * int(n) ** 2 * 8)
    return int(min(FACTOR_BLOCK, max(FACTOR_MIN_BLOCK, FACTOR_BLOCK_BYTES // per_step)))

