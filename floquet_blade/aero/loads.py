"""Johnson's quasi-steady section loads with profile drag, and their linearization.

A blade section at pitch ``theta`` sees the air with a tangential velocity ``U_T`` (towards
the trailing edge, i.e. the section's speed in the direction of rotation) and a
perpendicular velocity ``U_P`` (down through the section, positive when the inflow and
the flapping carry air downwards past it). With the inflow angle ``phi = U_P / U_T``
small, lift ``L = 1/2 rho a c U_T^2 (theta - phi)`` and profile drag
``D = 1/2 rho c c_d0 U_T^2``, the force components in the blade's (unpitched) frame are
(Johnson, *Helicopter Theory*, 1980, section 5.1; *Rotorcraft Aeromechanics*, 2013)::

    F_z = 1/2 rho a c ( theta U_T^2 - U_P U_T )                        normal, up
    F_x = 1/2 rho a c ( theta U_T U_P - U_P^2 + (c_d0 / a) U_T^2 )     in-plane, against
                                                                       the rotation

``F_z = L cos(phi) - D sin(phi)`` and ``F_x = L sin(phi) + D cos(phi)`` kept to the
ordering ``theta, phi ~ eps``, ``c_d0 / a ~ eps^2`` (relative errors of order ``eps^2``:
``U^2 = U_T^2 (1 + phi^2)``, the drag's normal part ``c_d0 phi``). The functions here work in
either units: pass ``factor = 1/2 rho a c`` (and velocities in m/s) for loads per unit span
in N/m, or the default ``factor = 1`` with velocities divided by ``Omega R`` for the
nondimensional loads ``F / (1/2 rho a c (Omega R)^2)`` that the rigid flap-lag blade uses.

The loads are polynomials (linear in ``theta``, quadratic in the velocities):
:func:`load_partials` gives their first derivatives analytically and :func:`linearized`
the tangent model at an operating point ``(theta, U_T, U_P)``, whose remainder is the
exact second- and third-order term.

Reversed flow (``U_T < 0``, the retreating side inboard of ``mu R``): the air meets the
section from its trailing edge. The inflow angle is still ``phi = U_P / U_T`` (the flow
line), the lift is normal to the wind in the sense that makes a nose-up pitch push the
section down, and drag acts along the wind. With ``sigma = sign(U_T)``::

    F_z = 1/2 rho a c ( theta U_T |U_T| - U_P |U_T| )
    F_x = 1/2 rho a c ( theta |U_T| U_P - sigma U_P^2 + (c_d0 / a) U_T |U_T| )

(``reversed_flow=True``; the forward forms where ``U_T > 0``). ``F_z`` is continuous
through ``U_T = 0``; ``F_x`` jumps by ``2 U_P^2`` there (where the small-angle model does
not hold anyway), which a spanwise integral over a moving reversed-flow boundary must
account for (:mod:`floquet_blade.rotor.flap_lag` does).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

__all__ = ["section_loads", "load_partials", "LoadPartials", "linearized"]


def _drag_ratio(c_d0_over_a) -> np.ndarray:
    d = np.asarray(c_d0_over_a, dtype=float)
    if not np.all(np.isfinite(d)) or np.any(d < 0):
        raise InputError("c_d0_over_a", c_d0_over_a,
                         "the profile drag over the lift slope, c_d0 / a >= 0")
    return d


def _sense(ut, reversed_flow: bool):
    """``sigma = sign(U_T)`` (+1 at ``U_T = 0``) with reversed flow, else 1."""
    if not reversed_flow:
        return 1.0
    return np.where(ut < 0, -1.0, 1.0)


def section_loads(theta, U_T, U_P, c_d0_over_a=0.0, factor=1.0, *,
                  reversed_flow: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Normal and in-plane section loads ``(F_z, F_x)`` of Johnson's quasi-steady model.

    Parameters
    ----------
    theta : array_like
        Section pitch (rad), nose up.
    U_T, U_P : array_like
        Tangential and perpendicular velocities (see the module notes), broadcast together.
    c_d0_over_a : float
        Profile drag coefficient over the lift-curve slope, ``c_d0 / a >= 0``.
    factor : float or array_like
        ``1/2 rho a c`` for dimensional loads; 1 for loads per ``1/2 rho a c (Omega R)^2``.
    reversed_flow : bool
        Use the reversed-flow forms (module notes) where ``U_T < 0``.

    Returns
    -------
    F_z, F_x : ndarray
        Normal force (up) and in-plane force (against the rotation) per unit span.

    Examples
    --------
    Hovering section at ``x = 0.75`` with pitch 0.1 rad, inflow ``lambda = 0.05`` and
    ``c_d0 / a = 0.01 / 5.73`` (velocities per tip speed):

    >>> F_z, F_x = section_loads(0.1, 0.75, 0.05, 0.01 / 5.73)
    >>> round(float(F_z), 6), round(float(F_x), 6)
    (0.01875, 0.002232)
    """
    d = _drag_ratio(c_d0_over_a)
    arrays = {}
    for name, v in (("theta", theta), ("U_T", U_T), ("U_P", U_P), ("factor", factor)):
        try:
            arrays[name] = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            raise InputError(name, v, "a real number or array") from None
    try:
        th, ut, up, f = np.broadcast_arrays(*arrays.values())
    except ValueError:
        shapes = ", ".join(f"{k} {a.shape}" for k, a in arrays.items())
        raise InputError("theta, U_T, U_P", shapes, "arrays of shapes that broadcast "
                         "together (numpy's rules)") from None
    Fz, Fx = loads_unchecked(th, ut, up, d, reversed_flow)
    return f * Fz, f * Fx


def loads_unchecked(theta, U_T, U_P, c_d0_over_a, reversed_flow: bool = False):
    """:func:`section_loads` with ``factor = 1`` for arrays already checked (no validation)."""
    sg = _sense(U_T, reversed_flow)
    aT = sg * U_T
    return (theta * U_T * aT - U_P * aT,
            theta * aT * U_P - sg * U_P * U_P + c_d0_over_a * U_T * aT)


@dataclass(frozen=True)
class LoadPartials:
    """First derivatives of ``(F_z, F_x)`` with respect to ``theta``, ``U_T`` and ``U_P``.

    Attributes are arrays of the broadcast shape of the operating point:
    ``dFz_dtheta = U_T^2``, ``dFz_dUT = 2 theta U_T - U_P``, ``dFz_dUP = -U_T``,
    ``dFx_dtheta = U_T U_P``, ``dFx_dUT = theta U_P + 2 (c_d0/a) U_T``,
    ``dFx_dUP = theta U_T - 2 U_P`` (each times ``factor``); with reversed flow ``U_T``
    becomes ``|U_T|`` where it is a magnitude and ``sigma = sign(U_T)`` multiplies the
    ``U_P`` terms of ``dF_z/dU_T``, ``dF_x/dU_T`` and ``dF_x/dU_P`` (module notes).
    """

    dFz_dtheta: np.ndarray
    dFz_dUT: np.ndarray
    dFz_dUP: np.ndarray
    dFx_dtheta: np.ndarray
    dFx_dUT: np.ndarray
    dFx_dUP: np.ndarray

    def jacobian(self) -> np.ndarray:
        """``(..., 2, 3)``: rows ``(F_z, F_x)``, columns ``(theta, U_T, U_P)``."""
        return np.stack([np.stack([self.dFz_dtheta, self.dFz_dUT, self.dFz_dUP], -1),
                         np.stack([self.dFx_dtheta, self.dFx_dUT, self.dFx_dUP], -1)], -2)


def load_partials(theta, U_T, U_P, c_d0_over_a=0.0, factor=1.0, *,
                  reversed_flow: bool = False) -> LoadPartials:
    """Analytic partial derivatives of :func:`section_loads` at an operating point.

    Examples
    --------
    >>> p = load_partials(0.1, 0.75, 0.05, 0.0)
    >>> float(p.dFz_dUP), round(float(p.dFx_dUP), 6)   # -U_T, theta U_T - 2 U_P
    (-0.75, -0.025)
    """
    d = _drag_ratio(c_d0_over_a)
    th, ut, up = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (theta, U_T, U_P)))
    f = np.asarray(factor, dtype=float)
    sg = _sense(ut, reversed_flow)
    aT = sg * ut
    return LoadPartials(
        dFz_dtheta=f * ut * aT,
        dFz_dUT=f * (2.0 * th * aT - sg * up),
        dFz_dUP=f * (-aT),
        dFx_dtheta=f * aT * up,
        dFx_dUT=f * (sg * th * up + 2.0 * d * aT),
        dFx_dUP=f * (th * aT - 2.0 * sg * up),
    )


def linearized(theta, U_T, U_P, c_d0_over_a=0.0, factor=1.0, *, reversed_flow: bool = False):
    """The tangent model of the loads at an operating point.

    Returns a function ``(d_theta, d_UT, d_UP) -> (F_z, F_x)`` giving the loads at the
    operating point plus their first-order change; its error is of second order in the
    perturbations (the loads are quadratic in the velocities and bilinear in pitch).

    Examples
    --------
    >>> lin = linearized(0.1, 0.75, 0.05)
    >>> F_z, F_x = lin(0.0, 0.0, 1e-3)          # a small extra downwash
    >>> round(float(F_z), 8)                    # 0.01875 - 0.75e-3
    0.018
    """
    F0 = section_loads(theta, U_T, U_P, c_d0_over_a, factor, reversed_flow=reversed_flow)
    p = load_partials(theta, U_T, U_P, c_d0_over_a, factor, reversed_flow=reversed_flow)

    def model(d_theta, d_UT, d_UP):
        Fz = F0[0] + p.dFz_dtheta * d_theta + p.dFz_dUT * d_UT + p.dFz_dUP * d_UP
        Fx = F0[1] + p.dFx_dtheta * d_theta + p.dFx_dUT * d_UT + p.dFx_dUP * d_UP
        return Fz, Fx

    return model
