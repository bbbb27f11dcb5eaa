"""Natural modes of the rotating blade, their classification and the fan (Southwell) plot.

The modes solve ``K phi = omega^2 M phi`` for the finite-element matrices of the case
(coupled flap-torsion, and in-plane bending when the blade has ``EI_lag``; the case's own
``x_theta`` and formulation). Each mode is called ``"bending"``, ``"torsion"`` or ``"lag"``
by which part of its kinetic energy dominates: the flap part ``phi_w^T M_ww phi_w``, the
torsion part ``phi_th^T M_thth phi_th`` or the in-plane part ``phi_v^T M_vv phi_v``.

Normalisation: the dominant component of every mode has its largest nodal magnitude equal
to 1 (1 m of flap or lag displacement, or 1 rad of twist), with a positive tip value; for
the uniform blades this is the tip value 1.

With the Houbolt-Brooks equations beyond the critical eccentricity the mass matrix is not
positive definite and a torsion root has ``omega^2 < 0``; :attr:`ModesResult.omega_squared`
keeps the sign and ``frequencies`` is then the signed root ``sign(omega^2) sqrt|omega^2|``;
such a root (negative kinetic energy) is classified by its strain energy (:func:`classify`).
Modes are ordered by ``1/omega^2`` descending, which is ascending frequency while
``omega^2 > 0`` and continues through ``omega^2 = +-inf`` to the negative roots (the way a
Houbolt-Brooks torsion root moves as ``x_theta`` grows, CR-2379 Table 3).
"""

from __future__ import annotations

import math

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla

from ..case.data import Case
from ..errors import InputError
from .assembly import FEModel, fe_model

__all__ = ["ModesResult", "modes", "FanResult", "fan_plot", "solve_modes", "KINDS"]


def _is_pd(A: np.ndarray) -> bool:
    try:
        np.linalg.cholesky(A)
        return True
    except np.linalg.LinAlgError:
        return False


def solve_modes(K: np.ndarray, M: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenpairs of ``K phi = omega^2 M phi``, ordered by ``1/omega^2`` descending.

    Symmetric solvers are used when ``M`` (or else ``K``) is positive definite, a general
    one otherwise. Returns ``(omega_squared, vectors)`` with vectors in columns.

    Examples
    --------
    >>> w2, _ = solve_modes(np.diag([4.0, 1.0]), np.eye(2))
    >>> w2.tolist()
    [1.0, 4.0]
    """
    if _is_pd(M):
        lam, V = sla.eigh(K, M)
        return lam, V
    if _is_pd(K):
        mu, V = sla.eigh(M, K)
        order = np.argsort(-mu)
        mu, V = mu[order], V[:, order]
        with np.errstate(divide="ignore"):
            lam = np.where(mu != 0.0, 1.0 / np.where(mu != 0, mu, 1.0), np.inf)
        return lam, V
    lam, V = sla.eig(K, M)
    lam, V = np.real_if_close(lam, tol=1e6), np.real_if_close(V, tol=1e6)
    if np.iscomplexobj(lam):
        raise InputError("case", "indefinite mass and stiffness",
                         "a structural problem with real eigenvalues (check x_theta and the "
                         "formulation: the Houbolt-Brooks equations far beyond their critical "
                         "eccentricity)")
    with np.errstate(divide="ignore"):
        mu = np.where(np.isfinite(lam) & (lam != 0), 1.0 / np.where(lam != 0, lam, 1.0), np.inf)
    order = np.argsort(-mu)
    return lam[order], np.real(V[:, order])


#: Kinds of modes and generalized coordinates, and their label letters.
KINDS = ("bending", "torsion", "lag")
LETTERS = {"bending": "B", "torsion": "T", "lag": "L"}


def energy_shares(fem: FEModel, M: np.ndarray, V: np.ndarray, K: np.ndarray | None = None
                  ) -> np.ndarray:
    """Flap, twist and lag shares of each mode's kinetic energy, ``(n_modes, 3)``.

    The shares are ``phi_w^T M_ww phi_w``, ``phi_th^T M_thth phi_th`` and
    ``phi_v^T M_vv phi_v`` over their sum. A mode whose kinetic energy ``phi^T M phi`` is
    negative (a Houbolt-Brooks root beyond the critical eccentricity, ``omega^2 < 0``) has
    no meaningful kinetic split (``w ~ -x_theta theta`` makes the flap part look large);
    given ``K``, such a mode is split by its strain energy instead.
    """
    idx = (fem.w_free, fem.th_free, fem.v_free)

    def shares(A):
        e = np.stack([np.einsum("ik,ij,jk->k", V[i], A[np.ix_(i, i)], V[i]) for i in idx], -1)
        tot = e.sum(axis=-1, keepdims=True)
        return e / np.where(tot != 0, tot, 1.0)

    out = shares(M)
    if K is not None:
        negative = np.einsum("ik,ij,jk->k", V, M, V) < 0
        if np.any(negative):
            out = np.where(negative[:, None], shares(K), out)
    return out


def classify(fem: FEModel, M: np.ndarray, V: np.ndarray, K: np.ndarray | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
    """Kinds (``"bending"``, ``"torsion"`` or ``"lag"``) and flap energy fraction of modal
    vectors ``V``: the kind whose share of the kinetic energy is largest
    (:func:`energy_shares`; a negative-energy root by its strain energy)."""
    sh = energy_shares(fem, M, V, K)
    if not fem.has_lag:                 # flap-torsion: the flap share decides at 0.5 exactly
        kinds = np.where(sh[:, 0] >= 0.5, "bending", "torsion")
    else:
        kinds = np.asarray(KINDS)[np.argmax(sh, axis=-1)]
    return kinds, sh[:, 0]


def normalise(fem: FEModel, V: np.ndarray, kinds) -> np.ndarray:
    """Scale columns so that the dominant component peaks at 1 with a positive tip value."""
    V = np.array(V, dtype=float, copy=True)
    g = fem.expand(V)
    n, nft = fem.n_nodal, fem.n_flap_torsion
    for k in range(V.shape[1]):
        comp = {"bending": g[0:n:3, k], "torsion": g[2:n:3, k], "lag": g[nft::2, k]}[kinds[k]]
        i = np.argmax(np.abs(comp))
        peak = abs(comp[i])
        if peak == 0:
            continue
        tip = comp[-1] if abs(comp[-1]) > 1e-8 * peak else comp[i]
        V[:, k] *= np.sign(tip) / peak
    return V


def _pick(kinds, n_bending: int | None, n_torsion: int | None, n_lag: int | None = 0
          ) -> np.ndarray:
    kinds = np.asarray(kinds)
    sel = []
    for kind, n in (("bending", n_bending), ("torsion", n_torsion), ("lag", n_lag)):
        i = np.flatnonzero(kinds == kind)
        sel.append(i if n is None else i[:n])
    return np.sort(np.concatenate(sel))


def labels_of(kinds) -> tuple[str, ...]:
    """``B1, B2, ..., T1, ..., L1, ...`` numbered within each kind in the given order."""
    count = dict.fromkeys(KINDS, 0)
    out = []
    for k in kinds:
        count[k] += 1
        out.append(f"{LETTERS[k]}{count[k]}")
    return tuple(out)


def _count(name: str, v, default: int) -> int:
    if v is None:
        return default
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
        raise InputError(name, v, "an integer >= 0 (or None for the case's model setting)")
    return int(v)


@dataclass(frozen=True, eq=False)
class ModesResult:
    """Natural modes of a case.

    Attributes
    ----------
    case : Case
        The case analysed.
    omega : float
        Rotor speed used (rad/s).
    omega_squared : ndarray
        Eigenvalues ``omega^2`` (rad^2/s^2), signed.
    frequencies : ndarray
        ``sign(omega^2) sqrt(|omega^2|)`` (rad/s).
    per_rev : ndarray
        ``frequencies / omega``.
    kinds : tuple of str
        ``"bending"``, ``"torsion"`` or ``"lag"`` per mode (dominant kinetic energy).
    bending_fraction : ndarray
        Flap share of each mode's kinetic energy.
    lag_fraction : ndarray
        In-plane share of each mode's kinetic energy (zeros without in-plane bending).
    vectors : ndarray
        Modal vectors in the free finite-element dofs, in columns (normalised as in the
        module docstring).
    fem : FEModel
        The finite-element model.
    """

    case: Case
    omega: float
    omega_squared: np.ndarray
    kinds: tuple
    bending_fraction: np.ndarray
    vectors: np.ndarray
    fem: FEModel = field(repr=False)
    lag_fraction: np.ndarray | None = None

    @property
    def frequencies(self) -> np.ndarray:
        return np.sign(self.omega_squared) * np.sqrt(np.abs(self.omega_squared))

    @property
    def per_rev(self) -> np.ndarray:
        """``frequencies / omega``; ``nan`` for a non-rotating blade (``omega = 0``)."""
        if not self.omega > 0:
            return np.full_like(self.frequencies, np.nan)
        return self.frequencies / self.omega

    @property
    def labels(self) -> tuple[str, ...]:
        """``B1, B2, ..., T1, ..., L1, ...`` numbered within each kind in frequency order."""
        return labels_of(self.kinds)

    def shapes(self, r) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(w, dw/dr, theta)`` of every mode at radii ``r``, each ``(n_modes, len(r))``."""
        return self.fem.interpolate(self.vectors, r)

    def lag_shapes(self, r) -> tuple[np.ndarray, np.ndarray]:
        """``(v, dv/dr)``: in-plane displacement (m, positive in the direction of rotation)
        of every mode at radii ``r``, each ``(n_modes, len(r))``; zeros without lag dofs."""
        return self.fem.interpolate_lag(self.vectors, r)

    def table(self) -> str:
        """Plain-text table: label, kind, rad/s, per rev, flap (and lag) energy share."""
        lag = self.fem.has_lag
        head = f"{'mode':>4} {'kind':>8} {'omega (rad/s)':>14} {'per rev':>9} {'flap share':>10}"
        rows = [head + (f" {'lag share':>10}" if lag else "")]
        lf = self.lag_fraction if self.lag_fraction is not None else np.zeros(len(self.kinds))
        for lab, k, f, p, b, v in zip(self.labels, self.kinds, self.frequencies, self.per_rev,
                                      self.bending_fraction, lf):
            rows.append(f"{lab:>4} {k:>8} {f:14.2f} {p:9.3f} {b:10.3f}"
                        + (f" {v:10.3f}" if lag else ""))
        return "\n".join(rows)

    def __str__(self) -> str:
        return f"Modes of {self.case.name!r} at Omega = {self.omega:g} rad/s\n{self.table()}"

    def plot(self, n_points: int = 101):
        """Mode shapes: flap displacement (left) and twist (right) along the span."""
        import matplotlib.pyplot as plt

        r = np.linspace(self.fem.nodes[0], self.fem.nodes[-1], n_points)
        w, _, th = self.shapes(r)
        lag = self.fem.has_lag
        fig, axes = plt.subplots(1, 3 if lag else 2, figsize=(14 if lag else 10, 4), sharex=True)
        a1, a2 = axes[0], axes[1]
        v = self.lag_shapes(r)[0] if lag else None
        for k, lab in enumerate(self.labels):
            txt = f"{lab} {self.frequencies[k]:.1f} rad/s"
            a1.plot(r, w[k], label=txt)
            a2.plot(r, th[k], label=txt)
            if lag:
                axes[2].plot(r, v[k], label=txt)
        a1.set(xlabel="r (m)", ylabel="w (m)", title="flap displacement of the EA")
        a2.set(xlabel="r (m)", ylabel="theta (rad)", title="twist")
        if lag:
            axes[2].set(xlabel="r (m)", ylabel="v (m)", title="lag (in-plane) displacement")
        a1.legend(fontsize="small")
        fig.suptitle(f"{self.case.name}: modes at Omega = {self.omega:g} rad/s")
        fig.tight_layout()
        return fig


def modes(case: Case, n_bending: int | None = None, n_torsion: int | None = None,
          n_lag: int | None = None, *, omega: float | None = None) -> ModesResult:
    """Natural modes of the coupled rotating blade.

    Parameters
    ----------
    case : Case
        Mesh, formulation and the numbers of modes default to ``case.model``.
    n_bending, n_torsion : int, optional
        How many of the lowest bending-dominated and torsion-dominated modes to keep
        (``0`` allowed for either); default ``case.model.bending_modes`` / ``torsion_modes``.
    n_lag : int, optional
        How many of the lowest lag-dominated (in-plane) modes; default
        ``case.model.lag_modes``. More than 0 needs ``blade.EI_lag``.
    omega : float, optional
        Rotor speed (rad/s), default ``case.rotor.omega``; ``0`` for the non-rotating blade.

    Returns
    -------
    ModesResult

    Examples
    --------
    >>> from floquet_blade.case.data import Aero, BladeProperties, Case, ModelSettings, Rotor
    >>> case = Case(name="uniform", rotor=Rotor(radius=8.0, hinge_offset=0.0, omega=23.0),
    ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5),
    ...             model=ModelSettings(elements=8))
    >>> res = modes(case, n_bending=2, n_torsion=1)
    >>> res.kinds
    ('bending', 'bending', 'torsion')
    >>> round(float(res.per_rev[0]), 6)      # hinged at the axis: the flap mode is 1/rev
    1.0
    """
    nb = _count("n_bending", n_bending, case.model.bending_modes)
    nt = _count("n_torsion", n_torsion, case.model.torsion_modes)
    nl = _count("n_lag", n_lag, case.model.lag_modes)
    if nb == 0 and nt == 0 and nl == 0:
        raise InputError("n_bending", 0, "n_bending, n_torsion and n_lag cannot all be 0")
    if nl > 0 and case.blade.EI_lag is None:
        raise InputError("n_lag", nl, "lag modes need the in-plane stiffness blade.EI_lag "
                         "(N m^2) in the case; give it, or n_lag = 0")
    from ..case.plausibility import check_modes, check_resources

    check_resources(case)  # memory and mode count before the work
    fem = fe_model(case)
    om = case.rotor.omega if omega is None else float(omega)
    M, _, K = fem.matrices(case.model.formulation, omega=om)
    lam, V = solve_modes(K, M)
    kinds, frac = classify(fem, M, V, K)
    sel = _pick(kinds, nb, nt, nl)
    lag_frac = energy_shares(fem, M, V[:, sel], K)[:, 2]
    check_modes(case, lam, lam[sel], kinds[sel], om)  # noise and implausible frequencies
    V = normalise(fem, V[:, sel], kinds[sel])
    return ModesResult(case=case, omega=om, omega_squared=lam[sel], kinds=tuple(str(k) for k in kinds[sel]),
                       bending_fraction=frac[sel], vectors=V, fem=fem, lag_fraction=lag_frac)


@dataclass(frozen=True, eq=False)
class FanResult:
    """Frequencies versus rotor speed (fan or Southwell plot).

    Attributes
    ----------
    case : Case
    omegas : ndarray
        Rotor speeds (rad/s).
    frequencies : ndarray
        ``(len(omegas), n_modes)`` rad/s, modes ordered as :func:`modes` orders them.
    kinds : ndarray of str
        Same shape: kind of each mode at each speed.
    """

    case: Case
    omegas: np.ndarray
    frequencies: np.ndarray
    kinds: np.ndarray

    def series(self) -> dict[str, np.ndarray]:
        """Frequencies (rad/s) per mode label (``B1, B2, ..., T1, ...``) over :attr:`omegas`.

        The ``k``-th bending (torsion) mode at every rotor speed is ``Bk`` (``Tk``), so a
        bending and a torsion curve that cross keep their labels. ``nan`` where a speed has
        fewer modes of a kind.
        """
        out: dict[str, np.ndarray] = {}
        for i, kinds in enumerate(self.kinds):
            for k, lab in enumerate(labels_of(str(x) for x in kinds)):
                out.setdefault(lab, np.full(self.omegas.size, np.nan))[i] = self.frequencies[i, k]
        order = {L: j for j, L in enumerate(LETTERS.values())}
        return dict(sorted(out.items(), key=lambda kv: (order[kv[0][0]], int(kv[0][1:]))))

    def plot(self, per_rev_lines: tuple[int, ...] | None = None):
        """Frequencies (rad/s) versus rotor speed with the ``n/rev`` lines.

        ``per_rev_lines`` defaults to every ``n/rev`` ray that enters the plot (at most 12);
        each is labelled where it leaves the plot (right edge or top).
        """
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(8.5, 5.5))
        om = self.omegas
        top = np.nanmax(self.frequencies) * 1.08
        if per_rev_lines is None:
            lowest = max(om[0], 1e-12 * om[-1])
            per_rev_lines = tuple(n for n in range(1, 9) if n * lowest < top)
        span = max(om[-1] - om[0], 1e-12)
        last_top = math.inf
        for n in sorted(per_rev_lines):
            ax.plot(om, n * om, ":", color="0.6", lw=0.8)
            if n * om[-1] < top:  # leaves through the right edge
                ax.annotate(f"{n}/rev", (om[-1], n * om[-1]), xytext=(3, -3),
                            textcoords="offset points", fontsize="x-small", color="0.4")
            elif om[0] < top / n and last_top - top / n > 0.06 * span:  # through the top
                ax.annotate(f"{n}/rev", (top / n, top), xytext=(-3, -10),
                            textcoords="offset points", fontsize="x-small", color="0.4",
                            ha="right")
                last_top = top / n
        count = {"B": 0, "T": 0, "L": 0}
        style = {"B": (plt.cm.Blues, "-", "o"), "T": (plt.cm.Reds, "--", "s"),
                 "L": (plt.cm.Greens, "-.", "^")}
        for lab, f in self.series().items():
            cmap, ls, marker = style[lab[0]]
            color = cmap(0.95 - 0.55 * min(count[lab[0]], 5) / 5)
            count[lab[0]] += 1
            ax.plot(om, f, ls, color=color, marker=marker, ms=3, label=lab)
        ax.axvline(self.case.rotor.omega, color="0.3", lw=0.8,
                   label=f"case Omega\n= {self.case.rotor.omega:g} rad/s")
        ax.set(xlabel="rotor speed Omega (rad/s)", ylabel="frequency (rad/s)", ylim=(0, top),
               xlim=(om[0] - 0.02 * span, om[-1] + 0.09 * span),
               title=f"{self.case.name}: fan (Southwell) plot, {self.case.model.formulation}")
        ax.legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.02, 1.0),
                  title="B: bending\nT: torsion" + ("\nL: lag" if count["L"] else ""),
                  title_fontsize="small")
        fig.tight_layout()
        return fig


def fan_plot(case: Case, omegas=None, n_bending: int | None = None,
             n_torsion: int | None = None, n_lag: int | None = None) -> FanResult:
    """Frequencies of the lowest modes versus rotor speed (Southwell/fan diagram).

    Parameters
    ----------
    case : Case
    omegas : array_like, optional
        Rotor speeds (rad/s, >= 0); default 0 to 1.5 ``case.rotor.omega`` in 16 steps.
    n_bending, n_torsion, n_lag : int, optional
        Defaults from ``case.model``.

    Examples
    --------
    >>> from floquet_blade.case.data import Aero, BladeProperties, Case, ModelSettings, Rotor
    >>> case = Case(name="uniform", rotor=Rotor(radius=8.0, hinge_offset=0.0, omega=23.0),
    ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
    ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5),
    ...             model=ModelSettings(elements=6))
    >>> fan = fan_plot(case, [10.0, 20.0], n_bending=1, n_torsion=0)
    >>> fan.frequencies.round(6).tolist()
    [[10.0], [20.0]]
    """
    if omegas is None and not case.rotor.omega > 0:
        raise InputError("omegas", None, "the rotor speeds (rad/s) to plot: the case's "
                         "rotor.omega is 0, so the default 0 to 1.5 omega is empty")
    try:
        om = (case.rotor.omega * np.linspace(0, 1.5, 16) if omegas is None
              else np.asarray(omegas, float))
    except (TypeError, ValueError):
        om = np.empty((0, 0))                                    # refused just below
    if om.ndim != 1 or om.size == 0 or np.any(~np.isfinite(om)) or np.any(om < 0):
        raise InputError("omegas", omegas, "a 1-D array of rotor speeds >= 0 (rad/s)")
    freqs, kinds = [], []
    for o in om:
        res = modes(case, n_bending, n_torsion, n_lag, omega=float(o))
        freqs.append(res.frequencies)
        kinds.append(res.kinds)
    n = min(len(f) for f in freqs)
    return FanResult(case=case, omegas=om, frequencies=np.array([f[:n] for f in freqs]),
                     kinds=np.array([k[:n] for k in kinds]))
