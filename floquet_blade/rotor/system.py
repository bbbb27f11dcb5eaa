"""The blade's periodic system ``x' = A(psi) x`` (one point, or many sharing a structure).

``docs/model.md`` section 5: the generalized structure (``fb.generalized(case)``: ``M_s, C_s, K_s``
in physical time ``t``) and the periodic aerodynamics (:mod:`floquet_blade.aero.matrices`:
``M_a, C_a(psi), K_a(psi)``) give::

    (M_s + M_a) q_tt + (C_s + C_a(psi)) q_t + (K_s + K_a(psi)) q = 0

With ``d/dt = Omega d/dpsi`` and the state ``x = [q, dq/dpsi]`` (the generalized
coordinates in the order of ``GeneralizedStructure.labels``, bending ``B1, B2, ...`` then
torsion ``T1, ...``, followed by their azimuth rates) this is ``x' = A(psi) x`` with::

    A(psi) = [[0, I], [-M^-1 K(psi) / Omega^2, -M^-1 C(psi) / Omega]],   M = M_s + M_a

periodic with period ``2 pi`` in ``psi``. Exponents of ``A`` are per unit azimuth, i.e. in
units of ``Omega`` ("per rev" in the rotorcraft sense; multiply by ``Omega`` for rad/s).

The imaginary parts of the Floquet exponents are resolved by the engine
(:func:`floquet_blade.engine.floquet`) with the dominant-harmonic rule: the periodic part of each
Floquet mode has its largest harmonic at zero frequency. In hover this returns the
constant-coefficient eigenvalues exactly.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Sequence

import numpy as np

from ..engine import kernels
from ..aero.matrices import AeroModel
from ..aero.inputs import boundary_crossings, reversed_flow_edges, resolve_case
from ..case.data import Case
from ..errors import CaseError

__all__ = ["build_system", "TWO_PI", "KINDS"]

TWO_PI = 2.0 * np.pi
KINDS = ("bending", "torsion", "lag")


def _structure(case: Case, structure):
    if structure is not None:
        return structure
    from ..structure import generalized

    return generalized(case)


# ---------------------------------------------------------------------------------------
# A(psi) for one or many points sharing the structure and mu
# ---------------------------------------------------------------------------------------
class _Assembler:
    """``A(psi)`` of ``P`` systems that share structure and ``mu`` (aero may differ)."""

    def __init__(self, cases: Sequence[Case], structure, *, gauss_points: int | None = None):
        base = cases[0]
        #: per case, what the lag coordinates add (in-plane aerodynamics about the
        #: equilibrium, Coriolis, lag damper: rotor/elastic_lag.py); None without lag
        self.lag = None
        if "lag" in tuple(structure.kinds):
            from .elastic_lag import lag_terms

            self.lag = [lag_terms(c, structure, gauss_points=gauss_points) for c in cases]
        self.cases = tuple(cases)
        self.structure = structure
        self.mu = base.mu
        self.omega = base.rotor.omega
        self.n = len(structure.kinds)
        self.Ms = np.asarray(structure.M, dtype=float)
        self.Cs = np.asarray(structure.C, dtype=float)
        self.Ks = np.asarray(structure.K, dtype=float)
        # group the points by their aerodynamic data apart from a scalar elastic axis and the
        # centres (their weights are AeroModel.powers); whether kappa is given changes the
        # tables (the centres move with the EA), and a spanwise blade.x_ea enters the
        # quadrature, so each table is its own group
        groups: dict[Any, list[int]] = {}
        for i, c in enumerate(cases):
            key = (dataclasses.replace(c.aero, kappa=None, x_ea=None, x_ac=None, x_cp_rev=None),
                   c.aero.kappa is None, c.blade.x_ea)
            groups.setdefault(key, []).append(i)
        self.groups = []
        for idx in groups.values():
            model = AeroModel(cases[idx[0]], structure, gauss_points=gauss_points)
            pw = np.stack([model.powers(None if c.spanwise_ea else c.x_ea, c.aero)
                           for c in (cases[i] for i in idx)])               # (Pg, 7)
            M = self.Ms + np.einsum("pk,kij->pij", pw[:, :3], model.mass_poly())
            try:
                Minv = np.linalg.inv(M)
            except np.linalg.LinAlgError:
                raise CaseError("blade.x_theta", cases[idx[0]].blade.x_theta,
                                "the blade's generalized mass matrix is singular "
                                "(see fb.critical_eccentricity)") from None
            self.groups.append((np.array(idx), model, pw, Minv))
        edges = reversed_flow_edges(base)
        if self.lag is not None and getattr(structure, "fem", None) is not None:
            # the in-plane loads' spanwise quadrature splits the element holding the
            # reversed-flow boundary: A(psi) has a kink where the boundary passes a node
            # (docs/lag.md section 12)
            edges = np.union1d(edges, boundary_crossings(base, structure.fem.nodes))
        self.edges = tuple(float(x) for x in edges)
        #: state count: ``2 n`` plus the lag damper's internal states
        self.states = 2 * self.n + (self.lag[0].states if self.lag else 0)
        #: names of the states (``B1, .., B1', .., a1, ..``)
        labels = tuple(structure.labels)
        self.state_labels = (labels + tuple(f"{x}'" for x in labels)
                             + (self.lag[0].labels if self.lag else ()))
        self._last: tuple[bytes, np.ndarray] | None = None

    def __call__(self, psi: np.ndarray, select=None) -> np.ndarray:
        """``A(psi)`` of every point ``(P, m, S, S)``, or of the points ``select``
        (ascending indices) alone: each point's rows are computed on their own (the same
        bits either way), so the engine samples only the points still refining their step
        counts (:class:`~floquet_blade.engine.evaluate.BatchSampler`)."""
        psi = np.asarray(psi, dtype=float).ravel()
        sel = None if select is None else np.asarray(select, dtype=int)
        key = (psi.tobytes(), None if sel is None else sel.tobytes())
        if self._last is not None and self._last[0] == key:
            return self._last[1]
        n, Om = self.n, self.omega
        out = None
        # [K / Om^2, C / Om] side by side: one product with M^-1 gives the lower block row
        scale = np.concatenate([np.full(n, -1.0 / Om ** 2), np.full(n, -1.0 / Om)])
        KC0 = np.concatenate([self.Ks, self.Cs], axis=-1) * scale
        whole = len(self.groups) == 1 and sel is None
        P = len(self.cases) if sel is None else sel.size
        for idx, model, pw, Minv in self.groups:
            if sel is not None:
                keep = np.isin(idx, sel)
                if not keep.any():
                    continue
                idx, pw, Minv = idx[keep], pw[keep], Minv[keep]
            Cp, Kp = model.periodic_poly(self.mu, psi)  # (7, m, n, n): AeroModel.powers
            KCp = np.concatenate([Kp, Cp], axis=-1) * scale        # (7, m, n, 2n)
            # a sum of products per entry (einsum, not BLAS): each point's matrices are then
            # bitwise the same whatever batch it is computed in
            KC = np.einsum("pk,kmij->pmij", pw, KCp)
            KC += KC0
            if self.lag is not None:
                for p, i in enumerate(idx):
                    Cx, Kx = self.lag[i].at(psi)
                    KC[p] += np.concatenate([Kx, Cx], axis=-1) * scale
            A = _first_order(Minv, KC)  # [[0, I], [M^-1 [K, C]]]
            if self.lag is not None and self.lag[0].states:
                from .elastic_lag import extend

                A = np.stack([extend(A[p], Minv[p], self.lag[i], Om) for p, i in enumerate(idx)])
            if whole:  # the common case
                out = A
            else:
                if out is None:
                    out = np.empty((P, psi.size) + A.shape[-2:])
                out[idx if sel is None else np.searchsorted(sel, idx)] = A
        out.setflags(write=False)  # shared with the cache: read-only, never copied
        self._last = (key, out)
        return out


def _first_order(Minv: np.ndarray, KC: np.ndarray) -> np.ndarray:
    """``[[0, I], [Minv[p] @ KC[p, m]]]``: compiled (``kernels.first_order``, no BLAS:
    threads of one process do not contend) when the kernels are on, else numpy."""
    n = Minv.shape[-1]
    if kernels.enabled(2 * n):
        return kernels.first_order(Minv, KC)
    out = np.empty(KC.shape[:2] + (2 * n, 2 * n))
    out[:, :, :n, :] = 0.0
    out[:, :, :n, n:] = np.eye(n)
    np.matmul(Minv[:, None], KC, out=out[:, :, n:, :])
    return out


def build_system(case: Case, mu: float | None = None, kappa: float | None = None, *,
                 structure=None, gauss_points: int | None = None):
    """The blade's periodic system ``x' = A(psi) x`` (period ``2 pi``), ``x = [q, dq/dpsi]``.

    Parameters
    ----------
    case : Case
        The blade case (its model settings choose elements, modes, basis, formulation).
    mu, kappa : float, optional
        Overrides of the case's advance ratio and ``kappa``, validated like the case file.
    structure : GeneralizedStructure-like, optional
        Default ``fb.generalized(case)``.
    gauss_points : int, optional
        Spanwise Gauss points per interval of the aerodynamic integrals.

    Returns
    -------
    PeriodicSystem
        Vectorized over ``psi``; its ``edges`` are the reversed-flow edge azimuths. The
        first ``n`` states are the generalized coordinates in the order of
        ``structure.labels``, the next ``n`` their derivatives with respect to ``psi``.

    Examples
    --------
    A rigid flap in hover without reversed flow: ``A = [[0, 1], [-1, -gamma/8]]``.

    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> from floquet_blade.case.data import Case, Rotor, BladeProperties, Aero
    >>> case = Case(name="flap", rotor=Rotor(radius=2.0, hinge_offset=0.0, omega=10.0),
    ...             blade=BladeProperties(mass=3.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.1),
    ...             aero=Aero(rho=1.0, lift_slope=6.0, kappa=0.5, noncirculatory=False))
    >>> I_b = 3.0 * 2.0**3 / 3
    >>> flap = SimpleNamespace(M=[[I_b]], C=[[0.0]], K=[[I_b * 100.0]], kinds=("bending",),
    ...                        labels=("B1",),
    ...                        shapes=lambda r: (r[None], np.ones((1, r.size)), 0 * r[None]))
    >>> sys = build_system(case, mu=0.0, structure=flap)
    >>> sys(0.0)                          # gamma = rho a c R^4 / I_b = 1.2
    array([[ 0.  ,  1.  ],
           [-1.  , -0.15]])
    """
    if structure is None and getattr(case, "model", None) is not None and case.model.blade == "rigid":
        _structure(case, None)  # the FE's error names what a rigid blade lacks (and build_rotor)
    case = resolve_case(case, mu=mu, kappa=kappa)
    if structure is None:  # an elastic lag blade on flight.C_T: its trimmed operating point
        from .elastic_lag_trim import trimmed_case

        case = trimmed_case(case, gauss_points=gauss_points)
    structure = _structure(case, structure)
    asm = _Assembler([case], structure, gauss_points=gauss_points)
    return _system(asm, case)


def _system(asm: _Assembler, case: Case):
    from ..engine.periodic import PeriodicSystem

    def A(psi):
        scalar = np.ndim(psi) == 0
        a = asm(np.atleast_1d(psi))[0]
        return a[0] if scalar else a

    return PeriodicSystem(A, TWO_PI, vectorized=True, edges=asm.edges, name=case.name)


