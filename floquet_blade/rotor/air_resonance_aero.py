"""The aerodynamic part of the air-resonance rotor's loads (:mod:`.air_resonance`): the
force and moment on the body of each blade's quasi-steady section loads, linearized in the
blade's flap and lag and in the body's motion, and the blade's generalized forces of the
body's velocity (``docs/ground-resonance.md``, "Air resonance").

The section at ``x = r/R`` sits at ``s(x) = h k + e i_k + (x R - e) e1`` from the body's
roll and pitch centre; its load ``f_z e3 - f_x e2`` (per ``1/2 rho a c R^3 Omega^2``, the
isolated blade's :func:`~floquet_blade.aero.loads.loads_unchecked`) is integrated at the
isolated blade's Gauss points, split at the reversed-flow boundary, whose motion adds the
Leibniz term of the in-plane load's jump. Also here: the small vector helpers both
modules use.
"""

from __future__ import annotations

import numpy as np

from .flap_lag import _boundary, section_loads

__all__: list[str] = []


def _cross(a, b):
    """``a x b`` along the last axis (length 3), broadcast: the operations of
    ``numpy.cross`` (the same bits) without its per-call axis handling, which was most of
    the time of an air-resonance system's ``A(psi)`` (2740 calls a Floquet analysis)."""
    a, b = np.asarray(a), np.asarray(b)
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack(np.broadcast_arrays(a1 * b2 - a2 * b1, a2 * b0 - a0 * b2,
                                        a0 * b1 - a1 * b0), axis=-1)


def _dot(a, b):
    return np.sum(a * b, axis=-1)


def _aero(rot, bd, psi, X, locals_, F_b, M_b, F_u, M_u, Q, F0):
    """Aerodynamic parts of :func:`_terms` (added in place)."""
    blade, flight = bd.blade, bd.eq.flight
    I_b = bd.I_b
    g = blade.gamma / 2.0
    Fc = blade.gamma * I_b / (2.0 * rot.R)              # 1/2 rho a c R^3
    e, R, nh = rot.e, rot.R, rot.nh
    E1, Eb, Ez, E2, E3 = (locals_[n] for n in ("E1", "Eb", "Ez", "E2", "E3"))
    E3b, E2b, E2z, p = (locals_[n] for n in ("E3b", "E2b", "E2z", "p"))
    w, vc = locals_["w"], locals_["vc"]
    uT, uP, x, wt, fz, fx, pa = section_loads(blade, flight, psi, X)
    rf = blade.reversed_flow
    mu, lam = flight.mu, flight.inflow
    b, z, bdot = X[:, 0:1], X[:, 1:2], X[:, 2:3]
    sp, cp = np.sin(psi)[:, None], np.cos(psi)[:, None]
    sb, cb, sz, cz = np.sin(b), np.cos(b), np.sin(z), np.cos(z)
    one = np.ones_like(uT)
    duT = [-x * sb - mu * cp * sz * sb - lam * cb * sz,
           mu * (-sp * sz + cp * cz * cb) - lam * sb * cz, 0.0 * one, x * one]
    duP = [-lam * sb + x * cb * sz + mu * cp * cb, x * (-bdot * sz + sb * cz),
           x * cz * one, 0.0 * one]
    # section positions s(x) = p + (x R - e) e1 (m, nodes, 3)
    rho = x * R - e
    s = p[:, None, :] + rho[..., None] * E1[:, None, :]
    e2, e3 = E2[:, None, :], E3[:, None, :]
    fvec = fz[..., None] * e3 - fx[..., None] * e2      # section force direction x value
    F0 += Fc * np.sum(wt[..., None] * fvec, axis=1)
    # Leibniz data of the reversed-flow boundary (u_T = c1 x + c0 = 0 at x_r)
    leib = None
    if rf and mu > 0:
        c0, c1, xr = _boundary(blade, flight, psi, X)
        inside = (xr > blade.root) & (xr <= blade.tip_loss)    # at the tip: its limit
        if np.any(inside):
            xr_ = np.where(inside, xr, 0.0)
            c1_ = np.where(inside, c1, 1.0)
            Sb_, Cb_, Sz_, Cz_ = sb[:, 0], cb[:, 0], sz[:, 0], cz[:, 0]
            uPr = lam * Cb_ + xr_ * (bdot[:, 0] * Cz_ + Sb_ * Sz_) + mu * cp[:, 0] * Sb_
            J = np.where(inside, 2.0 * uPr * uPr * np.sign(c1_), 0.0)   # f_x(x_r-) - f_x(x_r+)
            s_r = p + (xr_ * R - e)[:, None] * E1
            leib = (xr_, c1_, J, s_r, np.where(inside, c0, 0.0))
            Sb_, Cb_, Sz_, Cz_ = sb[:, 0], cb[:, 0], sz[:, 0], cz[:, 0]
            sp0, cp0 = sp[:, 0], cp[:, 0]
            dc0 = [-mu * cp0 * Sz_ * Sb_ - lam * Cb_ * Sz_,
                   mu * (-sp0 * Sz_ + cp0 * Cz_ * Cb_) - lam * Sb_ * Cz_, 0.0 * Sb_, 0.0 * Sb_]
            dc1 = [-Sb_, 0.0 * Sb_, 0.0 * Sb_, 1.0 + 0.0 * Sb_]

    # the moment arms of the two load directions at every node, once: s x e3, s x e2
    se3, se2 = _cross(s, e3), _cross(s, e2)
    wtx = wt * x

    def integrate(dfz, dfx, dvec_dir=None, ds=None, dxr=None, blade_col=None):
        """Force, moment and blade generalized forces of a load perturbation
        ``dfz e3 - dfx e2 (+ dvec_dir)`` (spanwise sums as weighted sums of the loads;
        ``s x (dfz e3 - dfx e2) = dfz (s x e3) - dfx (s x e2)``)."""
        wz, wx = wt * dfz, wt * dfx
        F = Fc * (np.sum(wz, axis=1)[:, None] * E3 - np.sum(wx, axis=1)[:, None] * E2)
        Mo = Fc * (np.einsum("mk,mkc->mc", wz, se3) - np.einsum("mk,mkc->mc", wx, se2))
        if dvec_dir is not None:
            F = F + Fc * np.sum(wt[..., None] * dvec_dir, axis=1)
            Mo = Mo + Fc * np.sum(wt[..., None] * _cross(s, dvec_dir), axis=1)
        if ds is not None:
            Mo = Mo + Fc * np.sum(wt[..., None] * _cross(ds, fvec), axis=1)
        Qb = g * I_b * cz[:, 0] * np.sum(wtx * dfz, axis=1)
        Qz = -g * I_b * np.sum(wtx * dfx, axis=1)
        if leib is not None and dxr is not None:
            xr_, c1_, J, s_r, _ = leib
            jd = (J * dxr)[:, None]                 # jump of f_x times the boundary's motion
            F = F + Fc * jd * (-E2)
            Mo = Mo + Fc * jd * _cross(s_r, -E2)
            Qz = Qz - g * I_b * xr_ * J * dxr
        return F, Mo, Qb, Qz

    # blade states: the isolated blade's own generalized forces are in A_iso; here the
    # force and moment on the body
    dxr_b = None
    for jj in range(4):
        dfz = pa.dFz_dUT * duT[jj] + pa.dFz_dUP * duP[jj]
        dfx = pa.dFx_dUT * duT[jj] + pa.dFx_dUP * duP[jj]
        if jj == 0:
            ddir = fz[..., None] * E3b[:, None, :] - fx[..., None] * E2b[:, None, :]
            ds = rho[..., None] * Eb[:, None, :]
        elif jj == 1:
            ddir = -fx[..., None] * E2z[:, None, :]
            ds = rho[..., None] * Ez[:, None, :]
        else:
            ddir, ds = None, None
        if leib is not None:
            xr_, c1_, J, s_r, c0 = leib
            dxr_b = -dc0[jj] / c1_ + c0 * dc1[jj] / (c1_ * c1_)
        F, Mo, _, _ = integrate(dfz, dfx, ddir, ds, dxr_b)
        F_b[:, :, jj] += F
        M_b[:, :, jj] += Mo
    # body motion: section velocity v_c + w x s (per Omega R) and the free stream's tilt
    for c in range(2 * nh):
        om = w[:, c]
        v = vc[:, c]
        pitch_disp = c < nh and c >= 2 and rot.rotations[c - 2] == "pitch"
        if not (om.any() or v.any() or pitch_disp):
            continue
        dv = (v[None, None, :] + _cross(np.broadcast_to(om, s.shape), s)) / R
        dUT = _dot(dv, e2)
        dUP = _dot(dv, e3)
        if pitch_disp:                       # air velocity (0, 0, mu theta) in body axes
            dUT = dUT - mu * (-sz * sb) * one
            dUP = dUP - mu * cb * one
        dfz = pa.dFz_dUT * dUT + pa.dFz_dUP * dUP
        dfx = pa.dFx_dUT * dUT + pa.dFx_dUP * dUP
        dxr = None
        if leib is not None:
            xr_, c1_, J, s_r, _ = leib
            dvr = (v[None, :] + _cross(np.broadcast_to(om, s_r.shape), s_r)) / R
            dUTr = _dot(dvr, E2)
            if pitch_disp:
                dUTr = dUTr + mu * sz[:, 0] * sb[:, 0]
            dxr = -dUTr / c1_
        F, Mo, Qb, Qz = integrate(dfz, dfx, None, None, dxr)
        F_u[:, :, c] += F
        M_u[:, :, c] += Mo
        Q[:, 0, c] += Qb
        Q[:, 1, c] += Qz
