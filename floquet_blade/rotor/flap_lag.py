"""Rigid articulated (or spring-restrained) blade in flap and lag: nonlinear equations.

The blade is a rigid line of mass ``I_b = int m r^2 dr`` about its hinges at the rotation
axis: a flap hinge (angle ``beta``, up), then a lag hinge (``zeta``, positive in the
direction of rotation, i.e. lead), feathering outboard of both, so the pitch ``theta`` is
measured in the flapped and lagged blade frame

    e1 = (cos zeta cos beta, sin zeta, cos zeta sin beta)      along the blade
    e2 = (-sin zeta cos beta, cos zeta, -sin zeta sin beta)    towards the leading edge
    e3 = (-sin beta, 0, cos beta)                              normal, up

of the rotating hub frame (x out along the blade at rest, y in the direction of rotation,
z up). Time is the azimuth ``psi = Omega t``, ``' = d/dpsi``, lengths per ``R`` (``x = r/R``),
moments per ``I_b Omega^2``. The state is ``X = [beta, zeta, beta', zeta']``.

Kinetic energy ``T = 1/2 |e1' + k x e1|^2`` (per unit ``I_b``) gives, exactly (Lagrange),

    cos^2 zeta (beta'' + 2 sin beta zeta' + sin beta cos beta) - sin 2zeta beta' zeta'
        + c_beta beta' + K_bb (beta - beta_p) + K_bz zeta = Q_beta
    zeta'' - 2 sin beta cos^2 zeta beta' + sin zeta cos zeta (beta'^2 - sin^2 beta)
        + c_zeta zeta' + K_zb (beta - beta_p) + K_zz zeta = Q_zeta

with the generalized aerodynamic forces ``Q_beta = gamma/2 cos zeta int x f_z dx`` and
``Q_zeta = -gamma/2 int x f_x dx`` (``f_z, f_x``: :mod:`floquet_blade.aero.loads` per
``1/2 rho a c (Omega R)^2``; ``gamma = rho a c R^4 / I_b``). The section velocities per tip
speed are the exact projections of the hub-frame air velocity
``(mu cos psi, -mu sin psi, -lambda)`` and of the blade's own velocity on ``e2``, ``e3``:

    u_T = x (cos beta + zeta') + mu (sin psi cos zeta + cos psi sin zeta cos beta)
          - lambda sin beta sin zeta
    u_P = lambda cos beta + x (beta' cos zeta + sin beta sin zeta) + mu cos psi sin beta

(``x sin beta sin zeta`` is the kinematic pitch-lag coupling of this hinge order.) The
pitch is ``theta = theta_0 + theta_tw x + theta_1c cos psi + theta_1s sin psi``. With
reversed flow the span is split at ``u_T = 0`` (linear in ``x``), where the in-plane load
jumps; the Jacobian includes the moving boundary's Leibniz term.

Springs: Ormiston & Hodges' (JAHS 17(2), 1972) series model. Hub springs inboard of the
feathering bearing and blade springs outboard of it, in the proportion set by the elastic
coupling parameter ``R`` (``R = 0``: all flexibility inboard, no coupling; ``R = 1``: all
outboard, rotating with the pitch), give the nonrotating spring matrix

    K_bb = (w_b^2 + R (w_z^2 - w_b^2) sin^2 theta) / Delta
    K_zz = (w_z^2 - R (w_z^2 - w_b^2) sin^2 theta) / Delta
    K_bz = K_zb = R (w_z^2 - w_b^2) sin theta cos theta / Delta
    Delta = 1 + R (1 - R) (w_z^2 - w_b^2)^2 sin^2 theta / (w_b^2 w_z^2)

at the feathering-bearing pitch ``theta = theta_0 + theta_1c cos psi + theta_1s sin psi``,
where ``w_b^2 = nu_beta^2 - 1`` and ``w_z^2 = nu_zeta^2`` are the nonrotating spring
frequencies (per rev) that give the rotating frequencies ``nu_beta``, ``nu_zeta`` at zero
pitch. A hinge offset enters only through these frequencies (its centrifugal stiffness
``e S_b / I_b`` is counted in them) and through the start of the lifting span.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from ..aero.loads import load_partials, loads_unchecked
from ..errors import InputError
from .dampers import DamperStateSpace

__all__ = ["FlapLagBlade", "FlapLagFlight", "spring_matrix", "rates", "jacobian",
           "thrust_coefficient", "velocities"]


def _num(cls: str, name: str, value, *, lo=None, lo_open=False, hi=None) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(f"{cls}.{name}", value, "a real number") from None
    if not math.isfinite(v):
        raise InputError(f"{cls}.{name}", value, "a finite number")
    if lo is not None and (v <= lo if lo_open else v < lo):
        raise InputError(f"{cls}.{name}", value, f"must be {'>' if lo_open else '>='} {lo}")
    if hi is not None and v > hi:
        raise InputError(f"{cls}.{name}", value, f"must be <= {hi}")
    return v


@dataclass(frozen=True)
class FlapLagBlade:
    """Nondimensional data of a rigid flap-lag blade (hinges at the axis, see the module).

    Parameters
    ----------
    gamma : float
        Lock number ``rho a c R^4 / I_b``, > 0.
    nu_beta : float
        Rotating flap frequency per rev at zero pitch, ``>= 1`` (1: articulated, no spring).
    nu_zeta : float
        Rotating lag frequency per rev at zero pitch, ``>= 0``.
    coupling : float
        Ormiston & Hodges' elastic coupling parameter ``R`` in ``[0, 1]``.
    precone : float
        Precone ``beta_p`` (rad): the flap angle at which the springs are unloaded.
    flap_damping, lag_damping : float
        Hinge viscous dampers per ``I_b Omega``, ``>= 0``.
    lift_slope : float
        Section lift-curve slope ``a`` (1/rad), > 0 (enters through ``c_d0 / a`` and ``C_T``).
    c_d0 : float
        Profile drag coefficient, ``>= 0``.
    solidity : float
        Rotor solidity ``sigma = N_b c / (pi R)``, > 0 (for the thrust coefficient).
    root : float
        Start of the lifting span per ``R`` (hinge offset or root cutout), in ``[0, tip_loss)``.
    tip_loss : float
        Tip-loss factor ``B`` in ``(0, 1]``: lift acts on ``x <= B``.
    gauss_points : int
        Spanwise Gauss points; the integrands are polynomials of degree 4 in ``x``, which
        3 points already integrate exactly (on each side of the reversed-flow boundary).
    reversed_flow : bool
        Use the reversed-flow section loads where ``u_T < 0``
        (:mod:`floquet_blade.aero.loads`); the span is split at the boundary ``u_T = 0``.
    lag_damper : DamperStateSpace, optional
        A lag damper's law in the azimuth and per ``I_b Omega^2``
        (:meth:`floquet_blade.rotor.dampers.DamperStateSpace.per_rev`): its moment
        ``m_d = C a + D zeta + E zeta'`` enters the lag equation and its internal states
        ``a' = A a + B zeta`` (an elastomer's chain) follow the four states of the blade,
        ``X = [beta, zeta, beta', zeta', a_1 .. a_n]``.

    Examples
    --------
    >>> b = FlapLagBlade(gamma=5.0, nu_beta=1.15, nu_zeta=0.7, c_d0=0.01)
    >>> round(b.c_d0 / b.lift_slope, 6), b.coupling
    (0.001745, 0.0)
    >>> b.with_(coupling=1.0).coupling
    1.0
    """

    gamma: float
    nu_beta: float
    nu_zeta: float
    coupling: float = 0.0
    precone: float = 0.0
    flap_damping: float = 0.0
    lag_damping: float = 0.0
    lift_slope: float = 5.73
    c_d0: float = 0.0
    solidity: float = 0.1
    root: float = 0.0
    tip_loss: float = 1.0
    gauss_points: int = 4
    reversed_flow: bool = True
    lag_damper: DamperStateSpace | None = None

    def __post_init__(self):
        s = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        if not isinstance(self.reversed_flow, (bool, np.bool_)):
            raise InputError("FlapLagBlade.reversed_flow", self.reversed_flow, "true or false")
        c = "FlapLagBlade"
        s("gamma", _num(c, "gamma", self.gamma, lo=0, lo_open=True))
        s("nu_beta", _num(c, "nu_beta", self.nu_beta, lo=1.0))
        s("nu_zeta", _num(c, "nu_zeta", self.nu_zeta, lo=0.0))
        s("coupling", _num(c, "coupling", self.coupling, lo=0.0, hi=1.0))
        s("precone", _num(c, "precone", self.precone))
        s("flap_damping", _num(c, "flap_damping", self.flap_damping, lo=0.0))
        s("lag_damping", _num(c, "lag_damping", self.lag_damping, lo=0.0))
        s("lift_slope", _num(c, "lift_slope", self.lift_slope, lo=0, lo_open=True))
        s("c_d0", _num(c, "c_d0", self.c_d0, lo=0.0))
        s("solidity", _num(c, "solidity", self.solidity, lo=0, lo_open=True))
        s("tip_loss", _num(c, "tip_loss", self.tip_loss, lo=0, lo_open=True, hi=1.0))
        s("root", _num(c, "root", self.root, lo=0.0))
        if not self.root < self.tip_loss:
            raise InputError(f"{c}.root", self.root,
                             "the lifting span is empty: root must be < tip_loss = "
                             f"{self.tip_loss}")
        g = self.gauss_points
        if isinstance(g, bool) or not isinstance(g, (int, np.integer)) or g < 3:
            raise InputError(f"{c}.gauss_points", g, "an integer >= 3")
        d = self.lag_damper
        if d is not None:
            if not isinstance(d, DamperStateSpace):
                raise InputError(f"{c}.lag_damper", type(d).__name__,
                                 "a DamperStateSpace per rev (Damper.state_space().per_rev("
                                 "I_b, Omega)) or None")
            if d.E < 0 or not np.all(np.isfinite(np.concatenate(
                    [d.A.ravel(), d.B, d.C, [d.D, d.E]]))):
                raise InputError(f"{c}.lag_damper", d, "finite coefficients, E >= 0")
        if self.coupling > 0 and (self.nu_beta <= 1.0 or self.nu_zeta <= 0.0):
            raise InputError(f"{c}.coupling", self.coupling,
                             "R > 0 needs flap and lag springs (nu_beta > 1 and nu_zeta > 0): "
                             "the series spring model divides by their stiffnesses")

    def with_(self, **changes) -> "FlapLagBlade":
        """A modified, re-validated copy."""
        return dataclasses.replace(self, **changes)

    @property
    def damper_states(self) -> int:
        """Internal states of the lag damper (0 without one, or for a viscous one)."""
        return 0 if self.lag_damper is None else self.lag_damper.states

    @property
    def states(self) -> int:
        """Length of the state ``X = [beta, zeta, beta', zeta', a_1 .. a_n]``."""
        return 4 + self.damper_states

    @property
    def labels(self) -> tuple[str, ...]:
        """Names of the states: ``beta, zeta, beta', zeta'`` and the damper's ``a1 .. an``."""
        return ("beta", "zeta", "beta'", "zeta'") + tuple(
            f"a{j + 1}" for j in range(self.damper_states))

    @property
    def drag_ratio(self) -> float:
        """``c_d0 / a``."""
        return self.c_d0 / self.lift_slope

    def span(self) -> tuple[np.ndarray, np.ndarray]:
        """Gauss nodes and weights on the lifting span ``[root, tip_loss]``."""
        return self._span

    @functools.cached_property
    def _unit(self) -> tuple[np.ndarray, np.ndarray]:
        """Gauss nodes and weights on ``[0, 1]``."""
        xg, wg = np.polynomial.legendre.leggauss(int(self.gauss_points))
        return 0.5 * (xg + 1.0), 0.5 * wg

    @functools.cached_property
    def _span(self) -> tuple[np.ndarray, np.ndarray]:
        xg, wg = np.polynomial.legendre.leggauss(int(self.gauss_points))
        a, b = self.root, self.tip_loss
        return a + 0.5 * (b - a) * (xg + 1.0), 0.5 * (b - a) * wg


@dataclass(frozen=True)
class FlapLagFlight:
    """Operating point of the rigid flap-lag blade (angles in rad).

    Parameters
    ----------
    mu : float
        Advance ratio, ``>= 0``.
    theta_0, theta_1c, theta_1s : float
        Collective and cyclic pitch: ``theta_0 + theta_1c cos psi + theta_1s sin psi``.
    twist : float
        Linear twist ``theta_tw`` (rad per ``R``), pitch ``theta_0 + theta_tw x`` along
        the span (``theta_0`` is the pitch extrapolated to the rotation axis).
    inflow : float
        Uniform inflow ratio ``lambda``, positive down through the disc.
    """

    mu: float = 0.0
    theta_0: float = 0.0
    theta_1c: float = 0.0
    theta_1s: float = 0.0
    twist: float = 0.0
    inflow: float = 0.0

    def __post_init__(self):
        c = "FlapLagFlight"
        object.__setattr__(self, "mu", _num(c, "mu", self.mu, lo=0.0))
        for k in ("theta_0", "theta_1c", "theta_1s", "twist", "inflow"):
            object.__setattr__(self, k, _num(c, k, getattr(self, k)))
        for k in ("theta_0", "theta_1c", "theta_1s"):
            if abs(getattr(self, k)) >= math.pi / 2:
                raise InputError(f"{c}.{k}", getattr(self, k),
                                 "a pitch angle in radians, |theta| < pi/2 (a larger value "
                                 "looks like degrees)")

    def with_(self, **changes) -> "FlapLagFlight":
        """A modified, re-validated copy."""
        return dataclasses.replace(self, **changes)

    @property
    def hover(self) -> bool:
        """No advance ratio and no cyclic pitch: the equilibrium is constant."""
        return self.mu == 0.0 and self.theta_1c == 0.0 and self.theta_1s == 0.0

    def root_pitch(self, psi) -> np.ndarray:
        """Pitch at the feathering bearing, ``theta_0 + theta_1c cos psi + theta_1s sin psi``."""
        psi = np.asarray(psi, dtype=float)
        return self.theta_0 + self.theta_1c * np.cos(psi) + self.theta_1s * np.sin(psi)


def spring_matrix(blade: FlapLagBlade, theta) -> np.ndarray:
    """Nonrotating spring matrix ``[[K_bb, K_bz], [K_zb, K_zz]]`` at pitch ``theta``.

    Shape ``theta.shape + (2, 2)``. See the module notes (Ormiston & Hodges' series model).

    Examples
    --------
    >>> b = FlapLagBlade(gamma=5.0, nu_beta=1.15, nu_zeta=1.5, coupling=1.0)
    >>> K = spring_matrix(b, 0.3)             # R = 1: the blade springs rotated by theta
    >>> wb2, wz2 = 1.15**2 - 1, 1.5**2
    >>> bool(np.allclose(np.linalg.eigvalsh(K), [wb2, wz2]))
    True
    """
    th = np.asarray(theta, dtype=float)
    wb2 = blade.nu_beta ** 2 - 1.0
    wz2 = blade.nu_zeta ** 2
    R = blade.coupling
    s, c = np.sin(th), np.cos(th)
    dw = wz2 - wb2
    if R > 0 and R < 1:
        delta = 1.0 + R * (1.0 - R) * dw * dw * s * s / (wb2 * wz2)
    else:
        delta = np.ones_like(th)
    K = np.empty(th.shape + (2, 2))
    K[..., 0, 0] = (wb2 + R * dw * s * s) / delta
    K[..., 1, 1] = (wz2 - R * dw * s * s) / delta
    K[..., 0, 1] = K[..., 1, 0] = R * dw * s * c / delta
    return K


def _unpack(X):
    X = np.asarray(X, dtype=float)
    return X[..., 0], X[..., 1], X[..., 2], X[..., 3]


def _boundary(blade, flight, psi, X):
    """``u_T = c1 x + c0``: the coefficients and the reversed-flow boundary ``x_r = -c0/c1``."""
    b, z, bd, zd = _unpack(X)
    mu, lam = flight.mu, flight.inflow
    c1 = np.cos(b) + zd
    c0 = (mu * (np.sin(psi) * np.cos(z) + np.cos(psi) * np.sin(z) * np.cos(b))
          - lam * np.sin(b) * np.sin(z))
    with np.errstate(divide="ignore", invalid="ignore"):
        xr = np.where(c1 != 0, -c0 / c1, np.inf)
    return c0, c1, xr


def velocities(blade: FlapLagBlade, flight: FlapLagFlight, psi, X):
    """Section pitch and velocities at the Gauss nodes: ``theta, u_T, u_P`` of shape
    ``psi.shape + (nodes,)``, and the nodes and weights ``x, w``. With reversed flow the
    lifting span is split at ``u_T = 0`` (two Gauss sets, one of them of zero length when the
    boundary is off the span), so that each piece integrates a polynomial."""
    psi = np.asarray(psi, dtype=float)
    b, z, bd, zd = (v[..., None] for v in _unpack(X))
    mu, lam = flight.mu, flight.inflow
    if blade.reversed_flow and mu > 0:
        _, _, xr = _boundary(blade, flight, psi, X)
        a, e = blade.root, blade.tip_loss
        sp_ = np.clip(np.nan_to_num(xr, nan=a, posinf=a, neginf=a), a, e)[..., None]
        xg, wg = blade._unit
        x = np.concatenate([a + (sp_ - a) * xg, sp_ + (e - sp_) * xg], axis=-1)
        w = np.concatenate([(sp_ - a) * wg, (e - sp_) * wg], axis=-1)
    else:
        x, w = blade.span()
    sp, cp = np.sin(psi)[..., None], np.cos(psi)[..., None]
    sb, cb, sz, cz = np.sin(b), np.cos(b), np.sin(z), np.cos(z)
    uT = x * (cb + zd) + mu * (sp * cz + cp * sz * cb) - lam * sb * sz
    uP = lam * cb + x * (bd * cz + sb * sz) + mu * cp * sb
    theta = flight.root_pitch(psi)[..., None] + flight.twist * x
    return theta, uT, uP, x, w


def _forces(blade, flight, psi, X):
    """Generalized aerodynamic forces ``Q_beta, Q_zeta`` and the integrals they need."""
    theta, uT, uP, x, w = velocities(blade, flight, psi, X)
    fz, fx = loads_unchecked(theta, uT, uP, blade.drag_ratio, blade.reversed_flow)
    Iz = np.sum(w * x * fz, axis=-1)
    Ix = np.sum(w * x * fx, axis=-1)
    return Iz, Ix


def _inertia(X):
    """Inertial terms ``I_beta`` (less ``cos^2 zeta beta''``) and ``I_zeta`` (less ``zeta''``)."""
    b, z, bd, zd = _unpack(X)
    sb, cb, sz, cz = np.sin(b), np.cos(b), np.sin(z), np.cos(z)
    Ib = cz * cz * (2.0 * sb * zd + sb * cb) - 2.0 * sz * cz * bd * zd
    Iz = -2.0 * sb * cz * cz * bd + sz * cz * (bd * bd - sb * sb)
    return Ib, Iz


def _generalized(blade, flight, psi, X):
    """``g_beta, g_zeta``: the right-hand sides with ``cos^2 zeta beta'' = g_beta``,
    ``zeta'' = g_zeta``."""
    psi = np.asarray(psi, dtype=float)
    b, z, bd, zd = _unpack(X)
    K = spring_matrix(blade, flight.root_pitch(psi))
    Az, Ax = _forces(blade, flight, psi, X)
    Ib, Iz = _inertia(X)
    db = b - blade.precone
    g = blade.gamma / 2.0
    gb = g * np.cos(z) * Az - Ib - blade.flap_damping * bd - K[..., 0, 0] * db - K[..., 0, 1] * z
    gz = -g * Ax - Iz - blade.lag_damping * zd - K[..., 1, 0] * db - K[..., 1, 1] * z
    d = blade.lag_damper
    if d is not None:
        gz = gz - d.D * z - d.E * zd
        if d.states:
            gz = gz - X[..., 4:] @ d.C
    return gb, gz


def rates(blade: FlapLagBlade, flight: FlapLagFlight, psi, X) -> np.ndarray:
    """``X' = f(psi, X)`` of the nonlinear equations, for ``X`` of shape ``(..., 4)``.

    Examples
    --------
    Without aerodynamics and pitch the blade is a pair of oscillators,
    ``beta'' = -nu_beta^2 beta`` and ``zeta'' = -nu_zeta^2 zeta`` to first order:

    >>> b = FlapLagBlade(gamma=1e-12, nu_beta=1.1, nu_zeta=0.3)
    >>> np.round(rates(b, FlapLagFlight(), 0.0, [1e-6, 2e-6, 0.0, 0.0]) / 1e-6, 6)
    array([ 0.  ,  0.  , -1.21, -0.18])
    """
    X = np.asarray(X, dtype=float)
    gb, gz = _generalized(blade, flight, psi, X)
    cz = np.cos(X[..., 1])
    n = blade.states
    if X.shape[-1] != n:
        raise InputError("X", f"<{X.shape[-1]} states>", f"the blade's {n} states "
                         f"{', '.join(blade.labels)}")
    out = np.empty(np.broadcast_shapes(X.shape, np.shape(psi) + (n,)))
    out[..., 0] = X[..., 2]
    out[..., 1] = X[..., 3]
    out[..., 2] = gb / (cz * cz)
    out[..., 3] = gz
    if n > 4:
        d = blade.lag_damper
        out[..., 4:] = X[..., 4:] @ d.A.T + X[..., 1, None] * d.B
    return out


def section_loads(blade: FlapLagBlade, flight: FlapLagFlight, psi, X):
    """At the Gauss nodes of :func:`velocities`: ``uT, uP, x, w`` (velocities, stations,
    weights), the loads ``fz, fx`` and their partials (:func:`~floquet_blade.aero.loads.
    load_partials`) -- what the linearized loads of :func:`jacobian` and of the
    air-resonance rotor start from."""
    theta, uT, uP, x, w = velocities(blade, flight, psi, X)
    d, rf = blade.drag_ratio, blade.reversed_flow
    fz, fx = loads_unchecked(theta, uT, uP, d, rf)
    return uT, uP, x, w, fz, fx, load_partials(theta, uT, uP, d, reversed_flow=rf)


def jacobian(blade: FlapLagBlade, flight: FlapLagFlight, psi, X) -> np.ndarray:
    """``df/dX`` of :func:`rates` (analytic), shape ``(..., 4, 4)``: the matrix of the
    linear perturbation equations ``dX' = A(psi) dX`` about the motion ``X(psi)``."""
    psi = np.asarray(psi, dtype=float)
    X = np.asarray(X, dtype=float)
    b, z, bd, zd = _unpack(X)
    uT, uP, x, w, fz, fx, p = section_loads(blade, flight, psi, X)
    rf = blade.reversed_flow
    mu, lam = flight.mu, flight.inflow
    bb, zz = b[..., None], z[..., None]
    bdd = bd[..., None]
    sp, cp = np.sin(psi)[..., None], np.cos(psi)[..., None]
    sb, cb, sz, cz = np.sin(bb), np.cos(bb), np.sin(zz), np.cos(zz)
    one = np.ones_like(uT)
    # partial derivatives of u_T, u_P with respect to (beta, zeta, beta', zeta')
    duT = [-x * sb - mu * cp * sz * sb - lam * cb * sz,
           mu * (-sp * sz + cp * cz * cb) - lam * sb * cz,
           0.0 * one,
           x * one]
    duP = [-lam * sb + x * cb * sz + mu * cp * cb,
           x * (-bdd * sz + sb * cz),
           x * cz * one,
           0.0 * one]
    Iz_ = np.sum(w * x * fz, axis=-1)
    dAz = np.stack([np.sum(w * x * (p.dFz_dUT * duT[j] + p.dFz_dUP * duP[j]), axis=-1)
                    for j in range(4)], axis=-1)
    dAx = np.stack([np.sum(w * x * (p.dFx_dUT * duT[j] + p.dFx_dUP * duP[j]), axis=-1)
                    for j in range(4)], axis=-1)
    if rf and mu > 0:
        # F_x jumps by 2 U_P^2 where u_T = 0: the moving boundary x_r adds
        # x_r (f_x(x_r-) - f_x(x_r+)) dx_r/dX to d(int x f_x)/dX (Leibniz)
        c0, c1, xr = _boundary(blade, flight, psi, X)
        inside = (xr > blade.root) & (xr <= blade.tip_loss)    # at the tip: its limit
        if np.any(inside):
            Sb_, Cb_, Sz_, Cz_ = np.sin(b), np.cos(b), np.sin(z), np.cos(z)
            sp0, cp0 = np.sin(psi), np.cos(psi)
            xr_ = np.where(inside, xr, 0.0)
            c1_ = np.where(inside, c1, 1.0)
            uPr = lam * Cb_ + xr_ * (bd * Cz_ + Sb_ * Sz_) + mu * cp0 * Sb_
            jump = np.where(inside, 2.0 * xr_ * uPr * uPr * np.sign(c1_), 0.0)
            dc0 = [-mu * cp0 * Sz_ * Sb_ - lam * Cb_ * Sz_,
                   mu * (-sp0 * Sz_ + cp0 * Cz_ * Cb_) - lam * Sb_ * Cz_, 0.0, 0.0]
            dc1 = [-Sb_, 0.0, 0.0, 1.0]
            for j in range(4):
                dxr = -dc0[j] / c1_ + c0 * dc1[j] / (c1_ * c1_)
                dAx[..., j] += jump * dxr
    g = blade.gamma / 2.0
    Sb, Cb, Sz, Cz = np.sin(b), np.cos(b), np.sin(z), np.cos(z)
    dQb = g * Cz[..., None] * dAz
    dQb[..., 1] += -g * Sz * Iz_
    dQz = -g * dAx
    # inertial terms
    dIb = np.stack([Cz * Cz * (2 * Cb * zd + np.cos(2 * b)),
                    -2 * Sz * Cz * (2 * Sb * zd + Sb * Cb) - 2 * np.cos(2 * z) * bd * zd,
                    -np.sin(2 * z) * zd,
                    2 * Sb * Cz * Cz - np.sin(2 * z) * bd], axis=-1)
    dIz = np.stack([-2 * Cb * Cz * Cz * bd - 2 * Sz * Cz * Sb * Cb,
                    4 * Sb * Sz * Cz * bd + np.cos(2 * z) * (bd * bd - Sb * Sb),
                    -2 * Sb * Cz * Cz + 2 * Sz * Cz * bd,
                    np.zeros_like(b)], axis=-1)
    K = spring_matrix(blade, flight.root_pitch(psi))
    dgb = dQb - dIb
    dgz = dQz - dIz
    dgb[..., 0] -= K[..., 0, 0]
    dgb[..., 1] -= K[..., 0, 1]
    dgb[..., 2] -= blade.flap_damping
    dgz[..., 0] -= K[..., 1, 0]
    dgz[..., 1] -= K[..., 1, 1]
    dgz[..., 3] -= blade.lag_damping
    gb, _ = _generalized(blade, flight, psi, X)
    c2 = Cz * Cz
    row_b = dgb / c2[..., None]
    row_b[..., 1] += gb * 2.0 * Sz / (c2 * Cz)
    n = blade.states
    A = np.zeros(np.broadcast_shapes(X.shape[:-1], psi.shape) + (n, n))
    A[..., 0, 2] = 1.0
    A[..., 1, 3] = 1.0
    A[..., 2, :4] = row_b
    A[..., 3, :4] = dgz
    d = blade.lag_damper
    if d is not None:  # the damper moment in the lag row, its states' own equations
        A[..., 3, 1] -= d.D
        A[..., 3, 3] -= d.E
        if n > 4:
            A[..., 3, 4:] = -d.C
            A[..., 4:, 4:] = d.A
            A[..., 4:, 1] = d.B
    return A


def thrust_coefficient(blade: FlapLagBlade, flight: FlapLagFlight, psi, X) -> np.ndarray:
    """Instantaneous rotor thrust coefficient of blades moving like ``X(psi)``.

    ``C_T = sigma a / 2 int (f_z cos beta + f_x sin beta sin zeta) dx``: the vertical
    component of the section force ``F_z e3 - F_x e2`` summed over the blades (each blade
    carries ``C_T / N_b``); the steady thrust is its average over the azimuth.

    Examples
    --------
    Hover, untwisted blade, no flapping: ``sigma a / 2 (theta_0 / 3 - lambda / 2)``:

    >>> b = FlapLagBlade(gamma=5.0, nu_beta=1.1, nu_zeta=0.7, solidity=0.1, lift_slope=6.0)
    >>> f = FlapLagFlight(theta_0=0.15, inflow=0.05)
    >>> round(float(thrust_coefficient(b, f, 0.0, [0, 0, 0, 0])), 12)   # 0.3 (0.05 - 0.025)
    0.0075
    """
    theta, uT, uP, x, w = velocities(blade, flight, psi, X)
    fz, fx = loads_unchecked(theta, uT, uP, blade.drag_ratio, blade.reversed_flow)
    X = np.asarray(X, dtype=float)
    b, z = X[..., 0][..., None], X[..., 1][..., None]
    integrand = fz * np.cos(b) + fx * np.sin(b) * np.sin(z)
    return 0.5 * blade.solidity * blade.lift_slope * np.sum(w * integrand, axis=-1)
