"""What the aerodynamics takes from a case: overrides, lifting span, reversed-flow edges,
flap inertia and Lock number, and the spanwise Gauss quadrature they share.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np

from ..case.data import Case
from ..case.structural import no_aero
from ..errors import CaseError, InputError

__all__ = ["resolve_case", "lifting_span", "reversed_flow_edges", "flap_inertia",
           "lock_number"]


def resolve_case(case: Case, mu: float | None = None, kappa: float | None = None,
                 x_ea: float | None = None) -> Case:
    """The case with ``mu``, ``kappa`` or ``x_ea`` overridden, validated like a case file.

    Parameters
    ----------
    case : Case
        The base case.
    mu, kappa, x_ea : float, optional
        Overrides; ``None`` keeps the case's value. ``kappa`` sets the moment arms about
        the elastic axis (``x_ac = x_ea + 0.5 - kappa``, ``x_cp_rev = x_ea + kappa``) and
        ``x_ea`` moves the elastic axis; they may be given together.

    Raises
    ------
    CaseError
        ``flight.mu < 0``, a ``kappa`` that puts a centre off the chord, an ``x_ea`` off the
        chord, a non-case object.
    InputError
        ``mu``, ``kappa`` or ``x_ea`` given as text or a bool rather than a number.

    Examples
    --------
    >>> from floquet_blade.case.data import Case, Rotor, BladeProperties, Aero
    >>> case = Case(name="c", rotor=Rotor(radius=8.0, hinge_offset=0.3, omega=23.0),
    ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5))
    >>> c = resolve_case(case, mu=0.3, kappa=0.4)
    >>> c.x_ea, round(c.x_ac, 12), round(c.x_cp_rev, 12)
    (0.25, 0.35, 0.65)
    >>> resolve_case(case, mu=-0.1)
    Traceback (most recent call last):
    ...
    floquet_blade.errors.CaseError: flight.mu = -0.1 is invalid: the advance ratio must be >= 0
    """
    if not isinstance(case, Case):
        raise CaseError("case", type(case).__name__, "a floquet_blade Case (fb.load_case(path))")
    no_aero(case)                            # a structural case cannot be analysed
    for name, v in (("mu", mu), ("kappa", kappa), ("x_ea", x_ea)):  # not "0.3" nor True
        if v is not None and (isinstance(v, (bool, np.bool_))
                              or not isinstance(v, (int, float, np.integer, np.floating))):
            raise InputError(name, v, "a real number (or None: the case's value)")
    changes: dict[str, Any] = {}
    if mu is not None:
        changes["mu"] = mu
    if kappa is not None:
        changes["kappa"] = kappa
    if x_ea is not None:
        changes["x_ea"] = x_ea
    return case.with_(**changes) if changes else case


def lifting_span(case: Case) -> tuple[float, float]:
    """The radii ``(r0, r1)`` carrying aerodynamic loads: ``max(e, root_cutout)`` to ``B R``.

    Examples
    --------
    >>> from floquet_blade.case.data import Case, Rotor, BladeProperties, Aero
    >>> case = Case(name="c", rotor=Rotor(radius=8.0, hinge_offset=0.3, omega=23.0),
    ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4,
    ...                                   root_cutout=1.0),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5, tip_loss=0.97))
    >>> lifting_span(case)
    (1.0, 7.76)
    """
    R = case.rotor.radius
    r0 = max(case.rotor.hinge_offset, case.blade.root_cutout)
    r1 = case.aero.tip_loss * R
    if not r1 > r0:
        raise CaseError("aero.tip_loss", case.aero.tip_loss,
                        f"the lifting span is empty: tip_loss * radius = {r1:g} m must exceed "
                        f"max(hinge_offset, root_cutout) = {r0:g} m")
    return float(r0), float(r1)


def boundary_crossings(case: Case, radii, mu: float | None = None) -> np.ndarray:
    """Azimuths (rad, in ``[0, 2 pi)``) where the reversed-flow boundary ``r = -mu R
    sin(psi)`` passes the radii ``radii`` inside the lifting span and below ``mu R`` (the
    finite-element nodes of a blade whose spanwise quadrature splits the element holding the
    boundary: ``A(psi)`` has a kink there, so these are step edges too). Empty without
    reversed flow.

    Examples
    --------
    >>> import numpy as np
    >>> from floquet_blade.case.data import Case, Rotor, BladeProperties, Aero
    >>> case = Case(name="c", rotor=Rotor(radius=8.0, hinge_offset=0.0, omega=23.0),
    ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5))
    >>> np.degrees(boundary_crossings(case, [2.0, 4.0, 8.0], mu=0.5))  # 4 m = mu R: tangent
    array([210., 330.])
    """
    mu = case.mu if mu is None else float(mu)
    if not case.aero.reversed_flow or mu <= 0:
        return np.array([])
    r0, r1 = lifting_span(case)
    radii = [r for r in np.asarray(radii, dtype=float).ravel() if r0 < r < r1]
    return np.unique(np.round(_azimuths_at(radii, mu * case.rotor.radius), 14))


def _azimuths_at(radii, reach: float) -> np.ndarray:
    """Azimuths in ``[0, 2 pi)`` where ``-reach sin(psi)`` (the reversed-flow boundary,
    ``reach = mu R``) equals each radius below ``reach``: two a radius, on the retreating
    side."""
    out = []
    for rr in radii:
        if reach > rr:
            a = math.asin(rr / reach)
            out += [math.pi + a, 2 * math.pi - a]
    return np.mod(np.array(out), 2 * np.pi)


def reversed_flow_edges(case: Case, mu: float | None = None) -> np.ndarray:
    """Azimuths (rad, in ``[0, 2 pi)``) where the reversed-flow circle meets the span ends.

    The reversed region is ``r < -mu R sin(psi)``; it starts (and stops) touching the lifting
    span ``[r0, r1]`` where ``-mu R sin(psi) = r0`` and covers all of it between the
    azimuths where ``-mu R sin(psi) = r1``. There ``A(psi)`` is not smooth, so these are the
    step edges of the Floquet integrator. Empty when ``reversed_flow`` is off or ``mu R <= r0``.

    Examples
    --------
    >>> import numpy as np
    >>> from floquet_blade.case.data import Case, Rotor, BladeProperties, Aero
    >>> case = Case(name="c", rotor=Rotor(radius=8.0, hinge_offset=0.0, omega=23.0),
    ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5))
    >>> np.degrees(reversed_flow_edges(case, mu=0.3))      # no cutout: the whole retreating side
    array([  0., 180.])
    """
    mu = case.mu if mu is None else float(mu)
    if not case.aero.reversed_flow or mu <= 0:
        return np.array([])
    return np.unique(_azimuths_at(lifting_span(case), mu * case.rotor.radius))


def flap_inertia(case: Case, points: int = 64) -> float:
    """Flap inertia about the hinge ``I_b = int_e^R m (r - e)^2 dr`` (+ tip mass), kg m^2.

    Examples
    --------
    >>> from floquet_blade.case.data import Case, Rotor, BladeProperties, Aero
    >>> case = Case(name="c", rotor=Rotor(radius=3.0, hinge_offset=0.0, omega=20.0),
    ...             blade=BladeProperties(mass=2.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5))
    >>> round(flap_inertia(case), 12)       # m R^3 / 3
    18.0
    """
    e, R = case.rotor.hinge_offset, case.rotor.radius
    r, w = _gauss_on(_stations(case, e, R), points)
    m = case.blade.at("mass", r)
    return float(np.sum(w * m * (r - e) ** 2) + case.rotor.tip_mass * (R - e) ** 2)


def lock_number(case: Case) -> float:
    """Lock number ``gamma = rho a c R^4 / I_b`` (chord taken at ``0.75 R``).

    ``I_b`` is the flap inertia about the hinge: the case's ``blade.I_b`` for a rigid blade
    (``model.blade = "rigid"``), else the integral of the mass distribution
    (:func:`flap_inertia`). A case without an ``[aero]`` table or a chord has none
    (:class:`CaseError` naming what is missing).

    Examples
    --------
    >>> from floquet_blade.case.data import Case, Rotor, BladeProperties, Aero
    >>> case = Case(name="c", rotor=Rotor(radius=8.534, hinge_offset=0.0, omega=23.1),
    ...             blade=BladeProperties(mass=9.23, EI=1e8, GJ=1e5, I_theta=0.1, chord=0.4167),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5))
    >>> round(lock_number(case), 4)         # 3 rho a c R / m for a uniform blade on the axis
    8.1131
    """
    aero = no_aero(case, "aero.rho")
    R = case.rotor.radius
    if case.blade.chord is None:
        raise CaseError("blade.chord", None, "missing: the Lock number needs the chord")
    c = float(case.blade.at("chord", 0.75 * R))
    rigid = getattr(case.model, "blade", "elastic") == "rigid"
    I_b = case.rigid_blade()[2] if rigid else flap_inertia(case)
    return aero.rho * aero.lift_slope * c * R ** 4 / I_b


def _stations(case: Case, a: float, b: float) -> np.ndarray:
    """Breakpoints on [a, b]: the ends plus the property stations inside."""
    pts = [a, b]
    if case.blade.r is not None:
        pts += [x for x in case.blade.r if a < x < b]
    return np.unique(np.asarray(pts, dtype=float))


@functools.lru_cache(maxsize=16)
def _leggauss(points: int) -> tuple[np.ndarray, np.ndarray]:
    return np.polynomial.legendre.leggauss(points)


def _gauss_on(breaks: np.ndarray, points: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on each interval of ``breaks`` (last axis)."""
    xg, wg = _leggauss(points)
    a = breaks[..., :-1, None]
    h = np.diff(breaks, axis=-1)[..., None]
    r = a + 0.5 * h * (xg + 1.0)
    w = 0.5 * h * wg
    shape = breaks.shape[:-1] + (-1,)
    return r.reshape(shape), w.reshape(shape)

