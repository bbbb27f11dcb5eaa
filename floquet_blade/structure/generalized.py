"""Generalized coordinates of the blade (``docs/model.md`` section 3, CR-2379 B3-B10).

``w(r, t) = sum_i h_i(r) q_i(t)``, ``theta(r, t) = sum_i th_i(r) q_i(t)`` and, for a blade
with in-plane bending, ``v(r, t) = sum_i g_i(r) q_i(t)``: bending coordinates first, then
torsion, then lag (``case.model.lag_modes``, default 0). Two bases (``case.model.basis``):

``"uncoupled"``
    the lowest bending modes of the bending-only problem and the lowest torsion modes of
    the torsion-only problem, both at ``x_theta = 0`` (CR-2379's choice): a bending
    coordinate has ``th_i = 0``, a torsion coordinate ``h_i = 0``; the lag coordinates are
    the modes of the in-plane-only problem (``h_i = th_i = 0``). The coupled matrices of
    the case (its own ``x_theta`` and formulation) projected on them give the generalized
    mass ``alpha_ij``, stiffness ``gamma_ij`` and their off-diagonal coupling (Tables 4a, 4b).
``"coupled"``
    eigenvectors of the full rotating structural problem, kinds by dominant kinetic energy;
    ``M`` and ``K`` are then diagonal.

Normalisation: the dominant component of each shape has its largest nodal magnitude equal
to 1 (1 m of tip flap, or 1 rad of tip twist for uniform blades), positive at the tip.

Damping: modal viscous ratio ``zeta = case.model.damping_ratio`` on every coordinate,
``beta_i = 2 zeta sqrt(|alpha_ii gamma_ii|)`` on the diagonal, plus the flap-hinge damper
``c_beta h_i'(e) h_j'(e)``.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field

import numpy as np

from ..case.data import BladeProperties, Case, ModelSettings, Rotor
from ..errors import InputError
from .assembly import TORSION_ORDER, FEModel, _build, collective, structural_blade
from .modes import classify, labels_of, normalise, solve_modes

__all__ = ["GeneralizedStructure", "generalized", "uncoupled_basis", "uncoupled_lag_basis"]


def uncoupled_basis(fem: FEModel, n_bending: int | None, n_torsion: int | None, *,
                    omega: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bending-only and torsion-only modes at ``x_theta = 0`` as free-dof vectors.

    Returns ``(Phi_b, Phi_t, omega_squared)``: ``Phi_b`` (n_free, n_bending) has zero twist,
    ``Phi_t`` (n_free, n_torsion) zero flap; ``omega_squared`` their uncoupled eigenvalues
    (bending first). ``None`` keeps every mode of that kind.
    """
    return _uncoupled(fem, n_bending, n_torsion, omega=omega)[:3]


def _uncoupled(fem: FEModel, n_bending, n_torsion, *, omega=None):
    """:func:`uncoupled_basis` plus, for the plausibility checks, every eigenvalue of both
    problems and, per retained mode, the largest eigenvalue magnitude of its own problem
    (what sets the round-off of its eigenvalue)."""
    M, _, K = fem.matrices("houbolt-brooks", omega=omega, x_theta=0.0)
    w, t = fem.w_free, fem.th_free
    out, lams, every, scales = [], [], [], []
    for idx, n in ((w, n_bending), (t, n_torsion)):
        lam, V = solve_modes(K[np.ix_(idx, idx)], M[np.ix_(idx, idx)])
        n = idx.size if n is None else min(n, idx.size)
        Phi = np.zeros((fem.n_dofs, n))
        Phi[idx] = V[:, :n]
        out.append(Phi)
        lams.append(lam[:n])
        every.append(lam)
        scales.append(np.full(n, np.max(np.abs(lam)) if lam.size else 0.0))
    kinds = ["bending"] * out[0].shape[1] + ["torsion"] * out[1].shape[1]
    Phi = normalise(fem, np.hstack(out), kinds)
    nb = out[0].shape[1]
    return (Phi[:, :nb], Phi[:, nb:], np.concatenate(lams), np.concatenate(every),
            np.concatenate(scales))


def uncoupled_lag_basis(fem: FEModel, n_lag: int | None, *, omega: float | None = None
                        ) -> tuple[np.ndarray, np.ndarray]:
    """In-plane modes of the lag-only problem (``v`` alone: no flap, no twist) as free-dof
    vectors ``(n_free, n_lag)`` and their eigenvalues. Empty without in-plane bending."""
    v = fem.v_free
    if v.size == 0 or n_lag == 0:
        return np.zeros((fem.n_dofs, 0)), np.zeros(0)
    M, _, K = fem.matrices("houbolt-brooks", omega=omega, x_theta=0.0)
    lam, V = solve_modes(K[np.ix_(v, v)], M[np.ix_(v, v)])
    n = v.size if n_lag is None else min(n_lag, v.size)
    Phi = np.zeros((fem.n_dofs, n))
    Phi[v] = V[:, :n]
    return normalise(fem, Phi, ["lag"] * n), lam[:n]


@dataclass(frozen=True, eq=False)
class GeneralizedStructure:
    """Generalized structural matrices of a blade (the structure -> aerodynamics contract).

    Attributes
    ----------
    M, C, K : ndarray
        ``(n, n)`` generalized mass (kg-like), damping and stiffness in physical time ``t``,
        SI, centrifugal stiffening, root springs, flap damper and modal damping included.
    kinds : tuple of str
        ``"bending"``/``"torsion"``/``"lag"`` per coordinate: bending first, then torsion,
        then lag.
    labels : tuple of str
        ``("B1", "B2", ..., "T1", ..., "L1", ...)``.
    case : Case
        The case it was built from.
    basis : str
        ``"uncoupled"`` or ``"coupled"``.
    omega_squared : ndarray
        Eigenvalues of the basis modes (uncoupled: of the bending-only / torsion-only
        problems; coupled: of the full problem), rad^2/s^2.
    vectors : ndarray
        Basis vectors in the free finite-element dofs, in columns.
    fem : FEModel
        The finite-element model.
    """

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    kinds: tuple
    labels: tuple
    case: Case
    basis: str
    omega_squared: np.ndarray
    vectors: np.ndarray = field(repr=False)
    fem: FEModel = field(repr=False)

    @property
    def n(self) -> int:
        """Number of generalized coordinates."""
        return len(self.kinds)

    @property
    def frequencies(self) -> np.ndarray:
        """Signed ``sqrt`` of :attr:`omega_squared` (rad/s)."""
        return np.sign(self.omega_squared) * np.sqrt(np.abs(self.omega_squared))

    def shapes(self, r) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(h, dh, th)`` at radii ``r``: each ``(n, len(r))``.

        ``h`` is the flap displacement of the elastic axis per unit coordinate (m), ``dh``
        its slope ``dw/dr``, ``th`` the twist (rad), interpolated with the element shape
        functions. ``r`` must lie in ``[hinge_offset, radius]``.
        """
        return self.fem.interpolate(self.vectors, r)

    def lag_shapes(self, r) -> tuple[np.ndarray, np.ndarray]:
        """``(g, dg)`` at radii ``r``: the in-plane displacement of the elastic axis per unit
        coordinate (m, positive in the direction of rotation) and its slope, each
        ``(n, len(r))``; zeros for a blade without in-plane bending."""
        return self.fem.interpolate_lag(self.vectors, r)

    @property
    def lag_hinge_angle(self) -> np.ndarray:
        """``dg_i(e_l)`` per coordinate (rad per unit q): the lag hinge (or in-plane root)
        rotation, the slope just outboard of ``rotor.e_lag``. A lag damper or spring moment
        ``M`` about the hinge loads coordinate ``i`` with ``-M dg_i(e_l)``; the case's
        ``rotor.lag_spring`` is already in ``K``. Zeros without in-plane bending."""
        _, dg = self.lag_shapes([self.fem.rotor.e_lag])
        return dg[:, 0]

    @property
    def in_plane_moment(self) -> np.ndarray:
        """``S_i = int m v_G,i dr + M_tip v_i(R) + sum_p m_p v_i(r_p)`` per coordinate (kg,
        per unit q, point masses included): the
        in-plane first mass moment of each shape, with ``v_G = v - x_theta sin(phi) theta``
        the in-plane displacement of the section's centre of mass (``phi`` the pitch of
        the principal axes). A hub acceleration ``a`` in the plane of rotation, along the
        blade's lead direction, loads coordinate ``i`` with ``-S_i a``; for a rigid blade
        on a lag hinge with ``v = (r - e_l)`` per unit lag angle it is ``S_b``."""
        return self._first_moments()[1]

    @property
    def flap_moment(self) -> np.ndarray:
        """``int m w_G,i dr + M_tip h_i(R)`` per coordinate (kg, per unit q), with
        ``w_G = h + x_theta cos(phi) th``: the out-of-plane first mass moment."""
        return self._first_moments()[0]

    def coriolis(self, q0) -> np.ndarray:
        """Coriolis flap-lag coupling about a steady deflection ``q0`` (generalized
        coordinates, ``(n,)``): the antisymmetric gyroscopic matrix ``G`` (physical time,
        N s per unit q) to add to ``C``.

        The rotating frame's kinetic energy ``1/2 m |(udot - Omega v, vdot + Omega (r + u),
        wdot)|^2`` with the foreshortening ``u(r) = -1/2 int_e^r (v'^2 + w'^2) ds`` holds
        ``Omega m (vdot u - udot v)``; linear in the perturbation about a steady slope
        ``w_0'`` it is ``Omega int m [v int_e^r w_0' w'dot ds - vdot int_e^r w_0' w' ds] dr``.
        With ``P_ij = int m g_i(r) int_e^r w_0' h_j' ds dr`` (``g`` the lag, ``h`` the flap
        shapes; tip and point masses included) Lagrange's equations give
        ``G = 2 Omega (P^T - P)``. A coned blade flapping up (``w_0' > 0``, ``wdot > 0``)
        comes closer to the axis and is pushed forward (lead): for a rigid blade on the
        axis coned by ``beta_0`` the lag equation holds ``-2 Omega beta_0 I_b betadot``.
        Zero without lag coordinates or without a steady flap slope.
        """
        om = self.case.rotor.omega if self.case is not None else self.fem.rotor.omega
        P = self.coriolis_moments(q0)
        return 2.0 * om * (P.T - P)

    def coriolis_moments(self, q0) -> np.ndarray:
        """``P_ij = int m g_i(r) int_e^r w_0' h_j' ds dr`` (tip and point masses included)
        about a deflection ``q0``: :meth:`coriolis` is ``2 Omega (P^T - P)``. For a steady
        deflection that moves (``q0(t)``), Lagrange's equations add ``-2 Omega P(q0_dot)``
        to the stiffness of the lag rows: the Coriolis force of the moving slope."""
        from .elements import gauss_rule

        q0 = np.asarray(q0, dtype=float).ravel()
        if q0.shape != (self.n,) or not np.all(np.isfinite(q0)):
            raise InputError("q0", q0 if q0.size < 8 else f"<{q0.size} values>",
                             f"the steady generalized coordinates, {self.n} finite numbers")
        fem = self.fem
        xi, wq = gauss_rule(4)
        nodes = fem.nodes
        l = np.diff(nodes)
        r = (nodes[:-1, None] + l[:, None] * xi).ravel()            # outer quadrature
        wts = (l[:, None] * wq).ravel()
        # inner integral int_e^r w_0' h_j' ds, exact per element (degree <= 4 polynomials)
        def inner(rr):
            rr = np.atleast_1d(rr)
            k = np.clip(np.searchsorted(nodes, rr, side="right") - 1, 0, nodes.size - 2)
            full = np.zeros((self.n, nodes.size))
            for e in range(nodes.size - 1):
                s = nodes[e] + l[e] * xi
                _, dh, _ = self.shapes(s)
                full[:, e + 1] = full[:, e] + (dh * (q0 @ dh)) @ (l[e] * wq)
            s = nodes[k][:, None] + (rr - nodes[k])[:, None] * xi    # [node_k, r]
            _, dh, _ = self.shapes(s.ravel())
            dh = dh.reshape(self.n, rr.size, xi.size)
            part = np.einsum("jpg,pg,g->jp", dh, np.einsum("j,jpg->pg", q0, dh),
                             wq) * (rr - nodes[k])
            return full[:, k] + part                                   # (n, len rr)
        bl = fem.blade
        g, _ = self.lag_shapes(r)
        P = (g * bl.at("mass", r) * wts) @ inner(r).T                  # (n lag-ish, n)
        masses = [(nodes[-1], fem.rotor.tip_mass)] + list(zip(bl.point_mass_r or (),
                                                              bl.point_mass or ()))
        for rp, mp in masses:
            if mp:
                P = P + mp * np.outer(self.lag_shapes([rp])[0][:, 0], inner(rp)[:, 0])
        return P

    def _first_moments(self) -> tuple[np.ndarray, np.ndarray]:
        from .elements import gauss_rule

        fem, case = self.fem, self.case
        xi, wq = gauss_rule(max(case.model.gauss_points, 4))
        l = np.diff(fem.nodes)
        r = (fem.nodes[:-1, None] + l[:, None] * xi).ravel()
        wts = (l[:, None] * wq).ravel()
        bl = fem.blade
        m, x = bl.at("mass", r), bl.at("x_theta", r)
        phi = fem.pitch + bl.at("twist", r)
        h, _, th = self.shapes(r)
        g, _ = self.lag_shapes(r)
        R = fem.nodes[-1]
        ht, _, _ = self.shapes([R])
        gt, _ = self.lag_shapes([R])
        Mt = fem.rotor.tip_mass
        flap = (h + x * np.cos(phi) * th) @ (m * wts) + Mt * ht[:, 0]
        lag = (g - x * np.sin(phi) * th) @ (m * wts) + Mt * gt[:, 0]
        if bl.point_mass:
            pr, pm = np.asarray(bl.point_mass_r), np.asarray(bl.point_mass)
            flap = flap + self.shapes(pr)[0] @ pm
            lag = lag + self.lag_shapes(pr)[0] @ pm
        return flap, lag

    @property
    def critical_damping(self) -> np.ndarray:
        """``2 sqrt(alpha_ii gamma_ii)`` per coordinate (N s per unit q), CR-2379 Table 5's
        critical damping: ``beta_ii = zeta * critical_damping`` for the modal ratio ``zeta``."""
        return 2.0 * np.sqrt(np.abs(np.diag(self.M) * np.diag(self.K)))

    def table(self, digits: int = 4) -> str:
        """The generalized mass, damping and stiffness tables (CR-2379 Tables 4a, 4b, 5).

        Tables 4a and 4b of CR-2379 are the mass ``alpha_ij`` and stiffness ``gamma_ij`` of
        the uncoupled modes at ``x_theta = 0.0254 m``; Table 5 lists per mode ``alpha_i``,
        the critical damping ``2 sqrt(alpha_i gamma_i)`` and ``gamma_i``.
        """
        def fmt(A, title):
            A = np.where(np.abs(A) < 1e-10 * max(np.max(np.abs(A)), 1e-300), 0.0, A)  # round-off
            head = " " * 6 + "".join(f"{lab:>13}" for lab in self.labels)
            rows = [f"{lab:>6}" + "".join(f"{v:13.{digits}e}" for v in row)
                    for lab, row in zip(self.labels, A)]
            return "\n".join([title, head, *rows])

        x = self.case.blade.x_theta
        xs = f"{x:g} m" if np.ndim(x) == 0 else "spanwise table"
        t5 = [f"{'':>6}{'alpha_i':>13}{'crit. damp.':>13}{'gamma_i':>13}{'omega_i':>13}",
              *(f"{lab:>6}{a:13.{digits}e}{c:13.{digits}e}{g:13.{digits}e}{w:13.{digits}e}"
                for lab, a, c, g, w in zip(self.labels, np.diag(self.M), self.critical_damping,
                                           np.diag(self.K), self.frequencies))]
        return "\n\n".join([
            f"{self.case.name}: {self.basis} basis, {self.case.model.formulation}, x_theta = {xs}",
            fmt(self.M, "generalized mass alpha_ij (CR-2379 Table 4a)"),
            fmt(self.C, "generalized damping beta_ij (zeta = "
                        f"{self.case.model.damping_ratio:g})"),
            fmt(self.K, "generalized stiffness gamma_ij (CR-2379 Table 4b)"),
            "\n".join(["CR-2379 Table 5: diagonal mass, critical damping 2 sqrt(alpha_i gamma_i) "
                       "and stiffness; omega_i of the basis mode (rad/s)", *t5]),
            "SI units; a bending coordinate q_i is 1 m of peak flap, a torsion coordinate "
            "1 rad of peak twist: alpha in kg (B-B), kg m (B-T), kg m^2 (T-T); gamma in N/m, "
            "N, N m; damping in N s/m, N s, N m s",
        ])

    def plot(self, n_points: int = 101):
        """Basis shapes ``h_i(r)`` and ``th_i(r)``."""
        import matplotlib.pyplot as plt

        r = np.linspace(self.fem.nodes[0], self.fem.nodes[-1], n_points)
        h, _, th = self.shapes(r)
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
        for i, lab in enumerate(self.labels):
            a1.plot(r, h[i], label=lab)
            a2.plot(r, th[i], label=lab)
        a1.set(xlabel="r (m)", ylabel="h (m per unit q)", title="flap")
        a2.set(xlabel="r (m)", ylabel="theta (rad per unit q)", title="twist")
        a1.legend(fontsize="small")
        fig.suptitle(f"{self.case.name}: {self.basis} generalized coordinates")
        fig.tight_layout()
        return fig


def _labels(kinds) -> tuple[str, ...]:
    return labels_of(kinds)


def _freeze(*arrays):
    for a in arrays:
        a.flags.writeable = False


@functools.lru_cache(maxsize=256)
def _generalized(rotor: Rotor, blade: BladeProperties, model: ModelSettings, pitch: float = 0.0):
    fem = _build(rotor, blade, model.elements, model.gauss_points, pitch,
                 TORSION_ORDER[model.torsion_elements])
    M, Cd, K = fem.matrices(model.formulation)
    nb, nt, nl = model.bending_modes, model.torsion_modes, model.lag_modes
    if model.basis == "uncoupled":
        Pb, Pt, lam, lam_all, scales = _uncoupled(fem, nb, nt)
        Pl, lam_l = uncoupled_lag_basis(fem, nl)
        V = np.hstack([Pb, Pt, Pl])
        lam = np.concatenate([lam, lam_l])
        lam_all = np.concatenate([lam_all, lam_l])
        scales = np.concatenate([scales, np.abs(lam_l)])  # (lag modes are not noise-checked)
        kinds = ("bending",) * Pb.shape[1] + ("torsion",) * Pt.shape[1] + ("lag",) * Pl.shape[1]
    else:
        lam_all, Vall = solve_modes(K, M)
        k_all, _ = classify(fem, M, Vall, K)
        b = np.flatnonzero(k_all == "bending")[:nb]
        t = np.flatnonzero(k_all == "torsion")[:nt]
        lg = np.flatnonzero(k_all == "lag")[:nl]
        sel = np.concatenate([b, t, lg])
        kinds = tuple(str(k) for k in k_all[sel])
        V = normalise(fem, Vall[:, sel], kinds)
        lam = lam_all[sel]
        scales = None
    Mg = V.T @ M @ V
    Kg = V.T @ K @ V
    Mg, Kg = 0.5 * (Mg + Mg.T), 0.5 * (Kg + Kg.T)
    if model.basis == "coupled":           # exact zeros off the diagonal
        Mg, Kg = np.diag(np.diag(Mg)), np.diag(np.diag(Kg))
    Cg = V.T @ Cd @ V + np.diag(2.0 * model.damping_ratio * np.sqrt(np.abs(np.diag(Mg) * np.diag(Kg))))
    lam = np.asarray(lam, dtype=float)
    _freeze(Mg, Cg, Kg, V, lam)
    gs = GeneralizedStructure(M=Mg, C=Cg, K=Kg, kinds=kinds, labels=_labels(kinds), case=None,
                              basis=model.basis, omega_squared=lam, vectors=V, fem=fem)
    return gs, np.asarray(lam_all, dtype=float), scales


#: structures whose frequencies were checked (and warned of) already, in this process
_CHECKED: dict[tuple, None] = {}


def _check_frequencies(case: Case, gs: GeneralizedStructure, lam_all, scales) -> None:
    """The frequency checks of :func:`floquet_blade.modes` on the structure's own modes,
    once per structure (and source): a map warns once, not once per point. An error
    (an eigenvalue the eigensolution cannot resolve) is raised every time."""
    key = (case.rotor, case.blade, case.model, case.source)
    if key in _CHECKED:
        return
    from ..case.plausibility import check_modes

    check_modes(case, lam_all, gs.omega_squared, gs.kinds, case.rotor.omega, scales=scales,
                stacklevel=4)
    if len(_CHECKED) >= 256:
        _CHECKED.pop(next(iter(_CHECKED)))
    _CHECKED[key] = None


def check_structure(case) -> None:
    """Run the frequency checks of :func:`generalized` on ``case`` before a map's work
    (:func:`floquet_blade.stability_map` calls it once): raises :class:`CaseError` for
    frequencies that are noise, warns once of implausible ones. A case without a
    finite-element blade, or one whose structure fails otherwise, is left to the points."""
    from ..errors import CaseError

    if not isinstance(case, Case) or any(getattr(case.blade, k, None) is None
                                         for k in ("mass", "EI", "GJ", "I_theta")):
        return
    try:
        generalized(case)
    except CaseError:
        raise
    except Exception:  # noqa: BLE001 - each point reports its own failure
        return


def generalized(case: Case) -> GeneralizedStructure:
    """Generalized structural mass, damping and stiffness of a case (``docs/model.md`` section 3).

    Settings from ``case.model``: ``formulation``, ``elements``, ``gauss_points``,
    ``bending_modes``, ``torsion_modes``, ``basis`` and ``damping_ratio``. The result is
    cached on ``(case.rotor, case.blade, case.model)``: sweeps over ``mu`` or ``kappa``
    reuse it, a change of ``x_theta``, ``omega`` or mesh builds a new one.

    Examples
    --------
    >>> from floquet_blade.case.data import Aero, BladeProperties, Case, ModelSettings, Rotor
    >>> case = Case(name="uniform", rotor=Rotor(radius=8.0, hinge_offset=0.3, omega=23.0),
    ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4,
    ...                                   x_theta=0.02),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5),
    ...             model=ModelSettings(elements=10, bending_modes=2, torsion_modes=1))
    >>> gs = generalized(case)
    >>> gs.labels, gs.M.shape
    (('B1', 'B2', 'T1'), (3, 3))
    >>> h, dh, th = gs.shapes([8.0])
    >>> h[:, 0].round(6).tolist(), th[:, 0].round(6).tolist()   # unit tip values
    ([1.0, 1.0, 0.0], [0.0, 0.0, 1.0])
    """
    if not isinstance(case, Case):
        raise InputError("case", type(case).__name__, "a floquet_blade.Case")
    from ..case.plausibility import check_resources

    check_resources(case)  # memory and mode count before the work
    gs, lam_all, scales = _generalized(case.rotor, structural_blade(case.blade), case.model,
                                       collective(case))
    _check_frequencies(case, gs, lam_all, scales)  # once per structure
    return dataclasses.replace(gs, case=case)
