"""The in-plane aerodynamics of an elastic blade with lag coordinates (``docs/lag.md`` section 12).

The flap-torsion matrices (:mod:`floquet_blade.aero.matrices`) are the linearization of
Johnson's normal load ``F_z`` (:mod:`floquet_blade.aero.loads`) about ``theta = 0``,
``U_P = 0``: ``F_z`` is linear in ``theta`` and ``U_P``, so its partials
``dF_z/dtheta = U_T |U_T|`` and ``dF_z/dU_P = -|U_T|`` do not depend on the operating point
and those blocks stay as they are. A blade with in-plane bending ``v = sum g_i q_i`` (lead
positive) adds, linearized about the steady operating point (pitch ``theta_op``, inflow
velocity ``U_P0``, steady flap slope ``w_0'``, steady normal load ``F_z0``), the
perturbations

    dU_T  = vdot + mu Omega R cos(psi) v'
    dU_P  = wdot + mu Omega R cos(psi) w' - s_sigma thetadot  +  Omega w_0' v
    dtheta = theta

(the last ``dU_P`` term is the kinematic pitch-lag coupling: a coned section moving in the
lag direction meets the rotation partly as downwash; it is ``x sin(beta) sin(zeta)`` of the
rigid flap-lag blade). With the generalized forces ``Q_w = int h F_z``,
``Q_theta = int th e_sigma F_z`` and ``Q_v = -int g F_x`` (``F_x`` against the rotation)
and the partials of :func:`~floquet_blade.aero.loads.load_partials` at the operating point
(reversed-flow forms where ``U_T < 0``), moved to the left-hand side::

    C[i,j] += int g_i [F_x,UT g_j + F_x,UP (h_j - s_sigma th_j)]
    K[i,j] += int g_i [F_x,UT V g_j' + F_x,UP (V h_j' + Omega w_0' g_j) + F_x,theta th_j]
    C[i,j] -= int (h_i + e_sigma th_i) F_z,UT g_j
    K[i,j] -= int (h_i + e_sigma th_i) [F_z,UT V g_j' + F_z,UP Omega w_0' g_j]
    K[i,j] -= int F_z0 w_0'(r) int_e^r g_i' g_j' ds dr                  (load tilt)

with ``V = mu Omega R cos(psi)``. The last term is the work of the steady normal load through
the foreshortening ``u = -1/2 int_e^r (v'^2 + w'^2) ds`` of a coned blade that lags: the
section normal of a blade flapped before it lags has no in-plane component, so a lag
displacement moves the loaded section inward along a tilted normal. For a rigid blade on the
axis it is the centrifugal ``-beta_0^2`` of the lag equation (Ormiston & Hodges, 1972).

Kept and dropped (the ordering ``theta, lambda, w_0' ~ eps``, ``c_d0/a, v_0' ~ eps^2``;
flap and torsion equations to ``O(eps)``, lag equation to ``O(eps^2)``, as Ormiston &
Hodges): dropped are the coning's change of ``U_T`` (``-Omega int w_0' w'``: ``O(eps^2)``
in the flap equation, ``O(eps^3)`` in the lag equation), the steady lag's kinematic term
``Omega v_0 w'``, the second-order tilt of the normal load in the flap equation, and the
products of the lag velocity with the steady pitch rate in the non-circulatory loads
(zero in hover). The non-circulatory loads of the flap-torsion model stay as they are;
they hold no ``U_T`` perturbation from lag in hover.

The spanwise quadrature is :meth:`floquet_blade.aero.matrices.AeroModel.nodes` (Gauss
points between the element nodes and property stations, split at the reversed-flow radius,
where ``F_x`` jumps).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..case.data import Case
from .loads import load_partials
from .matrices import AeroModel

__all__ = ["LagAero", "OperatingPoint"]


@dataclass(frozen=True)
class OperatingPoint:
    """The steady state the in-plane loads are linearized about, per azimuth.

    Attributes
    ----------
    inflow : float
        Uniform inflow ratio ``lambda`` (positive down through the disc).
    q0, q0_dot : ndarray ``(m, n)``
        Steady generalized coordinates and their time derivatives (1/s) at each azimuth
        (constant and zero in hover).
    """

    inflow: float
    q0: np.ndarray
    q0_dot: np.ndarray


class LagAero:
    """The in-plane and flap-lag aerodynamic matrices of an elastic blade (module notes).

    Parameters
    ----------
    case : Case
        Rotor, chord, twist, elastic axis and centres, lift slope, ``c_d0``, controls.
    structure : GeneralizedStructure
        ``shapes(r)``, ``lag_shapes(r)`` and ``fem.nodes`` (``fb.generalized(case)``).
    gauss_points : int, optional
        As :class:`~floquet_blade.aero.matrices.AeroModel`.
    """

    def __init__(self, case: Case, structure, *, gauss_points: int | None = None):
        self.case = case
        self.structure = structure
        self.model = AeroModel(case, structure, gauss_points=gauss_points)
        self.n = len(structure.kinds)
        self._full = None                  # int_e^r_k g_i' g_j' ds at the nodes (tilt)
        self._table = None                 # shapes at the unsplit intervals' Gauss nodes
        self._inner_fixed = None           # int_e^r g_i' g_j' ds at those nodes

    # -- the shapes at the quadrature nodes, cached --------------------------------------
    def _fixed_nodes(self) -> tuple[np.ndarray, dict]:
        """The Gauss nodes of the unsplit intervals between the breaks (sorted) and the
        five shape arrays there: every azimuth's nodes are these but for the interval that
        holds the reversed-flow radius, computed by the same formula, so bitwise equal."""
        if self._table is None:
            r, _ = self.model.nodes(0.0, np.array([0.0]))   # r* = r0: the unsplit intervals
            xf = np.unique(r.ravel())
            h, dh, th = (np.asarray(x, float) for x in self.structure.shapes(xf))
            g, dg = (np.asarray(x, float) for x in self.structure.lag_shapes(xf))
            self._table = (xf, dict(h=h, dh=dh, th=th, g=g, dg=dg))
        return self._table

    def _lookup(self, rr: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For flat radii ``rr``: the index into the fixed nodes and whether it matches
        exactly."""
        xf, _ = self._fixed_nodes()
        k = np.clip(np.searchsorted(xf, rr), 0, xf.size - 1)
        return k, xf[k] == rr

    def shapes_at(self, r: np.ndarray) -> dict:
        """``h, dh, th, g, dg`` at nodes ``r`` (any shape): arrays ``(n, *r.shape)``, the
        fixed nodes' from the table, the others (the split interval's) evaluated."""
        r = np.asarray(r, dtype=float)
        rr = r.ravel()
        _, tab = self._fixed_nodes()
        k, hit = self._lookup(rr)
        out = {key: v[:, k] for key, v in tab.items()}
        miss = np.flatnonzero(~hit)
        if miss.size:
            h, dh, th = (np.asarray(x, float) for x in self.structure.shapes(rr[miss]))
            g, dg = (np.asarray(x, float) for x in self.structure.lag_shapes(rr[miss]))
            for key, v in zip(("h", "dh", "th", "g", "dg"), (h, dh, th, g, dg)):
                out[key][:, miss] = v
        return {key: v.reshape((self.n,) + r.shape) for key, v in out.items()}

    def inner_at(self, r: np.ndarray) -> np.ndarray:
        """``int_e^r g_i' g_j' ds`` at nodes ``r`` (any shape): ``(n, n, *r.shape)``, the
        fixed nodes' tabulated once."""
        r = np.asarray(r, dtype=float)
        rr = r.ravel()
        if self._full is None:
            self._full = _inner_table(self.structure)
        if self._inner_fixed is None:
            xf, _ = self._fixed_nodes()
            self._inner_fixed = _inner_lag(self.structure, xf, self._full)
        k, hit = self._lookup(rr)
        out = self._inner_fixed[:, :, k]
        miss = np.flatnonzero(~hit)
        if miss.size:
            out[:, :, miss] = _inner_lag(self.structure, rr[miss], self._full)
        return out.reshape((self.n, self.n) + r.shape)

    # -- what the section sees -----------------------------------------------------------
    def pitch(self, r: np.ndarray, psi: np.ndarray) -> np.ndarray:
        """Geometric pitch ``theta_0 + twist(r) + theta_1c cos psi + theta_1s sin psi``
        at nodes ``r`` ``(m, K)`` and azimuths ``psi`` ``(m,)``."""
        fl = self.case.flight
        th0 = float(getattr(fl, "theta_0", 0.0) or 0.0)
        c1 = float(getattr(fl, "theta_1c", 0.0) or 0.0)
        s1 = float(getattr(fl, "theta_1s", 0.0) or 0.0)
        tw = self.case.blade.at("twist", r.ravel()).reshape(r.shape)
        return th0 + tw + (c1 * np.cos(psi) + s1 * np.sin(psi))[:, None]

    def arms(self, r: np.ndarray, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(e_sigma, s_sigma)`` at nodes ``r`` on flow side ``sigma``: the moment arm of the
        lift about the elastic axis and the distance of the 3/4 (1/4) chord point aft of it."""
        cs = self.case
        c = cs.blade.at("chord", r.ravel()).reshape(r.shape)
        x = np.asarray(cs.x_ea_at(r.ravel()), dtype=float).reshape(r.shape)
        al, bf, br = cs.aero.arms()
        fwd = sigma > 0
        e = np.where(fwd, (x - (al * x + bf)) * c, (x - (al * x + br)) * c)
        s = np.where(fwd, (0.75 - x) * c, (0.25 - x) * c)
        return e, s

    def nodes(self, psi: np.ndarray):
        """Spanwise nodes and weights ``(m, K)`` (split at the reversed-flow radius)."""
        return self.model.nodes(self.case.mu, psi)

    def state(self, psi, op: OperatingPoint):
        """The section quantities at the nodes: a dict of ``(m, K)`` arrays (``r``, ``w``,
        ``U_T``, ``U_P0``, ``theta``, ``sigma``, ``factor`` = 1/2 rho a c, ``e``, ``s``,
        ``w0p`` the steady flap slope) and the shapes ``(n, m, K)``."""
        cs = self.case
        a, R, Om = cs.aero, cs.rotor.radius, cs.rotor.omega
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        r, w = self.nodes(psi)
        m, K = r.shape
        n = self.n
        sh = self.shapes_at(r)
        h, dh, th = sh["h"], sh["dh"], sh["th"]
        q0 = np.broadcast_to(np.asarray(op.q0, float), (m, n))
        q0d = np.broadcast_to(np.asarray(op.q0_dot, float), (m, n))
        UT = Om * (r + cs.mu * R * np.sin(psi)[:, None])
        sigma = np.where(UT < 0, -1.0, 1.0) if a.reversed_flow else np.ones_like(UT)
        e, s = self.arms(r, sigma)
        V = (cs.mu * Om * R * np.cos(psi))[:, None]
        w0p = np.einsum("mj,jmk->mk", q0, dh)
        th_el = np.einsum("mj,jmk->mk", q0, th)
        UP0 = (op.inflow * Om * R + np.einsum("mj,jmk->mk", q0d, h) + V * w0p
               - s * np.einsum("mj,jmk->mk", q0d, th))
        c = cs.blade.at("chord", r.ravel()).reshape(r.shape)
        factor = 0.5 * a.rho * a.lift_slope * c
        theta = self.pitch(r, psi) + th_el
        return dict(r=r, w=w, UT=UT, UP0=UP0, theta=theta, sigma=sigma, factor=factor, e=e,
                    s=s, V=V, w0p=w0p), sh

    def steady_loads(self, psi, op: OperatingPoint):
        """``(F_z0, F_x0, M_0)`` per unit span at the nodes (N/m, N/m, N m/m) and the node
        data: the loads at the operating point (``M_0 = e_sigma F_z0``)."""
        from .loads import loads_unchecked

        st, sh = self.state(psi, op)
        a = self.case.aero
        Fz, Fx = loads_unchecked(st["theta"], st["UT"], st["UP0"], a.c_d0 / a.lift_slope,
                                 bool(a.reversed_flow))
        Fz, Fx = st["factor"] * Fz, st["factor"] * Fx
        return Fz, Fx, st["e"] * Fz, st, sh

    def generalized_loads(self, psi, op: OperatingPoint) -> np.ndarray:
        """``Q_i = int (h_i F_z0 + th_i e F_z0 - g_i F_x0) dr``, ``(m, n)``: the generalized
        steady loads at the operating point."""
        Fz, Fx, M0, st, sh = self.steady_loads(psi, op)
        w = st["w"]
        return (np.einsum("jmk,mk->mj", sh["h"], w * Fz) + np.einsum("jmk,mk->mj", sh["th"], w * M0)
                - np.einsum("jmk,mk->mj", sh["g"], w * Fx))

    def thrust(self, psi, op: OperatingPoint) -> np.ndarray:
        """``int F_z0 dr`` per blade (N) at each azimuth."""
        Fz, _, _, st, _ = self.steady_loads(psi, op)
        return np.sum(st["w"] * Fz, axis=-1)

    def matrices(self, psi, op: OperatingPoint, *, tilt: bool = True, leibniz: bool = True
                 ) -> tuple[np.ndarray, np.ndarray]:
        """``(C, K)``, each ``(m, n, n)`` (SI, physical time): the terms of the module notes
        to add to the flap-torsion ``C_a(psi)``, ``K_a(psi)``; ``tilt`` and ``leibniz``
        switch the load tilt and the reversed-flow boundary's term (for tests)."""
        a = self.case.aero
        Om = self.case.rotor.omega
        st, sh = self.state(psi, op)
        p = load_partials(st["theta"], st["UT"], st["UP0"], a.c_d0 / a.lift_slope,
                          reversed_flow=bool(a.reversed_flow))
        qa = st["w"] * st["factor"]
        V, s, e, w0p = st["V"], st["s"], st["e"], st["w0p"]
        h, dh, th, g, dg = (sh[k] for k in ("h", "dh", "th", "g", "dg"))
        L = h + e[None] * th                               # flap + torsion rows


        def integ(left, weight, right):
            return self._integ(left, qa * weight, right)

        C = (integ(g, p.dFx_dUT, g) + integ(g, p.dFx_dUP, h) - integ(g, p.dFx_dUP * s, th)
             - integ(L, p.dFz_dUT, g))
        K = (integ(g, p.dFx_dUT * V, dg) + integ(g, p.dFx_dUP * V, dh)
             + integ(g, p.dFx_dUP * Om * w0p, g) + integ(g, p.dFx_dtheta, th)
             - integ(L, p.dFz_dUT * V, dg) - integ(L, p.dFz_dUP * Om * w0p, g))
        if tilt:
            K = K - self._tilt(st, sh, p_loads=None)
        if leibniz and a.reversed_flow and self.case.mu > 0:
            Cb, Kb = self.boundary(psi, op)
            C, K = C - Cb, K - Kb
        return C, K

    @staticmethod
    def _integ(left: np.ndarray, weight: np.ndarray, right: np.ndarray) -> np.ndarray:
        """``sum_k left[i, m, k] weight[m, k] right[j, m, k]``, ``(m, n, n)``: one batched
        matrix product per azimuth."""
        return ((np.moveaxis(left, 0, 1) * weight[:, None, :])
                @ np.moveaxis(right, 0, 1).transpose(0, 2, 1))

    def boundary(self, psi, op: OperatingPoint) -> tuple[np.ndarray, np.ndarray]:
        """The reversed-flow boundary's (Leibniz) term ``(C_b, K_b)``, ``(m, n, n)``.

        ``F_x`` jumps by ``J = f (U_P-^2 + U_P+^2)`` (``f = 1/2 rho a c``; ``2 f U_P0^2``
        without a steady pitch rate) at ``r* = -mu R sin(psi)``, where ``U_T = 0``; a lag
        perturbation moves the boundary by ``-dU_T(r*) / Omega``, so ``Q_v,i`` changes by
        ``J g_i(r*) dU_T(r*) / Omega``: ``C_b = J g_i g_j / Omega`` and
        ``K_b = J g_i V g_j' / Omega`` at ``r*`` (zero when ``r*`` is off the lifting span),
        subtracted from ``C``, ``K``.
        """
        cs = self.case
        R, Om, mu = cs.rotor.radius, cs.rotor.omega, cs.mu
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        m, n = psi.size, self.n
        Cb, Kb = np.zeros((m, n, n)), np.zeros((m, n, n))
        rs = -mu * R * np.sin(psi)
        on = (rs > self.model.r0) & (rs <= self.model.r1)   # tangent at the tip: its limit
        if not np.any(on):
            return Cb, Kb
        k = np.flatnonzero(on)
        r = rs[k]
        h, dh, th = (np.asarray(x, float) for x in self.structure.shapes(r))
        g, dg = (np.asarray(x, float) for x in self.structure.lag_shapes(r))
        q0 = np.broadcast_to(np.asarray(op.q0, float), (m, n))[k]
        q0d = np.broadcast_to(np.asarray(op.q0_dot, float), (m, n))[k]
        V = mu * Om * R * np.cos(psi[k])
        # U_P0 on either side (the arm s_sigma of the pitch rate differs): the jump is
        # F_x(r*-) - F_x(r*+) = f (U_P-^2 + U_P+^2)
        c = cs.blade.at("chord", r)
        x = np.asarray(cs.x_ea_at(r), dtype=float)
        base = (op.inflow * Om * R + np.einsum("pj,jp->p", q0d, h)
                + V * np.einsum("pj,jp->p", q0, dh))
        rate = np.einsum("pj,jp->p", q0d, th)
        up_f = base - (0.75 - x) * c * rate
        up_r = base - (0.25 - x) * c * rate
        f = 0.5 * cs.aero.rho * cs.aero.lift_slope * c
        w = f * (up_f ** 2 + up_r ** 2) / Om
        Cb[k] = np.einsum("p,ip,jp->pij", w, g, g)
        Kb[k] = np.einsum("p,ip,jp->pij", w * V, g, dg)
        return Cb, Kb

    def load_tilt(self, psi, op: OperatingPoint) -> np.ndarray:
        """``int F_z0 w_0'(r) int_e^r g_i' g_j' ds dr``, ``(m, n, n)`` (module notes)."""
        st, sh = self.state(psi, op)
        return self._tilt(st, sh)

    def _tilt(self, st, sh, p_loads=None) -> np.ndarray:
        from .loads import loads_unchecked

        a = self.case.aero
        Fz, _ = loads_unchecked(st["theta"], st["UT"], st["UP0"], a.c_d0 / a.lift_slope,
                                bool(a.reversed_flow))
        Fz = st["factor"] * Fz
        r, w, w0p = st["r"], st["w"], st["w0p"]
        if not np.any(w0p):
            return np.zeros((r.shape[0], self.n, self.n))
        inner = self.inner_at(r)
        m = r.shape[0]
        wt = (w * Fz * w0p)                                  # (m, K)
        return (inner.reshape(self.n * self.n, m, -1).transpose(1, 0, 2)
                @ wt[:, :, None]).reshape(m, self.n, self.n)


def _inner_table(structure) -> np.ndarray:
    """``int_e^{r_k} g_i' g_j' ds`` at the element nodes ``r_k``: ``(n, n, nodes)``."""
    from ..structure.elements import gauss_rule

    xi, wq = gauss_rule(4)
    nodes = np.asarray(structure.fem.nodes, dtype=float)
    n = len(structure.kinds)
    l = np.diff(nodes)
    s = (nodes[:-1, None] + l[:, None] * xi).ravel()
    _, dg = structure.lag_shapes(s)
    dg = np.asarray(dg, float).reshape(n, nodes.size - 1, xi.size)
    per = np.einsum("ieg,jeg,g,e->ije", dg, dg, wq, l)
    return np.concatenate([np.zeros((n, n, 1)), np.cumsum(per, axis=-1)], axis=-1)


def _inner_lag(structure, rr: np.ndarray, full: np.ndarray | None = None) -> np.ndarray:
    """``int_e^r g_i'(s) g_j'(s) ds`` at radii ``rr``: ``(n, n, len(rr))``, exact per
    element (``g'`` is quadratic on an element, the products of degree 4)."""
    from ..structure.elements import gauss_rule

    xi, wq = gauss_rule(4)
    nodes = np.asarray(structure.fem.nodes, dtype=float)
    n = len(structure.kinds)
    if full is None:
        full = _inner_table(structure)
    rr = np.atleast_1d(np.asarray(rr, dtype=float))
    k = np.clip(np.searchsorted(nodes, rr, side="right") - 1, 0, nodes.size - 2)
    d = rr - nodes[k]
    s = nodes[k][:, None] + d[:, None] * xi
    _, dg = structure.lag_shapes(s.ravel())
    dg = np.asarray(dg, float).reshape(n, rr.size, xi.size)
    part = np.einsum("ipg,jpg,g,p->ijp", dg, dg, wq, d)
    return full[:, :, k] + part
