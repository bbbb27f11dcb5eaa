"""Linear time-periodic systems ``x' = A(t) x`` with ``A(t + T) = A(t)``.

:class:`PeriodicSystem` wraps a callable ``A(t)`` with its period, samples it (one point or
many at once), checks what it can (square, finite, periodic) and carries the *step edges*:
instants inside the period where ``A`` has a kink or a jump (a reversed-flow boundary, say),
on which fixed-step integrators place a step boundary.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence

import numpy as np

from ..errors import InputError

__all__ = ["PeriodicSystem", "as_system"]



@functools.lru_cache(maxsize=8)
def _gauss(m: int):
    """Gauss-Legendre nodes and weights on [-1, 1] (computed once per order)."""
    x, w = np.polynomial.legendre.leggauss(m)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w

def check_harmonics(harmonics) -> int | None:
    """A declared harmonic bound: None or an integer >= 0."""
    if harmonics is None:
        return None
    if isinstance(harmonics, bool) or not isinstance(harmonics, (int, np.integer)) \
            or harmonics < 0:
        raise InputError("harmonics", harmonics, "None or an integer >= 0 (the highest "
                         "harmonic of A(t) the model can have)")
    return int(harmonics)


class PeriodicSystem:
    """A periodic coefficient matrix ``A(t)`` of period ``T``.

    Parameters
    ----------
    A : callable
        ``A(t) -> (n, n)`` array for a scalar ``t``; with ``vectorized=True``,
        ``A(t) -> (m, n, n)`` for a 1-D array ``t`` of length ``m``.
    period : float
        The period ``T > 0`` (``2 pi`` for a rotor in azimuth ``psi``).
    vectorized : bool
        Whether ``A`` accepts an array of times.
    edges : sequence of float, optional
        Instants where ``A`` is not smooth; reduced modulo ``period``.
    name : str, optional
        A label used in reprs and plots.
    check : bool
        Check squareness, finiteness and periodicity (``A(0) == A(T)``) on construction.
    harmonics : int, optional
        A bound the model guarantees: ``A(t)`` is a trigonometric polynomial of degree at
        most ``harmonics`` in ``2 pi t / T`` (exactly, or with higher harmonics below
        ``1e-13`` of the largest). The automatic first step guess then samples ``A`` at
        the fewest even points that resolve it without aliasing (16 up to 7 harmonics,
        32 up to 15) instead of 64 and takes the bound as the harmonic content instead
        of an FFT (never fewer steps); the results are the same to round-off. Leave it
        out when in doubt.

    Examples
    --------
    Damped Mathieu equation ``x'' + 0.1 x' + (1 - 0.4 cos 2t) x = 0``:

    >>> import numpy as np
    >>> import floquet_blade as fb
    >>> sys = fb.PeriodicSystem(lambda t: np.array([[0, 1], [-(1 - 0.4*np.cos(2*t)), -0.1]]), np.pi)
    >>> sys.n, sys(0.0).shape, sys(np.array([0.0, 1.0])).shape
    (2, (2, 2), (2, 2, 2))
    """

    def __init__(
        self,
        A: Callable,
        period: float,
        vectorized: bool = False,
        *,
        edges: Sequence[float] | None = None,
        name: str | None = None,
        check: bool = True,
        harmonics: int | None = None,
    ):
        if not callable(A):
            raise InputError("A", type(A).__name__, "a callable A(t) returning an (n, n) array")
        period = check_period(period)
        self._harmonics = check_harmonics(harmonics)
        self._A = A
        self._period = period
        self.vectorized = bool(vectorized)
        self.name = name
        a0 = self._one(0.0)
        self._n = a0.shape[0]
        self._edges = self._clean_edges(edges)
        if check:
            aT = self._one(period)
            scale = max(np.max(np.abs(a0)), 1e-300)
            if np.max(np.abs(aT - a0)) > 1e-7 * scale + 1e-300:
                raise InputError(
                    "A", f"A(0) != A(period = {period:g}) (max difference "
                    f"{np.max(np.abs(aT - a0)):.3g})", "A(t) must be periodic with the given period")
            if self.vectorized:
                s = self.sample(np.array([0.0, 0.5 * period]))
                if not np.allclose(s[0], a0, rtol=1e-12, atol=1e-300):
                    raise InputError("A", "A(t_array)[0] != A(t_array[0])",
                                     "a vectorized A must return A at each time of the array")

    # -- basic properties ---------------------------------------------------------------
    @property
    def A(self) -> Callable:
        """The callable ``A(t)``."""
        return self._A

    @property
    def period(self) -> float:
        """The period ``T``."""
        return self._period

    @property
    def n(self) -> int:
        """Number of states."""
        return self._n

    @property
    def harmonics(self) -> int | None:
        """The model's bound on the harmonic degree of ``A`` (None: unknown)."""
        return self._harmonics

    @property
    def edges(self) -> tuple[float, ...]:
        """Kink/jump instants in ``[0, period)`` on which steps are placed.

        An edge at ``0`` matters when the integration starts elsewhere (``t0 != 0``)."""
        return self._edges

    def __repr__(self) -> str:
        if not hasattr(self, "_edges"):  # construction failed part-way (shown in tracebacks)
            return "<PeriodicSystem (incomplete)>"
        nm = f" {self.name!r}" if self.name else ""
        return f"<PeriodicSystem{nm} n={self.n} period={self.period:g} edges={len(self.edges)}>"

    # -- sampling -------------------------------------------------------------------------
    def _clean_edges(self, edges) -> tuple[float, ...]:
        if edges is None:
            return ()
        e = np.asarray(edges, dtype=float).ravel()
        if not np.all(np.isfinite(e)):
            raise InputError("edges", list(e), "finite instants")
        e = np.mod(e, self._period)
        tol = 1e-12 * self._period
        e = np.where(e >= self._period - tol, 0.0, e)  # t = T is the edge t = 0
        e = np.unique(e)
        if e.size > 1:
            keep = np.concatenate([[True], np.diff(e) > tol])
            e = e[keep]
        return tuple(float(x) for x in e)

    def _validate(self, a: np.ndarray, t) -> np.ndarray:
        if not np.all(np.isfinite(a)):
            bad = np.argwhere(~np.isfinite(a))[0]
            raise InputError("A", f"non-finite entry at index {tuple(int(i) for i in bad)} "
                             f"(t = {t})", "A(t) must be finite for every t")
        return a

    def _one(self, t: float) -> np.ndarray:
        try:
            if self.vectorized:
                a = np.asarray(self._A(np.array([float(t)])))
                if a.ndim == 3 and a.shape[0] == 1:
                    a = a[0]
            else:
                a = np.asarray(self._A(float(t)))
        except InputError:
            raise
        except Exception as exc:  # report the user's callable failing, with context
            raise InputError("A", f"A({t}) raised {type(exc).__name__}: {exc}",
                             "a callable returning an (n, n) array") from exc
        if a.ndim != 2 or a.shape[0] != a.shape[1] or a.shape[0] == 0:
            raise InputError("A", f"array of shape {a.shape} at t = {t}", "a square (n, n) matrix")
        if not np.issubdtype(a.dtype, np.number):
            raise InputError("A", f"dtype {a.dtype}", "a numeric matrix")
        return self._validate(a.astype(np.result_type(a.dtype, float), copy=False), t)

    def sample(self, t) -> np.ndarray:
        """``A`` at each time of the 1-D array ``t``: shape ``(m, n, n)``."""
        t = np.asarray(t, dtype=float).ravel()
        if self.vectorized:
            a = np.asarray(self._A(t))
            if a.shape != (t.size, self.n, self.n):
                raise InputError("A", f"A(t_array) of shape {a.shape}",
                                 f"a vectorized A must return shape ({t.size}, {self.n}, {self.n})")
            return self._validate(a.astype(np.result_type(a.dtype, float), copy=False), "array")
        out = np.empty((t.size, self.n, self.n), dtype=np.result_type(self._one(0.0).dtype, float))
        for k, tk in enumerate(t):
            a = self._one(tk) if k == 0 else np.asarray(self._A(float(tk)))
            if a.shape != (self.n, self.n):
                raise InputError("A", f"array of shape {a.shape} at t = {tk}",
                                 f"the same ({self.n}, {self.n}) shape at every t")
            out[k] = a
        return self._validate(out, "array")

    def __call__(self, t):
        """``A(t)``: ``(n, n)`` for a scalar ``t``, ``(m, n, n)`` for a 1-D array."""
        if np.ndim(t) == 0:
            return self._one(float(t))
        return self.sample(t)

    def trace_integral(self, t0: float = 0.0, nodes_per_interval: int = 8,
                       intervals: int = 16, edges: Sequence[float] | None = None) -> float:
        """``int_{t0}^{t0+T} tr A(t) dt`` by composite Gauss-Legendre quadrature split at the
        edges (the system's own, or ``edges`` when given)."""
        grid = step_grid(self.period, intervals, self.edges if edges is None else tuple(edges),
                         t0)
        x, w = _gauss(int(nodes_per_interval))
        a, b = grid[:-1], grid[1:]
        t = (0.5 * (a + b))[:, None] + (0.5 * (b - a))[:, None] * x[None, :]
        tr = np.trace(self.sample(t.ravel()), axis1=1, axis2=2).reshape(t.shape)
        return float(np.sum(tr.real * w[None, :] * (0.5 * (b - a))[:, None]))


def _finite_real(value) -> float | None:
    """``value`` as a finite float, or None (text and bools are not numbers here)."""
    if isinstance(value, (str, bytes, bool)):
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def check_period(period) -> float:
    """``period`` as a float, or :class:`InputError` unless it is positive and finite."""
    T = _finite_real(period)
    if T is None or not T > 0:
        raise InputError("period", period, "a positive finite number")
    return T


def check_t0(t0) -> float:
    """``t0`` as a float, or :class:`InputError` unless it is a finite real number."""
    x = _finite_real(t0)
    if x is None:
        raise InputError("t0", t0, "a finite real number (the start of the period)")
    return x


def step_grid(period: float, steps: int, edges: Sequence[float] = (), t0: float = 0.0) -> np.ndarray:
    """Step boundaries over ``[t0, t0 + period]``: ``steps`` steps, none straddling an edge.

    With edges, the sub-intervals between them receive steps in proportion to their length
    (at least one each), so the total may exceed ``steps`` by the number of edges.
    """
    if not edges:
        return t0 + period * np.arange(steps + 1) / steps
    rel = np.sort(np.mod(np.asarray(edges, float) - t0, period))
    rel = rel[(rel > 1e-12 * period) & (rel < period * (1 - 1e-12))]
    cuts = np.concatenate([[0.0], rel, [period]])
    lengths = np.diff(cuts)
    counts = np.maximum(1, np.round(steps * lengths / period).astype(int))
    pieces = [cuts[i] + lengths[i] * np.arange(counts[i]) / counts[i] for i in range(len(lengths))]
    return t0 + np.concatenate(pieces + [[period]])


def as_system(A, period=None, **kwargs) -> PeriodicSystem:
    """``A`` if it is a :class:`PeriodicSystem`, else ``PeriodicSystem(A, period, **kwargs)``."""
    if isinstance(A, PeriodicSystem):
        if period is not None and not math.isclose(float(period), A.period, rel_tol=1e-12):
            raise InputError("period", period, f"the system's own period {A.period} (or None)")
        return A
    if period is None:
        raise InputError("period", None, "a positive number when A is a callable")
    return PeriodicSystem(A, period, **kwargs)
