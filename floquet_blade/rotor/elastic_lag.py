"""The elastic blade in flap, lag and torsion: equilibrium, and what lag adds to ``A(psi)``.

``docs/lag.md`` section 12. A case with ``model.lag_modes >= 1`` has in-plane coordinates
``L1, ...`` beside the bending and torsion ones (``fb.generalized(case)``). Its perturbation
equations about the steady deflection ``q_0`` are::

    M q_tt + (C_s + C_a(psi) + C_l + G(q_0) + E phi phi^T) q_t
           + (K_s + K_a(psi) + K_l + D phi phi^T) q + phi C_d a = 0
    a_t = A_d a + B_d phi^T q

with ``C_a, K_a`` the flap-torsion aerodynamics (:mod:`floquet_blade.aero.matrices`),
``C_l, K_l`` the in-plane and flap-lag aerodynamic terms about the operating point
(:mod:`floquet_blade.aero.lag`), ``G(q_0)`` the Coriolis flap-lag coupling about the steady
deflection (:meth:`GeneralizedStructure.coriolis`), and the lag damper's state space
(:class:`~floquet_blade.rotor.dampers.DamperStateSpace`: ``a' = A_d a + B_d zeta``,
``M_d = C_d a + D zeta + E zetadot``) acting on the hinge angle ``zeta = phi^T q``,
``phi_i = dg_i(e_l)`` (:attr:`GeneralizedStructure.lag_hinge_angle`): its moment loads
coordinate ``i`` with ``-M_d phi_i``. The state is ``x = [q, dq/dpsi, a]``.

**Equilibrium (hover).** With ``mu = 0`` and no cyclic pitch the steady deflection is
constant: the section loads at ``q = 0`` (pitch ``theta_0 + twist(r)``, inflow
``U_P = lambda Omega R``) are linear in ``q`` (``F_z`` and ``F_x`` are linear in the pitch at
a fixed ``U_P``), so ``q_0`` solves ``(K_s + K_a + K_l(0) + K*(0) phi phi^T) q_0 = Q_0``
exactly (``K*(0)`` the damper's static stiffness; the geometric terms quadratic in ``q_0``,
the kinematic ``Omega v_0 w_0'`` downwash, are of higher order and dropped). Then the
perturbation is linearized about ``theta_op = theta_0 + twist + th . q_0`` and ``w_0'``. The
inflow is ``flight.inflow``, or with neither ``inflow`` nor ``C_T`` the uniform momentum
inflow of the blade's own thrust (``lambda = sqrt(C_T / 2)``; ``C_T`` is affine in
``lambda``, so this is a quadratic, solved exactly). Forward flight (a periodic
equilibrium) and the thrust trim on ``flight.C_T`` are not implemented for the elastic
blade: the case is refused with the key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..aero.lag import LagAero, OperatingPoint
from ..aero.matrices import AeroModel
from ..case.data import Case
from ..errors import CaseError
from .dampers import DamperStateSpace, damper

__all__ = ["ElasticLagEquilibrium", "elastic_lag_equilibrium", "LagTerms", "lag_terms"]


@dataclass(frozen=True, eq=False)
class ElasticLagEquilibrium:
    """The steady deflection of an elastic blade with lag coordinates (hover).

    Attributes
    ----------
    case : Case
    q0 : ndarray ``(n,)``
        Steady generalized coordinates (order of ``labels``).
    labels : tuple of str
    inflow : float
        Uniform inflow ratio ``lambda`` used.
    inflow_source : str
        ``"flight.inflow"`` or ``"momentum"`` (of the blade's own thrust).
    C_T : float
        Thrust coefficient ``N_b int F_z dr / (rho pi R^2 (Omega R)^2)`` at the equilibrium.
    residual : float
        ``|K q_0 - Q_0| / |Q_0|`` of the linear solve.
    """

    case: Case
    q0: np.ndarray
    labels: tuple
    inflow: float
    inflow_source: str
    C_T: float
    residual: float
    hinge_angle: float = field(default=0.0)

    def table(self) -> str:
        """The steady coordinates, the lag hinge angle and the thrust."""
        lines = [f"{self.case.name}: elastic blade equilibrium (hover), lambda = "
                 f"{self.inflow:.6g} ({self.inflow_source}), C_T = {self.C_T:.6g}",
                 *(f"  {lab:>4} = {v:+.6e}" for lab, v in zip(self.labels, self.q0)),
                 f"  lag hinge angle zeta_0 = {self.hinge_angle:+.6e} rad "
                 f"(linear solve residual {self.residual:.2e})"]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def _check_supported(case: Case) -> None:
    fl = case.flight
    if case.mu != 0.0:
        raise CaseError("flight.mu", case.mu,
                        "0 (hover) for an elastic blade with lag modes (model.lag_modes > 0): "
                        "its periodic equilibrium in forward flight is not implemented yet "
                        "(lag_modes = 0 for the flap-torsion blade in forward flight, or the "
                        "rigid flap-lag blade, [model] blade = \"rigid\")")
    for k in ("theta_1c", "theta_1s"):
        if float(getattr(fl, k, 0.0) or 0.0) != 0.0:
            raise CaseError(f"flight.{k}", getattr(fl, k),
                            "0 for an elastic blade with lag modes: cyclic pitch makes the "
                            "equilibrium periodic, which is not implemented for it yet")
    if getattr(fl, "C_T", None) is not None:
        raise CaseError("flight.C_T", fl.C_T,
                        "not available for an elastic blade with lag modes (no thrust trim "
                        "of the elastic blade yet): give flight.theta_0 and flight.inflow, "
                        "or neither inflow nor C_T (momentum inflow of the blade's own thrust)")


def _law(case: Case) -> DamperStateSpace | None:
    d = damper(case)
    if d is None or d.model == "none":
        return None
    return d.state_space()


def _flap_torsion_stiffness(case: Case, structure, gauss_points=None) -> np.ndarray:
    model = AeroModel(case, structure, gauss_points=gauss_points)
    _, _, K = model.matrices(mu=0.0, psi=np.array([0.0]))
    return K[0]


def elastic_lag_equilibrium(case: Case, structure=None, *, gauss_points: int | None = None
                            ) -> ElasticLagEquilibrium:
    """The steady deflection ``q_0`` of an elastic blade with lag coordinates, in hover.

    Parameters
    ----------
    case : Case
        ``model.lag_modes >= 1``; hover (``flight.mu = 0``, no cyclic); ``flight.inflow``
        or neither ``inflow`` nor ``C_T``.
    structure : GeneralizedStructure, optional
        Default ``fb.generalized(case)``.

    Returns
    -------
    ElasticLagEquilibrium
    """
    if structure is None:
        from ..structure import generalized

        structure = generalized(case)
    _check_supported(case)
    n = len(structure.kinds)
    la = LagAero(case, structure, gauss_points=gauss_points)
    Ks = np.asarray(structure.K, float)
    Ka = _flap_torsion_stiffness(case, structure, gauss_points)
    phi = np.asarray(structure.lag_hinge_angle, float)
    law = _law(case)
    Kd = (law.static_stiffness if law is not None else 0.0) * np.outer(phi, phi)
    zero = np.zeros((1, n))
    psi = np.array([0.0])

    def solve(lam):
        op = OperatingPoint(inflow=lam, q0=zero, q0_dot=zero)
        _, Kl = la.matrices(psi, op, tilt=False)
        K = Ks + Ka + Kl[0] + Kd
        Q = la.generalized_loads(psi, op)[0]
        try:
            q0 = np.linalg.solve(K, Q)
        except np.linalg.LinAlgError:
            raise CaseError("rotor.lag_spring", case.rotor.lag_spring,
                            "a blade that its springs, offset or damper hold in the plane: "
                            "the elastic blade's stiffness is singular (no lag stiffness)") \
                from None
        res = float(np.linalg.norm(K @ q0 - Q) / max(np.linalg.norm(Q), 1e-300))
        T = float(la.thrust(psi, OperatingPoint(inflow=lam, q0=q0[None], q0_dot=zero))[0])
        return q0, res, T

    ro = case.rotor
    ct = ro.blades / (case.aero.rho * math.pi * ro.radius ** 2 * (ro.omega * ro.radius) ** 2)
    inflow = getattr(case.flight, "inflow", None)
    if inflow is not None:
        lam, src = float(inflow), "flight.inflow"
    else:
        # C_T(lambda) = a - b lambda exactly (loads and q0 affine in lambda): 2 lam^2 = C_T
        a = solve(0.0)[2] * ct
        b = a - solve(1.0)[2] * ct
        disc = b * b + 8.0 * a
        if a < 0 or disc < 0:
            raise CaseError("flight.theta_0", case.flight.theta_0,
                            "a collective that gives the blade a positive thrust (momentum "
                            f"inflow of its own thrust; C_T at zero inflow is {a:.4g}), or "
                            "give flight.inflow")
        lam, src = (-b + math.sqrt(disc)) / 4.0, "momentum"
    q0, res, T = solve(lam)
    return ElasticLagEquilibrium(case=case, q0=q0, labels=tuple(structure.labels), inflow=lam,
                                 inflow_source=src, C_T=T * ct, residual=res,
                                 hinge_angle=float(phi @ q0))


@dataclass(frozen=True, eq=False)
class LagTerms:
    """What the lag coordinates add to one case's system (physical time, SI).

    Attributes
    ----------
    C, K : ndarray ``(n, n)``
        In-plane and flap-lag aerodynamics about the equilibrium, Coriolis ``G(q_0)``, the
        damper's ``E phi phi^T`` and ``D phi phi^T``.
    equilibrium : ElasticLagEquilibrium
    phi : ndarray ``(n,)``
        Lag hinge angle per coordinate.
    law : DamperStateSpace or None
        The lag damper (time ``t``); its internal states follow ``[q, dq/dpsi]``.
    """

    C: np.ndarray
    K: np.ndarray
    equilibrium: ElasticLagEquilibrium
    phi: np.ndarray
    law: DamperStateSpace | None

    @property
    def states(self) -> int:
        """Internal damper states."""
        return 0 if self.law is None else self.law.states

    @property
    def labels(self) -> tuple[str, ...]:
        """Names of the damper states ``a1 .. an``."""
        return tuple(f"a{j + 1}" for j in range(self.states))


def lag_terms(case: Case, structure, *, gauss_points: int | None = None) -> LagTerms:
    """The lag coordinates' terms of one case (module notes); hover only."""
    eq = elastic_lag_equilibrium(case, structure, gauss_points=gauss_points)
    n = len(structure.kinds)
    la = LagAero(case, structure, gauss_points=gauss_points)
    psi = np.array([0.0])
    op = OperatingPoint(inflow=eq.inflow, q0=eq.q0[None], q0_dot=np.zeros((1, n)))
    C, K = la.matrices(psi, op)
    C, K = C[0] + structure.coriolis(eq.q0), K[0]
    phi = np.asarray(structure.lag_hinge_angle, float)
    law = _law(case)
    if law is not None:
        P = np.outer(phi, phi)
        C = C + law.E * P
        K = K + law.D * P
    return LagTerms(C=C, K=K, equilibrium=eq, phi=phi, law=law)


def extend(A: np.ndarray, Minv: np.ndarray, terms: LagTerms, omega: float) -> np.ndarray:
    """``A (m, 2n, 2n)`` of one case with the damper's internal states appended:
    ``(m, 2n + nd, 2n + nd)`` (module notes)."""
    law = terms.law
    nd = terms.states
    if nd == 0:
        return A
    m, N, _ = A.shape
    n = N // 2
    out = np.zeros((m, N + nd, N + nd))
    out[:, :N, :N] = A
    out[:, n:N, N:] = Minv @ (-np.outer(terms.phi, law.C)) / omega ** 2
    out[:, N:, :n] = np.outer(law.B, terms.phi) / omega
    out[:, N:, N:] = law.A / omega
    return out
