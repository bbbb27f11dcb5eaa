"""Step counts and the error estimate of a fixed-step monodromy matrix.

:func:`_integrate` samples ``A``, balances the step exponentials, guesses a first step
count from the spectral radius and harmonic content of ``A`` (:func:`_initial_steps`) and
refines it (:func:`_select_steps`) until the estimated relative error of [Q] meets the
requested tolerance. :func:`_integrate_each` does the same for each system of a batch on
its own (``floquet_batch`` with ``steps=None``), so that no result depends on its batch.
``error_estimate`` is ``ESTIMATE_SAFETY`` times the Richardson estimate: a bound.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .methods import (METHODS, _balance, _block_steps, _Method, _ordered_product,
                      monodromy_factors)

#: default relative accuracy targeted when ``steps`` is not given
DEFAULT_RTOL = 1e-9
MAX_STEPS = 2 ** 16
EPS = float(np.finfo(float).eps)
#: the Richardson estimate ``change / (r**order - 1)`` is asymptotically the error of [Q];
#: the next term of the error expansion makes the true error up to 1.17 times larger on the
#: benchmark's classes (96 runs: two classes, n = 4 and 8, three seeds, four methods, rtol
#: 1e-6 to 1e-9). ``error_estimate`` is this factor times it, so that it bounds the error
#: and a result accepted at ``error_estimate <= rtol`` meets ``rtol``.
ESTIMATE_SAFETY = 1.5
#: a refinement aims at this fraction of ``rtol`` (the prediction's own margin)
REFINE_TARGET = 0.6
#: a refinement multiplies the step count by at most this: a prediction from a comparison
#: outside the method's asymptotic range (a coarse run with ``h rho`` beyond the Magnus
#: series' reach, whose [Q] is noise) can ask for any count, up to ``max_steps``; a few
#: bounded refinements cost at most ``GROW_MAX / (GROW_MAX - 1)`` times the count that
#: meets ``rtol`` (an elastic lag blade at mu = 1: 512 steps instead of 65536)
GROW_MAX = 8.0
#: share of ``rtol`` the truncation of the step exponentials may take over a period in
#: :func:`floquet` (each of ``N`` steps ``EXPM_SHARE * rtol / N`` relative to its
#: exponential, a bound): the Taylor degree and squarings then follow from the accuracy
#: asked for, not from round-off (``expm_batch``'s ``tol``)
EXPM_SHARE = 0.01
#: a refinement that would store more factor bytes than this stops and is flagged instead
MAX_FACTOR_BYTES = 2e9

#: the automatic comparison run of a first guess of ``N`` steps takes ``N // r`` steps,
#: ``r = 2``, or ``r = 3`` from ``THIRD_FROM`` steps and ``r = 4`` from ``QUARTER_FROM`` on:
#: its cost falls from 1/2 to 1/3 or 1/4 of the run it checks while it keeps 16 steps or
#: more, where the error of the benchmark's classes, a blade and a rotor already falls as
#: ``h^order`` (``docs/engine.md``: error over the plain estimate 0.5-1.08 for r = 3 and 4)
THIRD_FROM = 48
QUARTER_FROM = 96


def _coarse(N):
    """Steps of the comparison run of a first guess ``N`` (automatic steps)."""
    N = np.asarray(N)
    out = np.where(N >= QUARTER_FROM, N // 4, np.where(N >= THIRD_FROM, N // 3, N // 2))
    return int(out) if out.ndim == 0 else out


def _matrix_change(Q: np.ndarray, Qc: np.ndarray) -> np.ndarray:
    """``||Q - Qc||_F / ||Q||_F`` over the last two axes: the refinement measure.

    The monodromy matrix is what the step count controls; its relative change bounds the
    change of every well-conditioned multiplier, and (unlike a multiplier-by-multiplier
    comparison) it is not fooled by defective multipliers at a stability boundary nor by
    multipliers far below the largest one (those are taken care of by periodic deflation).
    """
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # scaled by the largest entry first: the squares of entries above 1e154 overflow
        s = np.max(np.abs(Q), axis=(-2, -1), keepdims=True)
        s = np.where((s > 0) & np.isfinite(s), s, 1.0)
        num = np.linalg.norm((Q - Qc) / s, axis=(-2, -1))
        den = np.maximum(np.linalg.norm(Q / s, axis=(-2, -1)), 1e-300)
        out = num / den
    return np.where(np.isfinite(out), out, np.inf)


def _memory_steps(n: int, batch: int = 1) -> int:
    """Largest automatic step count whose factors fit in ``MAX_FACTOR_BYTES``."""
    return max(16, int(MAX_FACTOR_BYTES // (8 * n * n * max(batch, 1))))


def _check_steps(steps, name: str = "steps", n: int | None = None) -> int | None:
    """A step count: a positive integer, not above ``MAX_STEPS`` and (with ``n``) whose
    stored factors fit (:func:`_check_memory`, checked first: its message says why)."""
    if steps is None:
        return None
    if isinstance(steps, bool) or not isinstance(steps, (int, np.integer)) or steps < 1:
        raise InputError(name, steps, "a positive integer, or None to choose automatically")
    if n is not None:
        _check_memory(int(steps), n)
    if steps > MAX_STEPS:
        raise InputError(name, steps, f"at most {MAX_STEPS}")
    return int(steps)


def _check_memory(steps: int | None, n: int, systems: int = 1) -> None:
    """Refuse a step count whose stored factors would exceed ``MAX_FACTOR_BYTES``, before
    any work (``steps x n x n x 8`` bytes per system; the step maps' temporaries come in
    blocks of a few MB on top)."""
    if steps is None:
        return
    need = float(steps) * n * n * 8 * max(int(systems), 1)
    if need > MAX_FACTOR_BYTES:
        most = min(MAX_STEPS, _memory_steps(n, systems))
        raise InputError("steps", steps, f"at most {most} for {n} states"
                         f"{f' x {systems} systems' if systems > 1 else ''}: the step factors "
                         f"would take {need / 1e9:.3g} GB (limit {MAX_FACTOR_BYTES / 1e9:g} GB)")



def _power_bound(sub: np.ndarray, balance) -> np.ndarray:
    """A bound on the spectral radius of every sample ``X`` of ``sub`` (``(..., m, n, n)``):
    the 1-norm of the 16th power of the balanced sample ``D X D^-1`` (scaled by its own
    norm first, so that the powers neither overflow nor underflow) to the 1/16, ``(..., m)``;
    ``balance`` (``(..., n)``) is the diagonal of ``D``."""
    d = np.asarray(balance)[..., None, :, :]                       # (..., 1, 1, n)
    X = sub * (d / np.swapaxes(d, -1, -2))
    norm1 = np.abs(X).sum(axis=-2).max(axis=-1)
    with np.errstate(all="ignore"):
        X = X / np.where(norm1 > 0, norm1, 1.0)[..., None, None]
        for _ in range(4):
            X = X @ X
        return norm1 * np.abs(X).sum(axis=-2).max(axis=-1) ** (1.0 / 16.0)


def _rfft_abs(x: np.ndarray, axis: int) -> np.ndarray:
    """``|rfft(x)|`` along ``axis``; for a complex ``x`` the larger of its real and
    imaginary parts' (harmonic ``k`` of either is harmonic ``+-k`` of ``x``)."""
    if np.iscomplexobj(x):
        return np.maximum(np.abs(np.fft.rfft(x.real, axis=axis)),
                          np.abs(np.fft.rfft(x.imag, axis=axis)))
    return np.abs(np.fft.rfft(x, axis=axis))


def _initial_steps(sample: np.ndarray, period: float, meth: _Method, rtol: float,
                   balance: np.ndarray | None = None, harmonics: int | None = None) -> int:
    """A first step count from the spectral radius and harmonic content of sampled A.

    ``balance`` (the diagonal of :func:`_balance`, optional) gives a cheap upper bound on
    the spectral radius, ``rho(A) <= ||(D^-1 A D)^16||_1^(1/16)`` (four squarings); when
    the step count that bound implies is no more than the harmonic one, the eigenvalues
    are not needed (the result is the same). Otherwise, from ``RADIUS_FROM`` states on, the
    largest radius of the 4 samples comes from as few ``eigvals`` as the bounds allow
    (:func:`_largest_radius`, the same number). ``harmonics``: the model's bound on the
    harmonics of ``A``, taken as the harmonic content (as :func:`_initial_steps_each`).
    """
    sub = sample[..., :: max(1, sample.shape[-3] // 4), :, :]  # 4 azimuths suffice for a guess
    # harmonic content: highest significant harmonic of the sampled entries
    if harmonics is not None:
        K = int(harmonics)
    else:
        m = sample.shape[-3]
        spec = _rfft_abs(sample.reshape(sample.shape[:-3] + (m, -1)), axis=-2)
        spec = spec.reshape(-1, spec.shape[-2], spec.shape[-1]).max(axis=(0, 2))
        sig = np.nonzero(spec > 1e-8 * max(spec.max(), 1e-300))[0]
        K = int(sig.max()) if sig.size else 0
    # (h_rho was tuned for DEFAULT_RTOL on the plain Richardson estimate)
    scale = (rtol / (DEFAULT_RTOL * ESTIMATE_SAFETY)) ** (1.0 / meth.order)

    def steps_for(rho):
        h = meth.h_rho * scale / max(rho, 2 * np.pi * K / period, 1e-12)
        return int(min(max(16, 4 * K, int(np.ceil(period / h))), MAX_STEPS))

    if balance is not None and sub.size:
        bounds = _power_bound(sub, balance) * (1.0 + 1e-10)            # (round-off)
        bound = float(np.max(bounds))
        if np.isfinite(bound) and steps_for(bound) == steps_for(0.0):
            return steps_for(0.0)                                   # rho <= bound
        if sub.shape[-1] >= RADIUS_FROM:
            return steps_for(_largest_radius(sub, balance, bounds))
    rho = float(np.max(np.abs(np.linalg.eigvals(sub)))) if sub.size else 0.0
    return steps_for(rho)


#: from this many states on, :func:`_initial_steps` solves as few samples' eigenvalues as
#: the bounds allow (:func:`_largest_radius`; 5.6 -> 2.9 ms at 80 states, one sample
#: instead of 4; below, ``eigvals`` of the 4 is cheaper than the bounds)
RADIUS_FROM = 16
#: squarings of the tighter spectral-radius bound of :func:`_largest_radius`
#: (``||X^256||^(1/256)``: within 1 % of the radius on the benchmark systems)
DEEP_SQUARINGS = 8


def _largest_radius(sub: np.ndarray, balance: np.ndarray, bounds: np.ndarray) -> float:
    """``max |eig(X)|`` over the samples ``X`` of ``sub (..., m, n, n)``, with the
    eigenvalues of as few samples as the bounds allow (the same number as ``eigvals`` of
    all of them: the largest of exact radii).

    The sample of the largest upper bound ``bounds (..., m)`` (:func:`_power_bound`) is
    solved first; a sample whose bound, or failing that a tighter one
    (``DEEP_SQUARINGS`` squarings), is not above that radius cannot hold the maximum and
    is skipped. ``eigvals`` of an 80 x 80 sample costs as much as about 150 of its
    matrix products.
    """
    n = sub.shape[-1]
    X = sub.reshape(-1, n, n)
    b = np.asarray(bounds, dtype=float).reshape(-1)
    d = np.broadcast_to(np.asarray(balance, dtype=float), sub.shape[:-1]).reshape(-1, n)
    if not np.all(np.isfinite(b)):
        return float(np.max(np.abs(np.linalg.eigvals(X))))
    first = int(np.argmax(b))
    rho = float(np.max(np.abs(np.linalg.eigvals(X[first]))))
    rest = np.nonzero(b > rho)[0]
    rest = rest[rest != first]
    if rest.size:
        deep = _deep_bound(X[rest], d[rest]) * (1.0 + 1e-10)
        rest = rest[~(deep <= rho)]                     # (a NaN bound keeps the sample)
    if rest.size:
        rho = max(rho, float(np.max(np.abs(np.linalg.eigvals(X[rest])))))
    return rho


def _deep_bound(X: np.ndarray, d: np.ndarray, squarings: int = DEEP_SQUARINGS) -> np.ndarray:
    """``||(D X D^-1)^(2^squarings)||_1^(2^-squarings) >= rho(X)`` for each ``X (k, n, n)``
    with the balancing diagonal ``d (k, n)``; each power normalised to a unit 1-norm (no
    overflow), the norms collected in logarithms."""
    Y = X * (d[:, None, :] / d[:, :, None])
    with np.errstate(all="ignore"):
        norm = np.abs(Y).sum(axis=-2).max(axis=-1)
        log_bound = np.log(norm)
        Y = Y / np.where(norm > 0, norm, 1.0)[:, None, None]
        for i in range(1, squarings + 1):
            Y = Y @ Y
            norm = np.abs(Y).sum(axis=-2).max(axis=-1)
            log_bound = log_bound + np.log(norm) / 2.0 ** i
            Y = Y / np.where(norm > 0, norm, 1.0)[:, None, None]
        return np.exp(log_bound)


def _initial_steps_each(probe: np.ndarray, period: float, meth: _Method, rtol: float,
                        balance: np.ndarray | None, harmonics: int | None = None
                        ) -> np.ndarray:
    """:func:`_initial_steps` for each system of a probe ``(P, m, n, n)`` on its own
    samples (vectorized across the systems; each count is what the system alone gets).

    ``harmonics``: the models' bound on the harmonics of ``A``, taken as the harmonic
    content instead of the FFT's (no fewer steps than the FFT would give)."""
    P, m = probe.shape[0], probe.shape[-3]
    sub = probe[:, :: max(1, m // 4), :, :]  # the 4 azimuths of _initial_steps
    if harmonics is not None:
        return _steps_from(sub, np.full(P, int(harmonics)), period, meth, rtol, balance)
    flat = probe.reshape(P, m, -1)
    # harmonic content: only the entries that vary need a transform (a constant entry has
    # its harmonic 0 alone, of size m |a|, which sets the significance threshold)
    varies = np.any(flat != flat[:, :1, :], axis=1)                           # (P, n*n)
    const = np.where(varies, 0.0, np.abs(flat[:, 0, :])).max(axis=-1) * m    # (P,)
    H = m // 2 + 1
    spec = np.zeros((P, H))
    spec[:, 0] = const
    rows = np.nonzero(varies.ravel())[0]
    if rows.size:
        owner = rows // flat.shape[-1]
        # the varying entries' series, gathered in one copy (rows, m), C-contiguous
        series = flat[owner, :, rows % flat.shape[-1]]
        mag = _rfft_abs(series, axis=-1)                                     # (rows, H)
        starts = np.r_[0, np.nonzero(np.diff(owner))[0] + 1]
        spec[owner[starts]] = np.maximum(spec[owner[starts]],
                                         np.maximum.reduceat(mag, starts, axis=0))
    sig = spec > 1e-8 * np.maximum(spec.max(axis=-1, keepdims=True), 1e-300)
    K = np.max(np.where(sig, np.arange(H), 0), axis=-1)                       # (P,)
    return _steps_from(sub, K, period, meth, rtol, balance)


def _steps_from(sub: np.ndarray, K: np.ndarray, period: float, meth: _Method, rtol: float,
                balance: np.ndarray | None) -> np.ndarray:
    """The step counts of :func:`_initial_steps_each` from the 4 azimuths ``sub``
    ``(P, 4, n, n)`` and the harmonic content ``K (P,)``."""
    P = sub.shape[0]
    scale = (rtol / (DEFAULT_RTOL * ESTIMATE_SAFETY)) ** (1.0 / meth.order)

    def steps_for(rho, k):
        """The vectorized ``steps_for`` of :func:`_initial_steps`."""
        h = meth.h_rho * scale / np.maximum(np.maximum(rho, 2 * np.pi * k / period), 1e-12)
        return np.minimum(np.maximum(np.maximum(16, 4 * k), np.ceil(period / h)),
                          MAX_STEPS).astype(int)

    out = steps_for(np.zeros(P), K)
    need = np.ones(P, dtype=bool)
    if balance is not None:
        bound = np.max(_power_bound(sub, balance), axis=-1) * (1.0 + 1e-10)
        fin = np.isfinite(bound)
        need = ~(fin & (steps_for(np.where(fin, bound, 0.0), K) == out))   # rho <= bound
    if need.any():
        idx = np.nonzero(need)[0]
        rho = np.max(np.abs(np.linalg.eigvals(sub[idx])), axis=(-2, -1))
        out[idx] = steps_for(rho, K[idx])
    return out


def _quantize(N: int) -> int:
    """``N`` rounded up to 5 significant bits (..., 31, 32, 34, ..., 62, 64, 68, ...):
    systems of a batch then share few step counts (at most 1/16 more steps)."""
    N = int(N)
    e = max(0, N.bit_length() - 5)
    return -(-N >> e) << e if N > 0 else N


def _subset(sampler, sel):
    """The sampler of the systems ``sel`` of ``sampler``'s batch (its own ``subset`` when it
    has one: :class:`~.evaluate.BatchSampler`)."""
    if hasattr(sampler, "subset"):
        return sampler.subset(sel)
    return lambda t: sampler(t)[sel]


def _integrate_each(sampler, T, n, method, rtol, max_steps, refine, edges, t0,
                    harmonics=None):
    """Automatic steps chosen for each system on its own, so that a system's result does not
    depend on the batch it is computed in (bit for bit).

    Each system gets its first guess from its own samples, its comparison with half as
    many steps, and its own refinements (counts rounded by :func:`_quantize`); systems at
    the same step count are integrated together. Returns ``groups, nfev, probe`` with
    ``groups`` a list of ``(indices, F, grid, Q, change, estimate)``, one per final step
    count, and ``probe`` the samples of ``A`` at :func:`probe_times_auto`.
    """
    meth = METHODS[method]
    probe = sampler(probe_times_auto(T, t0, harmonics))
    nfev = probe.shape[-3]
    P = probe.shape[0]
    max_steps = min(max_steps, _memory_steps(n, 1))
    scale = _balance(probe)
    N = np.minimum([_quantize(k) for k in _initial_steps_each(probe, T, meth, rtol, scale,
                                                               harmonics)],
                   max_steps).astype(int)

    def run(idx, counts, keep):
        """Integrate the systems ``idx`` at ``counts``: a list of
        ``(count, sel, F or None, grid, Q)``, one per distinct count (``sel`` ascending)."""
        nonlocal nfev
        out = []
        for c in np.unique(counts):
            sel = idx[counts == c]
            whole = sel.size == P
            sub = sampler if whole else _subset(sampler, sel)
            sc = None if scale is None else scale[sel]
            F, grid, k = monodromy_factors(sub, T, int(c), method, edges, t0, sc,
                                           _block_steps(sel.size, n))
            nfev += k
            out.append((int(c), sel, F if keep else None, grid, _ordered_product(F)))
        return out

    everyone = np.arange(P)
    finals: list[tuple] = []          # (sel, F, grid, Q, change, est) accepted together
    if not refine:
        for _c, sel, F, grid, Q in run(everyone, N, True):
            nan = np.full(sel.size, np.nan)
            finals.append((sel, F, grid, Q, nan, nan))
    else:
        Qprev = np.empty((P, n, n), dtype=probe.dtype)
        steps_prev = np.zeros(P, dtype=int)
        for _c, sel, _F, grid, Q in run(everyone, _coarse(N), False):
            Qprev[sel] = Q
            steps_prev[sel] = grid.size - 1
        todo, counts = everyone, N
        while todo.size:
            nxt, nxt_counts = [], []
            for c, sel, F, grid, Q in run(todo, counts, True):
                steps = grid.size - 1
                r = steps / steps_prev[sel]
                change = _matrix_change(Q, Qprev[sel])                     # (m,)
                with np.errstate(over="ignore", invalid="ignore"):
                    est = np.maximum(ESTIMATE_SAFETY * change
                                     / np.maximum(r ** meth.order - 1.0, 1e-12), EPS * steps)
                stop = (est <= rtol) | (c >= max_steps) | ~np.isfinite(est)
                if stop.all():
                    finals.append((sel, F, grid, Q, change, est))
                    continue
                if stop.any():
                    finals.append((sel[stop], F[stop], grid, Q[stop], change[stop], est[stop]))
                go = ~stop
                grow = np.clip((est[go] / (REFINE_TARGET * rtol)) ** (1.0 / meth.order),
                               2.0 ** (1.0 / meth.order), GROW_MAX)
                nxt.extend(sel[go].tolist())
                nxt_counts.extend(min(max_steps, _quantize(int(np.ceil(c * g)))) for g in grow)
                Qprev[sel[go]] = Q[go]
                steps_prev[sel[go]] = steps
            order = np.argsort(nxt, kind="stable")
            todo = np.array(nxt, dtype=int)[order]
            counts = np.array(nxt_counts, dtype=int)[order]
    # one group per final step count, members in ascending order
    by_steps: dict[int, list[tuple]] = {}
    for item in finals:
        by_steps.setdefault(item[2].size - 1, []).append(item)
    out = []
    for _steps, items in sorted(by_steps.items()):
        if len(items) == 1:
            out.append(items[0])
            continue
        idx = np.concatenate([it[0] for it in items])
        order = np.argsort(idx, kind="stable")
        cat = [np.concatenate([it[j] for it in items])[order] for j in (1, 3, 4, 5)]
        out.append((idx[order], cat[0], items[0][2], cat[1], cat[2], cat[3]))
    return out, nfev, probe


#: the automatic first guess's even samples of ``A`` over the period (its FFT sees
#: harmonics up to 31), unless the model bounds the harmonics (``harmonics``)
PROBE_SAMPLES = 64
#: the fewest samples of the first guess: its spectral-radius bound takes every m/4-th
PROBE_MIN = 16


def probe_size(harmonics: int | None = None) -> int:
    """How many even samples the automatic first guess takes: 64, or for ``A`` of at most
    ``harmonics`` harmonics the smallest power of two ``m >= 16`` with ``m > 2 harmonics``
    (its FFT then sees every harmonic unaliased, and the trapezoid rule for ``int tr A`` on
    ``m`` or on ``m/2`` samples is exact), at most 64.

    >>> probe_size(), probe_size(2), probe_size(7), probe_size(8), probe_size(40)
    (64, 16, 16, 32, 64)
    """
    if harmonics is None:
        return PROBE_SAMPLES
    m = PROBE_MIN
    while m <= 2 * harmonics and m < PROBE_SAMPLES:
        m *= 2
    return m


def probe_times_auto(T: float, t0: float, harmonics: int | None = None) -> np.ndarray:
    """Where the automatic step count samples ``A`` first (:func:`probe_size` even samples
    over the period: 64 unless the model bounds ``A``'s harmonics)."""
    m = probe_size(harmonics)
    return t0 + T * np.arange(m) / m


def _probe_trace(probe: np.ndarray, period: float):
    """``int tr A`` from the ``m`` even samples the automatic first guess takes
    (``probe (..., m, n, n)``, :func:`probe_size`: 64, or 16 or 32 for a model that bounds
    its harmonics), and whether to trust it, per system.

    With no kink inside the period the trapezoid rule on ``m`` even samples is exact for
    the harmonics of ``tr A`` below ``m``; it is kept for a system when the rule on every
    other sample (``m/2``) agrees with it to 1e-13 of the integral's scale (a jump at the
    seam, or harmonics up to ``m/2`` and beyond, fail that and go to the Gauss rule).
    """
    tr = np.trace(probe, axis1=-2, axis2=-1).real               # (..., m)
    t64 = period * np.mean(tr, axis=-1)
    t32 = period * np.mean(tr[..., ::2], axis=-1)
    ok = np.abs(t64 - t32) <= 1e-13 * period * np.max(np.abs(tr), axis=-1) + 1e-300
    return t64, ok


@np.errstate(over="ignore", invalid="ignore")
def _select_steps(compute, N1: int, order: int, rtol: float, max_steps: int, *,
                  fixed: bool, refine: bool):
    """Run a fixed-step method at a step count that meets ``rtol``, with evidence.

    ``compute(N) -> (F, grid, Q, nfev)`` (``Q`` may carry leading batch axes). With
    ``fixed``, ``N1`` is the caller's step count and the check is the change from ``N1 // 2``.
    Otherwise ``N1`` is a first guess: the change between ``_coarse(N1)`` (``N1 // 2``, or
    ``N1 // 3`` from ``THIRD_FROM`` steps on) and ``N1`` gives the
    Richardson estimate ``change / (r**order - 1)`` of the error at ``N1`` (``r`` the ratio of
    step counts); when it exceeds ``rtol`` the step count needed is predicted from it
    (at least ``2**(1/order)`` times more) and the comparison repeated, until the estimate meets ``rtol``
    or ``max_steps`` is reached.

    Returns ``F, grid, Q, change, estimate, nfev`` (change and estimate per batch member).
    """
    if not refine:
        F, grid, Q, k = compute(N1)
        none = np.full(Q.shape[:-2], np.nan)
        return F, grid, Q, none, none, k
    if N1 < 2:  # no half step count to compare with: compare with the doubled one instead
        F, grid, Q, k = compute(N1)
        _Ff, gf, Qf, kf = compute(2 * N1)
        change = _matrix_change(Qf, Q)
        r = (gf.size - 1) / (grid.size - 1)
        est = np.maximum(ESTIMATE_SAFETY * change * r ** order / max(r ** order - 1.0, 1e-12),
                         EPS * N1)
        return F, grid, Q, change, est, k + kf
    _F, gc, Qc, nfev = compute(N1 // 2 if fixed else _coarse(N1))
    steps_c = gc.size - 1
    N = N1
    while True:
        F, grid, Q, k = compute(N)
        nfev += k
        r = (grid.size - 1) / steps_c
        change = _matrix_change(Q, Qc)
        # Richardson estimate (with its safety factor), never below the round-off of N
        # products (eps * N)
        est = np.maximum(ESTIMATE_SAFETY * change / max(r ** order - 1.0, 1e-12),
                         EPS * (grid.size - 1))
        worst = float(np.max(est))
        if fixed or worst <= rtol or N >= max_steps or not np.isfinite(worst):
            return F, grid, Q, change, est, nfev
        # the step count predicted to reach REFINE_TARGET * rtol, at least 2**(1/order)
        # times more (a comparison over a smaller ratio would be dominated by round-off)
        grow = min(max((worst / (REFINE_TARGET * rtol)) ** (1.0 / order),
                       2.0 ** (1.0 / order)), GROW_MAX)
        N_new = int(min(max_steps, np.ceil(N * grow)))
        Qc, steps_c, N = Q, grid.size - 1, N_new


def _integrate(sampler, T, n, batch, method, steps, rtol, max_steps, refine, edges, t0,
               harmonics=None, expm_share: float | None = None):
    """A fixed-step method at the given or an automatic step count, with its check.

    ``batch`` is the number of systems sampled together (None: read it from the samples).
    ``expm_share`` (optional): the share of ``rtol`` the step exponentials' truncation may
    take over the period; a run of ``N`` steps allows ``expm_share * rtol / N`` in each
    (``expm_batch``'s ``tol``). None: the exponentials to round-off.
    Returns ``F, grid, Q, change, estimate, nfev`` (see :func:`_select_steps`) and the
    samples of ``A`` the first guess took (:func:`probe_size` even ones with automatic steps,
    else 16).
    """
    meth = METHODS[method]
    nfev = 0

    if steps is None:
        probe = sampler(probe_times_auto(T, t0, harmonics))
        nfev += probe.shape[-3]
        P = batch if batch is not None else (probe.shape[0] if probe.ndim == 4 else 1)
        max_steps = min(max_steps, _memory_steps(n, P))
        scale = _balance(probe)
        N1 = min(_initial_steps(probe, T, meth, rtol, scale, harmonics), max_steps)
    else:
        probe = sampler(t0 + T * np.arange(16) / 16)
        nfev += 16
        _check_memory(steps, n, batch if batch is not None else
                      (probe.shape[0] if probe.ndim == 4 else 1))
        N1 = steps
        scale = _balance(probe)
    block = _block_steps(probe.shape[0] if probe.ndim == 4 else 1, n)

    def compute(N):
        tol = None if expm_share is None else expm_share * rtol / N
        F, grid, k = monodromy_factors(sampler, T, N, method, edges, t0, scale, block, tol)
        return F, grid, _ordered_product(F), k

    F, grid, Q, change, est, k = _select_steps(compute, N1, meth.order, rtol, max_steps,
                                               fixed=steps is not None, refine=refine)
    return F, grid, Q, change, est, nfev + k, probe

