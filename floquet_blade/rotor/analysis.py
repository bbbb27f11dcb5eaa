"""Floquet stability of a blade, with its frozen-azimuth roots beside it.

:func:`analyze` builds the blade's periodic system (:mod:`.system`), computes the monodromy
[Q] and its multipliers with the engine, names each mode after the structural coordinates it
deforms (:mod:`.shares`) and adds the frozen-azimuth roots (:mod:`.frozen`):
:class:`BladeFloquetResult`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..aero.inputs import resolve_case
from ..case.data import Case
from ..errors import InputError
from .frozen import _COLORS, _ea_title, _frozen_eigs, _plot_frozen
from .shares import mode_kind_shares
from .spectrum import FloquetSpectrum
from .system import KINDS, TWO_PI, _Assembler, _structure, _system

__all__ = ["analyze", "BladeFloquetResult"]


@dataclass(frozen=True, eq=False)
class BladeFloquetResult(FloquetSpectrum):
    """Floquet stability of a blade in forward flight, with the frozen-azimuth roots.

    Attributes
    ----------
    case : Case
        The analysed case (``mu`` and ``kappa`` applied).
    floquet : FloquetResult
        The engine's result (monodromy [Q], checks, Floquet modes).
    system : PeriodicSystem
        ``x' = A(psi) x``, ``x = [q, dq/dpsi]``.
    labels, kinds : tuple of str
        The generalized coordinates.
    omega : float
        Rotor speed (rad/s).
    kind_shares : ndarray ``(2n, 2)``
        Strain-energy share (bending, torsion) of each Floquet mode, averaged over the
        revolution (:func:`mode_kind_shares`).
    frozen_psi : ndarray ``(m,)``
        Azimuths of the frozen-azimuth analysis (rad).
    frozen_roots : ndarray ``(m, 2n)``
        Eigenvalues of ``A(psi)`` at each frozen azimuth, per rev (sorted by imaginary part).
    frozen_kinds : ndarray ``(m, 2n, 2)``
        Energy shares (bending, torsion) of each frozen root's eigenvector.
    """

    case: Case
    floquet: Any
    system: Any = field(repr=False)
    labels: tuple[str, ...]
    kinds: tuple[str, ...]
    omega: float
    kind_shares: np.ndarray
    frozen_psi: np.ndarray
    frozen_roots: np.ndarray
    frozen_kinds: np.ndarray

    # -- the flight condition (the spectrum's properties: FloquetSpectrum) ---------------
    @property
    def mu(self) -> float:
        return self.case.mu

    @property
    def kappa(self) -> float:
        """The case's ``kappa`` (at ``0.75 R`` for a spanwise ``blade.x_ea``)."""
        return self.case.kappa

    def _ea_title(self) -> str:
        return _ea_title(self.case)

    @property
    def mode_kind(self) -> tuple[str, ...]:
        """``"bending"``, ``"torsion"`` (or ``"lag"``): the kind holding most of each mode's
        strain energy."""
        return tuple(KINDS[int(k)] for k in np.argmax(self.kind_shares, axis=1))

    # -- frozen roots beside each exponent -------------------------------------------------
    def frozen_nearest(self) -> np.ndarray:
        """For each Floquet exponent, the frozen root nearest to it at every azimuth, ``(2n, m)``."""
        s = self.exponents
        d = np.abs(self.frozen_roots[None, :, :] - s[:, None, None])
        j = np.argmin(d, axis=2)
        return np.take_along_axis(self.frozen_roots[None].repeat(s.size, 0), j[..., None],
                                  axis=2)[..., 0]

    def table(self) -> str:
        """A text table: multipliers, exponents, damping, frequency, kind, frozen min/max."""
        fz = self.frozen_nearest()
        lines = [
            f"{self.case.name}: Floquet analysis, mu = {self.mu:g}, {self.case.ea_text()}, "
            f"Omega = {self.omega:g} rad/s",
            f"spectral radius {self.spectral_radius:.6g} -> "
            f"{'stable' if self.is_stable else 'UNSTABLE'}; status {self.status}"
            + (f" ({self.message})" if self.message else ""),
            "states x = [q, dq/dpsi" + (", a" if self.system.n > 2 * len(self.labels) else "")
            + "], q = " + ", ".join(self.labels)
            + (f" (a: {self.system.n - 2 * len(self.labels)} lag damper states)"
               if self.system.n > 2 * len(self.labels) else ""),
            "",
            f"{'#':>2} {'multiplier':>24} {'|lam|':>9} {'s (per rev)':>24} {'s (rad/s)':>24} "
            f"{'zeta':>8} {'freq/rev':>9} {'freq rad/s':>10} {'kind':>8} {'share':>5} "
            f"{'frozen Re min..max (per rev)':>29} {'frozen Im min..max':>21}",
        ]
        for k, lam in enumerate(self.multipliers):
            s, srad = self.exponents[k], self.exponents_rad_s[k]
            share = float(np.max(self.kind_shares[k]))
            lines.append(
                f"{k:>2} {lam.real:>11.4g}{lam.imag:>+12.4g}j {abs(lam):>9.4g} "
                f"{s.real:>11.5f}{s.imag:>+12.5f}j {srad.real:>11.4f}{srad.imag:>+12.4f}j "
                f"{self.damping_ratio[k]:>8.4f} {self.frequency[k]:>9.4f} "
                f"{self.frequency_rad_s[k]:>10.3f} {self.mode_kind[k]:>8} {share:>5.2f} "
                f"{fz[k].real.min():>14.4f}..{fz[k].real.max():<13.4f} "
                f"{fz[k].imag.min():>10.4f}..{fz[k].imag.max():<9.4f}")
        worst = self.frozen_roots.real.max(axis=1)
        i = int(np.argmax(worst))
        lines += ["", f"frozen azimuth: largest real part {worst[i]:.5f} per rev at psi = "
                  f"{np.degrees(self.frozen_psi[i]):.1f} deg "
                  f"({'some azimuths look unstable' if worst[i] > 0 else 'all azimuths stable'}"
                  f"; frozen roots are not a stability test, the multipliers are)"]
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def _plotted_exponents(self) -> list[int]:
        """One exponent per mode: ``Im s >= 0`` of each conjugate pair, and every exponent
        without a conjugate partner (a real negative multiplier gives ``Im s = -1/2``)."""
        s = self.exponents
        tol = 1e-9 * max(1.0, float(np.max(np.abs(s), initial=0.0)))
        keep = []
        for k, z in enumerate(s):
            paired = np.any(np.abs(np.delete(s, k) - np.conj(z)) <= tol)
            if z.imag >= 0 or not paired:
                keep.append(k)
        return keep

    def plot(self):
        """Multipliers on the unit circle and the frozen roots versus azimuth (JA Figs. 11-19).

        Frozen roots are coloured by their dominant kind (bending blue, torsion red); the
        Floquet exponents are drawn as dashed lines at their resolved values, one line per
        mode (frequency ``|Im s|``), modes locked at 1/2 per rev included.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        fig = plt.figure(figsize=(12.0, 6.5))
        gs = fig.add_gridspec(2, 2, width_ratios=(1.0, 1.6))
        ax0 = fig.add_subplot(gs[:, 0])
        th = np.linspace(0, TWO_PI, 361)
        ax0.plot(np.cos(th), np.sin(th), color="0.5", lw=0.8)
        colors = {k: _COLORS[k] for k in KINDS[:self.kind_shares.shape[-1]]}
        lam = self.multipliers
        for k in range(lam.size):
            ax0.plot(lam[k].real, lam[k].imag, "x" if self.mode_kind[k] == "bending" else "o",
                     color=colors[self.mode_kind[k]], ms=8, mfc="none")
        for kind, c in colors.items():
            ax0.plot([], [], "x" if kind == "bending" else "o", color=c, mfc="none", label=kind)
        ax0.set_aspect("equal")
        lim = max(1.1, 1.05 * float(np.max(np.abs(lam))))
        ax0.set_xlim(-lim, lim)
        ax0.set_ylim(-lim, lim)
        ax0.axhline(0, color="0.8", lw=0.5)
        ax0.axvline(0, color="0.8", lw=0.5)
        ax0.set_xlabel("Re lambda")
        ax0.set_ylabel("Im lambda")
        ax0.legend(fontsize=8, loc="upper right")
        ax0.set_title(f"Floquet multipliers, |lambda|max = {self.spectral_radius:.4f}")
        ax1 = fig.add_subplot(gs[0, 1])
        ax2 = fig.add_subplot(gs[1, 1], sharex=ax1)
        _plot_frozen(ax1, ax2, self.frozen_psi, self.frozen_roots, self.frozen_kinds)
        colors = _COLORS
        for k in self._plotted_exponents():
            s = self.exponents[k]
            c = colors[self.mode_kind[k]]
            ax1.axhline(abs(s.imag), color=c, ls="--", lw=0.8)
            ax2.axhline(s.real, color=c, ls="--", lw=0.8)
        ax2.plot([], [], "k--", lw=0.8, label="Floquet exponent")
        ax2.legend(fontsize=8)
        fig.suptitle(f"{self.case.name}: mu = {self.mu:g}, {self._ea_title()}, "
                     f"x_theta = {np.max(self.case.blade.x_theta):g} m")
        fig.tight_layout()
        return fig


def analyze(case: Case, mu: float | None = None, kappa: float | None = None, *,
            structure=None, frozen_points: int = 145, method: str | None = None,
            steps: int | None = None, gauss_points: int | None = None,
            **floquet_options: Any) -> BladeFloquetResult:
    """Floquet stability of the blade, with the frozen-azimuth roots beside it.

    Parameters
    ----------
    case : Case
        The blade case.
    mu, kappa : float, optional
        Overrides, validated like the case file.
    structure : GeneralizedStructure-like, optional
        Default ``fb.generalized(case)``.
    frozen_points : int
        Azimuths of the frozen-azimuth roots over one revolution.
    method, steps, **floquet_options
        Passed to :func:`floquet_blade.engine.floquet` (``method=None``: the engine's default).
    gauss_points : int, optional
        Spanwise Gauss points per interval.

    Returns
    -------
    BladeFloquetResult
        Or, for an isolated rigid-blade case (``[model] blade = "rigid"``, no ``[hub]``),
        a :class:`~floquet_blade.rotor.flap_lag_analysis.FlapLagFloquetResult`: the rigid
        flap-lag blade trimmed as its ``[flight]`` asks and Floquet theory on the
        perturbation about that equilibrium (``docs/lag.md``).

    Examples
    --------
    >>> import numpy as np
    >>> from types import SimpleNamespace
    >>> from floquet_blade.case.data import Case, Rotor, BladeProperties, Aero
    >>> case = Case(name="flap", rotor=Rotor(radius=2.0, hinge_offset=0.0, omega=10.0),
    ...             blade=BladeProperties(mass=3.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.1),
    ...             aero=Aero(rho=1.0, lift_slope=6.0, kappa=0.5, noncirculatory=False,
    ...                       reversed_flow=False))
    >>> flap = SimpleNamespace(M=[[8.0]], C=[[0.0]], K=[[800.0]], kinds=("bending",),
    ...                        labels=("B1",),
    ...                        shapes=lambda r: (r[None], np.ones((1, r.size)), 0 * r[None]))
    >>> res = analyze(case, mu=0.3, structure=flap)
    >>> round(float(res.exponents.real.sum()), 8)          # Liouville: -gamma/8, gamma = 1.2
    -0.15
    """
    from .flap_lag_analysis import analyze_flap_lag, is_flap_lag_case

    if is_flap_lag_case(case):  # the isolated rigid flap-lag blade: equilibrium, then Floquet
        return analyze_flap_lag(case, mu=mu, kappa=kappa, method=method, steps=steps,
                                **floquet_options)
    if isinstance(frozen_points, bool) or not isinstance(frozen_points, (int, np.integer)) \
            or frozen_points < 2:
        raise InputError("frozen_points", frozen_points, "an integer >= 2")
    from ..engine.floquet import floquet

    case = resolve_case(case, mu=mu, kappa=kappa)
    if structure is None:  # an elastic lag blade on flight.C_T: its trimmed operating point
        from .elastic_lag_trim import trimmed_case

        case = trimmed_case(case, gauss_points=gauss_points)
    structure = _structure(case, structure)
    asm = _Assembler([case], structure, gauss_points=gauss_points)
    sys = _system(asm, case)
    if method is not None:
        floquet_options["method"] = method
    res = floquet(sys, steps=steps, **floquet_options)
    n = asm.n
    kinds = tuple(structure.kinds)
    shares = None
    if res.mode_mean_square is not None:
        # strain energy of each kind averaged over the revolution along the Floquet mode
        # (the same measure as the stability maps)
        shares = mode_kind_shares(np.sqrt(res.mode_mean_square), kinds, asm.Ms, asm.Ks,
                                  asm.omega)
    if shares is None or shares.shape[0] != asm.states:
        V = res.eigenvectors
        if V is None:
            w, V = np.linalg.eig(res.monodromy)
            order = [int(np.argmin(np.abs(w - lam))) for lam in res.multipliers]
            V = V[:, order]
        shares = mode_kind_shares(np.asarray(V).T, kinds, asm.Ms, asm.Ks, asm.omega)
    psi = np.linspace(0.0, TWO_PI, int(frozen_points))
    w, fk = _frozen_eigs(asm, psi, kinds)
    return BladeFloquetResult(case=case, floquet=res, system=sys,
                              labels=tuple(structure.labels), kinds=kinds, omega=asm.omega,
                              kind_shares=np.asarray(shares), frozen_psi=psi, frozen_roots=w,
                              frozen_kinds=fk)
