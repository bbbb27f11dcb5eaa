"""A case file's blade as the rigid flap-lag blade of :mod:`.flap_lag`.

The blade's mass properties about the flap hinge ``e``:

- a rigid blade (``[model] blade = "rigid"``) takes ``m_b, S_b, I_b`` from ``[blade]``
  (:meth:`~floquet_blade.case.data.Case.rigid_blade`; integrated from a ``mass`` table when
  they are not given);
- an elastic blade integrates its mass distribution, ``I_b = int_e^R m (r - e)^2 dr``,
  ``S_b = int_e^R m (r - e) dr`` (the tip mass included).

Then

- Lock number ``gamma = rho a c(0.75 R) R^4 / I_b``;
- flap frequency: a hinged root gives the rigid-blade ``nu_beta^2 = 1 + e S_b / I_b +
  k_beta / (I_b Omega^2)``; an elastic cantilever root the first rotating bending frequency
  of the finite-element model (the equivalent spring of a hingeless blade, as Ormiston &
  Hodges);
- lag frequency: ``nu_zeta^2 = e_l S_b / I_b + k_zeta / (I_b Omega^2)`` with the lag hinge
  at ``rotor.lag_hinge_offset`` (default the flap hinge) and the lag spring
  ``rotor.lag_spring``, unless the caller gives ``nu_zeta``;
- the lag damper ``[rotor.lag_damper]`` (:func:`~floquet_blade.rotor.dampers.damper`) as
  its state space per rev (:meth:`~floquet_blade.rotor.dampers.DamperStateSpace.per_rev`):
  viscous and hydraulic dampers act through ``c / (I_b Omega)`` and ``k / (I_b Omega^2)``,
  an elastomer adds its chain's internal states to the blade's state; its static stiffness
  ``K*(0)`` holds the steady lag angle together with the hinge's ``nu_zeta``;
- solidity ``N_b c(0.75 R) / (pi R)``, lifting span from ``max(e, root_cutout)`` to
  ``tip_loss R``, flap damper per ``I_b Omega``; ``c_d0``, ``reversed_flow`` and the flight
  keys from the case.
"""

from __future__ import annotations

import math

import numpy as np

from ..aero.inputs import flap_inertia, lock_number
from ..case.data import Case
from ..errors import CaseError, InputError
from .dampers import damper
from .flap_lag import FlapLagBlade, FlapLagFlight

__all__ = ["flap_lag_from_case", "first_moment"]


def first_moment(case: Case, points: int = 64) -> float:
    """``S_b = int_e^R m (r - e) dr`` (+ tip mass ``(R - e)``), kg m.

    Examples
    --------
    >>> import floquet_blade as fb
    >>> case = fb.load_case("uniform")
    >>> e, R, m = case.rotor.hinge_offset, case.rotor.radius, case.blade.mass
    >>> round(first_moment(case) / (m * (R - e) ** 2 / 2), 12)
    1.0
    """
    e, R = case.rotor.hinge_offset, case.rotor.radius
    xg, wg = np.polynomial.legendre.leggauss(points)
    pts = np.unique([e, R] + [r for r in (case.blade.r or ()) if e < r < R])
    total = 0.0
    for a, b in zip(pts[:-1], pts[1:]):
        r = a + 0.5 * (b - a) * (xg + 1)
        total += float(np.sum(0.5 * (b - a) * wg * case.blade.at("mass", r) * (r - e)))
    return total + case.rotor.tip_mass * (R - e)


def flap_lag_from_case(case: Case, nu_zeta: float | None = None, coupling: float = 0.0):
    """``(FlapLagBlade, FlapLagFlight, C_T, inflow)`` of a case (see the module notes).

    ``C_T`` and ``inflow`` are the case's ``flight.C_T`` and ``flight.inflow``; with neither
    ``inflow`` is ``"momentum"`` (momentum inflow for the blade's own thrust).

    Examples
    --------
    >>> import floquet_blade as fb
    >>> blade, flight, C_T, inflow = flap_lag_from_case(fb.load_case("uniform"), nu_zeta=0.3)
    >>> round(blade.gamma, 3), round(blade.nu_beta, 4), inflow
    (9.048, 1.0274, 'momentum')
    """
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a floquet_blade Case")
    ro = case.rotor
    e, R, Om = ro.hinge_offset, ro.radius, ro.omega
    rigid = case.model.blade == "rigid"
    for key, v in (("rotor.radius", R), ("blade.chord", case.blade.chord),
                   ("aero.rho", case.aero)):
        if v is None:
            raise CaseError(key, None, "missing: the flap-lag blade's aerodynamics need "
                            "rotor.radius, blade.chord and the [aero] table (rho, lift_slope)")
    if not Om > 0:
        raise CaseError("rotor.omega", Om, "> 0: the flap-lag blade's equations are per rev "
                        "(a rotating blade)")
    if rigid:
        _, S_b, I_b = case.rigid_blade()
    else:
        I_b = flap_inertia(case)
        S_b = first_moment(case)
    if ro.root == "hinged" or rigid:
        nu_beta = math.sqrt(1.0 + e * S_b / I_b + ro.flap_spring / (I_b * Om ** 2))
    else:
        from ..structure import modes

        res = modes(case)
        bend = [f for f, k in zip(res.per_rev, res.kinds) if k == "bending"]
        if not bend:
            raise CaseError("rotor.root", ro.root, "a cantilever blade needs a bending mode "
                            "for its equivalent flap frequency")
        nu_beta = max(1.0, float(bend[0]))
    d = damper(case)
    law = None if d is None or d.model == "none" else d.state_space().per_rev(I_b, Om)
    if nu_zeta is None:
        e_l, k_z = ro.e_lag, ro.lag_spring
        nu2 = e_l * S_b / I_b + k_z / (I_b * Om ** 2)
        if not nu2 > 0 and not (law is not None and law.static_stiffness > 0):
            raise CaseError("nu_zeta", None,
                            "the case has no lag stiffness (rotor.hinge_offset = 0, no lag "
                            "spring and no static damper stiffness): give the lag frequency "
                            "nu_zeta (per rev)")
        nu_zeta = math.sqrt(max(nu2, 0.0))
    gamma = lock_number(case)                   # I_b of the rigid blade, or of its mass
    c75 = float(case.blade.at("chord", 0.75 * R))
    blade = FlapLagBlade(
        gamma=gamma, nu_beta=nu_beta, nu_zeta=float(nu_zeta), coupling=coupling,
        flap_damping=ro.flap_damper / (I_b * Om), lift_slope=case.aero.lift_slope,
        c_d0=getattr(case.aero, "c_d0", 0.0), solidity=ro.blades * c75 / (math.pi * R),
        root=max(e, case.blade.root_cutout) / R, tip_loss=case.aero.tip_loss,
        reversed_flow=bool(case.aero.reversed_flow), lag_damper=law)
    fl = case.flight
    theta = {k: float(getattr(fl, k, 0.0) or 0.0) for k in ("theta_0", "theta_1c", "theta_1s")}
    C_T = getattr(fl, "C_T", None)
    inflow = getattr(fl, "inflow", None)
    flight = FlapLagFlight(mu=fl.mu, inflow=0.0 if inflow is None else float(inflow), **theta)
    if C_T is None and inflow is None:
        inflow = "momentum"
    return blade, flight, C_T, inflow
