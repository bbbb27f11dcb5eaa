"""Thrust trim of the elastic blade in flap, lag and torsion on ``flight.C_T``.

``docs/lag.md`` section 12, "Thrust trim". The front is
:func:`floquet_blade.rotor.elastic_lag.elastic_lag_equilibrium` of a case with
``flight.C_T``. The inflow is the uniform momentum inflow of the target
(:func:`floquet_blade.aero.inflow.momentum_inflow`, the rigid blade's formula in
:mod:`.equilibrium`: ``lambda = sqrt(C_T / 2)`` in hover, ``lambda = C_T / (2 sqrt(mu^2 +
lambda^2))`` in forward flight), and the collective ``theta_0`` is found by the secant
method on ``C_T(theta_0) - C_T``. The collective also sets the pitch of the principal axes
(structural flap-lag coupling), so each iterate rebuilds the structure
``fb.generalized(case)`` at its ``theta_0``. In forward flight the iteration runs on two
collocation levels (64, 128 azimuths) and is then corrected with the converged
equilibrium's thrust (steps with the last secant slope) until ``|C_T - target| <=
trim_tol``. A collective beyond ``max_pitch`` (the rigid blade's bound, 0.5 rad by default),
or a thrust that does not grow with the collective, means the trim cannot be reached:
:class:`~floquet_blade.rotor.equilibrium_solvers.EquilibriumError` naming ``flight.C_T``.
"""

from __future__ import annotations

import dataclasses
import math

from ..aero.inflow import momentum_inflow
from ..case.data import Case
from ..errors import CaseError, InputError
from ..structure import generalized
from .elastic_lag import ElasticLagEquilibrium, elastic_lag_equilibrium, is_hover
from .equilibrium_solvers import EquilibriumError

__all__ = ["trim", "needs_trim", "trimmed_case"]


def trim(case: Case, *, gauss_points=None, tol=1e-9, max_points=512, max_pitch=0.5,
         trim_tol=1e-12, max_iter=30) -> ElasticLagEquilibrium:
    """The thrust trim of an elastic blade with lag modes on ``flight.C_T`` (module notes;
    the front is :func:`~floquet_blade.rotor.elastic_lag.elastic_lag_equilibrium`, whose
    parameters these are)."""
    target = float(case.flight.C_T)
    for k, v in (("max_pitch", max_pitch), ("trim_tol", trim_tol)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise InputError(k, v, "a positive number")
    if not max_pitch < math.pi / 2:
        raise InputError("max_pitch", max_pitch, "a pitch bound below pi/2 rad")
    try:
        lam = momentum_inflow(target, case.mu)
    except InputError as exc:
        raise CaseError("flight.C_T", target, exc.allowed) from None
    hover = is_hover(case)
    coarse_points = max_points if hover else min(128, max_points)
    memo: dict = {}
    history: list = []

    def at(th: float, fine: bool) -> ElasticLagEquilibrium:
        if abs(th) > max_pitch:
            raise EquilibriumError(
                "flight.C_T", f"the trim cannot be reached: C_T = {target:g} needs |theta_0| "
                f"> max_pitch = {max_pitch:g} rad (iterate theta_0 = {th:.6g} rad; last "
                "iterates (theta_0, C_T): "
                + ", ".join(f"({a:.4g}, {b:.4g})" for a, b in history[-3:]) + ")")
        key = (float(th), fine or hover)
        if key not in memo:
            c = case.with_(**{"flight.theta_0": float(th), "flight.C_T": None,
                              "flight.inflow": lam})
            eq = elastic_lag_equilibrium(c, generalized(c), gauss_points=gauss_points,
                                         tol=tol, max_points=max_points if fine
                                         else coarse_points)
            memo[key] = eq
            history.append((float(th), eq.C_T))
        return memo[key]

    def f(th, fine):
        return at(th, fine).C_T - target

    th0 = float(getattr(case.flight, "theta_0", 0.0) or 0.0)
    if abs(th0) > max_pitch:
        th0 = 0.0
    th1 = th0 + 0.02 if th0 + 0.02 <= max_pitch else th0 - 0.02
    fine = hover
    f0, f1 = f(th0, fine), f(th1, fine)
    slope = (f1 - f0) / (th1 - th0)
    for _ in range(max_iter):
        if not (math.isfinite(slope) and slope > 0):
            raise EquilibriumError(
                "flight.C_T", f"the trim cannot be reached: the thrust does not increase "
                f"with the collective (dC_T/dtheta_0 = {slope:.3g} at theta_0 = {th1:.4g} "
                "rad)")
        if abs(f1) <= trim_tol:
            if fine:
                break
            fine = True                      # converged on the coarse levels: refine
            f1 = f(th1, True)
            continue
        th0, f0, th1 = th1, f1, th1 - f1 / slope
        f1 = f(th1, fine)
        if not fine or abs(f1) > 10 * trim_tol:
            slope = (f1 - f0) / (th1 - th0) if th1 != th0 else slope
    else:
        raise EquilibriumError("flight.C_T", f"the trim did not converge in {max_iter} "
                               f"equilibrium solves (|C_T - target| = {abs(f1):.3g}; "
                               f"theta_0 = {th1:.6g} rad)")
    eq = at(th1, True)
    return dataclasses.replace(eq, case=case, inflow_source="momentum (C_T target)",
                               C_T_target=target, trim_iterations=len(history),
                               trim_history=tuple(history),
                               trim_residual=abs(eq.C_T - target))


def needs_trim(case) -> bool:
    """An elastic blade with lag modes whose ``[flight]`` asks for a thrust ``C_T``."""
    model, flight = getattr(case, "model", None), getattr(case, "flight", None)
    return (model is not None and flight is not None and model.blade == "elastic"
            and model.lag_modes >= 1 and getattr(flight, "C_T", None) is not None)


def trimmed_case(case: Case, *, gauss_points=None) -> Case:
    """``case`` itself, or for an elastic blade with lag modes on ``flight.C_T`` the trimmed
    operating point (collective and momentum inflow set, ``C_T`` cleared):
    :attr:`ElasticLagEquilibrium.operating_case`, what ``fb.analyze``,
    ``fb.build_system`` and ``fb.frozen_azimuth`` analyse for such a case."""
    if not needs_trim(case):
        return case
    return elastic_lag_equilibrium(case, gauss_points=gauss_points).operating_case
