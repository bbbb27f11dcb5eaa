"""Air resonance: ``Nb`` rigid flap-lag blades with aerodynamics on a hub with fuselage
translation, roll and pitch (``docs/ground-resonance.md``, section "Air resonance").

Each blade is the isolated rigid flap-lag blade of :mod:`floquet_blade.rotor.flap_lag`
(flap ``beta_k``, lag ``zeta_k``, its springs, hinge dampers and lag-damper states, Johnson's
quasi-steady loads) linearized about the rotor's trimmed equilibrium
(:func:`floquet_blade.rotor.equilibrium.equilibrium`; blade ``k`` at
``psi_k = psi + 2 pi (k - 1) / Nb`` follows the periodic motion ``X0(psi_k)``). The body
(fixed frame, ``x`` aft along ``psi = 0``, ``y`` along ``psi = 90 deg``, ``z`` up) has the
translations ``x_h, y_h`` of its roll and pitch centre ``c`` and, optionally, the roll
``phi`` (right side down) and pitch ``theta`` (nose up): the body's rotation vector is
``alpha = (-phi, theta, 0)``, its angular velocity ``w = (-phi', theta', 0)``, and the
hub sits at ``h k`` above ``c`` (``[hub] height``), so that the hub point moves by
``(x_h + h theta, y_h + h phi)`` as in :mod:`floquet_blade.rotor.hub`.

A blade point at ``rho`` from the hinge (radius ``e`` from the shaft) sits at
``s = h k + e i_k + rho e1`` relative to ``c`` in the body frame. With time in azimuth
(``' = d/dpsi``), its absolute acceleration, to first order in the body motion, is
``a = a_rel(s) + a_c + w' x s + 2 w x v_rel(s)``: ``a_rel`` and ``v_rel`` are relative to
the body (the isolated blade's, ``a_rel = s'' + 2 k x s' + k x (k x s)`` in the blade's
rotating frame), ``a_c = (x_h'', y_h'', 0)``. The equations (d'Alembert):

- blade ``k``: its isolated linearized equations plus the generalized forces of the body's
  inertial loads, ``Q_q = -int m a_body . ds/dq`` (``ds/dbeta = rho cos zeta e3``,
  ``ds/dzeta = rho e2``), and of the aerodynamic loads of the body's velocity: the section
  moves with ``v_c + w x s`` more, so ``u_T, u_P`` change by ``(v_c + w x s) . e2``,
  ``(v_c + w x s) . e3`` (per ``Omega R``), and a pitched body sees the free stream tilted:
  ``lambda`` changes by ``-mu theta``;
- body: ``M_u u'' + C_u u' + K_u u = J^T (F, M)``: the rotor's force ``F = sum_k int
  (df - m a)`` and moment about ``c``, ``M = sum_k int s x (df - m a)`` (body axes; ``J``
  maps them onto ``x_h, y_h`` (force) and ``phi, theta`` (``-M_x``, ``M_y``)), linearized in
  the blades' and the body's motion, plus the tilt of the steady rotor force with the body,
  ``alpha x F_0`` in the translations (the thrust tilting with the shaft). The steady hub
  moment is taken as balanced by loads fixed in the body (it enters no equation).

The inertial integrals need only ``m_b, S_b, I_b`` (the integrands are quadratic in
``rho``); the aerodynamic ones use the isolated blade's Gauss points (split at the
reversed-flow boundary, whose motion adds the Leibniz term of the in-plane load's jump).
The aerodynamic section at ``x = r/R`` sits at ``s(x) = h k + e i_k + (x R - e) e1``.
What is kept and dropped is listed in ``docs/ground-resonance.md``.

State: ``q = [beta_1 .. beta_Nb, zeta_1 .. zeta_Nb, x_h, y_h, (roll), (pitch)]``,
``x = [q, q', a_jk]`` (the lag dampers' internal states last), ``x' = A(psi) x``, period
``2 pi``, exponents per rev. ``A = [[0, I, 0], [M^-1 R], [damper rows]]`` with the mass
matrix ``M(psi)`` (symmetric: blades ``I_b diag(cos^2 zeta_0, 1)``, body
``diag(m_x, m_y, I_roll, I_pitch)`` plus the rotor's, and their coupling) solved at each
azimuth.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..case.data import Case
from ..engine.periodic import PeriodicSystem
from ..errors import CaseError
from .dampers import damper
from .air_resonance_aero import _aero, _cross, _dot
from .flap_lag import FlapLagBlade, jacobian, rates
from .hub import RotorSystem
from .multiblade import StateLayout

__all__ = ["build_air_resonance", "AirResonanceSystem", "is_air_resonance_case",
           "second_order"]

TWO_PI = 2.0 * math.pi


def is_air_resonance_case(case) -> bool:
    """A rotor-on-hub case with ``[model] air_resonance = true``."""
    return (isinstance(case, Case) and case.hub is not None
            and bool(getattr(case.model, "air_resonance", False)))


@dataclass(frozen=True)
class _Blade:
    """One blade: its isolated model, mass properties (about the flap hinge) and motion."""

    blade: FlapLagBlade
    m_b: float
    S_b: float
    I_b: float
    eq: object            # EquilibriumResult


def _check(case: Case) -> None:
    if case.model.blade != "rigid":
        raise CaseError("model.blade", case.model.blade,
                        "'rigid': air resonance is built of rigid flap-lag blades "
                        "(model.air_resonance = true)")
    if case.rotor.blades < 2:
        raise CaseError("rotor.blades", case.rotor.blades,
                        "a rotor on its hub has at least 2 blades")
    if case.aero is None:
        raise CaseError("aero.rho", None, "missing: air resonance (model.air_resonance = "
                        "true) needs the [aero] table (rho, lift_slope) and rotor.radius, "
                        "blade.chord; for the rotor without aerodynamics (ground "
                        "resonance) leave model.air_resonance out")
    if not case.rotor.omega > 0:
        raise CaseError("rotor.omega", case.rotor.omega, "> 0 (a rotating rotor)")


def _blades(case: Case) -> list[_Blade]:
    """Each blade's isolated flap-lag model (with its ``[blades.K]`` changes) and its
    equilibrium at the rotor's trimmed controls."""
    from .equilibrium import equilibrium
    from .flap_lag_case import flap_lag_from_case

    ro = case.rotor
    e, e_l, R, Om = ro.hinge_offset, ro.e_lag, ro.radius, ro.omega
    base, _, _, _ = flap_lag_from_case(case)
    eq1 = equilibrium(case)
    c75 = float(case.blade.at("chord", 0.75 * R))
    out = []
    for k in range(1, ro.blades + 1):
        m_b, S_b, I_b = case.rigid_blade(k)
        d = damper(case, k)
        law = None if d is None or d.model == "none" else d.state_space().per_rev(I_b, Om)
        nu2 = e_l * S_b / I_b + ro.lag_spring / (I_b * Om ** 2)
        blade = base.with_(
            gamma=case.aero.rho * case.aero.lift_slope * c75 * R ** 4 / I_b,
            nu_beta=math.sqrt(1.0 + e * S_b / I_b + ro.flap_spring / (I_b * Om ** 2)),
            nu_zeta=math.sqrt(max(nu2, 0.0)),
            flap_damping=ro.flap_damper / (I_b * Om), lag_damper=law)
        if blade == eq1.blade:
            eq = eq1
        else:  # the same controls and inflow as the trimmed rotor
            eq = equilibrium(blade, eq1.flight, inflow=eq1.flight.inflow)
        out.append(_Blade(blade, float(m_b), float(S_b), float(I_b), eq))
    return out


class _Rotor:
    """The data of the coupled system and its matrices at any azimuths."""

    def __init__(self, case: Case):
        _check(case)
        self.case = case
        ro, hub = case.rotor, case.hub
        self.nb = nb = ro.blades
        self.omega = float(ro.omega)
        self.R = float(ro.radius)
        self.e = float(ro.hinge_offset)
        self.h = float(hub.height)
        self.rotations = hub.rotations
        self.nh = nh = 2 + len(self.rotations)
        self.blades = _blades(case)
        self.flight = self.blades[0].eq.flight
        self.N = N = 2 * nb + nh
        counts = [b.blade.damper_states for b in self.blades]
        self.uniform = len(set(counts)) == 1
        slots = []
        if self.uniform:
            for j in range(counts[0]):
                for k0 in range(nb):
                    slots.append((k0, j))
        else:
            for k0, c in enumerate(counts):
                for j in range(c):
                    slots.append((k0, j))
        self.slots = slots
        self.na = len(slots)
        self.n = 2 * N + self.na
        # body: translations then rotations; T_u maps u'' onto a_c, R_u u' onto w
        T = np.zeros((3, nh))
        Ru = np.zeros((3, nh))
        T[0, 0] = T[1, 1] = 1.0
        for i, a in enumerate(self.rotations):
            if a == "roll":
                Ru[0, 2 + i] = -1.0
            else:
                Ru[1, 2 + i] = 1.0
        self.Tu, self.Ru = T, Ru
        om = self.omega
        self.Mu = np.diag([hub.m_x, hub.m_y] + [getattr(hub, f"I_{a}") for a in self.rotations])
        self.Ku = np.diag([hub.k_x, hub.k_y] + [getattr(hub, f"k_{a}") for a in self.rotations]) / om ** 2
        self.Cu = np.diag([hub.c_x, hub.c_y] + [getattr(hub, f"c_{a}") for a in self.rotations]) / om
        self.isotropic = all(_same(b, self.blades[0]) for b in self.blades)
        #: blades with the same data and equilibrium, evaluated together (_blade_terms)
        self.blade_groups: list[list[int]] = []
        for k0, bd in enumerate(self.blades):
            for g in self.blade_groups:
                if _same(self.blades[g[0]], bd) and self.blades[g[0]].eq is bd.eq:
                    g.append(k0)
                    break
            else:
                self.blade_groups.append([k0])
        self.constant = all(b.eq.constant for b in self.blades)

    def edges(self) -> list[float]:
        """Azimuths where a blade's reversed-flow boundary crosses the root or the tip of
        its lifting span (kinks of ``A(psi)``: the integrators' step edges)."""
        if self.constant:
            return []
        out = []
        for k0, bd in enumerate(self.blades):
            out.extend(np.mod(bd.eq.reversed_flow_edges() - TWO_PI * k0 / self.nb, TWO_PI))
        return sorted(float(v) for v in np.unique(np.round(out, 14)))

    # -- indices ---------------------------------------------------------------------
    def blade_columns(self, k0: int) -> list[int]:
        """Global columns of blade ``k0``'s isolated states ``[beta, zeta, beta', zeta', a]``."""
        nb, N = self.nb, self.N
        cols = [k0, nb + k0, N + k0, N + nb + k0]
        cols += [2 * N + s for s, (kk, j) in enumerate(self.slots) if kk == k0]
        return cols

    def labels(self) -> list[str]:
        nb = self.nb
        q = ([f"beta_{k}" for k in range(1, nb + 1)] + [f"zeta_{k}" for k in range(1, nb + 1)]
             + ["x_h", "y_h"] + list(self.rotations))
        return q + [s + "'" for s in q] + [f"a{j + 1}_{k0 + 1}" for k0, j in self.slots]

    def layout(self) -> StateLayout | None:
        if not self.uniform:
            return None
        nb, N = self.nb, self.N
        pos = [list(range(nb)), list(range(nb, 2 * nb))]
        rat = [[N + i for i in p] for p in pos]
        nd = self.blades[0].blade.damper_states
        firsts = [[2 * N + j * nb + k0 for k0 in range(nb)] for j in range(nd)]
        return StateLayout(nb, self.n, pos, rat, firsts)

    # -- matrices --------------------------------------------------------------------
    def second_order(self, psi, aero: bool = True, inertia: bool = True, motion=None):
        """``M (m, N, N)``, ``R (m, N, n)`` and the damper rows ``D (m, na, n)`` with
        ``M q'' = R x`` at the azimuths ``psi`` (``aero``/``inertia`` False leave out the
        body-coupling terms of that kind, for the tests; the blades' own equations are
        always whole; ``motion(psi) -> (X (m, 4), [beta'', zeta''] (m, 2))`` replaces the
        blades' equilibrium motion, for the tests)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float)).ravel()
        m, nb, N, nh, n = psi.size, self.nb, self.N, self.nh, self.n
        M = np.zeros((m, N, N))
        R = np.zeros((m, N, n))
        D = np.zeros((m, self.na, n))
        ub = slice(2 * nb, N)                        # body rows / coordinate columns
        ucols_q = list(range(2 * nb, N))
        ucols_v = [N + i for i in ucols_q]
        M[:, ub, ub] = self.Mu
        R[:, ub, 2 * nb:N] -= self.Ku
        R[:, ub, N + 2 * nb:2 * N] -= self.Cu
        F0 = np.zeros((m, 3))
        G = np.concatenate([self.Tu, self.Ru], axis=0)   # (6, nh): (F, M) -> u
        for k0, bd, t in self._blade_terms(psi, aero=aero, inertia=inertia, motion=motion):
            cols = self.blade_columns(k0)
            rows = [k0, nb + k0]
            nd = bd.blade.damper_states
            Ai = t["A_iso"]
            Mbb = t["Mbb"]
            M[:, rows[0], rows[0]] += Mbb[:, 0]
            M[:, rows[1], rows[1]] += Mbb[:, 1]
            Rbb = Mbb[:, :, None] * Ai[:, 2:4, :]
            for r in range(2):
                R[:, rows[r], cols] += Rbb[:, r]
            # blade rows: the body's loads Q_q = Qa u'' + Qv u' + Qd u
            for r in range(2):
                M[:, rows[r], ub] -= t["Q_acc"][:, r]
                R[:, rows[r], ucols_v] += t["Q_vel"][:, r]
                R[:, rows[r], ucols_q] += t["Q_dis"][:, r]
            # body rows: (F, M) of the blade, linear in [dbeta, dzeta, dbeta', dzeta',
            # dbeta'', dzeta''] (columns 0..5) and in [u, u', u'']
            FMb = np.concatenate([t["F_b"], t["M_b"]], axis=1)      # (m, 6, 6)
            FMu = np.concatenate([t["F_u"], t["M_u"]], axis=1)      # (m, 6, 3 nh)
            gb = np.einsum("cu,mcj->muj", G, FMb)                   # (m, nh, 6)
            gu = np.einsum("cu,mcj->muj", G, FMu)                   # (m, nh, 3 nh)
            M[:, ub, rows[0]] -= gb[:, :, 4]
            M[:, ub, rows[1]] -= gb[:, :, 5]
            for j in range(4):
                R[:, ub, cols[j]] += gb[:, :, j]
            R[:, ub, 2 * nb:N] += gu[:, :, :nh]
            R[:, ub, N + 2 * nb:2 * N] += gu[:, :, nh:2 * nh]
            M[:, ub, ub] -= gu[:, :, 2 * nh:]
            F0 += t["F0"]
            if nd:
                srows = [s for s, (kk, j) in enumerate(self.slots) if kk == k0]
                for i, s in enumerate(srows):
                    D[:, s, cols] = Ai[:, 4 + i, :]
        # the steady rotor force tilts with the body: alpha x F0 on the translations
        if inertia or aero:
            for i in range(2, nh):
                ax = self.Ru[:, i]
                tilt = _cross(np.broadcast_to(ax, F0.shape), F0)   # (m, 3)
                R[:, 2 * nb:2 * nb + 2, 2 * nb + i] += tilt[:, :2]
        return M, R, D

    def _blade_terms(self, psi, **kw):
        """``(k0, blade, _terms at its azimuths psi + 2 pi k0 / Nb)`` for every blade.
        Blades with the same data (:func:`_same`) and equilibrium are evaluated in one call of
        :func:`_terms` on all their azimuths together (the operations on each sample are
        those of a call of its own: every array of ``_terms`` has the samples on axis 0;
        one call's fixed cost, about 1.4 ms, instead of one a blade)."""
        m, nb = psi.size, self.nb
        for g in self.blade_groups:
            allpsi = np.concatenate([psi + TWO_PI * k0 / nb for k0 in g])
            t = _terms(self, self.blades[g[0]], allpsi, **kw)
            for i, k0 in enumerate(g):
                yield k0, self.blades[k0], {key: v[i * m:(i + 1) * m] for key, v in t.items()}

    def assemble(self, psi) -> np.ndarray:
        """``A(psi)`` (``(m, n, n)``)."""
        M, R, D = self.second_order(psi)
        m, N, n = M.shape[0], self.N, self.n
        A = np.zeros((m, n, n))
        A[:, np.arange(N), N + np.arange(N)] = 1.0
        # the blades' block of M is diagonal: M^-1 R through the body's Schur complement
        # (well conditioned whatever the ratio of the body's and the blades' inertias)
        nbb = 2 * self.nb
        d = np.diagonal(M[:, :nbb, :nbb], axis1=1, axis2=2)[:, :, None]   # (m, 2 Nb, 1)
        Mbu, Mub, Muu = M[:, :nbb, nbb:], M[:, nbb:, :nbb], M[:, nbb:, nbb:]
        Rb, Ru = R[:, :nbb], R[:, nbb:]
        Sc = Muu - Mub @ (Mbu / d)
        Zu = np.linalg.solve(Sc, Ru - Mub @ (Rb / d))
        A[:, N:N + nbb, :] = (Rb - Mbu @ Zu) / d
        A[:, N + nbb:2 * N, :] = Zu
        A[:, 2 * N:, :] = D
        return A


def _same(a: _Blade, b: _Blade) -> bool:
    return a.blade == b.blade and (a.m_b, a.S_b, a.I_b) == (b.m_b, b.S_b, b.I_b)


def _frame(psi):
    """Unit vectors ``i, j`` of a blade at azimuth ``psi`` and ``k`` in body axes."""
    c, s = np.cos(psi), np.sin(psi)
    z = np.zeros_like(psi)
    i = np.stack([c, s, z], axis=-1)
    j = np.stack([-s, c, z], axis=-1)
    k = np.stack([z, z, np.ones_like(psi)], axis=-1)
    return i, j, k


def _terms(rot: _Rotor, bd: _Blade, psi, *, aero: bool = True, inertia: bool = True,
           motion=None) -> dict:
    """Blade ``bd`` at its azimuths ``psi`` (``m``): its isolated Jacobian and mass, the body's
    generalized forces on it, and its force and moment on the body (see the module notes)."""
    blade, eq = bd.blade, bd.eq
    flight = eq.flight
    m_b, S_b, I_b = bd.m_b, bd.S_b, bd.I_b
    e, h, R = rot.e, rot.h, rot.R
    nh = rot.nh
    m = psi.size
    X = eq.state(psi)
    if motion is None:
        Xd = rates(blade, flight, psi, X)
        bdd, zdd = Xd[:, 2], Xd[:, 3]
    else:
        X4, acc = motion(psi)
        X = X.copy()
        X[:, :4] = X4
        bdd, zdd = acc[:, 0], acc[:, 1]
    A_iso = jacobian(blade, flight, psi, X)
    b, z, bd_, zd = X[:, 0], X[:, 1], X[:, 2], X[:, 3]
    i, j, k = _frame(psi)

    def H(a, bb, c):            # blade-frame components -> body axes
        return a[:, None] * i + bb[:, None] * j + c[:, None] * k

    sb, cb, sz, cz = np.sin(b), np.cos(b), np.sin(z), np.cos(z)
    O = np.zeros_like(b)
    E1 = H(cz * cb, sz, cz * sb)
    Eb = H(-cz * sb, O, cz * cb)
    Ez = H(-sz * cb, cz, -sz * sb)
    Ebb = H(-cz * cb, O, -cz * sb)
    Ebz = H(sz * sb, O, -sz * cb)
    Ezz = -E1
    Ebbz = H(sz * cb, O, sz * sb)
    E2, E3 = Ez, H(-sb, O, cb)
    E3b = H(-cb, O, -sb)
    E2b = H(sz * sb, O, -sz * cb)
    E2z = -E1

    def kx(v):                  # k x v
        return np.stack([-v[..., 1], v[..., 0], np.zeros_like(v[..., 0])], axis=-1)

    def kkx(v):                 # k x (k x v)
        return np.stack([-v[..., 0], -v[..., 1], np.zeros_like(v[..., 0])], axis=-1)

    bd2, zd2 = bd_[:, None], zd[:, None]
    e1p = Eb * bd2 + Ez * zd2
    e1pp = (Eb * bdd[:, None] + Ez * zdd[:, None] + Ebb * bd2 ** 2 + 2 * Ebz * bd2 * zd2
            + Ezz * zd2 ** 2)
    L0 = e1pp + 2 * kx(e1p) + kkx(E1)
    # perturbations of e1, e1', e1'' in the columns [db, dz, db', dz', db'', dz'']: (m, 3, 6)
    Z = np.zeros((m, 3))
    d1 = np.stack([Eb, Ez, Z, Z, Z, Z], axis=-1)
    d1p = np.stack([Ebb * bd2 + Ebz * zd2, Ebz * bd2 + Ezz * zd2, Eb, Ez, Z, Z], axis=-1)
    cbb = (Ebb * bdd[:, None] + Ebz * zdd[:, None] - Eb * bd2 ** 2 + 2 * Ebbz * bd2 * zd2
           - Eb * zd2 ** 2)
    czz = (Ebz * bdd[:, None] + Ezz * zdd[:, None] + Ebbz * bd2 ** 2 - 2 * Eb * bd2 * zd2
           - Ez * zd2 ** 2)
    d1pp = np.stack([cbb, czz, 2 * (Ebb * bd2 + Ebz * zd2), 2 * (Ebz * bd2 + Ezz * zd2),
                     Eb, Ez], axis=-1)
    kxm = lambda v: np.moveaxis(kx(np.moveaxis(v, -1, -2)), -1, -2)     # noqa: E731
    kkxm = lambda v: np.moveaxis(kkx(np.moveaxis(v, -1, -2)), -1, -2)   # noqa: E731
    dL = d1pp + 2 * kxm(d1p) + kkxm(d1)
    p = h * k + e * i                                   # hub point of the hinge
    crossm = lambda a, B: np.moveaxis(_cross(a[:, None, :], np.moveaxis(B, -1, -2)), -1, -2)  # noqa: E731
    Mbb = I_b * np.stack([cz * cz, np.ones_like(cz)], axis=-1)
    out = {"A_iso": A_iso, "Mbb": Mbb}
    # the body's motion as columns [u (nh), u' (nh), u'' (nh)]: a_c, w, w'
    ac = np.zeros((3, 3 * nh))
    ac[:, 2 * nh:] = rot.Tu
    w = np.zeros((3, 3 * nh))
    w[:, nh:2 * nh] = rot.Ru
    wd = np.zeros((3, 3 * nh))
    wd[:, 2 * nh:] = rot.Ru
    vc = np.zeros((3, 3 * nh))
    vc[:, nh:2 * nh] = rot.Tu
    Wv = e1p + kx(E1)                                   # v_rel of the e1 part
    nq = [Eb, Ez]
    F_b = np.zeros((m, 3, 6))
    M_b = np.zeros((m, 3, 6))
    F_u = np.zeros((m, 3, 3 * nh))
    M_u = np.zeros((m, 3, 3 * nh))
    Q = np.zeros((m, 2, 3 * nh))
    F0 = np.zeros((m, 3))
    if inertia:
        # blade motion: F = m_b e i - S_b L, M = -[-m_b e h j + S_b (p x L - e e1 x i)
        # + I_b e1 x L]
        F0 += m_b * e * i - S_b * L0
        F_b += -S_b * dL
        M_b += -(S_b * (crossm(p, dL) - e * np.moveaxis(_cross(np.moveaxis(d1, -1, -2),
                                                               i[:, None, :]), -1, -2))
                 + I_b * (np.moveaxis(_cross(np.moveaxis(d1, -1, -2), L0[:, None, :]), -1, -2)
                          + crossm(E1, dL)))
        # body motion: int m a_body = m_b a_c + w' x (m_b p + S_b e1) + 2 w x (m_b e j + S_b W)
        # for every body column with a motion at once: axis 0 the columns (the same
        # operations on each element as column by column)
        cols = [c for c in range(3 * nh) if ac[:, c].any() or w[:, c].any() or wd[:, c].any()]
        if cols:
            shape = (len(cols), m, 3)
            a_c = np.broadcast_to(ac[:, cols].T[:, None, :], shape)
            om = np.broadcast_to(w[:, cols].T[:, None, :], shape)
            omd = np.broadcast_to(wd[:, cols].T[:, None, :], shape)
            fa = (m_b * a_c + _cross(omd, m_b * p + S_b * E1)
                  + 2 * _cross(om, m_b * e * j + S_b * Wv))
            F_u[:, :, cols] -= np.moveaxis(fa, 0, -1)
            ma = (_cross(m_b * p + S_b * E1, a_c)
                  + m_b * _cross(p, _cross(omd, p))
                  + S_b * (_cross(p, _cross(omd, E1)) + _cross(E1, _cross(omd, p)))
                  + I_b * _cross(E1, _cross(omd, E1))
                  + 2 * (m_b * _cross(p, _cross(om, e * j))
                         + S_b * (_cross(p, _cross(om, Wv)) + _cross(E1, _cross(om, e * j)))
                         + I_b * _cross(E1, _cross(om, Wv))))
            M_u[:, :, cols] -= np.moveaxis(ma, 0, -1)
            for r in range(2):
                Q[:, r, cols] -= (S_b * _dot(nq[r], a_c + _cross(omd, p) + 2 * e * _cross(om, j))
                                  + I_b * _dot(nq[r], _cross(omd, E1) + 2 * _cross(om, Wv))).T
    if aero:
        _aero(rot, bd, psi, X, locals_=dict(E1=E1, Eb=Eb, Ez=Ez, E2=E2, E3=E3, E3b=E3b,
                                            E2b=E2b, E2z=E2z, p=p, w=w, vc=vc),
              F_b=F_b, M_b=M_b, F_u=F_u, M_u=M_u, Q=Q, F0=F0)
    out.update(F_b=F_b, M_b=M_b, F_u=F_u, M_u=M_u, F0=F0,
               Q_dis=Q[:, :, :nh], Q_vel=Q[:, :, nh:2 * nh], Q_acc=Q[:, :, 2 * nh:])
    return out


class AirResonanceSystem(RotorSystem):
    """The rotor of rigid flap-lag blades with aerodynamics on its hub and fuselage, as a
    :class:`~floquet_blade.engine.periodic.PeriodicSystem` in ``psi`` (period ``2 pi``), with
    state ``labels``, the ``case``, its multiblade ``layout`` (blade groups flap and lag) and
    ``isotropic``; ``equilibrium`` is blade 1's trimmed equilibrium."""

    blade_groups = ("flap", "lag")
    coordinates: tuple = ()            # rigid blades (the elastic rotor names its own)

    def __init__(self, case: Case, rotor: _Rotor):
        self.case = case
        self._rotor = rotor
        self.labels = tuple(rotor.labels())
        self.layout = rotor.layout()
        self.isotropic = bool(rotor.isotropic)
        self.omega = float(case.rotor.omega)
        self.blades = case.rotor.blades
        self.hub_labels = ("x_h", "y_h") + tuple(rotor.rotations)
        self.equilibrium = rotor.blades[0].eq
        PeriodicSystem.__init__(
            self, rotor.assemble, TWO_PI, vectorized=True, edges=rotor.edges() or None,
            name=f"{case.name} rotor on hub (air resonance, mu = {case.flight.mu:g})")

    def second_order(self, psi, **kw):
        """``(M, R, D)`` with ``M q'' = R x`` and the damper rows (see the module)."""
        return self._rotor.second_order(psi, **kw)

    def __repr__(self) -> str:
        return (f"<AirResonanceSystem {self.case.name!r} Nb={self.blades} n={self.n} "
                f"omega={self.omega:g} rad/s mu={self.case.flight.mu:g}>")


def build_air_resonance(case: Case, **changes) -> AirResonanceSystem:
    """The air-resonance system of a case (``[model] air_resonance = true``).

    Examples
    --------
    >>> import floquet_blade as fb
    >>> sys = fb.build_rotor(fb.load_case("air_resonance"))
    >>> sys.n, sys.labels[:2], sys.labels[6:10]
    (20, ('beta_1', 'beta_2'), ('x_h', 'y_h', 'roll', 'pitch'))
    >>> fb.multiblade(sys).method          # isotropic, hover: time-invariant
    'eigenvalues'
    """
    if changes:
        case = case.with_(**changes)
    return AirResonanceSystem(case, _Rotor(case))


def second_order(system: AirResonanceSystem, psi, **kw):
    """``(M, R, D)`` of an air-resonance system at the azimuths ``psi``."""
    return system.second_order(psi, **kw)


def build_air_resonance_batch(base: Case, points):
    """The air-resonance rotors ``base.with_(**p)`` of a map's points (each point trimmed
    and built on its own): a :class:`~floquet_blade.rotor.hub.RotorBatch`."""
    from .hub import RotorBatch

    rotors = [_Rotor(base.with_(**p) if p else base) for p in points]
    sizes = {r.n for r in rotors}
    if len(sizes) != 1:
        raise CaseError("rotor.blades", sorted(sizes),
                        "the rotors of one batch share their number of states")

    def A(psi, select=None):
        """``A(psi)`` of every rotor, or of the rotors ``select`` alone (each assembled on
        its own: the engine samples only the rotors still refining their steps)."""
        psi = np.asarray(psi, dtype=float).ravel()
        some = rotors if select is None else [rotors[i] for i in select]
        return np.stack([r.assemble(psi) for r in some])

    edges = tuple(sorted({e for r in rotors for e in r.edges()}))
    return RotorBatch(A, sizes.pop(), edges=edges)
