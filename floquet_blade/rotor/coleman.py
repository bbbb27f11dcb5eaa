"""Ground resonance: the rotor's modes in multiblade coordinates, the Coleman diagram,
Coleman & Feingold's undamped boundaries and Deutsch's damping criterion.

:func:`multiblade` transforms the rotor-on-hub system (:func:`~floquet_blade.rotor.hub.build_rotor`)
to multiblade coordinates (:mod:`floquet_blade.rotor.multiblade`). An isotropic rotor (every
blade alike) in hover is then time-invariant and solved by its eigenvalues; otherwise (a
damper inoperative, a mistuned blade) the transformed system is periodic and solved by
Floquet theory: over ``2 pi / Nb`` when the blades are alike (the blades' permutation is a
symmetry, ``[Q] = (P^-1 Phi(2 pi / Nb))^Nb``; a two-bladed rotor), over ``2 pi`` otherwise. Exponents are per rev in the fixed frame; frequencies and decay rates
in rad/s and 1/s (times ``Omega``).

Examples
--------
>>> import floquet_blade as fb
>>> res = fb.multiblade(fb.load_case("hammond1974"))
>>> res.method, res.is_stable
('eigenvalues', True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from ..case.data import Case
from ..errors import InputError
from .hub import RotorSystem, build_rotor, rotor_blades
from .multiblade import mbc_labels, to_multiblade

__all__ = ["multiblade", "MultibladeResult", "Mode", "coleman", "ColemanDiagram",
           "coleman_boundaries", "deutsch_criterion", "deutsch_boundary",
           "mode_name"]

TWO_PI = 2.0 * math.pi
#: relative variation of the transformed A(psi) below which it is time-invariant
LTI_TOL = 1e-11
#: a real part (per rev) up to this counts as neutral, not unstable: an undamped rotor's
#: eigenvalues carry round-off of order 1e-15 (Floquet: its accuracy, 1e-10)
NEUTRAL = 1e-8


@dataclass(frozen=True)
class Mode:
    """One mode of the rotor on its hub (fixed frame).

    ``exponent`` per rev; ``frequency`` (rad/s, >= 0) and ``decay`` (``Re s Omega``, 1/s,
    negative when damped); ``damping_ratio = -Re s / |s|``; ``hub`` and ``blades`` the
    shares of the mode's kinetic-energy-weighted amplitude (sum 1), ``shares`` per
    multiblade coordinate (``"0"``, ``"1c"``, ..., ``"x_h"``, ``"y_h"``).
    """

    name: str
    exponent: complex
    frequency: float
    decay: float
    damping_ratio: float
    hub: float
    blades: float
    shares: dict = field(repr=False, default_factory=dict)


def mode_name(vector: np.ndarray, s: complex, nb: int, weights: np.ndarray,
              hub: Sequence[str] = ("x_h", "y_h"),
              coordinates: Sequence[str] = (),
              blade_groups: Sequence[str] = ("lag",)) -> tuple[str, dict]:
    """Name of a mode from its position part ``vector`` (multiblade coordinates then the
    hub's ``x_h, y_h`` and fuselage rotations) and exponent ``s`` (per rev, ``Im s >= 0``).

    ``coordinates`` names the blades' lag coordinates of elastic blades (``("L1", "L2")``:
    each has its own multiblade set, ``vector`` holding them one set after the other; the
    shares are then keyed ``"L1 0"``, ``"L1 1c"``, ... and the names end with the
    coordinate, e.g. ``"regressive lag L1"``); ``()`` for rigid blades (one set).
    ``blade_groups = ("flap", "lag")`` (air resonance: rigid blades in flap and lag): a set
    per group, keyed ``"beta_0"``, ``"zeta_1c"``, ..., named ``"regressive flap"``, ...
    """
    if tuple(blade_groups) != ("lag",):
        sym = {"flap": "beta_", "lag": "zeta_"}
        sets = [(sym[g], g, "") for g in blade_groups]
    else:
        sets = [(f"{c} ", "lag", f" {c}") for c in coordinates] or [("", "lag", "")]
    labels = [p + x for p, _, _ in sets for x in mbc_labels(nb)] + list(hub)
    e = weights * np.abs(vector[: len(labels)]) ** 2
    tot = e.sum()
    shares = dict(zip(labels, (e / tot if tot > 0 else e).tolist()))
    groups: dict[str, float] = {"hub x": shares["x_h"], "hub y": shares["y_h"]}
    for a in hub[2:]:
        groups[a] = shares[a]
    cyclic = {}
    for p, word, suffix in sets:
        groups[f"collective {word}{suffix}"] = shares[p + "0"]
        if p + "d" in shares:
            groups[f"differential {word}{suffix}"] = shares[p + "d"]
        for n in range(1, (nb - 1) // 2 + 1):
            key = f"cyclic {n} {word}{suffix}"
            groups[key] = shares[f"{p}{n}c"] + shares[f"{p}{n}s"]
            cyclic[key] = (n, p, word, suffix)
    name = max(groups, key=groups.get)
    if name in cyclic:
        n, p, word, suffix = cyclic[name]
        i = labels.index(f"{p}{n}c")
        a, b = vector[i], vector[i + 1]
        pr, m = abs(a + 1j * b), abs(a - 1j * b)   # whirl with / against the rotation
        progressive = pr >= m and s.imag > n
        kind = "progressive" if progressive else "regressive"
        name = (f"{kind} {word}" if n == 1 else f"{kind} {word} (cyclic {n})") + suffix
    if abs(s.imag) < 1e-9 * max(abs(s), 1e-300):
        name += " (real)"
    return name, shares


@dataclass
class MultibladeResult:
    """Fixed-frame modes of the rotor on its hub.

    Attributes
    ----------
    system : RotorSystem
    method : {"eigenvalues", "floquet"}
    period : float
        Period of the transformed system in ``psi`` (``nan`` when time-invariant).
    exponents : ndarray
        Every exponent per rev (fixed frame), least stable first.
    vectors : ndarray
        Eigenvectors (columns) in multiblade coordinates (Floquet: at ``psi = 0``).
    labels : list of str
        The states in multiblade coordinates.
    modes : list of Mode
        One per conjugate pair (``Im >= 0``) and per real exponent, by frequency.
    floquet : FloquetResult or None
    variation : float
        Relative variation of the transformed ``A(psi)`` over the revolution.
    """

    system: RotorSystem
    method: str
    period: float
    exponents: np.ndarray
    vectors: np.ndarray
    labels: list
    modes: list
    floquet: Any = None
    variation: float = 0.0

    @property
    def case(self) -> Case:
        return self.system.case

    @property
    def omega(self) -> float:
        return self.system.omega

    @property
    def max_real(self) -> float:
        """Largest real part (1/s): positive means ground resonance."""
        return float(np.max(self.exponents.real) * self.omega)

    @property
    def is_stable(self) -> bool:
        """No real part above ``NEUTRAL`` per rev (neutral modes count as stable)."""
        return bool(self.max_real <= NEUTRAL * self.omega)

    @property
    def accuracy(self) -> str:
        """How accurate the exponents are, in words."""
        if self.method == "eigenvalues":
            return (f"time-invariant in multiblade coordinates (relative variation "
                    f"{self.variation:.1e} over the revolution): eigenvalues")
        f = self.floquet
        return (f"Floquet over {self.period / TWO_PI:.4g} rev, status {f.status}: {f.message}")

    def table(self) -> str:
        lines = [f"rotor on hub: {self.case.name}, Omega = {self.omega:.6g} rad/s, "
                 f"{self.method}" + ("" if self.method == "eigenvalues" else
                                     f" over {self.period / TWO_PI:.4g} rev"),
                 f"accuracy: {self.accuracy}",
                 f"{'mode':<26} {'freq (rad/s)':>12} {'freq (/rev)':>11} {'Re s (1/s)':>11} "
                 f"{'zeta':>9} {'hub':>6} {'blades':>6}"]
        for m in self.modes:
            lines.append(f"{m.name:<26} {m.frequency:12.5g} {m.exponent.imag:11.5g} "
                         f"{m.decay:11.5g} {m.damping_ratio:9.4g} {m.hub:6.3f} {m.blades:6.3f}")
        lines.append("stable" if self.is_stable else
                     f"UNSTABLE: largest real part {self.max_real:.4g} 1/s")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def plot(self, ax=None):
        """Fixed-frame roots (decay rate versus frequency), named."""
        import matplotlib.pyplot as plt

        fig = ax.figure if ax is not None else plt.figure(figsize=(6, 4.5))
        ax = ax or fig.add_subplot()
        names = sorted({m.name for m in self.modes})
        for i, nm in enumerate(names):
            ms = [m for m in self.modes if m.name == nm]
            ax.plot([m.decay for m in ms], [m.frequency for m in ms], "o", color=f"C{i % 10}",
                    label=nm)
        ax.axvline(0.0, color="k", lw=0.8)
        ax.set_xlabel("Re s (1/s)")
        ax.set_ylabel("frequency (rad/s), fixed frame")
        ax.set_title(f"{self.case.name}: Omega = {self.omega:.4g} rad/s")
        ax.legend(fontsize="small")
        return fig


def _weights(system: RotorSystem) -> np.ndarray:
    if system.coordinates:                    # elastic blades: each coordinate's M_ii
        return system._params.weights()
    blades = rotor_blades(system.case)
    nb = len(blades)
    I = float(np.mean([b.I_b for b in blades]))
    hub = system.case.hub
    mb = sum(b.m_b for b in blades)
    w = [nb * I] + [nb * I / 2] * (2 * ((nb - 1) // 2)) + ([nb * I] if nb % 2 == 0 else [])
    w = w * len(getattr(system, "blade_groups", ("lag",)))
    rot = [getattr(hub, f"I_{a}") + mb * hub.height ** 2 for a in system.hub_labels[2:]]
    return np.array(w + [hub.m_x + mb, hub.m_y + mb] + rot)


def _modes(system, s: np.ndarray, V: np.ndarray) -> list[Mode]:
    hub = system.hub_labels
    groups = getattr(system, "blade_groups", ("lag",))
    nb = system.blades
    N = nb * max(len(system.coordinates), len(groups), 1) + len(hub)
    w = _weights(system)
    Om = system.omega
    out = []
    for j in np.argsort(np.abs(s.imag)):
        sj = complex(s[j])
        if sj.imag < -1e-12 * max(abs(sj), 1.0):
            continue
        name, shares = mode_name(V[:N, j], sj, nb, w, hub, system.coordinates, groups)
        h = sum(shares[a] for a in hub)
        out.append(Mode(name, sj, abs(sj.imag) * Om, sj.real * Om,
                        -sj.real / abs(sj) if abs(sj) > 0 else float("nan"), h, 1.0 - h,
                        shares))
    return out


def multiblade(target, *, rtol: float = 1e-10, samples: int = 24, **changes) -> MultibladeResult:
    """The rotor's fixed-frame modes through the multiblade transform.

    Parameters
    ----------
    target : Case or RotorSystem
        The rotor on its hub (a case is built with :func:`build_rotor`).
    rtol : float
        Accuracy asked of the Floquet analysis when the transformed system is periodic.
    samples : int
        Azimuths at which the transformed system is compared to decide whether it is
        time-invariant (and its period).
    **changes
        Case parameters changed first (``omega=20.0``).

    Returns
    -------
    MultibladeResult
    """
    system = target if isinstance(target, RotorSystem) else build_rotor(target, **changes)
    if isinstance(target, RotorSystem) and changes:
        raise InputError("changes", sorted(changes), "none with a RotorSystem (give the case)")
    layout = system.layout
    if layout is None:
        raise InputError("system", system.name, "blades with the same number of damper "
                         "states (use fb.floquet on the rotating-frame system instead)")
    nb = system.blades
    psi = TWO_PI * np.arange(samples) / samples
    AF = to_multiblade(system.sample(psi), psi, layout)
    scale = max(float(np.max(np.abs(AF))), 1e-300)
    variation = float(np.max(np.abs(AF - AF[0])) / scale)
    labels = layout.labels(system.labels)
    if variation < LTI_TOL:
        s, V = np.linalg.eig(AF[0])
        order = np.argsort(-s.real)
        return MultibladeResult(system, "eigenvalues", float("nan"), s[order], V[:, order],
                                labels, _modes(system, s, V), None, variation)
    from ..engine.floquet import floquet
    from ..engine.periodic import PeriodicSystem

    def A_F(p):
        p = np.asarray(p, dtype=float).ravel()
        return to_multiblade(system.sample(p), p, layout)

    shift = TWO_PI / nb
    P = _blade_shift(system, shift) if system.isotropic else None
    if P is not None:
        # A(psi + 2 pi/Nb) = P A(psi) P^-1: Q = (P^-1 Phi(2 pi/Nb))^Nb. In multiblade
        # coordinates G_F = S Phi_F(2 pi/Nb, 0), S = L(0)^-1 P^-1 L(2 pi/Nb)
        edges = np.unique(np.mod(system.edges, shift)) if len(system.edges) else None
        part = PeriodicSystem(A_F, shift, vectorized=True, check=False, edges=edges,
                              name=f"{system.name} (multiblade, 1/{nb} rev)")
        res = floquet(part, rtol=rtol, resolve=False, warn=False)
        Lt = layout.transform(shift)[0][0]
        S = layout.inverse(0.0)[0] @ P.T @ Lt          # P is a permutation: P^-1 = P^T
        mu, V = np.linalg.eig(S @ res.monodromy)
        s0 = np.log(mu.astype(complex)) / shift
        # Im s is known modulo i Nb per rev: the member nearest to an eigenvalue of the
        # revolution-averaged multiblade matrix (the constant part of A_F)
        ref = np.linalg.eigvals(AF.mean(axis=0))
        j = np.round((ref.imag[None, :] - s0.imag[:, None]) / nb)
        cand = s0[:, None] + 1j * nb * j
        k = np.argmin(np.abs(cand - ref[None, :]), axis=1)
        s = cand[np.arange(s0.size), k]
        order = np.argsort(-s.real)
        return MultibladeResult(system, "floquet", shift, s[order], V[:, order], labels,
                                _modes(system, s, V), res, variation)

    period = TWO_PI
    psys = PeriodicSystem(A_F, period, vectorized=True, edges=system.edges or None,
                          name=f"{system.name} (multiblade)")
    res = floquet(psys, rtol=rtol)
    s = res.exponents
    V = res.eigenvectors
    order = np.argsort(-s.real)
    return MultibladeResult(system, "floquet", period, s[order], V[:, order], labels,
                            _modes(system, s, V), res, variation)


def _blade_shift(system: RotorSystem, shift: float, samples: int = 5):
    """The permutation ``P`` of the blades' states with ``A(psi + 2 pi/Nb) = P A(psi) P^-1``
    (blade ``k`` taking blade ``k + 1``'s place), or None when the rotor lacks the symmetry."""
    lay, n, nb = system.layout, system.n, system.blades
    psi = np.linspace(0.0, shift, samples, endpoint=False) + 0.123
    A0, A1 = system.sample(psi), system.sample(psi + shift)
    scale = np.max(np.abs(A0))
    for step in (1, -1):
        P = np.eye(n)
        for group in lay.positions + lay.rates + lay.firsts:
            for k in range(nb):
                P[group[k], :] = 0.0
                P[group[k], group[(k + step) % nb]] = 1.0
        if np.max(np.abs(A1 - P @ A0 @ P.T)) < 1e-12 * scale * n:
            return P
    return None


# ---------------------------------------------------------------------------------------
# Coleman diagram
# ---------------------------------------------------------------------------------------
@dataclass
class ColemanDiagram:
    """Modes versus rotor speed: ``omega`` (rad/s) and one :class:`MultibladeResult` each."""

    case: Case
    omega: np.ndarray
    results: list

    @property
    def max_real(self) -> np.ndarray:
        """Largest real part (1/s) at each rotor speed."""
        return np.array([r.max_real for r in self.results])

    def unstable_ranges(self) -> list[tuple[float, float]]:
        """Rotor-speed intervals (rad/s) where a real part is positive; the ends are
        interpolated linearly between grid points (an end of the grid stays as it is).
        A real part up to ``NEUTRAL`` per rev counts as neutral."""
        w = self.omega
        f = self.max_real - NEUTRAL * w
        out, start = [], None
        for i in range(len(w)):
            if f[i] > 0 and start is None:
                start = w[0] if i == 0 else w[i - 1] + (w[i] - w[i - 1]) * f[i - 1] / (f[i - 1] - f[i])
            if f[i] <= 0 and start is not None:
                out.append((float(start), float(w[i - 1] + (w[i] - w[i - 1]) * f[i - 1] / (f[i - 1] - f[i]))))
                start = None
        if start is not None:
            out.append((float(start), float(w[-1])))
        return out

    def table(self) -> str:
        lines = [f"Coleman diagram of {self.case.name}: {len(self.omega)} rotor speeds "
                 f"{self.omega[0]:.4g} .. {self.omega[-1]:.4g} rad/s",
                 f"{'Omega (rad/s)':>13} {'max Re s (1/s)':>15}  least-damped mode"]
        for w, r in zip(self.omega, self.results):
            m = max(r.modes, key=lambda m: m.decay)
            lines.append(f"{w:13.5g} {r.max_real:15.6g}  {m.name} ({m.frequency:.4g} rad/s)")
        rng = self.unstable_ranges()
        lines.append("unstable rotor speeds: " + (", ".join(f"{a:.4g} .. {b:.4g} rad/s"
                                                            for a, b in rng) or "none"))
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def plot(self, fig=None):
        """Frequency (fixed frame) and decay-rate panels versus rotor speed."""
        import matplotlib.pyplot as plt

        fig = fig or plt.figure(figsize=(7, 7))
        ax1, ax2 = fig.subplots(2, 1, sharex=True)
        names = sorted({m.name for r in self.results for m in r.modes})
        colour = (lambda i: plt.cm.tab20(i % 20)) if len(names) > 10 else \
            (lambda i: f"C{i % 10}")   # (elastic blades: modes per lag coordinate)
        for i, nm in enumerate(names):
            pts = [(w, m.frequency, m.decay) for w, r in zip(self.omega, self.results)
                   for m in r.modes if m.name == nm]
            if not pts:
                continue
            a = np.array(pts)
            ax1.plot(a[:, 0], a[:, 1], ".", ms=3, color=colour(i), label=nm)
            ax2.plot(a[:, 0], a[:, 2], ".", ms=3, color=colour(i))
        w = self.omega
        try:
            if self.case.model.blade != "rigid":   # the elastic blade's first lag mode
                from .hub import lag_frequency

                nu = np.array([lag_frequency(self.case.with_(omega=float(x))) for x in w])
            else:
                b = rotor_blades(self.case.with_(**{"lag_damper.c": 0.0}) if
                                 self.case.rotor.lag_damper is not None else self.case)[0]
                nu = np.sqrt(b.e_l * b.S_b / b.I_b + b.k_spring / (b.I_b * w ** 2))
            ax1.plot(w, np.abs(1 - nu) * w, "k--", lw=0.7, label="|1 - nu_zeta| Omega")
            ax1.plot(w, (1 + nu) * w, "k:", lw=0.7, label="(1 + nu_zeta) Omega")
        except Exception:  # noqa: BLE001 - reference lines only
            pass
        for lo, hi in self.unstable_ranges():
            for ax in (ax1, ax2):
                ax.axvspan(lo, hi, color="red", alpha=0.12, lw=0)
        ax2.plot(w, self.max_real, "k-", lw=1, label="largest real part")
        ax2.axhline(0, color="k", lw=0.6)
        ax1.set_ylabel("frequency (rad/s), fixed frame")
        ax2.set_ylabel("Re s (1/s)")
        ax2.set_xlabel("rotor speed Omega (rad/s)")
        ax1.set_title(f"Coleman diagram: {self.case.name} (unstable ranges shaded)")
        ax1.legend(fontsize="x-small", ncol=2)
        ax2.legend(fontsize="x-small")
        return fig


def coleman(case: Case, omega: Sequence[float], **kw) -> ColemanDiagram:
    """Modes of the rotor on its hub at each rotor speed ``omega`` (rad/s).

    Examples
    --------
    >>> import numpy as np, floquet_blade as fb
    >>> d = fb.coleman(fb.load_case("hammond1974").with_(**{"lag_damper.c": 0.0,
    ...                "c_x": 0.0, "c_y": 0.0}), omega=np.linspace(5, 40, 36))
    >>> [(round(a, 1), round(b, 1)) for a, b in d.unstable_ranges()][:1]
    [(14.0, 20.0)]
    """
    w = np.asarray(omega, dtype=float).ravel()
    if w.size == 0 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise InputError("omega", list(w), "positive rotor speeds (rad/s)")
    return ColemanDiagram(case, w, [multiblade(case.with_(omega=float(x)), **kw) for x in w])


# ---------------------------------------------------------------------------------------
# closed forms
# ---------------------------------------------------------------------------------------
def _params(case: Case):
    if isinstance(case, Case) and case.model.blade != "rigid":
        raise InputError("model.blade", case.model.blade,
                         "'rigid': Coleman & Feingold's and Deutsch's closed forms take rigid "
                         "lag blades (m_b, S_b, I_b); for an elastic blade's one lag mode they "
                         "hold with I_b -> M_11, S_b -> S_1, e_l S_b Omega^2 -> K_11 "
                         "(docs/ground-resonance.md)")
    blades = rotor_blades(case)
    b = blades[0]
    if any(x != b for x in blades):
        raise InputError("case", case.name, "an isotropic rotor (every blade alike)")
    hub = case.hub
    nb = len(blades)
    if not (hub.m_x == hub.m_y and hub.k_x == hub.k_y):
        raise InputError("hub", hub, "an isotropic hub (m_x = m_y, k_x = k_y)")
    M = hub.m_x + nb * b.m_b
    return nb, b, M, hub.k_x


def coleman_boundaries(case: Case) -> list[tuple[float, float]]:
    """Coleman & Feingold's undamped ground-resonance ranges of rotor speed (rad/s).

    For an isotropic rotor (no damping, no lag spring) on an isotropic hub the cyclic lag
    ``zeta = zeta_1c + i zeta_1s`` and hub ``z = x_h + i y_h`` motions ``e^{i w t}`` obey
    (NACA TR 1351; ``docs/ground-resonance.md``)

        ((x - 1)^2 - nu^2)(W^2 - x^2) + mu* x^4 = 0,   x = w / Omega,  W = w_h / Omega,

    ``nu^2 = e_l S_b / I_b``, ``w_h^2 = k / (m + Nb m_b)``, ``mu* = Nb S_b^2 / (2 I_b (m + Nb m_b))``.
    So ``W^2 = x^2 - mu* x^4 / ((x - 1)^2 - nu^2)`` in closed form; the stability boundaries
    are its stationary values (a double root ``x``), and the rotor is unstable where the
    quartic has complex roots.

    Returns
    -------
    list of (Omega_low, Omega_high)
    """
    nb, b, M, k = _params(case)
    nu2 = b.e_l * b.S_b / b.I_b
    mu = nb * b.S_b ** 2 / (2 * b.I_b * M)
    wh = math.sqrt(k / M)
    P = np.polynomial.Polynomial
    x = P([0, 1])
    D = x ** 2 - 2 * x + (1 - nu2)
    crit = (2 * D ** 2 - mu * (4 * x ** 2 * D - 2 * x ** 3 * (x - 1))).roots()
    xc = crit[np.abs(crit.imag) < 1e-9].real
    vals = np.array([xi ** 2 - mu * xi ** 4 / D(xi) for xi in xc if abs(D(xi)) > 1e-14])
    levels = np.unique(np.concatenate([[0.0], vals[vals > 0]]))

    def unstable(W2):
        r = (D * (W2 - x ** 2) + mu * x ** 4).roots()
        return bool(np.any(np.abs(r.imag) > 1e-7 * np.maximum(np.abs(r), 1.0)))

    out = []
    edges = list(levels) + [levels[-1] * 4 + 1.0]
    for lo, hi in zip(edges[:-1], edges[1:]):
        if unstable(0.5 * (lo + hi)):
            out.append((wh / math.sqrt(hi), wh / math.sqrt(lo) if lo > 0 else math.inf))
    return sorted(out)


def deutsch_criterion(case: Case) -> float:
    """Deutsch's criterion: the product ``c_zeta c_h`` (N m s/rad x N s/m) of the blades'
    lag damper and the hub damper above which no rotor speed is unstable.

    Near the coalescence of the regressive lag mode ``(1 - nu) Omega`` with the hub mode
    ``w_h``, both lightly damped and weakly coupled (isotropic rotor and hub), the two
    roots are ``s = (s_zeta + s_h)/2 +- sqrt(((s_zeta - s_h)/2)^2 + q^2)`` with
    ``q^2 = Nb S_b^2 w^3 / (8 I_b M nu Omega)``; stability at the worst speed (equal
    frequencies) requires ``(c_zeta / 2 I_b)(c_h / 2 M) > q^2``, i.e.

        c_zeta c_h > Nb S_b^2 w_h^2 (1 - nu) / (2 nu).
    """
    nb, b, M, k = _params(case)
    nu = math.sqrt(b.e_l * b.S_b / b.I_b)
    wh2 = k / M
    return nb * b.S_b ** 2 * wh2 * (1 - nu) / (2 * nu)


DEUTSCH_SOURCE = 'Deutsch, "Ground vibrations of helicopters", J. Aero. Sci. 13(5), 1946'
_DEUTSCH_AXES = ("lag_damper.c", "c_x", "c_y")


def deutsch_boundary(case: Case, omega, axis: str = "lag_damper.c") -> np.ndarray:
    """Deutsch's minimum damper coefficient versus rotor speed (isotropic rotor and hub).

    The two-mode model of :func:`deutsch_criterion` with the regressive lag ``(1 - nu) Omega``
    detuned by ``Delta = (1 - nu) Omega - w_h`` from the hub mode: with the decay rates
    ``a = c_zeta / (2 I_b)`` and ``b = c_h / (2 M)`` the two roots are stable when

        a b (1 + Delta^2 / (a + b)^2) > q^2,   q^2 = Nb S_b^2 w_h^3 / (8 I_b M nu Omega),

    which at ``Delta = 0`` is :func:`deutsch_criterion` (``c_zeta c_h`` > that product).
    The hub damping ``c_h`` is ``(c_x + c_y)/2`` (the part of the hub damper acting on the
    regressive whirl; the rest couples it to the forward whirl, off resonance).

    Parameters
    ----------
    case : Case
        A rotor on its hub with every blade alike and ``m_x = m_y``, ``k_x = k_y``.
    omega : array_like
        Rotor speeds (rad/s).
    axis : {"lag_damper.c", "c_x", "c_y"}
        The damper whose minimum coefficient is returned (N m s/rad or N s/m); the others
        keep the case's values.

    Returns
    -------
    numpy.ndarray
        The minimum coefficient at each speed (``inf`` where no value of it suffices).
        Valid near the coalescence ``Omega = w_h / (1 - nu)`` with weak coupling
        (``q << w_h``) and light damping (``a, b << w_h``).

    Examples
    --------
    >>> import floquet_blade as fb
    >>> case = fb.load_case("hammond1974").with_(m_y=8026.6, c_y=51078.7)
    >>> nb, b, M, k = _params(case)
    >>> nu, wh = math.sqrt(b.e_l * b.S_b / b.I_b), math.sqrt(k / M)
    >>> c = deutsch_boundary(case, [wh / (1 - nu)])[0]
    >>> bool(abs(c * 51078.7 / fb.deutsch_criterion(case) - 1) < 1e-12)
    True
    """
    if axis not in _DEUTSCH_AXES:
        raise InputError("axis", axis, f"one of {list(_DEUTSCH_AXES)}")
    nb, b, M, k = _params(case)
    nu = math.sqrt(b.e_l * b.S_b / b.I_b)
    wh = math.sqrt(k / M)
    hub = case.hub
    om = np.atleast_1d(np.asarray(omega, dtype=float))
    q2 = nb * b.S_b ** 2 * wh ** 3 / (8 * b.I_b * M * nu * om)
    delta = (1 - nu) * om - wh
    if axis == "lag_damper.c":
        known, scale = 0.5 * (hub.c_x + hub.c_y) / (2 * M), 2 * b.I_b
    else:
        known, scale = b.c / (2 * b.I_b), 2 * M
    out = np.full(om.shape, np.inf)
    if known > 0:
        for i, (Q, D) in enumerate(zip(q2, delta)):
            if D == 0.0:
                out[i] = Q / known
                continue
            # x (x + known)^2 known + x known D^2 - Q (x + known)^2 = 0, cubic in x
            kn = known
            poly = [kn, 2 * kn ** 2 - Q, kn ** 3 + kn * D ** 2 - 2 * Q * kn, -Q * kn ** 2]
            r = np.roots(poly)
            r = r[(np.abs(r.imag) <= 1e-9 * np.abs(r)) & (r.real > 0)].real
            out[i] = r.min() if r.size else np.inf
    rate = out * scale  # the decay rate -> the damper coefficient
    if axis != "lag_damper.c":  # c_h = (c_x + c_y)/2 with the other hub damper fixed
        other = hub.c_y if axis == "c_x" else hub.c_x
        rate = 2 * rate - other
    return rate
