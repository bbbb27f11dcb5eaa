"""The whole rotor on its hub: ``Nb`` rigid lag blades with their dampers plus the hub.

Equations (``docs/ground-resonance.md``; time derivatives in ``t``, blade ``k = 1 .. Nb``
at ``psi_k = Omega t + 2 pi (k - 1) / Nb``, lag ``zeta_k`` positive in the direction of
rotation, hub ``x_h`` along ``psi = 0`` and ``y_h`` along ``psi = 90 deg``, fixed frame)::

    I_b zeta_k'' + M_d,k + (Omega^2 e_l S_b + k_zeta) zeta_k
        + S_b (-x_h'' sin psi_k + y_h'' cos psi_k) = 0
    (m_x + Nb m_b) x_h'' + c_x x_h' + k_x x_h
        - sum_k S_b (zeta_k'' sin psi_k + 2 Omega zeta_k' cos psi_k - Omega^2 zeta_k sin psi_k) = 0
    (m_y + Nb m_b) y_h'' + c_y y_h' + k_y y_h
        + sum_k S_b (zeta_k'' cos psi_k - 2 Omega zeta_k' sin psi_k - Omega^2 zeta_k cos psi_k) = 0

with the damper moment ``M_d,k`` of :mod:`floquet_blade.rotor.dampers` (its internal
states ``c_j a_j_dot = k_j (zeta_k - a_j)``). Each blade may have its own mass properties
and damper (``[blades.K]``). In azimuth ``psi = Omega t`` (``' = d/dpsi``) with the state

    x = [zeta_1 .. zeta_Nb, x_h, y_h,  zeta_1' .. zeta_Nb', x_h', y_h',  a_jk]

this is ``x' = A(psi) x``, period ``2 pi``, exponents per rev (times ``Omega`` for rad/s),
the same convention as the single blade's system. The mass matrix (blades coupled to the
hub through ``S_b sin psi_k``, ``S_b cos psi_k``) is inverted in closed form through its
2 x 2 Schur complement.

Elastic blades (a finite-element blade with ``model.lag_modes >= 1``) enter through their
lag coordinates in place of ``zeta_k`` (:mod:`floquet_blade.rotor.hub_elastic`;
:func:`build_rotor` dispatches there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from ..case.data import Case
from ..engine.periodic import PeriodicSystem
from ..errors import CaseError
from .dampers import damper
from .multiblade import StateLayout

__all__ = ["build_rotor", "build_rotor_batch", "RotorSystem", "RotorBatch", "rotor_blades",
           "BladeData", "lag_frequency"]

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class BladeData:
    """One blade's effective data (after its ``[blades.K]`` changes), moment units."""

    m_b: float
    S_b: float
    I_b: float
    e_l: float
    k_spring: float
    k: float                  # damper's parallel spring (+ an elastomer's k_inf)
    c: float                  # damper's viscous coefficient
    branches: tuple[tuple[float, float], ...]


def _check(case: Case, rigid: bool = True) -> None:
    if not isinstance(case, Case):
        raise CaseError("case", type(case).__name__, "a floquet_blade Case")
    if rigid and case.model.blade != "rigid":
        raise CaseError("model.blade", case.model.blade,
                        "'rigid' for rigid lag blades' data (m_b, S_b, I_b); an elastic "
                        "blade's are its lag coordinates (rotor.hub_elastic.elastic_blades)")
    if case.hub is None:
        raise CaseError("hub.m_x", None, "missing: the rotor on its hub needs a [hub] table "
                        "with the hub's modal masses m_x, m_y (kg)")
    nb = case.rotor.blades
    if nb < 2:
        raise CaseError("rotor.blades", nb, "a rotor on its hub has at least 2 blades")


def rotor_blades(case: Case) -> list[BladeData]:
    """The ``Nb`` blades' data (blade 1 first).

    Examples
    --------
    >>> import floquet_blade as fb
    >>> b = rotor_blades(fb.load_case("hammond1974"))
    >>> len(b), b[0].I_b, b[0].c
    (4, 1084.7, 4067.5)
    """
    _check(case)
    e_l = case.rotor.e_lag
    k_spring = float(case.rotor.lag_spring)
    out = []
    for k in range(1, case.rotor.blades + 1):
        m_b, S_b, I_b = case.rigid_blade(k)
        d = damper(case, k)
        if d is None:
            kd, cd, br = 0.0, 0.0, ()
        else:
            kd, cd, br = d.k + d.k_inf, d.c, d.branches
        out.append(BladeData(m_b, S_b, I_b, float(e_l), k_spring, float(kd), float(cd),
                             tuple(br)))
    return out


def lag_frequency(case: Case, blade: int = 1) -> float:
    """The isolated blade's (hub fixed, damper's viscous part off) lag frequency per rev,
    ``nu_zeta = sqrt(e_l S_b / I_b + (k_zeta + k_d) / (I_b Omega^2))``; of an elastic
    blade the lowest of its lag coordinates (with the damper's parallel stiffness)."""
    if isinstance(case, Case) and case.model.blade != "rigid":
        from .hub_elastic import elastic_lag_frequencies

        _check(case, rigid=False)
        return float(elastic_lag_frequencies(case, blade)[0])
    b = rotor_blades(case)[blade - 1]
    return math.sqrt(b.e_l * b.S_b / b.I_b + (b.k_spring + b.k) / (b.I_b * case.rotor.omega ** 2))


def schur_bound(w: np.ndarray) -> int | None:
    """2 when the hub's Schur complement ``M_u - sum_k w_k u_k u_k^T`` (``u_k`` linear in
    ``sin psi_k, cos psi_k``) is constant in ``psi`` for every rotor of ``w (P, Nb)``, the
    blades' weights: ``Nb >= 3`` and ``sum_k w_k exp(2 i psi_k) = 0`` (to 1e-14 of
    ``sum w_k``); else None. ``A(psi)`` then has harmonics 0 to 2 only."""
    w = np.asarray(w, dtype=float)
    nb = w.shape[-1]
    if nb < 3:
        return None
    phase = np.exp(2j * TWO_PI * np.arange(nb) / nb)
    var = np.abs(w @ phase)
    return 2 if bool(np.all(var <= 1e-14 * np.sum(np.abs(w), axis=-1))) else None


class _Params:
    """Arrays of ``P`` rotors sharing ``Nb`` and their damper-state layout."""

    def __init__(self, cases: Sequence[Case]):
        blades = [rotor_blades(c) for c in cases]
        nb = cases[0].rotor.blades
        counts = [tuple(len(b.branches) for b in bl) for bl in blades]
        if any(c.rotor.blades != nb for c in cases) or len(set(counts)) != 1:
            raise CaseError("rotor.blades", [c.rotor.blades for c in cases],
                            "the rotors of one batch share Nb and their damper states")
        self.nb, self.counts = nb, counts[0]
        self.cases = tuple(cases)
        arr = lambda f: np.array([[f(b) for b in bl] for bl in blades], dtype=float)  # noqa: E731
        self.I, self.S, self.m = arr(lambda b: b.I_b), arr(lambda b: b.S_b), arr(lambda b: b.m_b)
        self.e = arr(lambda b: b.e_l)
        self.kstat = arr(lambda b: b.k_spring + b.k)
        self.c = arr(lambda b: b.c)
        self.omega = np.array([c.rotor.omega for c in cases], dtype=float)
        hub = lambda f: np.array([f(c.hub) for c in cases], dtype=float)  # noqa: E731
        self.Mx = hub(lambda h: h.m_x) + self.m.sum(axis=1)
        self.My = hub(lambda h: h.m_y) + self.m.sum(axis=1)
        self.kx, self.ky = hub(lambda h: h.k_x), hub(lambda h: h.k_y)
        self.cx, self.cy = hub(lambda h: h.c_x), hub(lambda h: h.c_y)
        # fuselage roll and pitch (optional): inertia, spring, damper, and the hub's height
        rot = {c.hub.rotations for c in cases}
        if len(rot) != 1:
            raise CaseError("hub.I_roll", [c.hub.rotations for c in cases],
                            "the rotors of one batch model the same fuselage rotations")
        self.rotations = rot.pop()
        ex = lambda f: np.array([[f(c.hub, a) for a in self.rotations] for c in cases],  # noqa: E731
                                dtype=float).reshape(len(cases), len(self.rotations))
        self.Ie = ex(lambda h, a: getattr(h, f"I_{a}"))
        self.ke = ex(lambda h, a: getattr(h, f"k_{a}"))
        self.ce = ex(lambda h, a: getattr(h, f"c_{a}"))
        self.h = hub(lambda h: h.height)
        self.nh = 2 + len(self.rotations)
        # damper states: branch-major (a_j of every blade together) when every blade has the
        # same number of branches (the multiblade transform needs it), else blade-major
        N = nb + self.nh
        self.N = N
        uniform = len(set(self.counts)) <= 1
        self.uniform_dampers = uniform
        slots = []                                   # (blade k0, branch j, state index)
        if uniform:
            for j in range(self.counts[0] if self.counts else 0):
                for k0 in range(nb):
                    slots.append((k0, j))
        else:
            for k0, cnt in enumerate(self.counts):
                for j in range(cnt):
                    slots.append((k0, j))
        self.slots = slots
        self.na = len(slots)
        self.n = 2 * N + self.na
        self.kj = np.array([[bl[k0].branches[j][0] for k0, j in slots] for bl in blades],
                           dtype=float).reshape(len(cases), self.na)
        self.cj = np.array([[bl[k0].branches[j][1] for k0, j in slots] for bl in blades],
                           dtype=float).reshape(len(cases), self.na)
        ref = blades[0]
        self.isotropic = [all(b == bl[0] for b in bl) for bl in blades]
        self._const = None
        del ref

    def harmonics(self) -> int | None:
        """The highest harmonic of ``A(psi)`` common to the batch's rotors, when the model
        bounds it: 2 when the mass matrix's 2 x 2 Schur complement is constant in ``psi``,
        else None (unknown: the engine then samples enough to see).

        The complement is ``diag(M_x, M_y) - sum_k (S_k^2 / I_k) [[sin^2, -sin cos],
        [-sin cos, cos^2]](psi_k)``, whose ``psi``-dependent part is
        ``sum_k w_k exp(2 i psi_k)`` with ``w_k = S_k^2 / I_k``: zero for ``Nb >= 3``
        blades alike in ``w_k`` (dampers, springs and hinge offsets may differ). Then
        ``M^-1`` has harmonics 0 and 1 and ``A`` at most 2. The fuselage's roll and pitch
        couple through the same ``sin psi_k, cos psi_k`` (times the hub height), so the
        condition is the same with them. Two-bladed rotors are left unknown.
        """
        return schur_bound(self.S ** 2 / self.I)

    def labels(self) -> list[str]:
        nb = self.nb
        q = [f"zeta_{k}" for k in range(1, nb + 1)] + ["x_h", "y_h"] + list(self.rotations)
        return q + [s + "'" for s in q] + [f"a{j + 1}_{k0 + 1}" for k0, j in self.slots]

    def layout(self) -> StateLayout | None:
        if not self.uniform_dampers:
            return None
        nb, N = self.nb, self.N
        firsts = [[2 * N + j * nb + k0 for k0 in range(nb)]
                  for j in range(self.counts[0] if self.counts else 0)]
        return StateLayout(nb, self.n, [list(range(nb))], [list(range(N, N + nb))], firsts)

    def _constants(self):
        """The parts of ``A`` that do not depend on ``psi`` (computed once)."""
        if getattr(self, "_const", None) is not None:
            return self._const
        P, nb, N, na, n = len(self.omega), self.nb, self.N, self.na, self.n
        om = self.omega[:, None]
        ncol = 2 * N + na
        ksum = np.zeros((P, nb))
        for s, (k0, j) in enumerate(self.slots):
            ksum[:, k0] += self.kj[:, s]
        ib = np.arange(nb)
        Rb = np.zeros((P, nb, ncol))        # blade rows of [K, C, G]: constant in psi
        Rb[:, ib, ib] = (self.kstat + ksum) / om ** 2 + self.e * self.S
        Rb[:, ib, N + ib] = self.c / om
        for s, (k0, j) in enumerate(self.slots):
            Rb[:, k0, 2 * N + s] = -self.kj[:, s] / self.omega ** 2
        hx, hy = np.zeros((P, ncol)), np.zeros((P, ncol))   # the hub rows' constant part
        hx[:, nb] = self.kx / self.omega ** 2
        hx[:, N + nb] = self.cx / self.omega
        hy[:, nb + 1] = self.ky / self.omega ** 2
        hy[:, N + nb + 1] = self.cy / self.omega
        D = np.zeros((P, na, n))            # damper-state rows
        for s, (k0, j) in enumerate(self.slots):
            rate = self.kj[:, s] / (self.cj[:, s] * self.omega)
            D[:, s, k0] = rate
            D[:, s, 2 * N + s] = -rate
        self._const = (Rb, hx, hy, D)
        return self._const

    def assemble(self, psi: np.ndarray) -> np.ndarray:
        """``A(psi)`` of every rotor: ``(P, m, n, n)``.

        The mass matrix ``[[diag I_b, B], [B^T, diag M]]`` (``B_k = S_b (-sin psi_k,
        cos psi_k)``) is inverted through its 2 x 2 Schur complement; the blades' rows of
        ``[K, C, G]`` are constant, the hub's carry ``sin psi_k, cos psi_k``.
        """
        psi = np.asarray(psi, dtype=float).ravel()
        P, m, nb, N, na, n = len(self.omega), psi.size, self.nb, self.N, self.na, self.n
        Rb, hx, hy, D = self._constants()
        if self.nh > 2:
            return self._assemble_rotations(psi)
        kernel = _kernel(n)
        if kernel is not None:
            pk = psi[:, None] + TWO_PI * np.arange(nb) / nb        # (m, nb)
            A = np.empty((P, m, n, n))
            kernel(Rb, hx, hy, D, self.S, self.I, self.Mx, self.My, np.sin(pk), np.cos(pk), A)
            return A
        # arrays are laid out with the azimuth samples innermost (long vector loops) and
        # copied into A (P, m, n, n) once at the end
        pk = TWO_PI * np.arange(nb)[:, None] / nb + psi[None, :]  # (nb, m)
        sn, cs = np.sin(pk)[None], np.cos(pk)[None]               # (1, nb, m)
        S, I = self.S[:, :, None], self.I[:, :, None]             # (P, nb, 1)
        Bx, By = -S * sn, S * cs                                   # (P, nb, m)
        BxI, ByI = Bx / I, By / I
        hxx = self.Mx[:, None] - np.sum(Bx * BxI, axis=1)         # (P, m)
        hyy = self.My[:, None] - np.sum(By * ByI, axis=1)
        hxy = -np.sum(Bx * ByI, axis=1)
        RbT = np.ascontiguousarray(np.swapaxes(Rb, 1, 2))          # (P, ncol, nb)
        # right-hand sides of the hub rows minus B^T D^-1 (blade rows): (P, ncol, m)
        tx = hx[:, :, None] - np.matmul(RbT, BxI)
        ty = hy[:, :, None] - np.matmul(RbT, ByI)
        tx[:, :nb] -= Bx                       # + S sin psi_k   (K, hub x row)
        tx[:, N:N + nb] -= 2 * By              # - 2 S cos psi_k (C, hub x row)
        ty[:, :nb] -= By                       # - S cos psi_k   (K, hub y row)
        ty[:, N:N + nb] += 2 * Bx              # - 2 S sin psi_k (C, hub y row)
        det = hxx * hyy - hxy * hxy
        zx = (hyy[:, None] * tx - hxy[:, None] * ty) / det[:, None]
        zy = (hxx[:, None] * ty - hxy[:, None] * tx) / det[:, None]
        # -(blade rows of M^-1 R) = (B_x zx + B_y zy - R_b) / I: (P, nb, ncol, m)
        Zb = Bx[:, :, None, :] * zx[:, None] + By[:, :, None, :] * zy[:, None]
        Zb -= Rb[..., None]
        Zb /= I[..., None]
        A = np.empty((P, m, n, n))
        A[:, :, :N, :] = 0.0
        A[:, :, np.arange(N), N + np.arange(N)] = 1.0
        A[:, :, N:N + nb, :] = Zb.transpose(0, 3, 1, 2)
        A[:, :, N + nb, :] = -zx.transpose(0, 2, 1)
        A[:, :, N + nb + 1, :] = -zy.transpose(0, 2, 1)
        if na:
            A[:, :, 2 * N:, :] = D[:, None]
        return A


def _assemble_body(Rb, hx, hy, D, S, I, Mx, My, sn, cs, A):  # pragma: no cover - compiled
    """``A`` of every rotor and azimuth, written once (the formulas of the numpy path)."""
    P, m, n = A.shape[0], A.shape[1], A.shape[2]
    nb = S.shape[1]
    N = nb + 2
    ncol = Rb.shape[2]
    na = n - 2 * N
    tx = np.empty(ncol)
    ty = np.empty(ncol)
    bx = np.empty(nb)
    by = np.empty(nb)
    for p in range(P):
        for q in range(m):
            hxx, hyy, hxy = Mx[p], My[p], 0.0
            for k in range(nb):
                bx[k] = -S[p, k] * sn[q, k]
                by[k] = S[p, k] * cs[q, k]
                hxx -= bx[k] * bx[k] / I[p, k]
                hyy -= by[k] * by[k] / I[p, k]
                hxy -= bx[k] * by[k] / I[p, k]
            for c in range(ncol):
                vx, vy = hx[p, c], hy[p, c]
                for k in range(nb):
                    vx -= bx[k] / I[p, k] * Rb[p, k, c]
                    vy -= by[k] / I[p, k] * Rb[p, k, c]
                tx[c], ty[c] = vx, vy
            for k in range(nb):
                tx[k] -= bx[k]
                tx[N + k] -= 2.0 * by[k]
                ty[k] -= by[k]
                ty[N + k] += 2.0 * bx[k]
            det = hxx * hyy - hxy * hxy
            for i in range(N):
                for c in range(n):
                    A[p, q, i, c] = 0.0
                A[p, q, i, N + i] = 1.0
            for c in range(n):
                zx = (hyy * tx[c] - hxy * ty[c]) / det
                zy = (hxx * ty[c] - hxy * tx[c]) / det
                A[p, q, N + nb, c] = -zx
                A[p, q, N + nb + 1, c] = -zy
                for k in range(nb):
                    A[p, q, N + k, c] = (bx[k] * zx + by[k] * zy - Rb[p, k, c]) / I[p, k]
            for s in range(na):
                for c in range(n):
                    A[p, q, 2 * N + s, c] = D[p, s, c]


_COMPILED = []


def _kernel(n: int):
    """The compiled assembly when the engine's kernels are on (numba, not switched off)."""
    from ..engine import kernels

    if not kernels.enabled():
        return None
    if not _COMPILED:
        import numba

        _COMPILED.append(numba.njit(nogil=True, cache=True)(_assemble_body))
    return _COMPILED[0]


def _assemble_rotations_impl(self, psi):
    """``A(psi)`` with the fuselage's roll and/or pitch (numpy, general hub).

    Hub coordinates ``u = [x, y, (roll), (pitch)]``; the hub point moves by
    ``(x_h, y_h) = J u`` (``x_h = x + height theta``, ``y_h = y + height phi``). The blades
    couple to ``J u``; the rotor's in-plane force on the hub enters ``u`` as ``J^T F``; the
    blades' mass adds ``Nb m_b J^T J``.
    """
    P, m, nb, N, na, n, nh = (len(self.omega), psi.size, self.nb, self.N, self.na, self.n,
                              self.nh)
    Rb, _, _, D = self._constants()
    ncol = 2 * N + na
    J = np.zeros((P, 2, nh))
    J[:, 0, 0] = J[:, 1, 1] = 1.0
    for i, a in enumerate(self.rotations):
        J[:, 1 if a == "roll" else 0, 2 + i] = self.h
    pk = psi[:, None] + TWO_PI * np.arange(nb) / nb               # (m, nb)
    sn, cs = np.sin(pk)[None], np.cos(pk)[None]
    S = self.S[:, None, :]
    # blade-hub mass coupling B_k J: (P, m, nb, nh)
    Bp = np.stack([-S * sn, S * cs], axis=-1)                     # (P, m, nb, 2)
    BJ = np.einsum("pmkd,pdu->pmku", Bp, J)
    M = np.zeros((P, m, N, N))
    ib = np.arange(nb)
    M[:, :, ib, ib] = self.I[:, None, :]
    Mu = np.zeros((P, nh, nh))
    Mu[:, 0, 0] = self.Mx - self.m.sum(axis=1)
    Mu[:, 1, 1] = self.My - self.m.sum(axis=1)
    for i in range(len(self.rotations)):
        Mu[:, 2 + i, 2 + i] = self.Ie[:, i]
    Mu += self.m.sum(axis=1)[:, None, None] * np.einsum("pdu,pdv->puv", J, J)
    M[:, :, nb:, nb:] = Mu[:, None]
    M[:, :, :nb, nb:] = BJ
    M[:, :, nb:, :nb] = np.swapaxes(BJ, -1, -2)
    # right-hand sides [K, C, G] of every row
    R = np.zeros((P, m, N, ncol))
    R[:, :, :nb, :] = Rb[:, None]
    F = np.zeros((P, m, 2, ncol))                                  # in-plane hub force rows
    F[:, :, 0, :nb] = S * sn
    F[:, :, 0, N:N + nb] = -2 * S * cs
    F[:, :, 1, :nb] = -S * cs
    F[:, :, 1, N:N + nb] = -2 * S * sn
    R[:, :, nb:, :] = np.einsum("pdu,pmdc->pmuc", J, F)
    om = self.omega[:, None]
    ku = np.concatenate([self.kx[:, None], self.ky[:, None], self.ke], axis=1) / om ** 2
    cu = np.concatenate([self.cx[:, None], self.cy[:, None], self.ce], axis=1) / om
    iu = np.arange(nh)
    R[:, :, nb + iu, nb + iu] += ku[:, None, :]
    R[:, :, nb + iu, N + nb + iu] += cu[:, None, :]
    # M^-1 R through the Schur complement of the blades' diagonal block (symmetric positive
    # definite, solved by elimination without pivoting: no LAPACK call, so a batch gives
    # each rotor exactly what it gives alone)
    I = self.I[:, None, :, None]                                  # (P, 1, nb, 1)
    Rb4, Ru = R[:, :, :nb, :], R[:, :, nb:, :]
    BJt = np.swapaxes(BJ, -1, -2)                                 # (P, m, nh, nb)
    Sc = M[:, :, nb:, nb:] - BJt @ (BJ / I)
    Zu = _spd_solve(Sc, Ru - BJt @ (Rb4 / I))
    Zb = (Rb4 - BJ @ Zu) / I
    A = np.zeros((P, m, n, n))
    A[:, :, np.arange(N), N + np.arange(N)] = 1.0
    A[:, :, N:N + nb, :] = -Zb
    A[:, :, N + nb:2 * N, :] = -Zu
    if na:
        A[:, :, 2 * N:, :] = D[:, None]
    return A


def _spd_solve(S: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``S^-1 B`` for stacks of small symmetric positive definite ``S`` (Gauss elimination
    without pivoting, vectorized over the stack)."""
    S, X = S.copy(), B.copy()
    k = S.shape[-1]
    for i in range(k):
        for j in range(i + 1, k):
            f = (S[..., j, i] / S[..., i, i])[..., None]
            S[..., j, i:] -= f * S[..., i, i:]
            X[..., j, :] -= f * X[..., i, :]
    for i in reversed(range(k)):
        if i + 1 < k:
            X[..., i, :] -= np.einsum("...j,...jc->...c", S[..., i, i + 1:], X[..., i + 1:, :])
        X[..., i, :] /= S[..., i, i][..., None]
    return X


_Params._assemble_rotations = _assemble_rotations_impl


class RotorSystem(PeriodicSystem):
    """The rotor on its hub as a :class:`~floquet_blade.engine.periodic.PeriodicSystem` in
    ``psi`` (period ``2 pi``), with state ``labels``, the ``case``, its ``layout`` for the
    multiblade transform (None when the blades' damper states differ) and ``isotropic``
    (every blade alike)."""

    def __init__(self, case: Case, params: _Params):
        self.case = case
        self._params = params
        self.labels = tuple(params.labels())
        self.layout = params.layout()
        self.isotropic = bool(params.isotropic[0])
        self.omega = float(case.rotor.omega)
        self.blades = case.rotor.blades
        self.hub_labels = ("x_h", "y_h") + tuple(params.rotations)
        #: the blades' lag coordinates: ``()`` for rigid blades (one angle ``zeta``), the
        #: labels ``("L1", ...)`` of an elastic blade's
        self.coordinates = tuple(getattr(params, "coords", ()))
        bound = getattr(params, "harmonics", None)
        super().__init__(lambda psi: params.assemble(psi)[0], TWO_PI, vectorized=True,
                         name=f"{case.name} rotor on hub",
                         harmonics=bound() if bound is not None else None)

    def __repr__(self) -> str:
        return (f"<RotorSystem {self.case.name!r} Nb={self.blades} n={self.n} "
                f"omega={self.omega:g} rad/s {'isotropic' if self.isotropic else 'anisotropic'}>")


def build_rotor(case: Case, **changes: Any) -> RotorSystem:
    """The periodic system of the rotor on its hub (``x' = A(psi) x``, period ``2 pi``).

    Parameters
    ----------
    case : Case
        A ``[hub]``, ``rotor.blades >= 2``, rigid blades (``model.blade = "rigid"``) or
        elastic ones with ``model.lag_modes >= 1`` (:mod:`floquet_blade.rotor.hub_elastic`);
        the lag damper ``[rotor.lag_damper]`` with per-blade changes ``[blades.K]``.
    **changes
        Case parameters changed first (``case.with_(**changes)``), e.g. ``omega=20.0``.

    Examples
    --------
    >>> import floquet_blade as fb
    >>> sys = fb.build_rotor(fb.load_case("hammond1974"))
    >>> sys.n, sys.labels[:2], sys.labels[4:6]
    (12, ('zeta_1', 'zeta_2'), ('x_h', 'y_h'))
    """
    if changes:
        case = case.with_(**changes)
    if getattr(getattr(case, "model", None), "air_resonance", False):
        from .air_resonance import build_air_resonance   # flap, aerodynamics, roll, pitch

        return build_air_resonance(case)
    _check(case, rigid=False)
    if case.model.blade != "rigid":           # elastic blades: their lag coordinates
        from .hub_elastic import build_elastic_rotor

        return build_elastic_rotor(case)
    return RotorSystem(case, _Params([case]))


@dataclass
class RotorBatch:
    """``P`` rotors evaluated together: ``A_batch(psi) -> (P, m, n, n)``."""

    A_batch: Any
    n: int
    period: float = TWO_PI
    edges: tuple = ()
    kinds: Any = None
    #: the highest harmonic of ``A`` the model guarantees for every rotor (None: unknown)
    harmonics: int | None = None


_HUB_KEYS = {"k_x", "k_y", "c_x", "c_y", "m_x", "m_y"}


def _fast_key(base: Case, key: str):
    """How a map axis changes the arrays of :class:`_Params` without rebuilding the case:
    ``(attribute, blades or None)``, or None when the case must be rebuilt."""
    try:
        table, name = Case.owner(key)
    except CaseError:
        return None
    d = base.rotor.lag_damper
    viscous = d is not None and d.model in ("viscous", "hydraulic")
    if (table, name) == ("rotor", "omega"):
        return ("omega", None)
    if table == "hub" and name in _HUB_KEYS and base.hub is not None:
        return (name, None)
    if (table, name) == ("rotor", "lag_damper.c") and viscous:
        own = [k for k in range(1, base.rotor.blades + 1)
               if base.override(k) is not None and base.override(k).get("lag_damper.c") is not None]
        return ("c", [k for k in range(1, base.rotor.blades + 1) if k not in own])
    if table == "blades" and name.endswith(".lag_damper.c") and viscous:
        k = int(name.split(".")[0])
        bd = base.blade_damper(k)
        if bd is not None and bd.model in ("viscous", "hydraulic"):
            return ("c", [k])
    return None


def build_rotor_batch(base: Case, points: Sequence[Mapping[str, Any]]) -> RotorBatch:
    """The rotors ``base.with_(**p)`` for each point ``p``, vectorized (for maps).

    Rotor speed, hub keys and viscous lag-damper coefficients (``lag_damper.c``,
    ``blades.K.lag_damper.c``) are written into the arrays directly (each value was
    validated by the map); any other key rebuilds the case of each point.
    """
    if getattr(getattr(base, "model", None), "air_resonance", False):
        from .air_resonance import build_air_resonance_batch

        return build_air_resonance_batch(base, points)
    if isinstance(base, Case) and base.model.blade != "rigid":   # elastic blades: rebuilt
        from .hub_elastic import ElasticParams

        _check(base, rigid=False)
        cases = [base.with_(**p) if p else base for p in points]
        params = ElasticParams(cases)
        return RotorBatch(params.assemble, params.n, harmonics=params.harmonics())
    keys = {k for p in points for k in p}
    fast = {k: _fast_key(base, k) for k in keys}
    if points and all(v is not None for v in fast.values()):
        _check(base)
        one = _Params([base])
        P = len(points)
        params = _Params.__new__(_Params)
        params.__dict__.update(one.__dict__)
        for name in ("I", "S", "m", "e", "kstat", "c", "kj", "cj", "Ie", "ke", "ce"):
            setattr(params, name, np.repeat(getattr(one, name), P, axis=0))
        for name in ("omega", "Mx", "My", "kx", "ky", "cx", "cy", "h"):
            setattr(params, name, np.repeat(getattr(one, name), P))
        params._const = None
        d = base.rotor.lag_damper
        arm2 = 1.0 if d is None or d.arm is None else d.arm ** 2
        mb = one.m.sum()
        def per_blade_last(key):  # a blade's own damper overrides the rotor's (as a case)
            return Case.owner(key)[0] == "blades"

        order = list(points[0])
        if all(list(p) == order for p in points):  # a map's points: one column per key
            for key in sorted(order, key=per_blade_last):
                attr, blades = fast[key]
                v = np.array([float(p[key]) for p in points])
                if attr == "c":
                    params.c[:, [k - 1 for k in blades]] = (v * arm2)[:, None]
                elif attr in ("m_x", "m_y"):
                    getattr(params, "M" + attr[-1])[:] = v + mb
                else:
                    getattr(params, attr.replace("_", ""))[:] = v
            return RotorBatch(params.assemble, params.n, harmonics=params.harmonics())
        for i, p in enumerate(points):
            for key in sorted(p, key=per_blade_last):
                v, (attr, blades) = p[key], fast[key]
                v = float(v)
                if attr == "c":
                    params.c[i, [k - 1 for k in blades]] = v * arm2
                elif attr in ("m_x", "m_y"):
                    getattr(params, "M" + attr[-1])[i] = v + mb
                else:
                    getattr(params, attr.replace("_", ""))[i] = v
        return RotorBatch(params.assemble, params.n, harmonics=params.harmonics())
    cases = [base.with_(**p) if p else base for p in points]
    for c in cases:
        _check(c)
    params = _Params(cases)
    return RotorBatch(params.assemble, params.n, harmonics=params.harmonics())
