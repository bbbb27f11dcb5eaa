"""Evaluating a system's matrix: the checks shared by the frozen-azimuth, time-domain and
python-control front ends and the batch engine (one job: turn ``sys`` and ``t`` into
checked matrices)."""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

import numpy as np

from ..errors import InputError


class BatchSampler:
    """``A_batch(t) -> (P, m, n, n)`` sampled with its checks (shape, finite entries).

    :meth:`subset` gives the sampler of some of the ``P`` systems. When ``A_batch`` takes
    a keyword ``select`` (``A_batch(t, select=idx)``: the systems ``idx``, ascending
    indices into the batch, alone, bit for bit the rows ``A_batch(t)[idx]``), a subset is
    sampled alone; otherwise the whole batch is sampled and the rows kept. A batch that
    assembles its systems one by one (a rotor in air resonance, a map of a user's factory)
    then costs what the systems still integrating cost, not what the whole batch does.

    Examples
    --------
    >>> import numpy as np
    >>> c = np.array([0.0, 1.0, 2.0])
    >>> def A(t, select=None):
    ...     cc = c if select is None else c[select]
    ...     return np.broadcast_to(-cc[:, None, None, None], (cc.size, t.size, 1, 1))
    >>> s = BatchSampler(A, 1)
    >>> s(np.zeros(2)).shape, s.selects, float(s.subset(np.array([2]))(np.zeros(1))[0, 0, 0, 0])
    ((3, 2, 1, 1), True, -2.0)
    """

    def __init__(self, A_batch: Callable, n: int, select: np.ndarray | None = None,
                 selects: bool | None = None):
        self.A_batch, self.n, self.select = A_batch, int(n), select
        self.selects = _takes_select(A_batch) if selects is None else selects

    def __call__(self, t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, float)
        if self.select is not None and self.selects:
            a = np.asarray(self.A_batch(t, select=self.select))
        else:
            a = np.asarray(self.A_batch(t))
        P = None if self.select is None or not self.selects else self.select.size
        if a.ndim != 4 or a.shape[1:] != (t.size, self.n, self.n) or (P is not None
                                                                       and a.shape[0] != P):
            raise InputError("A_batch", f"array of shape {a.shape}",
                             f"shape ({'P' if P is None else P}, {t.size}, {self.n}, {self.n})")
        if self.select is not None and not self.selects:
            a = a[self.select]
        if not np.all(np.isfinite(a)):
            raise InputError("A_batch", "non-finite entries", "finite A for every system and t")
        return a

    def subset(self, sel: np.ndarray) -> "BatchSampler":
        """The sampler of the systems ``sel`` (ascending indices into this sampler's)."""
        sel = np.asarray(sel, dtype=int)
        full = sel if self.select is None else self.select[sel]
        return BatchSampler(self.A_batch, self.n, full, self.selects)


def _takes_select(fn: Callable) -> bool:
    """Whether ``fn`` takes a keyword ``select``."""
    try:
        params = inspect.signature(fn).parameters
    except (TypeError, ValueError):
        return False
    p = params.get("select")
    return p is not None and p.kind in (p.KEYWORD_ONLY, p.POSITIONAL_OR_KEYWORD)

def _system_period(sys: Any) -> float | None:
    """The period of ``sys`` if it has one (a PeriodicSystem), else ``None``."""
    period = getattr(sys, "period", None)
    if period is None:
        return None
    return float(period)


def _check_matrix(A: Any, t: float, n: int | None = None) -> np.ndarray:
    """``A`` evaluated at ``t`` as a finite square float/complex array, or InputError."""
    try:
        M = np.asarray(A)
    except Exception:  # pragma: no cover - exotic objects
        raise InputError("A", f"<{type(A).__name__} at t={t!r}>", "A(t) must return a square array") from None
    if M.dtype == object or not (np.issubdtype(M.dtype, np.number) or M.dtype == bool):
        raise InputError("A", f"<{M.dtype} array at t={t!r}>", "A(t) must return a numeric square array")
    if M.ndim != 2 or M.shape[0] != M.shape[1] or M.shape[0] == 0:
        raise InputError("A", f"<array of shape {M.shape} at t={t!r}>", "A(t) must return a square (n, n) array")
    if n is not None and M.shape[0] != n:
        raise InputError("A", f"<array of shape {M.shape} at t={t!r}>", f"A(t) must return an ({n}, {n}) array")
    if not np.all(np.isfinite(M)):
        raise InputError("A", f"<non-finite entries at t={t!r}>", "A(t) must be finite")
    return M.astype(complex if np.iscomplexobj(M) else float)


def _eval_one(sys: Any, t: float) -> np.ndarray:
    """``A(t)`` for one scalar ``t`` from a PeriodicSystem or a plain callable."""
    if not callable(sys):
        raise InputError("sys", f"<{type(sys).__name__}>", "a PeriodicSystem or a callable A(t) -> (n, n)")
    n = getattr(sys, "n", None)
    return _check_matrix(sys(float(t)), float(t), n)


def _eval_many(sys: Any, t: np.ndarray) -> np.ndarray:
    """``A`` at every ``t`` as an ``(m, n, n)`` array.

    A PeriodicSystem (anything with ``period`` and ``n``) is sampled in one vectorized call;
    a plain callable is called once per ``t``.
    """
    if not callable(sys):
        raise InputError("sys", f"<{type(sys).__name__}>", "a PeriodicSystem or a callable A(t) -> (n, n)")
    n = getattr(sys, "n", None)
    if n is not None and getattr(sys, "period", None) is not None and t.size > 0:
        out = np.asarray(sys(t))
        if out.ndim == 3 and out.shape == (t.size, n, n):
            if not np.all(np.isfinite(out)):
                bad = int(np.argmax(~np.all(np.isfinite(out), axis=(1, 2))))
                raise InputError("A", f"<non-finite entries at t={float(t[bad])!r}>", "A(t) must be finite")
            return out
    return np.stack([_eval_one(sys, ti) for ti in t]) if t.size else np.empty((0, 0, 0))


def _check_times(t: Any, field: str = "t") -> np.ndarray:
    try:
        arr = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise InputError(field, t, "real numbers (a scalar or a 1-D array)") from None
    if arr.ndim > 1:
        raise InputError(field, f"<array of shape {arr.shape}>", "a scalar or a 1-D array")
    arr = np.atleast_1d(arr)
    if arr.size == 0:
        raise InputError(field, t, "at least one time")
    if not np.all(np.isfinite(arr)):
        raise InputError(field, t, "finite times")
    return arr
