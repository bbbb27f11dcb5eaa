"""Assembly of the blade's finite-element matrices, root conditions and the model cache.

The blade from the root ``r = e`` (``rotor.hinge_offset``) to the tip ``r = R`` is cut
into ``model.elements`` equal elements. Node ``i`` carries the dofs
``(w_i, w'_i, theta_i)``, global index ``3 i + (0, 1, 2)``. Root conditions remove or
load the dofs of node 0:

- ``hinged``: ``w_0 = 0``; the flap spring ``k_beta`` acts on ``w'_0`` (stiffness) and the
  flap damper on ``w'_0`` (damping);
- ``cantilever``: ``w_0 = w'_0 = 0``;
- torsion clamped (``rotor.pitch_spring is None``, ``theta_0 = 0``) or a root spring
  ``k_theta`` on ``theta_0``.

A tip mass ``rotor.tip_mass`` is a point mass on the elastic axis at the tip: it adds to
the flap mass of the tip node and to the centrifugal tension ``T(r)`` of every section; its
inertia ``rotor.tip_inertia`` adds to the tip's torsional inertia and propeller moment.
Point masses ``blade.point_mass`` at ``blade.point_mass_r`` (nodes of the mesh) add the same
way at their radii
(and, with in-plane bending, to the lag mass with its centrifugal softening
``-Omega^2 M_tip v(R)^2``).

In-plane bending (``blade.EI_lag`` given): node ``i`` also carries ``(v_i, v'_i)``, global
index ``3 (N+1) + 2 i + (0, 1)`` (after every flap-torsion dof, so that the flap-torsion
part keeps its numbering). The lag root is ``hinged`` (``v(e_l) = 0``, lag spring on
``v'(e_l)``, and ``v = v' = 0`` at the nodes inboard of the lag hinge ``e_l``, which is made
a node) or ``cantilever`` (``v = v' = 0`` at ``e``), following ``rotor.root``. The pitch of
the principal axes ``phi(r) = theta_0 + twist(r)`` rotates the bending stiffnesses::

    EI_ww = EI cos^2 phi + EI_lag sin^2 phi
    EI_vv = EI sin^2 phi + EI_lag cos^2 phi
    EI_wv = (EI_lag - EI) sin phi cos phi
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from ..case.data import BladeProperties, Case, Rotor
from ..errors import CaseError, InputError
from .elements import element_matrices, gauss_rule, hermite, lag_element_matrices, torsion_functions

__all__ = ["FEModel", "fe_model", "tension_per_omega2", "TORSION_ORDER"]

FORMULATIONS = {"houbolt-brooks": 0.0, "second-order": 1.0}

#: Polynomial order of the twist in an element, by ``model.torsion_elements``.
TORSION_ORDER = {"linear": 1, "quadratic": 2}


def tension_per_omega2(rotor: Rotor, blade: BladeProperties, r) -> np.ndarray:
    """Centrifugal tension per unit ``Omega^2``, ``T(r)/Omega^2 = int_r^R m s ds + M_tip R``
    plus ``m_p r_p`` of every point mass outboard of ``r``.

    Exact for the piecewise-linear mass distribution of :meth:`BladeProperties.at`.

    Examples
    --------
    >>> ro = Rotor(radius=2.0, hinge_offset=0.0, omega=1.0)
    >>> bl = BladeProperties(mass=3.0, EI=1.0, GJ=1.0, I_theta=1.0, chord=0.1)
    >>> float(tension_per_omega2(ro, bl, 0.0))      # m R^2 / 2
    6.0
    """
    r = np.asarray(r, dtype=float)
    R, e = rotor.radius, rotor.hinge_offset
    inner = [] if blade.r is None else [s for s in blade.r if e < s < R]
    b = np.array([e, *inner, R])
    xi, wq = gauss_rule(3)

    def piece(a, c):                       # int_a^c m(s) s ds, exact for linear m
        s = a[..., None] + (c - a)[..., None] * xi
        return (c - a) * np.sum(wq * blade.at("mass", s) * s, axis=-1)

    seg = piece(b[:-1], b[1:])
    tail = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])   # int_{b_k}^R
    k = np.clip(np.searchsorted(b, r, side="right") - 1, 0, b.size - 2)
    out = tail[k + 1] + piece(r, b[k + 1]) + rotor.tip_mass * R
    for rp, mp in zip(blade.point_mass_r or (), blade.point_mass or ()):
        out = out + np.where(r < rp, mp * rp, 0.0)
    return out


@dataclass(frozen=True, eq=False)
class FEModel:
    """Assembled finite-element matrices of one rotor blade (unconstrained and constrained).

    Build it with :func:`fe_model`. The global matrices (``3 (N+1)`` dofs) are split as in
    :mod:`floquet_blade.structure.elements`; ``*_unit`` are the coupling matrices for a
    uniform ``x_theta = 1 m`` (used by the eccentricity studies). :meth:`matrices` applies
    the root conditions and returns the matrices in the free dofs.

    Attributes
    ----------
    rotor, blade : Rotor, BladeProperties
        The data it was assembled from.
    nodes : ndarray
        Node radii (m), ``e`` to ``R``.
    free : ndarray
        Global indices of the free dofs (after the root conditions).
    parts : dict
        Global (unconstrained) matrices ``M0, M1, M2, K_el, K_cf, K1, K2`` and the
        ``M1_unit, M2_unit, K1_unit, K2_unit`` versions.
    """

    rotor: Rotor
    blade: BladeProperties
    nodes: np.ndarray
    free: np.ndarray
    parts: dict
    pitch: float = 0.0
    torsion_order: int = 1

    @property
    def elements(self) -> int:
        return self.nodes.size - 1

    @property
    def n_dofs(self) -> int:
        """Number of free dofs."""
        return self.free.size

    @property
    def n_nodal(self) -> int:
        """Number of nodal flap-torsion dofs ``(w, w', theta)``, ``3 (N+1)``."""
        return 3 * self.nodes.size

    @property
    def n_flap_torsion(self) -> int:
        """Number of flap-torsion dofs of the unconstrained model: ``3 (N+1)``, plus one
        twist bubble per element with quadratic torsion elements."""
        return 3 * self.nodes.size + (self.elements if self.torsion_order == 2 else 0)

    @property
    def has_lag(self) -> bool:
        """True when the model has in-plane bending dofs (``blade.EI_lag`` given)."""
        return self.blade.EI_lag is not None

    @property
    def w_free(self) -> np.ndarray:
        """Positions (in the free dofs) of the flap dofs ``w, w'``."""
        return np.flatnonzero((self.free < self.n_nodal) & (self.free % 3 != 2))

    @property
    def th_free(self) -> np.ndarray:
        """Positions (in the free dofs) of the twist dofs (nodal ``theta`` and bubbles)."""
        f = self.free
        return np.flatnonzero(((f < self.n_nodal) & (f % 3 == 2))
                              | ((f >= self.n_nodal) & (f < self.n_flap_torsion)))

    @property
    def v_free(self) -> np.ndarray:
        """Positions (in the free dofs) of the in-plane dofs ``v, v'`` (empty without lag)."""
        return np.flatnonzero(self.free >= self.n_flap_torsion)

    def kind_of_dofs(self) -> np.ndarray:
        """Per free dof: ``0`` flap (``w, w'``), ``1`` twist, ``2`` lag (``v, v'``)."""
        out = np.zeros(self.free.size, dtype=int)
        out[self.th_free] = 1
        out[self.v_free] = 2
        return out

    def _free(self, A: np.ndarray) -> np.ndarray:
        return A[np.ix_(self.free, self.free)]

    def matrices(self, formulation: str = "houbolt-brooks", *, omega: float | None = None,
                 x_theta: float | None = None, scale: dict | None = None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mass, damping and stiffness in the free dofs, root springs and damper included.

        Parameters
        ----------
        formulation : {"houbolt-brooks", "second-order"}
            ``eps = 0`` or ``1`` (``docs/model.md`` section 2).
        omega : float, optional
            Rotor speed (rad/s), default ``rotor.omega``; ``0`` gives the non-rotating beam.
        x_theta : float, optional
            A uniform centre-of-mass offset (m) replacing the blade's own ``x_theta``.

        Returns
        -------
        M, C, K : ndarray
            ``C`` holds only the flap damper (modal damping is added in generalized
            coordinates).
        """
        if formulation not in FORMULATIONS:
            raise InputError("formulation", formulation, f"one of {sorted(FORMULATIONS)}")
        eps = FORMULATIONS[formulation]
        om = self.rotor.omega if omega is None else float(omega)
        if not np.isfinite(om) or om < 0:
            raise InputError("omega", omega, "a rotor speed >= 0 (rad/s)")
        p = self.parts
        if x_theta is None:
            M1, M2, K1, K2 = p["M1"], p["M2"], p["K1"], p["K2"]
        else:
            x = float(x_theta)
            M1, M2, K1, K2 = x * p["M1_unit"], x * x * p["M2_unit"], x * p["K1_unit"], x * x * p["K2_unit"]
        M = p["M0"] + M1 + eps * M2
        K = p["K_el"] + om**2 * (p["K_cf"] + K1 + eps * K2)
        ro = self.rotor
        tip = self.n_nodal - 3                             # w of the tip node
        if self.has_lag:
            n, nv = self.n_flap_torsion, 2 * self.nodes.size
            if x_theta is None:
                TM, TK = p["TV_M1"], p["TV_K1"]
            else:
                TM, TK = x * p["TV_M1_unit"], x * p["TV_K1_unit"]
            Mf, Kf = np.zeros((n + nv, n + nv)), np.zeros((n + nv, n + nv))
            Mf[:n, :n], Kf[:n, :n] = M, K
            Mf[n:, n:] = p["VV_M"]
            Kf[n:, n:] = p["VV_K_el"] + om**2 * p["VV_K_cf"]
            Mf[:n, n:] = TM
            Kf[:n, n:] = p["WV_K_el"] + om**2 * TK
            Mf[n:, :n], Kf[n:, :n] = Mf[:n, n:].T, Kf[:n, n:].T
            M, K = Mf, Kf
            vt = n + nv - 2                                # v of the tip node
            M[vt, vt] += ro.tip_mass
            K[vt, vt] -= om**2 * ro.tip_mass
            if ro.root == "hinged":
                h = n + 2 * int(np.searchsorted(self.nodes, ro.e_lag - 1e-12 * ro.radius)) + 1
                K[h, h] += ro.lag_spring
        bl = self.blade
        for rp, mp in zip(bl.point_mass_r or (), bl.point_mass or ()):
            j = int(np.argmin(np.abs(self.nodes - rp)))
            M[3 * j, 3 * j] += mp
            if self.has_lag:
                jv = self.n_flap_torsion + 2 * j
                M[jv, jv] += mp
                K[jv, jv] -= om**2 * mp
        if ro.tip_inertia:
            phi = self.pitch + float(bl.at("twist", self.nodes[-1]))
            M[tip + 2, tip + 2] += ro.tip_inertia
            K[tip + 2, tip + 2] += om**2 * ro.tip_inertia * np.cos(2 * phi)
        C = np.zeros_like(M)
        M[tip, tip] += ro.tip_mass
        if ro.root == "hinged":
            K[1, 1] += ro.flap_spring
            C[1, 1] += ro.flap_damper
        if ro.pitch_spring is not None:
            K[2, 2] += ro.pitch_spring
        return self._free(M), self._free(C), self._free(K)

    def expand(self, v: np.ndarray) -> np.ndarray:
        """Free-dof vectors ``(n_free, k)`` -> global ``(3 (N+1) [+ 2 (N+1)], k)`` with zeros
        at the constrained dofs."""
        v = np.asarray(v)
        n = self.n_flap_torsion + (2 * self.nodes.size if self.has_lag else 0)
        out = np.zeros((n,) + v.shape[1:], dtype=v.dtype)
        out[self.free] = v
        return out

    def interpolate_lag(self, v: np.ndarray, r) -> tuple[np.ndarray, np.ndarray]:
        """In-plane displacement ``v`` and slope ``dv/dr`` at radii ``r`` of free-dof vectors
        (n_free, k); two arrays ``(k, len(r))`` (zeros for a model without lag dofs)."""
        r = np.atleast_1d(np.asarray(r, dtype=float))
        w, _, _ = self.interpolate(v, r)               # checks r and the shape
        if not self.has_lag:
            return np.zeros_like(w), np.zeros_like(w)
        g = self.expand(np.asarray(v).reshape(self.n_dofs, -1))[self.n_flap_torsion:]
        k = np.clip(np.searchsorted(self.nodes, r, side="right") - 1, 0, self.elements - 1)
        l = self.nodes[k + 1] - self.nodes[k]
        xi = np.clip((r - self.nodes[k]) / l, 0.0, 1.0)
        N, dN, _ = hermite(xi, l)
        if self.rotor.root == "hinged":
            # inboard of a lag hinge the blade is rigid in the plane: v = 0 there (the
            # elements' Hermite functions would carry the hinge node's slope inboard)
            first = int(np.searchsorted(self.nodes, self.rotor.e_lag - 1e-12 * self.rotor.radius))
            N, dN = np.where((k < first)[:, None], 0.0, N), np.where((k < first)[:, None], 0.0, dN)
        dofs = np.stack([2 * k, 2 * k + 1, 2 * k + 2, 2 * k + 3], -1)
        return np.einsum("ri,rik->kr", N, g[dofs]), np.einsum("ri,rik->kr", dN, g[dofs])

    def interpolate(self, v: np.ndarray, r) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``w``, ``dw/dr`` and ``theta`` at radii ``r`` of free-dof vectors ``v`` (n_free, k).

        Uses the element shape functions, so the result is exactly the finite-element field.
        Returns three arrays ``(k, len(r))``.
        """
        r = np.atleast_1d(np.asarray(r, dtype=float))
        e, R = self.nodes[0], self.nodes[-1]
        tol = 1e-9 * R
        if r.ndim != 1 or np.any(~np.isfinite(r)) or np.any(r < e - tol) or np.any(r > R + tol):
            raise InputError("r", r if r.size < 6 else f"<{r.size} radii>",
                             f"radii (1-D) inside the blade, [{e:g}, {R:g}] m")
        g = self.expand(np.asarray(v).reshape(self.n_dofs, -1))[:self.n_flap_torsion]
        k = np.clip(np.searchsorted(self.nodes, r, side="right") - 1, 0, self.elements - 1)
        l = self.nodes[k + 1] - self.nodes[k]
        xi = np.clip((r - self.nodes[k]) / l, 0.0, 1.0)
        N, dN, _ = hermite(xi, l)
        Nt, _ = torsion_functions(xi, l, self.torsion_order)
        wdofs = np.stack([3 * k, 3 * k + 1, 3 * k + 3, 3 * k + 4], -1)   # (len r, 4)
        tdofs = np.stack([3 * k + 2, 3 * k + 5] + ([self.n_nodal + k] if self.torsion_order == 2
                                                   else []), -1)
        w = np.einsum("ri,rik->kr", N, g[wdofs])
        dw = np.einsum("ri,rik->kr", dN, g[wdofs])
        th = np.einsum("ri,rik->kr", Nt, g[tdofs])
        return w, dw, th


def structural_blade(blade: BladeProperties) -> BladeProperties:
    """The blade without what only the aerodynamics uses (the elastic-axis chord position),
    so that cached structures are shared by cases that differ only there."""
    return blade if blade.x_ea is None else dataclasses.replace(blade, x_ea=None)


def mesh(rotor: Rotor, blade: BladeProperties, elements: int) -> np.ndarray:
    """Node radii: ``elements`` equal elements from ``e`` to ``R``, plus a node at the lag
    hinge (a blade with in-plane bending) and at every point mass, where they are not
    already nodes."""
    e, R = rotor.hinge_offset, rotor.radius
    nodes = np.linspace(e, R, elements + 1)
    extra = list(blade.point_mass_r or ())
    if blade.EI_lag is not None and rotor.root == "hinged":
        extra.append(rotor.e_lag)
    for x in extra:
        if np.min(np.abs(nodes - x)) > 1e-9 * R:
            nodes = np.sort(np.append(nodes, x))
        else:
            nodes[np.argmin(np.abs(nodes - x))] = x
    return nodes


def _rotated_stiffness(blade: BladeProperties, EI: np.ndarray, r: np.ndarray, pitch: float):
    """``EI_ww, EI_vv, EI_wv`` at ``r`` (Hodges & Dowell's rotation by the pitch)."""
    EI_lag = blade.at("EI_lag", r)
    phi = pitch + blade.at("twist", r)
    c, s = np.cos(phi), np.sin(phi)
    return (EI * c**2 + EI_lag * s**2, EI * s**2 + EI_lag * c**2, (EI_lag - EI) * s * c, phi)


@functools.lru_cache(maxsize=64)
def _build(rotor: Rotor, blade: BladeProperties, elements: int, gauss_points: int,
           pitch: float = 0.0, torsion_order: int = 1) -> FEModel:
    missing = [k for k, v in (("rotor.radius", rotor.radius), *((f"blade.{n}", getattr(blade, n))
               for n in ("mass", "EI", "GJ", "I_theta", "chord"))) if v is None]
    if missing:  # a rigid-blade case (model.blade = "rigid") has no finite-element blade
        raise CaseError(missing[0], None, "the finite-element blade needs it; a rigid blade "
                        "on its hub is analysed with fb.build_rotor, fb.multiblade or "
                        "floquet-blade coleman")
    nodes = mesh(rotor, blade, elements)
    ne = nodes.size - 1
    l = np.diff(nodes)
    xi, wq = gauss_rule(gauss_points)
    rg = nodes[:-1, None] + l[:, None] * xi[None, :]
    props = {k: blade.at(k, rg) for k in ("mass", "EI", "GJ", "I_theta", "x_theta")}
    tau = tension_per_omega2(rotor, blade, rg)
    phi = pitch + blade.at("twist", rg)
    EI_w = props["EI"]
    if blade.EI_lag is not None:
        EI_w, EI_vv, EI_wv, _ = _rotated_stiffness(blade, props["EI"], rg, pitch)
    extra = {}
    if np.any(phi != 0):
        extra["pitch"] = phi
    if np.any(blade.at("I_flap", rg) != 0):
        extra["I_flap"] = blade.at("I_flap", rg)
    if np.any(blade.at("EI_GJ", rg) != 0):
        extra["EI_GJ"] = blade.at("EI_GJ", rg)
    common = dict(m=props["mass"], EI=EI_w, GJ=props["GJ"], I_theta=props["I_theta"],
                  tau=tau, r=rg, **extra)
    common["torsion_order"] = torsion_order
    el = element_matrices(l, wq, xi, x_theta=props["x_theta"], **common)
    unit = element_matrices(l, wq, xi, x_theta=np.ones_like(rg), **common)
    for k in ("M1", "M2", "K1", "K2"):
        el[f"{k}_unit"] = unit[k]
    n_nodal = 3 * (ne + 1)
    n = n_nodal + (ne if torsion_order == 2 else 0)

    def edofs(i):                   # global indices of element i's flap-torsion dofs
        nodal = list(range(3 * i, 3 * i + 6))
        return np.array(nodal + ([n_nodal + i] if torsion_order == 2 else []))

    parts = {}
    for k, E in el.items():
        G = np.zeros((n, n))
        for i in range(ne):
            if torsion_order == 1:
                G[3 * i:3 * i + 6, 3 * i:3 * i + 6] += E[i]
            else:
                d = edofs(i)
                G[np.ix_(d, d)] += E[i]
        G.flags.writeable = False
        parts[k] = G
    fixed = [0] if rotor.root == "hinged" else [0, 1]
    if rotor.pitch_spring is None:
        fixed.append(2)
    if blade.EI_lag is not None:
        lag = lag_element_matrices(l, wq, xi, m=props["mass"], EI_vv=EI_vv, EI_wv=EI_wv,
                                   x_theta=props["x_theta"], tau=tau, r=rg, pitch=phi,
                                   torsion_order=torsion_order)
        nv = 2 * (ne + 1)
        # inboard of a lag hinge the blade is rigid in the plane (v = 0): those elements
        # carry no in-plane energy, and the hinge node's slope is the lag angle
        first = 0
        if rotor.root == "hinged":
            first = int(np.searchsorted(nodes, rotor.e_lag - 1e-12 * rotor.radius))
        for k, E in lag.items():
            G = np.zeros((nv, nv) if k.startswith("VV") else (n, nv))
            for i in range(first, ne):
                if k.startswith("VV"):
                    G[2 * i:2 * i + 4, 2 * i:2 * i + 4] += E[i]
                else:
                    G[edofs(i), 2 * i:2 * i + 4] += E[i]
            G.flags.writeable = False
            parts[k] = G
        if rotor.root == "hinged":
            h = int(np.searchsorted(nodes, rotor.e_lag - 1e-12 * rotor.radius))
            fixed += [n + j for j in range(2 * h)] + [n + 2 * h]   # rigid inboard, v(e_l) = 0
        else:
            fixed += [n, n + 1]
        n += nv
    free = np.setdiff1d(np.arange(n), fixed)
    nodes.flags.writeable = False
    free.flags.writeable = False
    return FEModel(rotor=rotor, blade=blade, nodes=nodes, free=free, parts=parts,
                   pitch=float(pitch), torsion_order=int(torsion_order))


def collective(case: Case) -> float:
    """The collective pitch ``theta_0`` (rad) of the case's flight condition (0 if it has
    none): with ``blade.twist`` it sets the pitch of the principal axes."""
    return float(getattr(case.flight, "theta_0", 0.0) or 0.0)


def fe_model(case: Case, *, elements: int | None = None, gauss_points: int | None = None) -> FEModel:
    """The assembled finite-element model of a case (cached on rotor, blade and mesh).

    Parameters
    ----------
    case : Case
    elements, gauss_points : int, optional
        Override ``case.model.elements`` / ``case.model.gauss_points``.

    Examples
    --------
    >>> from floquet_blade.case.data import Aero
    >>> case = Case(name="u", rotor=Rotor(radius=8.0, hinge_offset=0.3, omega=23.0),
    ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5))
    >>> fem = fe_model(case, elements=10)
    >>> fem.n_dofs        # 11 nodes x 3 dofs, minus w and theta at the hinge
    31
    """
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a floquet_blade.Case")
    ne = case.model.elements if elements is None else elements
    ng = case.model.gauss_points if gauss_points is None else gauss_points
    for name, v in (("elements", ne), ("gauss_points", ng)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InputError(name, v, "an integer >= 1")
    return _build(case.rotor, structural_blade(case.blade), int(ne), int(ng), collective(case),
                  TORSION_ORDER[case.model.torsion_elements])
