"""Floquet modes and the imaginary part of the exponents (the dominant-harmonic rule).

Exponents ``s_k = ln(lambda_k) / T`` are known only up to ``i 2 pi j / T``. :func:`_resolve`
chooses ``j`` so that the periodic part ``p_k(t) = exp(-s_k t) x_k(t)`` of the Floquet mode
has its largest harmonic at zero frequency. For a constant ``A`` this returns ``eig(A)``
exactly, whatever ``|Im| T``.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from . import kernels
from .methods import _ordered_product

__all__ = ["FloquetModes", "RULE", "LEAST_STABLE"]

@dataclass(frozen=True, eq=False)
class FloquetModes:
    """Floquet modes ``x_k(t) = exp(s_k t) p_k(t)`` with ``p_k`` periodic.

    Attributes
    ----------
    t : ndarray (m,)
        Sample times over one period from ``t0``.
    periodic : ndarray (k, m, n)
        Periodic part ``p_k(t)`` of each mode (eigenvector ``v_k`` at ``t0``).
    harmonic_numbers : ndarray (H,)
        Harmonic indices ``j`` (frequency ``2 pi j / T``).
    harmonics : ndarray (k, H, n)
        Fourier coefficients of ``p_k``; ``harmonic_power`` (k, H) sums them over states.
    exponents : ndarray (k,)
        The resolved exponents ``s_k`` the periodic parts refer to.
    """

    t: np.ndarray
    periodic: np.ndarray
    harmonic_numbers: np.ndarray
    harmonics: np.ndarray
    exponents: np.ndarray

    @property
    def harmonic_power(self) -> np.ndarray:
        return np.sum(np.abs(self.harmonics) ** 2, axis=-1)

    def plot(self, k: int = 0, ax=None):
        """Periodic part of mode ``k`` versus time, one line per state (real part)."""
        import matplotlib.pyplot as plt

        fig = ax.figure if ax is not None else plt.figure()
        ax = ax or fig.add_subplot()
        ax.plot(self.t, self.periodic[k].real)
        ax.set_xlabel("t")
        ax.set_ylabel(f"Re p_{k}(t)")
        ax.set_title(f"Floquet mode {k}: s = {self.exponents[k]:.4g}")
        return fig


# -------------------------------------------------------------------------------------------
# modes and exponent resolution
# -------------------------------------------------------------------------------------------
def _sample_indices(grid: np.ndarray, samples: int) -> np.ndarray:
    """``min(samples, N)`` step boundaries spread evenly over the N steps (segments between
    them hold ``L`` or ``L + 1`` steps)."""
    N = grid.size - 1
    m = max(1, min(samples, N))
    return np.floor(np.arange(m) * N / m + 1e-9).astype(int)


@np.errstate(over="ignore", invalid="ignore")
def _trajectory_real(F: np.ndarray, X: np.ndarray, take: np.ndarray) -> np.ndarray:
    """``Phi(t_j) X`` at the step boundaries ``take`` for real columns ``X (..., n, w)``.

    The factors of the segments are multiplied in batched tree products, then the
    segment maps are applied in turn. ``F (..., N, n, n)`` -> ``(..., m, n, w)``.
    """
    N, n = F.shape[-3], F.shape[-1]
    lengths = np.diff(np.concatenate([take, [N]]))
    G = F if take.size == N else np.empty(F.shape[:-3] + (take.size, n, n), dtype=F.dtype)
    for L in np.unique(lengths) if take.size < N else ():  # (every boundary: G is F)
        # one batched tree product per segment length (1 or 2)
        sel = np.nonzero(lengths == L)[0]
        idx = take[sel][:, None] + np.arange(L)[None, :]  # (segments, L)
        seg = F[..., idx, :, :]  # (..., segments, L, n, n)
        G[..., sel, :, :] = _ordered_product(seg) if L > 1 else seg[..., 0, :, :]
    if kernels.enabled(n) and np.isrealobj(G) and np.isrealobj(X):
        lead = X.shape[:-2]
        out = kernels.trajectory(G.reshape((-1,) + G.shape[-3:]),
                                 X.reshape((-1,) + X.shape[-2:]), take.size)
        return out.reshape(lead + out.shape[1:])
    out = np.empty(np.broadcast_shapes(X.shape[:-2], G.shape[:-3]) + (take.size,) + X.shape[-2:],
                   dtype=np.result_type(G, X))
    for i in range(take.size):
        out[..., i, :, :] = X
        if i + 1 < take.size:
            X = G[..., i, :, :] @ X
    return out


def _trajectory(F: np.ndarray, V: np.ndarray, take: np.ndarray) -> np.ndarray:
    """``Phi(t_j) V`` at the step boundaries ``take`` (from :func:`_sample_indices`): the
    real and imaginary parts of ``V (..., n, k)`` carried at once -> ``(..., m, n, k)``."""
    k = V.shape[-1]
    out = _trajectory_real(F, np.concatenate([V.real, V.imag], axis=-1), take)
    return out[..., :k] + 1j * out[..., k:]


def _modes_from(F, grid, V, s, period, samples=None) -> FloquetModes:
    samples = samples or RESOLVE_SAMPLES
    idx = _sample_indices(grid, samples)
    t = grid[idx] - grid[0]
    X = np.moveaxis(_trajectory(F, V, idx), -1, -3)  # (..., k, m, n)
    return _harmonics(X, t, period, s)


@np.errstate(over="ignore", invalid="ignore", under="ignore")
def _harmonics(X, t, period, s):
    """Fourier content of ``exp(-s t) x(t)`` sampled at (possibly non-uniform) ``t``.

    ``X (..., k, m, n)``, ``s (..., k)``. Trapezoid weights of a periodic function.
    """
    m = t.size
    p = X * np.exp(-s[..., :, None, None] * t[None, :, None])
    if _uniform(t, period):
        # uniform samples: the discrete Fourier transform is exactly the trapezoid rule
        H = max(1, (m - 1) // 2)
        js = np.arange(-H, H + 1)
        if _fft_friendly(m) and m > DFT_UP_TO:
            c = np.fft.fft(p, axis=-2)[..., js % m, :] / m
        else:  # few samples, or a large prime factor: one matrix product per mode
            q = np.ascontiguousarray(np.swapaxes(p, -1, -2))
            c = np.swapaxes(q @ _dft(m), -1, -2)
        return FloquetModes(t=t, periodic=p, harmonic_numbers=js, harmonics=c, exponents=s)
    tt = np.concatenate([t, [period]])
    w = 0.5 * (np.diff(tt) + np.diff(np.concatenate([[tt[-2] - period], tt[:-1]])))
    H = max(1, (m - 1) // 2)
    js = np.arange(-H, H + 1)
    E = np.exp(-2j * np.pi * js[:, None] * t[None, :] / period) * (w / period)[None, :]
    c = np.einsum("hm,...kmn->...khn", E, p, optimize=True)
    return FloquetModes(t=t, periodic=p, harmonic_numbers=js, harmonics=c, exponents=s)


#: from this many states on, :func:`_resolve` computes each conjugate pair once (below it
#: the bookkeeping costs what it saves: 0.1-0.3 ms at 4 states, even at 20, 23 -> 17 ms
#: at 80 states, one thread)
PAIRED_FROM = 24


def _resolve(F, grid, V, s0, period, samples=None):
    """Dominant-harmonic rule: shift each principal exponent by ``i 2 pi j / T``.

    Works on leading batch axes (``F (..., N, n, n)``, ``V (..., n, k)``, ``s0 (..., k)``).
    Returns the resolved exponents and the mean square of each state along each mode's
    periodic part, normalised to sum 1 per mode (``(..., k, n)``; independent of ``j``).

    For real factors the mode of a conjugate pair is not computed twice: the conjugate of
    a mode (eigenvector and exponent exactly conjugate to an earlier one) has the conjugate
    trajectory, its harmonic ``j`` is the pair's ``-j`` and its mean square the pair's. The
    trajectories are carried as real columns (one per real mode, two per pair).
    """
    if not (np.isrealobj(F) and V.ndim >= 2 and V.shape[-1] > 1 and V.shape[-2] >= PAIRED_FROM):
        return _resolve_direct(F, grid, V, s0, period, samples)
    lead, (n, k) = V.shape[:-2], V.shape[-2:]
    B = int(np.prod(lead, dtype=np.int64))
    Vf, sf = V.reshape(B, n, k), s0.reshape(B, k)
    Ff = np.broadcast_to(F, lead + F.shape[-3:]).reshape((B,) + F.shape[-3:])
    # partner[b, i] = j < i whose mode is exactly conjugate to mode i, else -1
    same = sf[:, :, None] == np.conj(sf)[:, None, :]                            # (B, k, k)
    same &= np.tri(k, k, -1, dtype=bool)[None]
    bb, ii, jj = np.nonzero(same)   # conjugate exponents: compare those eigenvectors only
    if bb.size:
        same[bb, ii, jj] = np.all(Vf[bb, :, ii] == np.conj(Vf[bb, :, jj]), axis=-1)
    cplx = np.any(Vf.imag != 0, axis=1) | (sf.imag != 0)                          # (B, k)
    paired = same.any(axis=-1) & cplx
    partner = np.where(paired, np.argmax(same, axis=-1), -1)
    primary = ~paired
    nreal = np.sum(primary & ~cplx, axis=-1)
    ncplx = np.sum(primary & cplx, axis=-1)
    idx = _sample_indices(grid, samples or RESOLVE_SAMPLES)
    t = grid[idx] - grid[0]
    jh = np.zeros((B, k), dtype=int)
    ms = np.zeros((B, k, n))
    # systems of the same make-up are computed together (a system's result does not
    # depend on the others: the same array shapes whatever the batch)
    keys = nreal * (k + 1) + ncplx
    for key in np.unique(keys):
        rows = np.nonzero(keys == key)[0]
        prim = [np.nonzero(primary[b])[0] for b in rows]     # same count for every row
        K = prim[0].size
        pcols = np.array(prim)                                # (r, K)
        iscx = np.take_along_axis(cplx[rows], pcols, axis=-1)  # (r, K)
        W = K + int(iscx[0].sum())
        # real columns: Re v for every primary mode, then Im v for the complex ones
        X = np.zeros((rows.size, n, W))
        Vp = np.take_along_axis(Vf[rows], pcols[:, None, :], axis=-1)   # (r, n, K)
        X[:, :, :K] = Vp.real
        im_pos = np.full((rows.size, K), -1)
        for r in range(rows.size):
            c = np.nonzero(iscx[r])[0]
            X[r, :, K:K + c.size] = Vp[r].imag[:, c]
            im_pos[r, c] = K + np.arange(c.size)
        Y = _trajectory_real(Ff[rows], X, idx)                          # (r, m, n, W)
        Yt = np.transpose(Y, (0, 3, 2, 1))                               # (r, W, n, m)
        # Z = Re + i Im of each primary mode's trajectory, time last (r, K, n, m)
        Z = np.empty((rows.size, K, n, idx.size), dtype=complex)
        Z.real = Yt[:, :K]
        Z.imag = 0.0
        rr, cc = np.nonzero(im_pos >= 0)
        if rr.size:
            Z.imag[rr, cc] = Yt[rr, im_pos[rr, cc]]
        sp = np.take_along_axis(sf[rows], pcols, axis=-1)               # (r, K)
        jd, msq = _dominant_harmonics(Z, t, period, sp)
        jrows = jh[rows]
        np.put_along_axis(jrows, pcols, jd, axis=-1)
        jh[rows] = jrows
        mrows = ms[rows]
        mrows[np.arange(rows.size)[:, None], pcols] = msq
        ms[rows] = mrows
    # the conjugate of a mode: harmonic -j, the same mean square
    bb, ii = np.nonzero(paired)
    jh[bb, ii] = -jh[bb, partner[bb, ii]]
    ms[bb, ii] = ms[bb, partner[bb, ii]]
    s = sf + 2j * np.pi * jh / period
    return s.reshape(lead + (k,)), ms.reshape(lead + (k, n))


#: harmonics whose power is within this fraction of the largest tie (round-off decides
#: between them otherwise: a real mode has equal power at j and -j)
TIE = 1e-9


def _dominant(js: np.ndarray, power: np.ndarray) -> np.ndarray:
    """The dominant harmonic of each row of ``power (..., H)`` over ``js`` (symmetric
    ``-H..H``): among the harmonics within ``TIE`` of the largest, the lowest ``|j|``,
    then the negative one."""
    top = power >= (1.0 - TIE) * np.max(power, axis=-1, keepdims=True)
    rank = np.abs(js) * 2 + (js > 0)                 # 0, -1, 1, -2, 2, ...
    return js[np.argmin(np.where(top, rank, np.iinfo(np.int64).max), axis=-1)]


#: sample counts with a prime factor above this get their harmonics from one matrix
#: product per mode rather than an FFT (pocketfft's large-prime path: 67 samples of 80
#: states' 40 modes took 7.0 ms by FFT, 5.2 ms as a product; 69 = 3 x 23 is fast either way)
FFT_PRIME = 50


#: up to this many samples the harmonics come from one product with the DFT matrix
#: rather than an FFT (31 samples of a 12-state system's 12 modes: 28 against 83 us with
#: the FFT's reordering; 144 to 3200 rows of 16 or 31 samples: 0.25-0.75 of the FFT's
#: time, of 32 or more about the same or slower; the same trapezoid sums, other round-off)
DFT_UP_TO = 31


def _fft_friendly(m: int) -> bool:
    """Whether ``m`` has no prime factor above ``FFT_PRIME``."""
    f = 2
    while f * f <= m:
        while m % f == 0:
            m //= f
        f += 1
    return m <= FFT_PRIME


@functools.lru_cache(maxsize=16)
def _dft(m: int) -> np.ndarray:
    """The trapezoid-rule DFT matrix ``(m, 2H + 1)`` of harmonics ``-H..H``, read-only."""
    H = max(1, (m - 1) // 2)
    js = np.arange(-H, H + 1)
    E = np.exp(-2j * np.pi * ((np.arange(m)[:, None] * js[None, :]) % m) / m) / m
    E.flags.writeable = False
    return E


@np.errstate(over="ignore", invalid="ignore", under="ignore")
def _harmonic_power(Z, t, period, s):
    """Harmonic numbers, harmonic power ``(..., K, H)`` and normalised mean square
    ``(..., K, n)`` of the periodic parts ``exp(-s t) x(t)`` of trajectories
    ``Z (..., K, n, m)`` (time last: what :func:`_resolve` needs of :func:`_harmonics`)."""
    m = t.size
    p = Z * np.exp(-s[..., :, None, None] * t)
    a2 = p.real ** 2 + p.imag ** 2
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        msq = np.mean(a2, axis=-1)
        msq = np.nan_to_num(msq / np.sum(msq, axis=-1, keepdims=True), nan=0.0)
    H = max(1, (m - 1) // 2)
    js = np.arange(-H, H + 1)
    q = p   # (..., K, n, m): one product per mode, its shape the same in any batch
    if _uniform(t, period):
        # uniform samples: the discrete Fourier transform is the trapezoid rule
        if _fft_friendly(m) and m > DFT_UP_TO:
            c = np.fft.fft(q, axis=-1)[..., js % m] / m
        else:
            c = q @ _dft(m)
    else:
        tt = np.concatenate([t, [period]])
        w = 0.5 * (np.diff(tt) + np.diff(np.concatenate([[tt[-2] - period], tt[:-1]])))
        E = np.exp(-2j * np.pi * t[:, None] * js[None, :] / period) * (w / period)[:, None]
        c = q @ E
    power = (c.real ** 2 + c.imag ** 2).sum(axis=-2)
    return js, np.nan_to_num(power, nan=0.0, posinf=0.0), msq


def _resolve_direct(F, grid, V, s0, period, samples=None):
    """:func:`_resolve` mode by mode (complex factors, and below ``PAIRED_FROM`` states:
    there the FFT of every mode costs less than :func:`_certain_dominant`'s test).

    The rule needs each harmonic's power only: :func:`_harmonic_power` of the trajectories
    (time last), not the harmonics themselves (:func:`_harmonics`, which
    :meth:`FloquetResult.modes` keeps): the same sums up to round-off, so the same dominant
    harmonic (ties within ``TIE`` are settled by the rule, not by round-off)."""
    idx = _sample_indices(grid, samples or RESOLVE_SAMPLES)
    t = grid[idx] - grid[0]
    Z = np.moveaxis(_trajectory(F, V, idx), (-3, -1), (-1, -3))      # (..., k, n, m)
    js, power, ms = _harmonic_power(Z, t, period, s0)
    return s0 + 2j * np.pi * _dominant(js, power) / period, ms


def _uniform(t: np.ndarray, period: float) -> bool:
    """Whether the sample times ``t`` are ``period * arange(m) / m`` (to 1e-12 of it)."""
    m = t.size
    return bool(np.max(np.abs(t - period * np.arange(m) / m), initial=0.0)
                <= 1e-12 * period)


#: the harmonic found by :func:`_certain_dominant` must hold this much more than half
#: of the mode's power (the full transform's round-off is about 1e-14 of it)
CERTAIN_MARGIN = 1e-6


@np.errstate(over="ignore", invalid="ignore", under="ignore")
def _certain_dominant(p: np.ndarray, mean_square: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The dominant harmonic of periodic parts ``p (..., K, n, m)`` (uniform samples,
    time last) where it is certain without the full transform: ``j (..., K)`` and
    ``ok (..., K)``; ``mean_square (..., K, n)`` is ``mean |p|^2`` over time.

    By Parseval the powers of all ``m`` harmonics of a mode sum to its mean square
    ``sum_n mean |p|^2``. A harmonic holding more than ``1 / (2 - TIE)`` of it (times
    ``1 + CERTAIN_MARGIN``) beats every other by more than ``TIE`` and by far more than
    the transform's round-off, so :func:`_dominant` on the full transform returns it. The
    candidate is the largest harmonic of the mode's largest state alone (``m^2``
    operations a mode), and only that harmonic is transformed for all states (``n m``
    instead of ``n m^2``). Modes that fail the test (``ok`` False) need the full
    transform.
    """
    m = p.shape[-1]
    H = max(1, (m - 1) // 2)
    js = np.arange(-H, H + 1)
    total = np.sum(mean_square, axis=-1)                                     # (..., K)
    top = np.argmax(mean_square, axis=-1)                                    # (..., K)
    row = np.take_along_axis(p, top[..., None, None], axis=-2)[..., 0, :]    # (..., K, m)
    E = _dft(m)                                                              # (m, 2H + 1)
    c = row @ E
    guess = js[np.argmax(c.real ** 2 + c.imag ** 2, axis=-1)]                # (..., K)
    e = E.T[guess + H]                                                       # (..., K, m)
    cj = (p @ e[..., :, None])[..., 0]                                       # (..., K, n)
    power = np.sum(cj.real ** 2 + cj.imag ** 2, axis=-1)
    ok = (np.isfinite(total) & (total > 0) & np.isfinite(power)
          & (power > total * (1.0 + CERTAIN_MARGIN) / (2.0 - TIE)))
    return guess, ok


def _dominant_harmonics(Z, t, period, s):
    """The dominant harmonic ``(..., K)`` and normalised mean square ``(..., K, n)`` of
    the periodic parts of trajectories ``Z (..., K, n, m)``: :func:`_dominant` of
    :func:`_harmonic_power`, with the full transform only for the modes that
    :func:`_certain_dominant` leaves open (the same harmonic numbers)."""
    if not _uniform(t, period):
        js, power, msq = _harmonic_power(Z, t, period, s)
        return _dominant(js, power), msq
    with np.errstate(over="ignore", invalid="ignore", under="ignore"):
        p = Z * np.exp(-s[..., :, None, None] * t)                  # as in _harmonic_power
    a2 = p.real ** 2 + p.imag ** 2
    with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
        mean_square = np.mean(a2, axis=-1)
        msq = np.nan_to_num(mean_square / np.sum(mean_square, axis=-1, keepdims=True), nan=0.0)
    j, ok = _certain_dominant(p, mean_square)
    if not ok.all():
        rest = ~ok
        js, power, _ = _harmonic_power(Z[rest], t, period, s[rest])
        j[rest] = _dominant(js, power)
    return j, msq


#: samples of each Floquet mode over the period used to resolve the exponents; every step
#: boundary is used when there are fewer steps (then no harmonic the steps resolve aliases)
RESOLVE_SAMPLES = 128


#: ``resolve=LEAST_STABLE`` (floquet_batch): resolve only the least-stable mode (maps)
LEAST_STABLE = "least-stable"

RULE = ("dominant harmonic: Im s shifted by 2 pi j / T so that the periodic part of the "
        "Floquet mode has its largest harmonic at zero frequency")

