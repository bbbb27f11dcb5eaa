"""Frozen-azimuth roots of the blade: eigenvalues of ``A(psi)`` at fixed ``psi``.

In forward flight they are not a stability test (the Floquet multipliers are), but they show
where over the revolution a mode loses damping or stiffness (JA Figs. 12-19).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..aero.inputs import resolve_case
from ..case.data import Case
from ..errors import InputError
from .shares import mode_kind_shares
from .system import KINDS, TWO_PI, _Assembler, _structure

__all__ = ["frozen_azimuth", "FrozenAzimuth"]


def _frozen_eigs(asm: "_Assembler", psi: np.ndarray, kinds):
    A = asm(psi)[0]
    w, V = np.linalg.eig(A)
    order = np.argsort(w.imag + 1e-9 * w.real, axis=1)
    w = np.take_along_axis(w, order, axis=1)
    V = np.take_along_axis(V, order[:, None, :], axis=2)
    fk = mode_kind_shares(np.swapaxes(V, 1, 2), kinds, asm.Ms, asm.Ks, asm.omega)
    return w, fk


@dataclass(frozen=True, eq=False)
class FrozenAzimuth:
    """Eigenvalues of ``A(psi)`` with the azimuth frozen (not a stability test in forward flight).

    Attributes
    ----------
    case : Case
    psi : ndarray ``(m,)``
        Azimuths (rad).
    roots : ndarray ``(m, 2n)``
        Eigenvalues per rev, sorted by imaginary part.
    kinds_share : ndarray ``(m, 2n, 2)``
        Energy share (bending, torsion) of each root's eigenvector.
    labels, kinds : tuple of str
    omega : float
    """

    case: Case
    psi: np.ndarray
    roots: np.ndarray
    kinds_share: np.ndarray
    labels: tuple[str, ...]
    kinds: tuple[str, ...]
    omega: float

    @property
    def root_kind(self) -> np.ndarray:
        """``"bending"``/``"torsion"`` of each root, ``(m, 2n)``."""
        return np.asarray(KINDS)[np.argmax(self.kinds_share, axis=-1)]

    def table(self, every: float = 30.0) -> str:
        """Roots with ``Im >= 0`` (per rev) every ``every`` degrees, and the extremes."""
        deg = np.degrees(self.psi)
        lines = [f"{self.case.name}: frozen-azimuth roots of A(psi) (per rev; x Omega = "
                 f"{self.omega:g} for rad/s), mu = {self.case.mu:g}, {_ea_title(self.case)}",
                 "coordinates: " + ", ".join(self.labels), ""]
        marks = np.arange(0.0, 360.0 + 1e-9, every)
        for d in marks:
            k = int(np.argmin(np.abs(deg - d)))
            up = self.roots[k].imag >= 0
            parts = [f"{r.real:+.4f}{r.imag:+.4f}j ({kd[0]})"
                     for r, kd in zip(self.roots[k][up], self.root_kind[k][up])]
            lines.append(f"psi = {deg[k]:6.1f} deg: " + "  ".join(parts))
        worst = self.roots.real.max(axis=1)
        i, j = int(np.argmax(worst)), int(np.argmin(worst))
        lines += ["", f"largest real part {worst[i]:+.5f} per rev at psi = {deg[i]:.1f} deg; "
                      f"smallest {worst[j]:+.5f} at psi = {deg[j]:.1f} deg"]
        return "\n".join(lines)

    def plot(self, ax=None):
        """Frequency and real part of the frozen roots versus azimuth, coloured by kind.

        Returns
        -------
        matplotlib.figure.Figure
        """
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(7.0, 6.0), sharex=True)
        _plot_frozen(ax1, ax2, self.psi, self.roots, self.kinds_share)
        ax2.legend(fontsize=8)
        fig.suptitle(f"{self.case.name}: frozen-azimuth roots, mu = {self.case.mu:g}, "
                     f"{_ea_title(self.case)}")
        fig.tight_layout()
        return fig


_COLORS = {"bending": "tab:blue", "torsion": "tab:red", "lag": "tab:green"}


def _ea_title(case: Case) -> str:
    """``kappa = 0.6``, ``kappa = 0.6, x_ea = 0.3``, ``x_ea = 0.3 (kappa = 0.45)`` without
    kappa (the geometric centres), or the spanwise elastic axis marked so."""
    if case.aero.kappa is not None:
        if case.spanwise_ea:
            return f"kappa = {case.kappa:g}, spanwise x_ea"
        if case.x_ea != 0.25:
            return f"kappa = {case.kappa:g}, x_ea = {case.x_ea:g}"
        return f"kappa = {case.kappa:g}"
    if case.spanwise_ea:
        return f"x_ea(0.75R) = {case.x_ea:.4g} (spanwise)"
    return f"x_ea = {case.x_ea:g} (kappa = {case.kappa:g})"


def _plot_frozen(ax1, ax2, psi, roots, shares):
    deg = np.degrees(psi)
    kind_idx = np.argmax(shares, axis=-1)
    up = roots.imag >= 0
    for j, kind in enumerate(KINDS[:shares.shape[-1]]):
        sel = (kind_idx == j) & up
        psi_rep = np.broadcast_to(deg[:, None], sel.shape)
        ax1.plot(psi_rep[sel], roots.imag[sel], ".", ms=3, color=_COLORS[kind])
        ax2.plot(psi_rep[sel], roots.real[sel], ".", ms=3, color=_COLORS[kind],
                 label=f"frozen, {kind}")
    ax2.axhline(0.0, color="0.4", lw=0.6)
    ax1.set_ylabel("frequency Im s (per rev)")
    ax2.set_ylabel("real part Re s (per rev)")
    ax2.set_xlabel("azimuth psi (deg)")
    ax2.set_xticks(np.arange(0, 361, 90))
    for ax in (ax1, ax2):
        ax.grid(True, alpha=0.3)


def frozen_azimuth(case: Case, mu: float | None = None, kappa: float | None = None, *,
                   psi: Any = None, structure=None) -> FrozenAzimuth:
    """Eigenvalues of the blade's ``A(psi)`` at frozen azimuths (JA Figs. 12-19 style).

    Parameters
    ----------
    case : Case
    mu, kappa : float, optional
        Overrides, validated like the case file.
    psi : array, optional
        Azimuths (rad); default 145 points over one revolution.
    structure : GeneralizedStructure-like, optional

    Returns
    -------
    FrozenAzimuth

    Examples
    --------
    The CH-34 blade at ``mu = 0.3``: the largest real part of the frozen roots (per rev)
    at four azimuths, least damped over the retreating side (``psi = 270 deg``):

    >>> import numpy as np
    >>> import floquet_blade as fb
    >>> fz = frozen_azimuth(fb.load_case("ch34"), mu=0.3, kappa=0.5,
    ...                     psi=np.radians([0, 90, 180, 270]))
    >>> np.round(fz.roots.real.max(axis=1), 3)
    array([-0.534, -0.759, -0.533, -0.322])
    """
    case = resolve_case(case, mu=mu, kappa=kappa)
    if structure is None:  # an elastic lag blade on flight.C_T: its trimmed operating point
        from .elastic_lag_trim import trimmed_case

        case = trimmed_case(case)
    structure = _structure(case, structure)
    if psi is None:
        psi = np.linspace(0.0, TWO_PI, 145)
    try:
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
    except (TypeError, ValueError):
        raise InputError("psi", psi, "a 1-D array of finite azimuths (rad)") from None
    if psi.ndim != 1 or not np.all(np.isfinite(psi)):
        raise InputError("psi", psi, "a 1-D array of finite azimuths (rad)")
    asm = _Assembler([case], structure)
    w, fk = _frozen_eigs(asm, psi, tuple(structure.kinds))
    return FrozenAzimuth(case=case, psi=psi, roots=w, kinds_share=fk,
                         labels=tuple(structure.labels), kinds=tuple(structure.kinds),
                         omega=asm.omega)

