"""Floquet analysis of ``x' = A(t) x``: the transition matrix over one period and its spectrum.

One front function, :func:`floquet` (and :func:`floquet_batch` for many systems at once),
with a method registry (:data:`METHODS`, :mod:`~floquet_blade.engine.methods`):
``"magnus4"``, ``"magnus6"`` (the default: at the default accuracy it needs about 4 times
fewer steps than ``magnus4`` and is 2-3 times faster, see ``docs/engine.md``), ``"rk4"``,
``"hsu"`` and the adaptive reference ``"scipy"``.

The fixed-step methods build one factor per step with a batched matrix exponential and
keep them (``steps x n x n`` floats), so that

* the monodromy matrix [Q] is their ordered product;
* multipliers spanning many orders of magnitude (a heavily damped mode beside a neutral
  one) are computed from the factors without trusting the multiplied-out product
  (:mod:`~floquet_blade.engine.spectra`), by default whenever the spread calls for it
  (``schur="auto"``);
* Floquet modes (the periodic part of each solution and its harmonics) are available, and
  the exponents' imaginary parts are resolved by the dominant-harmonic rule
  (:mod:`~floquet_blade.engine.exponents`).

Every result carries evidence of its accuracy: the Liouville residual
``|ln det Q - int tr A|`` and an estimate of the relative error of [Q]
(:mod:`~floquet_blade.engine.steps`); ``status`` is 1 (with a ``message``) when either check
fails.

This module holds the front functions and :class:`FloquetResult`.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import AccuracyWarning, InputError
from .evaluate import BatchSampler
from .exponents import LEAST_STABLE, RULE, FloquetModes, _modes_from, _resolve
from .heap import keep_heap
from .methods import DEFAULT_METHOD, METHODS, _ordered_product, monodromy_factors  # noqa: F401
from .periodic import (PeriodicSystem, _gauss, as_system, check_harmonics, check_period,
                       check_t0, step_grid)
from .spectra import _magnitude_key, _spectra, _spectrum, slycot_available
from .steps import (DEFAULT_RTOL, EXPM_SHARE, MAX_STEPS, _check_steps, _integrate,
                    _integrate_each, _probe_trace)

__all__ = ["floquet", "floquet_batch", "FloquetResult", "FloquetModes", "METHODS",
           "monodromy_factors"]

#: a result whose checks exceed this is flagged (status 1)
CHECK_TOL = 1e-6

_OPTIONS = {"rtol", "atol", "integrator", "max_steps", "refine", "chunks", "resolve"}
DEFAULT_CHUNKS = 256


@dataclass(frozen=True, eq=False)
class FloquetResult:
    """Transition matrix over one period, its multipliers and exponents, with accuracy checks.

    Attributes
    ----------
    system : PeriodicSystem or None
        The analysed system (``None`` for results of :func:`floquet_batch`).
    method, steps, t0 : str, int, float
        How the result was computed (``steps`` is the step count actually used).
    monodromy : ndarray (n, n)
        [Q] = Phi(t0 + T, t0).
    multipliers : ndarray (n,)
        Eigenvalues of [Q], largest magnitude first.
    exponents : ndarray (n,)
        Floquet exponents per unit time, imaginary part resolved (``exponent_rule``).
    exponents_principal : ndarray (n,)
        ``log(multipliers) / T`` with the principal logarithm.
    refinement_error : float or None
        Relative (Frobenius) change of [Q] between the comparison run and ``steps``: with
        a given ``steps``, the run at ``steps / 2``; with automatic steps, the run at
        ``N / 2``, ``N / 3`` or ``N / 4`` of a first guess of ``N`` steps (fewer than 48,
        48 to 95, 96 or more), or the previous count of a refinement. For the returned
        result the error is about this divided by ``r**order - 1`` (``r`` the ratio of
        the two step counts).
    error_estimate : float or None
        Richardson estimate of the relative error of [Q] from that change, times
        ``ESTIMATE_SAFETY = 1.5``: a bound (``docs/engine.md``).
    liouville_residual : float
        ``|ln det Q - int tr A dt|`` (a relative error of ``det Q``).
    status : int
        0 when the checks pass, 1 when one of them fails (see ``message``).
    mode_mean_square : ndarray (n, n) or None
        Row ``k``: the mean square of each state along the periodic part of mode ``k`` over
        one period, normalised to sum 1 (which states a mode lives in, averaged over the
        period rather than read at ``t0``); None when the exponents were not resolved.
    """

    system: PeriodicSystem | None
    method: str
    steps: int
    t0: float
    period: float
    monodromy: np.ndarray
    multipliers: np.ndarray
    exponents: np.ndarray
    exponents_principal: np.ndarray
    eigenvectors: np.ndarray | None
    exponent_rule: str
    refinement_error: float | None
    error_estimate: float | None
    liouville_residual: float
    trace_integral: float
    status: int
    message: str
    nfev: int
    elapsed: float
    used_schur: bool = False
    factors: np.ndarray | None = field(default=None, repr=False)
    grid: np.ndarray | None = field(default=None, repr=False)
    mode_mean_square: np.ndarray | None = field(default=None, repr=False)
    _modes: FloquetModes | None = field(default=None, repr=False)

    @property
    def spectral_radius(self) -> float:
        """``max |lambda_k|``: the growth of the worst disturbance per period."""
        return float(np.max(np.abs(self.multipliers)))

    @property
    def is_stable(self) -> bool:
        """True when every multiplier lies strictly inside the unit circle."""
        return bool(self.spectral_radius < 1.0)

    @property
    def n(self) -> int:
        return self.monodromy.shape[0]

    def modes(self, samples: int | None = None) -> FloquetModes:
        """Floquet modes (periodic parts and harmonic content); needs the stored factors."""
        if self._modes is not None and samples is None:
            return self._modes
        if self.factors is None:
            raise InputError("modes", None, "a result that kept its step factors "
                             "(fixed-step method, keep_factors=True)")
        return _modes_from(self.factors, self.grid, self.eigenvectors, self.exponents,
                           self.period, samples)

    def to_statespace(self):
        """The monodromy as a discrete-time ``control.StateSpace`` with ``dt = period``.

        Its poles are the multipliers, so ``control.damp`` applies.
        """
        import control

        n = self.n
        return control.ss(self.monodromy, np.zeros((n, 1)), np.eye(n), np.zeros((n, 1)),
                          dt=self.period)

    def summary(self) -> str:
        """A text table of multipliers and exponents."""
        lines = [f"Floquet analysis: method={self.method} steps={self.steps} "
                 f"status={self.status} ({self.message})",
                 f"spectral radius {self.spectral_radius:.10g} -> "
                 f"{'stable' if self.is_stable else 'UNSTABLE'}",
                 f"{'k':>3} {'|lambda|':>14} {'arg(lambda)':>12} {'Re s':>14} {'Im s':>14}"]
        for k, (lam, s) in enumerate(zip(self.multipliers, self.exponents)):
            lines.append(f"{k:3d} {abs(lam):14.8g} {np.angle(lam):12.6f} {s.real:14.8g} "
                         f"{s.imag:14.8g}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.summary()

    def plot(self, ax=None):
        """Multipliers in the complex plane with the unit circle."""
        import matplotlib.pyplot as plt

        fig = ax.figure if ax is not None else plt.figure(figsize=(5, 5))
        ax = ax or fig.add_subplot()
        th = np.linspace(0, 2 * np.pi, 361)
        ax.plot(np.cos(th), np.sin(th), "k-", lw=0.8, label="|lambda| = 1")
        ax.plot(self.multipliers.real, self.multipliers.imag, "o", label="multipliers")
        ax.set_aspect("equal")
        ax.set_xlabel("Re lambda")
        ax.set_ylabel("Im lambda")
        ax.set_title(f"Floquet multipliers ({'stable' if self.is_stable else 'unstable'}, "
                     f"rho = {self.spectral_radius:.5g})")
        ax.legend(loc="upper right", fontsize="small")
        return fig


def _check_schur(schur) -> bool | str:
    """``schur`` as given, checked (a numpy bool becomes a bool)."""
    if isinstance(schur, (bool, np.bool_)):
        return bool(schur)
    if isinstance(schur, str) and schur == "auto":
        return schur
    if isinstance(schur, str) and schur == "slycot":
        if not slycot_available():
            raise InputError("schur", schur, "'auto', True or False: 'slycot' needs the optional "
                             "dependency slycot (pip install 'floquet_blade[slycot]')")
        return schur
    raise InputError("schur", schur, "'auto', True, False or 'slycot'")


def _check_rtol(rtol) -> float:
    number = isinstance(rtol, (int, float, np.integer, np.floating)) and not isinstance(
        rtol, (bool, np.bool_))
    value = float(rtol) if number else math.nan
    if not (0 < value < 1):
        raise InputError("rtol", rtol, "a number in (0, 1)")
    return value


def _check_chunks(chunks) -> int:
    if isinstance(chunks, bool) or not isinstance(chunks, (int, np.integer)) or chunks < 1:
        raise InputError("chunks", chunks, "a positive integer (factor groups)")
    return int(chunks)


def _check_options(method: str, options: dict) -> None:
    if method not in METHODS:
        raise InputError("method", method, f"one of {sorted(METHODS)}")
    unknown = set(options) - _OPTIONS
    if unknown:
        raise InputError("options", sorted(unknown), f"known options are {sorted(_OPTIONS)}")


def _opt(x):
    """A float, or None for a missing (NaN) check."""
    x = float(x)
    return None if math.isnan(x) else x


#: intervals of the composite Gauss rule for the trace integral of floquet_batch
TRACE_INTERVALS = 8


@np.errstate(over="ignore", invalid="ignore", divide="ignore")
def _finish(*, system, method, period, t0, F, grid, Q, lam, V, used, trace_int, change,
            estimate=None, nfev, elapsed, rtol_check, keep_factors, resolve, resolved=None,
            rule=None):
    with np.errstate(divide="ignore", invalid="ignore"):
        s0 = np.log(lam.astype(complex)) / period
    n = Q.shape[0]
    finite = bool(np.all(np.isfinite(lam)))
    ms = None
    if resolved is not None and finite:
        (s, ms), rule = resolved, rule or RULE
    elif resolve and F is not None and finite:
        s, ms = _resolve(F, grid, V, s0, period)
        rule = RULE
    else:
        s = s0
        rule = "principal logarithm: Im s in (-pi/T, pi/T]"
    # order: largest |lambda| first, then the positive (resolved) frequency first
    order = np.lexsort((-s.imag, -_magnitude_key(lam)))
    lam, s, s0, V = lam[order], s[order], s0[order], V[:, order]
    if ms is not None:
        ms = ms[order]
    # det Q = prod(lambda_k): checking the multipliers themselves (also the tiny ones)
    with np.errstate(divide="ignore"):
        logdet = float(np.sum(np.log(np.abs(lam)))) if lam.size else 0.0
    lres = abs(logdet - trace_int) if np.isfinite(logdet) else math.inf
    problems = []
    if not np.all(np.isfinite(lam)) and np.all(np.isfinite(Q)):
        lam = np.where(np.isfinite(lam), lam, np.inf + 0j)  # unknown: never "stable"
        problems.append("the eigenvalues of the transition matrix could not be computed")
    if not np.all(np.isfinite(Q)):
        # the multipliers are then reported as inf: an unbounded growth, never "stable"
        lam = np.full_like(lam, np.inf + 0j)
        s = s0 = np.full_like(s, np.inf + 0j)
        problems.append("the transition matrix overflowed (an entry beyond 1.8e308 or not a "
                        "number): a disturbance grows by more than that in one period, so the "
                        "spectral radius is reported as unbounded (inf)")
    elif estimate is not None and estimate > rtol_check:
        problems.append(f"estimated relative error of [Q] {estimate:.2e} (it changed by "
                        f"{change:.2e} between the last two step counts); increase steps")
    if lres > rtol_check * max(1.0, n):
        problems.append(f"Liouville residual |ln det Q - int tr A| = {lres:.2e}")
    status = 1 if problems else 0
    checks = ([f"error estimate {estimate:.1e}"] if estimate is not None else []) + [
        f"Liouville {lres:.1e}"]
    message = "; ".join(problems) if problems else f"checks passed ({', '.join(checks)})"
    return FloquetResult(
        system=system, method=method, steps=grid.size - 1 if grid is not None else 0, t0=t0,
        period=period, monodromy=Q, multipliers=lam, exponents=s, exponents_principal=s0,
        eigenvectors=V, exponent_rule=rule, refinement_error=change, error_estimate=estimate,
        liouville_residual=float(lres), trace_integral=float(trace_int), status=status,
        message=message, nfev=nfev, elapsed=elapsed, used_schur=used,
        factors=F if keep_factors else None, grid=grid if keep_factors else None,
        mode_mean_square=ms)


def _scipy_monodromy(system: PeriodicSystem, t0, rtol, atol, integrator, chunks):
    from scipy.integrate import solve_ivp

    n = system.n
    T = system.period
    cuts = step_grid(T, max(1, chunks), system.edges, t0) if chunks > 1 or system.edges else \
        np.array([t0, t0 + T])
    factors = []
    nfev = 0
    for a, b in zip(cuts[:-1], cuts[1:]):
        def rhs(t, y):
            return (system(t) @ y.reshape(n, n)).ravel()

        sol = solve_ivp(rhs, (a, b), np.eye(n).ravel(), method=integrator, rtol=rtol, atol=atol)
        if not sol.success:
            raise InputError("method", "scipy", f"solve_ivp failed: {sol.message}")
        nfev += sol.nfev
        factors.append(sol.y[:, -1].reshape(n, n))
    return np.array(factors), cuts, nfev


def floquet(
    A,
    period: float | None = None,
    method: str = DEFAULT_METHOD,
    steps: int | None = None,
    *,
    edges: Sequence[float] | None = None,
    schur: bool | str = "auto",
    t0: float = 0.0,
    keep_factors: bool = True,
    warn: bool = True,
    **options: Any,
) -> FloquetResult:
    """Transition matrix over one period of ``x' = A(t) x`` and its Floquet spectrum.

    Parameters
    ----------
    A : PeriodicSystem or callable
        The system; a plain callable ``A(t) -> (n, n)`` needs ``period`` (wrap a vectorized
        callable in :class:`PeriodicSystem` with ``vectorized=True``).
    period : float, optional
        Required when ``A`` is a callable.
    method : str
        A key of :data:`METHODS`.
    steps : int, optional
        Number of steps. ``None`` chooses them: a first guess from the spectral radius and
        harmonic content of ``A``, then refined (Richardson estimate from two step
        counts) until the estimated relative error of [Q] is below ``rtol`` (default 1e-9).
    edges : sequence of float, optional
        Extra step edges (kinks of ``A``), added to the system's own.
    schur : {"auto", True, False, "slycot"}
        Compute the multipliers from the step factors (two-sided / periodic deflation, see
        the module notes) rather than from ``eig`` of the product: ``"auto"`` when the
        smallest is below ``SPREAD = 1e-4`` times the largest; ``"slycot"``: SLICOT's
        periodic Schur instead (for comparison).
    t0 : float
        Starting phase; the multipliers do not depend on it.
    keep_factors : bool
        Keep the step factors on the result (needed by :meth:`FloquetResult.modes`).
    warn : bool
        Emit :class:`~floquet_blade.errors.AccuracyWarning` when a check fails.
    **options
        ``rtol`` (target of the automatic steps, also scipy's), ``atol`` (scipy),
        ``integrator`` (scipy's method name, default ``"DOP853"``), ``max_steps``,
        ``refine`` (False skips the step-doubling check), ``chunks`` (factors grouped
        for periodic Schur, default 64), ``resolve`` (False: principal exponents only).

    Returns
    -------
    FloquetResult

    Examples
    --------
    The hovering flap equation ``beta'' + gamma/8 beta' + beta = 0`` with ``gamma = 12``
    has exponents ``-0.75 +- 0.66144 i`` per rev (the principal logarithm alone would
    report the alias ``-+ 0.33856 i``):

    >>> import numpy as np
    >>> import floquet_blade as fb
    >>> res = fb.floquet(lambda psi: np.array([[0.0, 1.0], [-1.0, -1.5]]), 2 * np.pi)
    >>> np.round(res.exponents, 5)
    array([-0.75+0.66144j, -0.75-0.66144j])
    >>> res.is_stable, res.status
    (True, 0)
    """
    t_start = time.perf_counter()
    _check_options(method, options)
    system = as_system(A, period)
    steps, T, t0 = _check_steps(steps, n=system.n), system.period, check_t0(t0)
    # the seam t = 0 (mod T) of a user's A(t) is always a step edge: it costs nothing when
    # t0 = 0 and keeps a jump there (piecewise definitions) off the inside of a step
    all_edges = (0.0,) + tuple(system.edges) + tuple(system._clean_edges(edges))
    rtol = _check_rtol(options.get("rtol", DEFAULT_RTOL))
    max_steps = _check_steps(options.get("max_steps", MAX_STEPS), "max_steps")
    refine = bool(options.get("refine", True))
    chunks = _check_chunks(options.get("chunks", DEFAULT_CHUNKS))
    resolve = bool(options.get("resolve", True))
    schur = _check_schur(schur)
    rtol_check = max(CHECK_TOL, 10 * rtol)

    if method == "scipy":
        trace_int = system.trace_integral(t0)
        F, grid, nfev = _scipy_monodromy(system, t0, rtol if "rtol" in options else 1e-12,
                                         float(options.get("atol", 1e-14)),
                                         options.get("integrator", "DOP853"),
                                         chunks if schur is True else 1)
        Q = _ordered_product(F)
        lam, V, used = _spectrum(F, Q, schur, chunks, trace_int)
        return _finish(system=system, method=method, period=T, t0=t0, F=None, grid=grid, Q=Q,
                       lam=lam, V=V, used=used, trace_int=trace_int, change=None, nfev=nfev,
                       elapsed=time.perf_counter() - t_start, rtol_check=rtol_check,
                       keep_factors=False, resolve=False)

    keep_heap()  # the temporaries' memory stays for the next call (engine/heap.py)
    sampler, nfev = system.sample, 0
    F, grid, Q, change, est, k, probe = _integrate(
        sampler, T, system.n, 1, method, steps, rtol, max_steps, refine, all_edges, t0,
        getattr(system, "harmonics", None), expm_share=EXPM_SHARE)
    nfev += k
    # trace integral, independent of the method's own nodes: from the first guess's even
    # samples when A has no kink inside the period (as floquet_batch), else Gauss-Legendre
    trace_int = math.nan
    if steps is None and len(all_edges) == 1:
        t64, ok = _probe_trace(probe, T)
        trace_int = float(t64) if bool(ok) else math.nan
    if math.isnan(trace_int):
        trace_int = system.trace_integral(t0, edges=all_edges)
    change, est = _opt(change), _opt(est)
    lam, V, used = _spectrum(F, Q, schur, chunks, trace_int)
    res = _finish(system=system, method=method, period=T, t0=t0, F=F, grid=grid, Q=Q, lam=lam,
                  V=V, used=used, trace_int=trace_int, change=change, estimate=est, nfev=nfev,
                  elapsed=time.perf_counter() - t_start, rtol_check=rtol_check,
                  keep_factors=keep_factors, resolve=resolve)
    if warn and res.status != 0:
        warnings.warn(f"floquet: {res.message}", AccuracyWarning, stacklevel=2)
    return res


def floquet_batch(
    A_batch: Callable[[np.ndarray], np.ndarray],
    period: float,
    *,
    n: int,
    method: str = DEFAULT_METHOD,
    steps: int | None = None,
    edges: Sequence[float] | None = None,
    schur: bool | str = "auto",
    t0: float = 0.0,
    harmonics: int | None = None,
    **options: Any,
) -> list[FloquetResult]:
    """Floquet analysis of ``P`` systems at once, vectorized across them.

    Parameters
    ----------
    A_batch : callable
        ``A_batch(t)`` for a 1-D array ``t`` of length ``m`` returns ``(P, m, n, n)``:
        the ``P`` systems sampled at the same times. If it takes a keyword ``select``,
        ``A_batch(t, select=idx)`` returns the systems ``idx`` alone (bit for bit those
        rows), and the systems still refining are then sampled without the others.
    period, n : float, int
        Common period and state count.
    method, steps, edges, schur, t0, **options
        As for :func:`floquet` (``method="scipy"`` is not batched). A given ``steps`` is
        common to the batch. With ``steps=None`` each system gets its own step count, from
        its own samples and its own Richardson comparison and refinements, rounded up to
        5 significant bits so that systems share counts (at most 1/16 more steps); the
        systems at one count are integrated together. Either way a system's result is the
        same, bit for bit, whatever batch it is computed in.
        ``resolve="least-stable"`` resolves the imaginary part of the two largest
        multipliers' exponents only (what a stability map keeps; the others stay
        principal, and ``exponent_rule`` says so).
    harmonics : int, optional
        A bound on every system's harmonics, as :class:`PeriodicSystem`'s.

    Returns
    -------
    list of FloquetResult
        One per system, without stored factors (``system`` is None).

    Examples
    --------
    >>> import numpy as np
    >>> import floquet_blade as fb
    >>> c = np.array([0.0, 0.1, 0.2])
    >>> def A(t):  # damped Mathieu x'' + c x' + (2 - 0.4 cos 2t) x = 0 for three c
    ...     out = np.zeros((3, t.size, 2, 2)); out[:, :, 0, 1] = 1
    ...     out[:, :, 1, 0] = -(2 - 0.4 * np.cos(2 * t)); out[:, :, 1, 1] = -c[:, None]
    ...     return out
    >>> [round(r.spectral_radius, 6) for r in fb.floquet_batch(A, np.pi, n=2)]
    [1.0, 0.854636, 0.730403]

    (inside a stability region the two multipliers are a complex pair with product
    ``exp(-c pi)``, so the spectral radius is ``exp(-c pi / 2)``, Liouville's formula.)
    """
    t_start = time.perf_counter()
    _check_options(method, options)
    if method == "scipy":
        raise InputError("method", method, "a fixed-step method for floquet_batch "
                         f"({sorted(k for k in METHODS if k != 'scipy')})")
    schur, harmonics = _check_schur(schur), check_harmonics(harmonics)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise InputError("n", n, "a positive integer (the state count)")
    steps = _check_steps(steps, n=int(n))
    T, t0 = check_period(period), check_t0(t0)
    rtol = _check_rtol(options.get("rtol", DEFAULT_RTOL))
    max_steps = _check_steps(options.get("max_steps", MAX_STEPS), "max_steps")
    refine = bool(options.get("refine", True))
    chunks = _check_chunks(options.get("chunks", DEFAULT_CHUNKS))
    resolve = options.get("resolve", True)
    if resolve != LEAST_STABLE:
        resolve = bool(resolve)
    helper = PeriodicSystem(lambda t: np.zeros((n, n)), T, check=False)
    all_edges = (0.0,) + helper._clean_edges(edges)

    sampler = BatchSampler(A_batch, n)
    if steps is None:  # each system's own step count: its result does not depend on the batch
        groups, nfev, probe = _integrate_each(sampler, T, n, method, rtol, max_steps, refine,
                                              all_edges, t0, harmonics)
    else:
        F, grid, Q, change, est, nfev, _probe = _integrate(
            sampler, T, n, None, method, steps, rtol, max_steps, refine, all_edges, t0, harmonics)
        groups = [(np.arange(Q.shape[0]), F, grid, Q, change, est)]
    P = sum(g[0].size for g in groups)
    # trace integral, independent of the method's own quadrature
    trace_all = np.full(P, np.nan)
    if steps is None and len(all_edges) == 1:
        t64, ok = _probe_trace(probe, T)
        trace_all[ok] = t64[ok]
    if np.isnan(trace_all).any():
        # 8-point Gauss-Legendre on TRACE_INTERVALS intervals split at the edges (exact to
        # round-off for the few harmonics of a blade's A)
        xg, wg = _gauss(8)
        tgrid = step_grid(T, TRACE_INTERVALS, all_edges, t0)
        a, b = tgrid[:-1], tgrid[1:]
        tq = ((0.5 * (a + b))[:, None] + (0.5 * (b - a))[:, None] * xg[None, :]).ravel()
        tr = np.trace(sampler(tq), axis1=-2, axis2=-1).reshape(P, a.size, xg.size)
        gauss = np.einsum("pkj,j,k->p", tr.real, wg, 0.5 * (b - a))
        trace_all = np.where(np.isnan(trace_all), gauss, trace_all)
        nfev += tq.size
    out: list = [None] * P
    rtol_check = max(CHECK_TOL, 10 * rtol)
    for idx, F, grid, Q, change, est in groups:
        trace_int = trace_all[idx]
        lam, V, used = _spectra(F, Q, schur, chunks, trace_int)
        with np.errstate(divide="ignore", invalid="ignore"):
            s0 = np.log(lam.astype(complex)) / T
        rule = None
        if resolve == LEAST_STABLE:
            # the two largest multipliers (the least-stable mode and, for a complex pair,
            # its conjugate) are resolved; the others keep the principal logarithm
            k = min(2, n)
            with np.errstate(all="ignore"):
                s_top, ms_top = _resolve(F, grid, V[..., :k], s0[..., :k], T)
            s_res = s0.copy()
            s_res[..., :k] = s_top
            ms_all = np.full(s0.shape + (n,), np.nan)
            ms_all[..., :k, :] = ms_top
            rule = RULE + f"; applied to the {k} largest multipliers only, the others principal"
        elif resolve:
            with np.errstate(all="ignore"):
                s_res, ms_all = _resolve(F, grid, V, s0, T)
        else:
            s_res, ms_all = s0, None
        elapsed = (time.perf_counter() - t_start) / max(P, 1)
        results = _finish_group(method=method, period=T, t0=t0, grid=grid, Q=Q, lam=lam, V=V,
                                used=used, trace_int=trace_int, change=change, estimate=est,
                                nfev=nfev, elapsed=elapsed, rtol_check=rtol_check,
                                resolved=(s_res, ms_all) if resolve else None, rule=rule)
        for i, p in enumerate(idx):
            out[p] = results[i]
    return out


_PRINCIPAL = "principal logarithm: Im s in (-pi/T, pi/T]"


@np.errstate(over="ignore", invalid="ignore", divide="ignore")
def _finish_group(*, method, period, t0, grid, Q, lam, V, used, trace_int, change, estimate,
                  nfev, elapsed, rtol_check, resolved, rule) -> list[FloquetResult]:
    """:func:`_finish` for the ``P`` results of one step count of :func:`floquet_batch`
    (``Q (P, n, n)``, ``lam (P, n)``, ...), the array work vectorized across them.

    Each result is what :func:`_finish` gives for it alone (no factors kept)."""
    P, n = lam.shape
    s0 = np.log(lam.astype(complex)) / period
    finite = np.all(np.isfinite(lam), axis=-1)
    Q_finite = np.all(np.isfinite(Q), axis=(-2, -1))
    if resolved is not None:
        s_res, ms_res = resolved
        s = np.where(finite[:, None], s_res, s0)
        ms = ms_res
    else:
        s, ms = s0, None
    # order: largest |lambda| first, then the positive (resolved) frequency first
    order = np.lexsort((-s.imag, -_magnitude_key(lam)), axis=-1)
    lam = np.take_along_axis(lam, order, axis=-1)
    s = np.take_along_axis(s, order, axis=-1)
    s0 = np.take_along_axis(s0, order, axis=-1)
    V = np.take_along_axis(V, order[:, None, :], axis=-1)
    if ms is not None:
        ms = np.take_along_axis(ms, order[:, :, None], axis=1)
    # det Q = prod(lambda_k): checking the multipliers themselves (also the tiny ones)
    logdet = np.sum(np.log(np.abs(lam)), axis=-1) if n else np.zeros(P)
    lres = np.where(np.isfinite(logdet), np.abs(logdet - trace_int), math.inf)
    bad_lres = lres > rtol_check * max(1.0, n)
    steps = grid.size - 1 if grid is not None else 0
    out = []
    # the per-result scalars as Python values at once (what float()/bool() of each gives)
    changes, estimates = np.asarray(change, float).tolist(), np.asarray(estimate, float).tolist()
    lres_l, trace_l = lres.tolist(), np.asarray(trace_int, float).tolist()
    finite_l, Q_finite_l, bad_l = finite.tolist(), Q_finite.tolist(), bad_lres.tolist()
    used_l = np.asarray(used, bool).tolist()
    for i in range(P):
        lam_i, s_i, s0_i = lam[i], s[i], s0[i]
        ch, est = _opt(changes[i]), _opt(estimates[i])
        problems = []
        if not finite_l[i] and Q_finite_l[i]:
            lam_i = np.where(np.isfinite(lam_i), lam_i, np.inf + 0j)  # unknown: never "stable"
            problems.append("the eigenvalues of the transition matrix could not be computed")
        if not Q_finite_l[i]:
            lam_i = np.full_like(lam_i, np.inf + 0j)
            s_i = s0_i = np.full_like(s_i, np.inf + 0j)
            problems.append(_OVERFLOW)
        elif est is not None and est > rtol_check:
            problems.append(f"estimated relative error of [Q] {est:.2e} (it changed by "
                            f"{ch:.2e} between the last two step counts); increase steps")
        if bad_l[i]:
            problems.append(f"Liouville residual |ln det Q - int tr A| = {lres_l[i]:.2e}")
        if problems:
            message = "; ".join(problems)
        elif est is not None:
            message = f"checks passed (error estimate {est:.1e}, Liouville {lres_l[i]:.1e})"
        else:
            message = f"checks passed (Liouville {lres_l[i]:.1e})"
        keep = resolved is not None and finite_l[i]
        out.append(FloquetResult(
            system=None, method=method, steps=steps, t0=t0, period=period, monodromy=Q[i],
            multipliers=lam_i, exponents=s_i, exponents_principal=s0_i, eigenvectors=V[i],
            exponent_rule=(rule or RULE) if keep else _PRINCIPAL, refinement_error=ch,
            error_estimate=est, liouville_residual=lres_l[i],
            trace_integral=trace_l[i], status=1 if problems else 0, message=message,
            nfev=nfev, elapsed=elapsed, used_schur=used_l[i],
            mode_mean_square=ms[i] if keep else None))
    return out


_OVERFLOW = ("the transition matrix overflowed (an entry beyond 1.8e308 or not a number): a "
             "disturbance grows by more than that in one period, so the spectral radius is "
             "reported as unbounded (inf)")
