"""Blade systems of many parameter points sampled together, for the sweeps.

:func:`build_batch` checks that the points share the structure and ``mu`` and builds one
assembler (:mod:`.system`) whose ``A_batch(psi)`` returns every point's ``A(psi)``.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Callable, Iterator, Mapping, Sequence

import numpy as np

from ..case.data import Case
from ..errors import InputError
from .system import TWO_PI, _Assembler, _structure

__all__ = ["build_batch", "BladeBatch"]


@dataclass(frozen=True, eq=False)
class BladeBatch:
    """``P`` blade systems sampled together, for :func:`floquet_blade.floquet_batch`.

    Unpacks as ``A_batch, n, edges`` (the contract of ``docs/development.md``).

    Attributes
    ----------
    A_batch : callable
        ``A_batch(psi: (m,)) -> (P, m, n, n)``.
    n : int
        States per system (``2 x`` generalized coordinates).
    edges : tuple of float
        Reversed-flow edge azimuths (common: the points share ``mu``).
    kinds, labels : tuple of str
        Of the generalized coordinates (the states are ``[q, dq/dpsi]``).
    period : float
        ``2 pi``.
    cases : tuple of Case
        The case of each point.
    points : tuple of dict
        The points as given.
    steps : int or None
        Step count to use with :meth:`floquet` (``None``: automatic).
    omega : float
        Rotor speed (rad/s).
    """

    A_batch: Callable[[np.ndarray], np.ndarray]
    n: int
    edges: tuple[float, ...]
    kinds: tuple[str, ...]
    labels: tuple[str, ...]
    period: float
    cases: tuple[Case, ...]
    points: tuple[dict, ...]
    steps: int | None
    omega: float

    def __iter__(self) -> Iterator[Any]:
        return iter((self.A_batch, self.n, self.edges))

    def __len__(self) -> int:
        return len(self.cases)

    def floquet(self, method: str | None = None, **options: Any) -> list:
        """Floquet results of every point (``fb.floquet_batch``; ``method=None``: its default)."""
        from ..engine.floquet import floquet_batch

        options.setdefault("steps", self.steps)
        if method is not None:
            options["method"] = method
        return floquet_batch(self.A_batch, self.period, n=self.n, edges=self.edges, **options)


_STRUCTURAL_TABLES = ("rotor", "blade", "model")


def build_batch(case: Case, points: Sequence[Mapping[str, Any]], *, steps: int | None = None,
                structure=None, gauss_points: int | None = None) -> BladeBatch:
    """Blade systems for a list of parameter points sharing structure and ``mu``.

    Parameters
    ----------
    case : Case
        The base case.
    points : sequence of dict
        Case parameters per point (``{"kappa": 0.45}``, ``{"mu": 0.3, "kappa": 0.5}``,
        ``{"rho": 1.0}``...). All points must give the same structure (``[rotor]``,
        ``[blade]``, ``[model]``) and the same ``mu``; the structure and the spanwise shape
        sampling are done once, and points differing only in ``kappa``/``x_ea`` share one
        aerodynamic quadrature. A spanwise ``"blade.x_ea"`` may differ between points (it
        is aerodynamic data); each table gets its own quadrature.
    steps : int, optional
        Step count used by :meth:`BladeBatch.floquet`.
    structure : GeneralizedStructure-like, optional
        Default ``fb.generalized(case)`` (of the first point).
    gauss_points : int, optional
        Spanwise Gauss points per interval.

    Returns
    -------
    BladeBatch

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> from floquet_blade.case.data import Case, Rotor, BladeProperties, Aero
    >>> case = Case(name="flap", rotor=Rotor(radius=2.0, hinge_offset=0.0, omega=10.0),
    ...             blade=BladeProperties(mass=3.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.1),
    ...             aero=Aero(rho=1.0, lift_slope=6.0, kappa=0.5, noncirculatory=False))
    >>> flap = SimpleNamespace(M=[[8.0]], C=[[0.0]], K=[[800.0]], kinds=("bending",),
    ...                        labels=("B1",),
    ...                        shapes=lambda r: (r[None], np.ones((1, r.size)), 0 * r[None]))
    >>> batch = build_batch(case, [{"mu": 0.3, "rho": 1.0}, {"mu": 0.3, "rho": 0.5}],
    ...                     structure=flap)
    >>> A_batch, n, edges = batch
    >>> A_batch(np.array([0.0, 1.0])).shape, n
    ((2, 2, 2, 2), 2)
    """
    if isinstance(points, Mapping) or not isinstance(points, Sequence) or len(points) == 0:
        raise InputError("points", points, "a non-empty list of dicts of case parameters")
    cases = []
    for k, p in enumerate(points):
        if not isinstance(p, Mapping):
            raise InputError(f"points[{k}]", p, "a dict of case parameters, e.g. {'kappa': 0.5}")
        cases.append(case.with_(**dict(p)) if p else case)
    first = cases[0]

    def part(c: Case, t: str):
        # the elastic axis is aerodynamic data: blade.x_ea does not change the structure
        return dataclasses.replace(c.blade, x_ea=None) if t == "blade" else getattr(c, t)

    first_parts = {t: part(first, t) for t in _STRUCTURAL_TABLES}
    for k, c in enumerate(cases[1:], start=1):
        for t in _STRUCTURAL_TABLES:
            if getattr(c, t) is not getattr(first, t) and part(c, t) != first_parts[t]:
                raise InputError(f"points[{k}]", dict(points[k]),
                                 f"every point must share the structure: [{t}] differs from "
                                 f"points[0]; group points by structure (see sweep.py)")
        if c.mu != first.mu:
            raise InputError(f"points[{k}]", dict(points[k]),
                             f"every point must share mu (points[0] has mu = {first.mu})")
    if steps is not None and (isinstance(steps, bool) or not isinstance(steps, (int, np.integer))
                              or steps < 1):
        raise InputError("steps", steps, "a positive integer or None")
    structure = _structure(first, structure)
    asm = _Assembler(cases, structure, gauss_points=gauss_points)
    return BladeBatch(A_batch=asm, n=asm.states, edges=asm.edges,
                      kinds=tuple(structure.kinds), labels=tuple(structure.labels),
                      period=TWO_PI, cases=tuple(cases), points=tuple(dict(p) for p in points),
                      steps=steps, omega=first.rotor.omega)
