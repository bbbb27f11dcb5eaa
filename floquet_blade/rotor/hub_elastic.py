"""Elastic lag blades on the hub: each blade's in-plane generalized coordinates in place of
the rigid lag angle.

A finite-element blade with ``model.lag_modes = n >= 1`` has, from
:func:`floquet_blade.structure.generalized.generalized`, the in-plane displacement
``v(r, t) = sum_i g_i(r) q_i(t)`` of its elastic axis (positive in the direction of
rotation), the lag block ``M, C, K`` of its generalized matrices (physical time,
centrifugal stiffening and the lag hinge spring in ``K``), the in-plane first mass moments
``S_i = int m g_i dr + M_tip g_i(R) + sum_p m_p g_i(r_p)`` and the lag hinge angles
``dg_i = g_i'(e_l)`` (the damper's angle is ``zeta = dg . q``). Blade ``k`` at
``psi_k = Omega t + 2 pi (k - 1) / Nb`` on the hub ``(x_h, y_h)`` (fixed frame), with dots
for time derivatives (``docs/ground-resonance.md``, "Elastic blades")::

    M q_k'' + C q_k' + K q_k + dg M_d,k + S (-x_h'' sin psi_k + y_h'' cos psi_k) = 0
    (m_x + Nb m_bl) x_h'' + c_x x_h' + k_x x_h
        - sum_k S . (q_k'' sin psi_k + 2 Omega q_k' cos psi_k - Omega^2 q_k sin psi_k) = 0
    (m_y + Nb m_bl) y_h'' + c_y y_h' + k_y y_h
        + sum_k S . (q_k'' cos psi_k - 2 Omega q_k' sin psi_k - Omega^2 q_k cos psi_k) = 0

with ``M_d,k = c_k zeta_k' + k_k zeta_k + sum_j k_j (zeta_k - a_jk)``, ``zeta_k = dg . q_k``,
``c_j a_jk' = k_j (zeta_k - a_jk)`` and ``m_bl = int m dr + M_tip + sum_p m_p`` the blade's
mass. A mistuned rotor (``[blades.K]`` structural keys) gives each blade its own
``M, C, K, S, dg, m_bl`` (one generalized structure per distinct blade) and the hub
``m_x + sum_k m_bl,k``. One mode whose shape is the rigid rotation ``g = r - e_l`` (``dg = 1``) gives
``M = I_b``, ``S = S_b``, ``K = Omega^2 e_l S_b + k_zeta``: the rigid-blade equations of
:mod:`floquet_blade.rotor.hub` exactly (tested). Only the lag-kind coordinates are used: at
zero coning and pitch flap and torsion do not couple to the in-plane motion.

In azimuth (``' = d/dpsi``) the state is, coordinates mode-major (each lag mode's ``Nb``
blades together, so that each gets its own multiblade set),

    x = [L1_1 .. L1_Nb, L2_1 .. L2_Nb, .., x_h, y_h, (roll, pitch),  rates,  a_jk]

and the mass matrix is inverted through the Schur complement of the blades' diagonal
blocks (constant, factored once).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..case.data import Case
from ..case.rotor_tables import OVERRIDE_BLADE_KEYS, blade_tables
from ..errors import CaseError
from .dampers import damper
from .multiblade import StateLayout

__all__ = ["ElasticBlade", "elastic_blades", "build_elastic_rotor", "elastic_lag_frequencies"]

TWO_PI = 2.0 * math.pi


@dataclass(frozen=True, eq=False)
class ElasticBlade:
    """One elastic blade on the hub: its lag coordinates and damper (SI, time ``t``).

    ``M, C, K`` (n, n), ``S`` (first mass moments, kg per unit ``q``) and ``dg`` (lag hinge
    angle per unit ``q``) (n,), ``m_blade`` (kg), ``labels`` of the coordinates
    (``"L1", ...``), the damper's parallel stiffness ``k`` (with an elastomer's ``k_inf``),
    viscous ``c`` and Maxwell ``branches`` ``((k_j, c_j), ...)``.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    S: np.ndarray
    dg: np.ndarray
    m_blade: float
    labels: tuple
    k: float = 0.0
    c: float = 0.0
    branches: tuple = ()

    def __post_init__(self):
        n = len(self.labels)
        for name, shape in (("M", (n, n)), ("C", (n, n)), ("K", (n, n)), ("S", (n,)),
                            ("dg", (n,))):
            a = np.array(getattr(self, name), dtype=float)
            if a.shape != shape or not np.all(np.isfinite(a)):
                raise CaseError(f"blade.{name}", a.shape, f"finite numbers of shape {shape}")
            a.flags.writeable = False
            object.__setattr__(self, name, a)

    def __eq__(self, other) -> bool:
        if not isinstance(other, ElasticBlade):
            return NotImplemented
        return (all(np.array_equal(getattr(self, k), getattr(other, k))
                    for k in ("M", "C", "K", "S", "dg"))
                and (self.m_blade, self.labels, self.k, self.c, self.branches)
                == (other.m_blade, other.labels, other.k, other.c, other.branches))

    __hash__ = None

    @property
    def n(self) -> int:
        return len(self.labels)


def _blade_mass(case: Case) -> float:
    """``int_e^R m dr + M_tip + sum_p m_p`` (exact for the piecewise-linear mass table)."""
    b, ro = case.blade, case.rotor
    e, R = ro.hinge_offset, ro.radius
    x, w = np.polynomial.legendre.leggauss(4)
    edges = [e] + [r for r in (b.r or ()) if e < r < R] + [R]
    m = 0.0
    for a, c in zip(edges[:-1], edges[1:]):
        r = 0.5 * (a + c) + 0.5 * (c - a) * x
        m += float(np.sum(b.at("mass", r) * w) * 0.5 * (c - a))
    return m + float(ro.tip_mass) + float(sum(b.point_mass or ()))


def check_elastic(case: Case) -> None:
    """What an elastic blade on the hub needs: lag coordinates, and per-blade changes of
    its structure (``[blade]`` keys, tip mass, lag hinge, ``mass_scale``) or damper, not a
    rigid blade's ``m_b, S_b, I_b``."""
    if case.model.lag_modes < 1:
        raise CaseError("model.lag_modes", case.model.lag_modes,
                        "an integer >= 1: an elastic blade on the hub enters through its "
                        "in-plane (lag) coordinates (with blade.EI_lag), or set "
                        "model.blade = 'rigid' with m_b, S_b, I_b")
    for o in case.blades:
        for key, value in o.changes:
            if key in OVERRIDE_BLADE_KEYS:
                raise CaseError(f"blades.{o.index}.{key}", value,
                                "a rigid blade's mass property (model.blade = 'rigid'); an "
                                "elastic blade's come from its mass table: change "
                                f"blades.{o.index}.mass (a table over blade.r or a scalar), "
                                f"blades.{o.index}.mass_scale (every mass times a factor), "
                                f"tip_mass or point_mass")


def elastic_blades(case: Case) -> list[ElasticBlade]:
    """The ``Nb`` elastic blades of a case (blade 1 first), each from the generalized
    structure of its own tables (``[blades.K]`` changes:
    :func:`~floquet_blade.case.rotor_tables.blade_tables`).

    Examples
    --------
    >>> import floquet_blade as fb
    >>> b = elastic_blades(fb.load_case("hammond1974_elastic"))
    >>> len(b), b[0].labels, round(b[0].m_blade, 3)
    (4, ('L1', 'L2'), 94.9)
    >>> b = elastic_blades(fb.load_case("hammond1974_elastic").with_(**{"blades.4.mass_scale": 1.05}))
    >>> round(b[3].m_blade / b[0].m_blade, 12), b[3] == b[0], b[2] == b[0]
    (1.05, False, True)
    """
    check_elastic(case)
    out = []
    last = None
    for k in range(1, case.rotor.blades + 1):
        ro, bl = blade_tables(case, k)
        if last is None or last[0] is not ro or last[1] is not bl:
            # the structure does not depend on the damper: cached without it (a map over
            # damper coefficients builds it once per rotor speed), one per distinct blade
            rotor = dataclasses.replace(ro, lag_damper=None)
            data = _lag_structure((rotor, bl, case.model, case.flight),
                                  lambda: dataclasses.replace(case, rotor=rotor, blade=bl,
                                                              blades=()))
            last = (ro, bl, data)
        M, C, K, S, dg, labels, mb = last[2]
        if out and labels != out[0].labels:
            o = case.override(k) or case.override(1)
            raise CaseError(f"blades.{o.index}", dict(o.changes),
                            f"blade {k}'s lag coordinates {labels} differ from blade 1's "
                            f"{out[0].labels}: the blades of a rotor share model.lag_modes "
                            "(a change that leaves a blade without in-plane modes?)")
        d = damper(case, k)
        kd, cd, br = (0.0, 0.0, ()) if d is None else (d.k + d.k_inf, d.c, tuple(d.branches))
        if not np.any(dg) and (kd or cd or br):
            key = "rotor.lag_damper" if not case.override(k) or not \
                case.override(k).damper_changes() else f"blades.{k}.lag_damper"
            raise CaseError(key, case.blade_damper(k),
                            "no lag damper with rotor.root = 'cantilever': the clamped root "
                            "has no lag hinge angle for it to act on (set its coefficients "
                            "to 0, or give the blade a lag hinge, root = 'hinged')")
        out.append(ElasticBlade(M, C, K, S, dg, mb, labels, float(kd), float(cd), br))
    return out


_STRUCTURES: dict = {}


def _lag_structure(key, make_case):
    """The lag block of a case's generalized structure (cached on ``key``, the structure's
    inputs): ``M, C, K, S, dg, labels, m_bl``."""
    hit = _STRUCTURES.get(key)
    if hit is not None:
        return hit
    from ..structure.generalized import generalized

    case = make_case()
    gs = generalized(case)
    idx = np.flatnonzero(np.asarray(gs.kinds) == "lag")
    ix = np.ix_(idx, idx)
    out = (gs.M[ix], gs.C[ix], gs.K[ix], gs.in_plane_moment[idx], gs.lag_hinge_angle[idx],
           tuple(gs.labels[i] for i in idx), _blade_mass(case))
    if len(_STRUCTURES) >= 256:
        _STRUCTURES.pop(next(iter(_STRUCTURES)))
    _STRUCTURES[key] = out
    return out


def elastic_lag_frequencies(case: Case, blade: int = 1) -> np.ndarray:
    """The isolated blade's (hub fixed, damper's parallel stiffness in, no damping) lag
    frequencies per rev in its ``model.lag_modes`` coordinates."""
    import scipy.linalg

    b = elastic_blades(case)[blade - 1]
    lam = scipy.linalg.eigh(b.K + b.k * np.outer(b.dg, b.dg), b.M, eigvals_only=True)
    return np.sqrt(np.maximum(lam, 0.0)) / case.rotor.omega


class ElasticParams:
    """Arrays of ``P`` rotors of elastic blades sharing ``Nb``, the lag coordinates and the
    damper-state layout; :meth:`assemble` gives ``A(psi)`` of each (``(P, m, n, n)``)."""

    def __init__(self, cases: Sequence[Case], blades: Sequence[Sequence[ElasticBlade]] | None = None):
        if blades is None:
            blades = [elastic_blades(c) for c in cases]
        self.cases = tuple(cases)
        nb = cases[0].rotor.blades
        nl = blades[0][0].n
        counts = [tuple(len(b.branches) for b in bl) for bl in blades]
        if any(c.rotor.blades != nb or len(bl) != nb for c, bl in zip(cases, blades)) \
                or len(set(counts)) != 1 or any(b.n != nl for bl in blades for b in bl):
            raise CaseError("rotor.blades", [c.rotor.blades for c in cases],
                            "the rotors of one batch share Nb, their lag coordinates and "
                            "their damper states")
        if len(set(counts[0])) > 1:
            raise CaseError("lag_damper.branches", counts[0],
                            "the same number of damper branches on every elastic blade")
        self.nb, self.nl, self.counts = nb, nl, counts[0]
        self.coords = blades[0][0].labels
        P = len(cases)
        st = lambda f: np.array([[f(b) for b in bl] for bl in blades], dtype=float)  # noqa: E731
        self.Mb, self.Cb, self.Kb = st(lambda b: b.M), st(lambda b: b.C), st(lambda b: b.K)
        self.S, self.dg = st(lambda b: b.S), st(lambda b: b.dg)       # (P, nb, nl)
        self.m = st(lambda b: b.m_blade)                              # (P, nb)
        self.kd, self.cd = st(lambda b: b.k), st(lambda b: b.c)
        self.omega = np.array([c.rotor.omega for c in cases], dtype=float)
        rot = {c.hub.rotations for c in cases}
        if len(rot) != 1:
            raise CaseError("hub.I_roll", [c.hub.rotations for c in cases],
                            "the rotors of one batch model the same fuselage rotations")
        self.rotations = rot.pop()
        self.nh = nh = 2 + len(self.rotations)
        self.N = N = nb * nl + nh
        nbr = self.counts[0] if self.counts else 0
        self.slots = [(k0, j) for j in range(nbr) for k0 in range(nb)]   # branch-major
        self.na = na = len(self.slots)
        self.n = n = 2 * N + na
        self.kj = np.array([[bl[k0].branches[j][0] for k0, j in self.slots] for bl in blades],
                           dtype=float).reshape(P, na)
        self.cj = np.array([[bl[k0].branches[j][1] for k0, j in self.slots] for bl in blades],
                           dtype=float).reshape(P, na)
        self.isotropic = [all(b == bl[0] for b in bl) for bl in blades]
        # the hub: J maps its coordinates u to the hub point (x_h, y_h)
        J = np.zeros((P, 2, nh))
        J[:, 0, 0] = J[:, 1, 1] = 1.0
        h = np.array([c.hub.height for c in cases], dtype=float)
        for i, a in enumerate(self.rotations):
            J[:, 1 if a == "roll" else 0, 2 + i] = h
        self.J = J
        mb = self.m.sum(axis=1)
        Mu = np.zeros((P, nh, nh))
        ku, cu = np.zeros((P, nh)), np.zeros((P, nh))
        for p, c in enumerate(cases):
            hb = c.hub
            Mu[p, 0, 0], Mu[p, 1, 1] = hb.m_x, hb.m_y
            ku[p, :2], cu[p, :2] = (hb.k_x, hb.k_y), (hb.c_x, hb.c_y)
            for i, a in enumerate(self.rotations):
                Mu[p, 2 + i, 2 + i] = getattr(hb, f"I_{a}")
                ku[p, 2 + i], cu[p, 2 + i] = getattr(hb, f"k_{a}"), getattr(hb, f"c_{a}")
        self.Mu = Mu + mb[:, None, None] * np.einsum("pdu,pdv->puv", J, J)
        self.ku, self.cu = ku, cu
        self._const = None

    # -- layout --------------------------------------------------------------------------
    def qindex(self, k0: int, i: int) -> int:
        """Position in ``q`` of blade ``k0`` (0-based)'s coordinate ``i``."""
        return i * self.nb + k0

    def labels(self) -> list[str]:
        q = [f"{c}_{k}" for c in self.coords for k in range(1, self.nb + 1)]
        q += ["x_h", "y_h"] + list(self.rotations)
        return q + [s + "'" for s in q] + [f"a{j + 1}_{k0 + 1}" for k0, j in self.slots]

    def layout(self) -> StateLayout:
        nb, N = self.nb, self.N
        pos = [[self.qindex(k0, i) for k0 in range(nb)] for i in range(self.nl)]
        firsts = [[2 * N + j * nb + k0 for k0 in range(nb)]
                  for j in range(self.counts[0] if self.counts else 0)]
        return StateLayout(nb, self.n, pos, [[N + x for x in g] for g in pos], firsts)

    def weights(self) -> np.ndarray:
        """Kinetic-energy weights of the multiblade coordinates (each lag coordinate's
        collective, cyclic and differential, then the hub's), for naming modes."""
        nb = self.nb
        w = []
        for i in range(self.nl):
            Mi = float(np.mean(self.Mb[0, :, i, i]))
            w += [nb * Mi] + [nb * Mi / 2] * (2 * ((nb - 1) // 2)) + ([nb * Mi] if nb % 2 == 0 else [])
        return np.array(w + list(np.diag(self.Mu[0])))

    def harmonics(self) -> int | None:
        """2 when the hub's Schur complement is constant in ``psi`` (``Nb >= 3`` blades
        alike in ``S . M_k^-1 S`` of their modes: dampers may differ; a stiffness change
        changes the modes), else None, as for rigid blades (:func:`floquet_blade.rotor.hub.schur_bound`)."""
        from .hub import schur_bound

        return schur_bound(self._constants()[3])

    # -- assembly ------------------------------------------------------------------------
    def _constants(self):
        if self._const is not None:
            return self._const
        P, nb, nl, N, na, n = len(self.omega), self.nb, self.nl, self.N, self.na, self.n
        om = self.omega
        ksum = np.zeros((P, nb))
        for s, (k0, j) in enumerate(self.slots):
            ksum[:, k0] += self.kj[:, s]
        dd = np.einsum("pki,pkj->pkij", self.dg, self.dg)
        Kt = (self.Kb + (self.kd + ksum)[..., None, None] * dd) / om[:, None, None, None] ** 2
        Ct = (self.Cb + self.cd[..., None, None] * dd) / om[:, None, None, None]
        Rb = np.zeros((P, nb, nl, n))             # blade rows of [K, C, G]: constant in psi
        for k0 in range(nb):
            for j in range(nl):
                c = self.qindex(k0, j)
                Rb[:, k0, :, c] = Kt[:, k0, :, j]
                Rb[:, k0, :, N + c] = Ct[:, k0, :, j]
        for s, (k0, j) in enumerate(self.slots):
            Rb[:, k0, :, 2 * N + s] = -(self.kj[:, s] / om ** 2)[:, None] * self.dg[:, k0]
        Ru = np.zeros((P, self.nh, n))            # the hub rows' constant part
        iu = np.arange(self.nh)
        Ru[:, iu, nb * nl + iu] = self.ku / om[:, None] ** 2
        Ru[:, iu, N + nb * nl + iu] = self.cu / om[:, None]
        D = np.zeros((P, na, n))                  # damper-state rows
        for s, (k0, j) in enumerate(self.slots):
            rate = self.kj[:, s] / (self.cj[:, s] * om)
            for i in range(nl):
                D[:, s, self.qindex(k0, i)] = rate * self.dg[:, k0, i]
            D[:, s, 2 * N + s] = -rate
        Minv = np.linalg.inv(self.Mb)             # (P, nb, nl, nl), constant
        w = np.einsum("pkij,pkj->pki", Minv, self.S)
        sk = np.einsum("pki,pki->pk", self.S, w)
        Y = Minv @ Rb                              # M_k^-1 R_k
        yk = np.einsum("pki,pkic->pkc", w, Rb)     # S^T M_k^-1 R_k
        self._const = (Ru, D, w, sk, Y, yk)
        return self._const

    def assemble(self, psi: np.ndarray) -> np.ndarray:
        """``A(psi)`` of every rotor: ``(P, m, n, n)``.

        Mass matrix ``[[diag M_k, B], [B^T, M_u]]`` with ``B_k = S u_k^T``,
        ``u_k = J^T (-sin psi_k, cos psi_k)``: with ``w_k = M_k^-1 S`` the hub's Schur
        complement is ``M_u - sum_k (S . w_k) u_k u_k^T`` (``nh x nh``, per azimuth).
        """
        from .hub import _spd_solve

        psi = np.asarray(psi, dtype=float).ravel()
        P, m, nb, nl, N, na, n = (len(self.omega), psi.size, self.nb, self.nl, self.N,
                                  self.na, self.n)
        Ru, D, w, sk, Y, yk = self._constants()
        pk = psi[:, None] + TWO_PI * np.arange(nb) / nb        # (m, nb)
        sn, cs = np.sin(pk), np.cos(pk)
        t = np.stack([-sn, cs], axis=-1)                        # lead direction (m, nb, 2)
        er = np.stack([cs, sn], axis=-1)                        # radial direction
        u = np.einsum("mkd,pdu->pmku", t, self.J)               # (P, m, nb, nh)
        Sc = self.Mu[:, None] - np.einsum("pk,pmku,pmkv->pmuv", sk, u, u)
        # in-plane force of the blades on the hub point: -t_k S.q_k (q cols), -2 e_r S.q_k'
        F = np.zeros((P, m, 2, n))
        F[:, :, :, :nb * nl] = -np.einsum("mkd,pki->pmdik", t, self.S).reshape(P, m, 2, nb * nl)
        F[:, :, :, N:N + nb * nl] = -2.0 * np.einsum("mkd,pki->pmdik", er, self.S).reshape(
            P, m, 2, nb * nl)
        rhs = Ru[:, None] + np.einsum("pdu,pmdc->pmuc", self.J, F) \
            - np.einsum("pmku,pkc->pmuc", u, yk)
        zu = _spd_solve(Sc, rhs)                                # (P, m, nh, n)
        zb = Y[:, None] - np.einsum("pki,pmku,pmuc->pmkic", w, u, zu)   # (P, m, nb, nl, n)
        A = np.zeros((P, m, n, n))
        A[:, :, np.arange(N), N + np.arange(N)] = 1.0
        A[:, :, N:N + nb * nl, :] = -np.swapaxes(zb, 2, 3).reshape(P, m, nb * nl, n)
        A[:, :, N + nb * nl:2 * N, :] = -zu
        if na:
            A[:, :, 2 * N:, :] = D[:, None]
        return A


def build_elastic_rotor(case: Case, blades: Sequence[ElasticBlade] | None = None):
    """The rotor of elastic blades on its hub as a
    :class:`~floquet_blade.rotor.hub.RotorSystem` (``fb.build_rotor`` dispatches here).

    ``blades`` may give the ``Nb`` blades' data directly (:class:`ElasticBlade`, e.g. to
    check the reduction to rigid blades); by default they come from the case's structure.

    Examples
    --------
    >>> import floquet_blade as fb
    >>> sys = fb.build_rotor(fb.load_case("hammond1974_elastic"))
    >>> sys.n, sys.labels[:2], sys.labels[8:10]
    (20, ('L1_1', 'L1_2'), ('x_h', 'y_h'))
    """
    from .hub import RotorSystem

    params = ElasticParams([case], None if blades is None else [list(blades)])
    return RotorSystem(case, params)
