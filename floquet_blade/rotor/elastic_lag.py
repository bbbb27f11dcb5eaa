"""The elastic blade in flap, lag and torsion: equilibrium, and what lag adds to ``A(psi)``.

``docs/lag.md`` section 12. A case with ``model.lag_modes >= 1`` has in-plane coordinates
``L1, ...`` beside the bending and torsion ones (``fb.generalized(case)``). Its perturbation
equations about the steady deflection ``q_0`` are::

    M q_tt + (C_s + C_a(psi) + C_l + G(q_0) + E phi phi^T) q_t
           + (K_s + K_a(psi) + K_l + D phi phi^T) q + phi C_d a = 0
    a_t = A_d a + B_d phi^T q

with ``C_a, K_a`` the flap-torsion aerodynamics (:mod:`floquet_blade.aero.matrices`),
``C_l, K_l`` the in-plane and flap-lag aerodynamic terms about the operating point
(:mod:`floquet_blade.aero.lag`), ``G(q_0)`` the Coriolis flap-lag coupling about the steady
deflection (:meth:`GeneralizedStructure.coriolis`), and the lag damper's state space
(:class:`~floquet_blade.rotor.dampers.DamperStateSpace`: ``a' = A_d a + B_d zeta``,
``M_d = C_d a + D zeta + E zetadot``) acting on the hinge angle ``zeta = phi^T q``,
``phi_i = dg_i(e_l)`` (:attr:`GeneralizedStructure.lag_hinge_angle`): its moment loads
coordinate ``i`` with ``-M_d phi_i``. The state is ``x = [q, dq/dpsi, a]``.

**Equilibrium (hover).** With ``mu = 0`` and no cyclic pitch the steady deflection is
constant: the section loads at ``q = 0`` (pitch ``theta_0 + twist(r)``, inflow
``U_P = lambda Omega R``) are linear in ``q`` (``F_z`` and ``F_x`` are linear in the pitch at
a fixed ``U_P``), so ``q_0`` solves ``(K_s + K_a + K_l(0) + K*(0) phi phi^T) q_0 = Q_0``
exactly (``K*(0)`` the damper's static stiffness; the geometric terms quadratic in ``q_0``,
the kinematic ``Omega v_0 w_0'`` downwash, are of higher order and dropped). Then the
perturbation is linearized about ``theta_op = theta_0 + twist + th . q_0`` and ``w_0'``. The
inflow is ``flight.inflow``, or with neither ``inflow`` nor ``C_T`` the uniform momentum
inflow of the blade's own thrust (``lambda = sqrt(C_T / 2)``, by the secant method on the
equilibrium's thrust).

**Equilibrium (forward flight, or cyclic pitch).** The periodic solution of the blade
linearized at ``q = 0`` under the loads at ``q = 0`` (damper states included), by Fourier
collocation on 64, 128, ... azimuths until two levels agree; one linearization about it
follows (no further iteration: the flap and torsion equations are linear to the kept
order, and the lag motion, which misses its quadratic forcing, enters the perturbation only
through dropped terms). The perturbation terms are then evaluated per azimuth about
``q_0(psi)``, with the moving slope's Coriolis stiffness ``-2 Omega P(q_0dot)``.

**Thrust trim (``flight.C_T``)**: :mod:`.elastic_lag_trim` (the momentum inflow of the
target, the collective by the secant method, the structure rebuilt at each collective).
:func:`lag_terms` builds the perturbation system about a fixed collective: it refuses
``flight.C_T`` and names :attr:`ElasticLagEquilibrium.operating_case`, the case to analyse;
``fb.analyze``, ``fb.build_system`` and ``fb.frozen_azimuth`` without a given structure
analyse that case (:func:`.elastic_lag_trim.trimmed_case`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..aero.lag import LagAero, OperatingPoint
from ..aero.matrices import AeroModel
from ..case.data import Case
from ..errors import CaseError
from .collocation import Damper, derivative, solve_periodic
from .dampers import DamperStateSpace, damper

__all__ = ["ElasticLagEquilibrium", "elastic_lag_equilibrium", "LagTerms", "lag_terms"]


@dataclass(frozen=True, eq=False)
class ElasticLagEquilibrium:
    """The steady (hover) or periodic (forward flight) deflection of an elastic blade with
    lag coordinates.

    Attributes
    ----------
    case : Case
    q0 : ndarray ``(n,)``
        Steady generalized coordinates (order of ``labels``); in forward flight their mean
        over the revolution.
    labels : tuple of str
    inflow : float
        Uniform inflow ratio ``lambda`` used.
    inflow_source : str
        ``"flight.inflow"`` or ``"momentum"`` (of the blade's own thrust).
    C_T : float
        Thrust coefficient ``N_b <int F_z dr> / (rho pi R^2 (Omega R)^2)`` at the equilibrium.
    residual : float
        Relative residual of the linear solve.
    hinge_angle : float
        Lag hinge angle ``phi . q0`` (rad; the mean in forward flight).
    psi, samples : ndarray
        Forward flight: the collocation azimuths ``(N,)`` and ``q0`` there ``(N, n)``;
        hover: ``[0]`` and ``q0[None]``.
    interpolation_error : float
        Forward flight: the largest change of ``q0`` (relative to its largest value) between
        the last two collocation levels; 0 in hover (exact).
    theta_0 : float
        Collective (rad) of the equilibrium: ``flight.theta_0``, or the trimmed one.
    C_T_target : float or None
        ``flight.C_T`` of a thrust trim (None without).
    trim_iterations : int
        Equilibrium solves of the trim (0 without).
    trim_history : tuple of (theta_0, C_T)
        Each trim iterate's collective and thrust (forward flight: the first ones on the
        coarse collocation levels, the last on the converged one).
    trim_residual : float
        ``|C_T - C_T_target|`` of the final equilibrium (0 without trim).
    tip_shapes : ndarray ``(3, n)`` or None
        Flap and lag displacements (m) and twist (rad) at the tip per unit coordinate (for
        :meth:`tip` and :meth:`plot`).
    """

    case: Case
    q0: np.ndarray
    labels: tuple
    inflow: float
    inflow_source: str
    C_T: float
    residual: float
    hinge_angle: float = 0.0
    psi: np.ndarray = field(default_factory=lambda: np.zeros(1), repr=False)
    samples: np.ndarray | None = field(default=None, repr=False)
    interpolation_error: float = 0.0
    theta_0: float = 0.0
    C_T_target: float | None = None
    trim_iterations: int = 0
    trim_history: tuple = ()
    trim_residual: float = 0.0
    tip_shapes: np.ndarray | None = field(default=None, repr=False)

    @property
    def hover(self) -> bool:
        return self.samples is None or self.samples.shape[0] == 1

    @property
    def operating_case(self) -> Case:
        """The case at the equilibrium's operating point: ``flight.theta_0`` and
        ``flight.inflow`` those used (the trim's), ``flight.C_T`` cleared; its perturbation
        system is the one about this equilibrium (``fb.analyze(eq.operating_case)``)."""
        return self.case.with_(**{"flight.theta_0": self.theta_0, "flight.C_T": None,
                                  "flight.inflow": self.inflow})

    def tip(self, psi) -> np.ndarray:
        """Flap ``w`` and lag ``v`` displacements (m, lag positive with the rotation) and
        twist (rad) of the elastic axis at the tip at azimuths ``psi``: ``(m, 3)``."""
        if self.tip_shapes is None:
            raise ValueError("no tip shapes stored with this equilibrium")
        q, _ = self.state(psi)
        return q @ self.tip_shapes.T

    def plot(self, ax=None):
        """Flap and lag displacement of the tip (per cent of the radius) and tip twist
        (deg) over one revolution."""
        import matplotlib.pyplot as plt

        fig = ax.figure if ax is not None else plt.figure(figsize=(7, 4))
        ax = ax or fig.add_subplot()
        psi = np.linspace(0.0, 2.0 * np.pi, 361)
        t = self.tip(psi)
        R = self.case.rotor.radius
        d = np.degrees(psi)
        ax.plot(d, 100 * t[:, 0] / R, label="tip flap w / R (%)")
        ax.plot(d, 100 * t[:, 1] / R, label="tip lag v / R (%, with the rotation)")
        ax.plot(d, np.degrees(t[:, 2]), label="tip twist (deg)")
        ax.set_xlabel("azimuth psi (deg)")
        ax.set_xlim(0, 360)
        trim = "" if self.C_T_target is None else f" (trimmed, theta_0 = {self.theta_0:.4g})"
        ax.set_title(f"{self.case.name}: elastic equilibrium, mu = {self.case.mu:g}, "
                     f"C_T = {self.C_T:.4g}{trim}", fontsize="medium")
        ax.legend(fontsize="small")
        ax.grid(alpha=0.3)
        return fig

    def state(self, psi) -> tuple[np.ndarray, np.ndarray]:
        """``(q0(psi), dq0/dpsi(psi))``, each ``(m, n)``: trigonometric interpolation of the
        collocation samples (constant in hover)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        if self.hover:
            n = self.q0.size
            return np.broadcast_to(self.q0, (psi.size, n)).copy(), np.zeros((psi.size, n))
        return _trig(self.samples, psi)

    def harmonics(self) -> dict[str, np.ndarray]:
        """Mean, cosine and sine first harmonics of each coordinate: ``{"0", "1c", "1s"}``."""
        if self.hover:
            z = np.zeros_like(self.q0)
            return {"0": self.q0.copy(), "1c": z, "1s": z.copy()}
        N = self.samples.shape[0]
        c = np.fft.rfft(self.samples, axis=0) / N
        return {"0": c[0].real, "1c": 2 * c[1].real, "1s": -2 * c[1].imag}

    def table(self) -> str:
        """The steady coordinates, the lag hinge angle and the thrust."""
        kind = "hover" if self.hover else f"forward flight, mu = {self.case.mu:g}"
        lines = [f"{self.case.name}: elastic blade equilibrium ({kind}), lambda = "
                 f"{self.inflow:.6g} ({self.inflow_source}), C_T = {self.C_T:.6g}"]
        if self.C_T_target is not None:
            lines.append(f"  trim: theta_0 = {self.theta_0:.8g} rad "
                         f"({math.degrees(self.theta_0):.4f} deg) for C_T = "
                         f"{self.C_T_target:g}: {self.trim_iterations} equilibrium solves, "
                         f"|C_T - target| = {self.trim_residual:.2e}")
        hm = self.harmonics()
        for k, lab in enumerate(self.labels):
            extra = "" if self.hover else (f"   1c {hm['1c'][k]:+.4e}   1s {hm['1s'][k]:+.4e}")
            lines.append(f"  {lab:>4} = {self.q0[k]:+.6e}{extra}")
        lines.append(f"  lag hinge angle zeta_0 = {self.hinge_angle:+.6e} rad (linear solve "
                     f"residual {self.residual:.2e}"
                     + ("" if self.hover else f", interpolation error "
                        f"{self.interpolation_error:.1e}") + ")")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()


def _trig(samples: np.ndarray, psi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Trigonometric interpolant of equally spaced periodic samples ``(N, n)`` and its
    derivative at ``psi``: ``q(psi) = sum_k c_k e^(i k psi)`` over ``|k| < N/2`` and, for even
    ``N``, the Nyquist coefficient split between ``+-N/2`` (a real interpolant,
    ``c_(N/2) cos(N psi / 2)``). Real samples: the harmonics ``k = 0 .. N/2`` of
    :func:`numpy.fft.rfft`, the others their conjugates; ``e^(i k psi)`` as powers of
    ``e^(i psi)`` (a running product, round-off ``k eps``, instead of ``m N`` exponentials)."""
    N = samples.shape[0]
    c = np.fft.rfft(samples, axis=0) / N                      # (N//2 + 1, n)
    k = np.arange(c.shape[0], dtype=float)
    w = np.full(c.shape[0], 2.0)                              # k and -k together
    w[0] = 1.0
    if N % 2 == 0:
        w[-1] = 1.0                                           # the split Nyquist mode
    z = np.exp(1j * np.asarray(psi, dtype=float))
    E = np.empty((z.size, k.size), dtype=complex)
    E[:, 0] = 1.0
    if k.size > 1:
        E[:, 1:] = z[:, None]
        np.cumprod(E[:, 1:], axis=1, out=E[:, 1:])
    cw = c * w[:, None]
    q = (E @ cw).real
    dq = (E @ (cw * (1j * k)[:, None])).real   # Nyquist: -N/2 c sin(N psi / 2), as split
    return q, dq


def is_hover(case: Case) -> bool:
    """No advance ratio and no cyclic pitch: the elastic equilibrium is constant."""
    fl = case.flight
    return (case.mu == 0.0 and float(getattr(fl, "theta_1c", 0.0) or 0.0) == 0.0
            and float(getattr(fl, "theta_1s", 0.0) or 0.0) == 0.0)


def _law(case: Case) -> DamperStateSpace | None:
    d = damper(case)
    if d is None or d.model == "none":
        return None
    return d.state_space()


def _flap_torsion_stiffness(case: Case, structure, gauss_points=None) -> np.ndarray:
    model = AeroModel(case, structure, gauss_points=gauss_points)
    _, _, K = model.matrices(mu=0.0, psi=np.array([0.0]))
    return K[0]


def elastic_lag_equilibrium(case: Case, structure=None, *, gauss_points: int | None = None,
                            tol: float = 1e-9, max_points: int = 512, max_pitch: float = 0.5,
                            trim_tol: float = 1e-12, max_iter: int = 30
                            ) -> ElasticLagEquilibrium:
    """The steady deflection ``q_0`` of an elastic blade with lag coordinates.

    Hover (``flight.mu = 0``, no cyclic): a constant, from one linear solve (exact for the
    loads at ``q = 0``). Forward flight: the periodic solution of the linear forced system
    ``M q_tt + C_0(psi) q_t + K_0(psi) q = Q_0(psi)`` (the blade and its loads linearized
    at ``q = 0``, the lag damper's states included) by Fourier collocation (harmonic
    balance) on ``N = 64, 128, ...`` azimuths until two levels agree to ``tol`` relative
    (or ``max_points``); ``interpolation_error`` is the last difference.

    With ``flight.C_T``: the thrust trim (module notes): the momentum inflow of the target
    and the collective found by the secant method, the structure rebuilt at each collective.

    Parameters
    ----------
    case : Case
        ``model.lag_modes >= 1``; ``flight.inflow``, ``flight.C_T`` (trim) or neither
        (momentum inflow of the blade's own thrust).
    structure : GeneralizedStructure, optional
        Default ``fb.generalized(case)``; not used by the trim (the structure depends on
        the collective, rebuilt per iterate).
    max_pitch : float
        Trim: the largest ``|theta_0|`` (rad) the iteration may reach; beyond it the trim
        cannot be reached.
    trim_tol : float
        Trim: convergence tolerance on ``|C_T - flight.C_T|``.
    max_iter : int
        Trim: equilibrium solves before :class:`EquilibriumError`.

    Returns
    -------
    ElasticLagEquilibrium

    Raises
    ------
    EquilibriumError
        ``what = "flight.C_T"``: the trim cannot be reached (collective beyond
        ``max_pitch``, thrust not increasing with the collective) or did not converge.

    Examples
    --------
    The CH-34 blade in flap, lag and torsion, hovering at ``theta_0 = 0.14`` with the
    momentum inflow of its own thrust (``lambda = sqrt(C_T / 2)``):

    >>> import floquet_blade as fb
    >>> eq = fb.elastic_lag_equilibrium(fb.load_case("ch34_lag"))
    >>> round(eq.inflow, 4), round(eq.C_T, 5), round(eq.hinge_angle, 3)   # zeta_0 lags
    (0.0462, 0.00427, -0.12)

    Trimmed to a thrust: ``lambda = sqrt(C_T / 2)``, the collective found:

    >>> tr = fb.elastic_lag_equilibrium(fb.load_case("ch34_lag").with_(**{"flight.C_T": 0.005}))
    >>> round(tr.inflow, 6), round(tr.C_T, 12), round(tr.theta_0, 4), tr.trim_residual < 1e-12
    (0.05, 0.005, 0.1579, True)
    """
    if getattr(case.flight, "C_T", None) is not None:
        from .elastic_lag_trim import trim

        return trim(case, gauss_points=gauss_points, tol=tol, max_points=max_points,
                     max_pitch=max_pitch, trim_tol=trim_tol, max_iter=max_iter)
    if structure is None:
        from ..structure import generalized

        structure = generalized(case)
    hover = is_hover(case)
    n = len(structure.kinds)
    ro = case.rotor
    Om = ro.omega
    la = LagAero(case, structure, gauss_points=gauss_points)
    am = la.model
    Ks, Cs, Ms = (np.asarray(x, float) for x in (structure.K, structure.C, structure.M))
    phi = np.asarray(structure.lag_hinge_angle, float)
    law = _law(case)
    P = np.outer(phi, phi)
    ct = ro.blades / (case.aero.rho * math.pi * ro.radius ** 2 * (Om * ro.radius) ** 2)

    # a blade that nothing holds in the plane (no lag spring, offset or static damper
    # stiffness) has no equilibrium: the static stiffness at psi = 0 tells
    Kd = (law.static_stiffness if law is not None else 0.0) * P
    Ka = _flap_torsion_stiffness(case, structure, gauss_points)
    zero1 = np.zeros((1, n))
    K00 = Ks + Ka + la.matrices(np.array([0.0]), OperatingPoint(0.0, zero1, zero1),
                                tilt=False)[1][0] + Kd
    if not np.linalg.cond(K00) < 1e9:
        raise CaseError("rotor.lag_spring", ro.lag_spring,
                        "a blade that its springs, hinge offset or damper hold in the plane: "
                        "the elastic blade's static stiffness is singular (no lag stiffness; "
                        f"condition number {np.linalg.cond(K00):.3g})")
    if hover:
        zero = np.zeros((1, n))
        psi = np.array([0.0])

        def solve(lam, coarse=False):
            op = OperatingPoint(inflow=lam, q0=zero, q0_dot=zero)
            _, Kl = la.matrices(psi, op, tilt=False)
            K = Ks + Ka + Kl[0] + Kd
            Q = la.generalized_loads(psi, op)[0]
            q0 = _solve_static(K, Q, case)
            res = float(np.linalg.norm(K @ q0 - Q) / max(np.linalg.norm(Q), 1e-300))
            T = float(la.thrust(psi, OperatingPoint(inflow=lam, q0=q0[None], q0_dot=zero))[0])
            return q0[None], res, T, 0.0, psi
    else:
        Ma = am.mass_poly()
        Mt = Ms + np.tensordot(am.powers(None if case.spanwise_ea else case.x_ea, case.aero)[:3],
                               Ma, 1)
        E = law.E if law is not None else 0.0
        D = law.D if law is not None else 0.0
        nd = 0 if law is None else law.states

        grid: dict = {}                      # per level N: what the inflow leaves alone

        def fixed(N):
            if N not in grid:
                psi = 2.0 * np.pi * np.arange(N) / N
                _, Ca, Ka = am.matrices(mu=case.mu, psi=psi)
                grid[N] = (psi, Cs + Ca, Ks + Ka)
            return grid[N]

        damper = None if not nd else Damper(A=np.asarray(law.A, float),
                                            b=np.asarray(law.B, float),
                                            c=np.asarray(law.C, float), phi=phi)

        def level(lam, N):
            psi, CsCa, KsKa = fixed(N)
            zero = np.zeros((N, n))
            op = OperatingPoint(inflow=lam, q0=zero, q0_dot=zero)
            Cl, Kl = la.matrices(psi, op, tilt=False)
            C = CsCa + Cl + E * P
            K = KsKa + Kl + D * P
            Q = la.generalized_loads(psi, op)                     # (N, n)
            x, res = _solve(C, K, Mt, Q, Om, damper, case)
            q = x[:, :n]
            dq = derivative(q) * Om
            T = float(np.mean(la.thrust(psi, OperatingPoint(inflow=lam, q0=q, q0_dot=dq))))
            return q, res, T, psi

        def solve(lam, coarse=False):
            if coarse:                       # one level: the inflow iteration's probe
                q, res, T, psi = level(lam, 64)
                return q, res, T, math.inf, psi
            N, prev, err = 64, None, math.inf
            while True:
                q, res, T, psi = level(lam, N)
                if prev is not None:
                    scale = max(float(np.max(np.abs(q))), 1e-300)
                    err = float(np.max(np.abs(q[::2] - prev))) / scale
                    if err <= tol or 2 * N > max_points:
                        return q, res, T, err, psi
                prev, N = q, 2 * N

    memo: dict = {}
    solve_once = solve

    def solve(lam, coarse=False):            # noqa: F811 - the last solves are reused
        key = (float(lam), bool(coarse))
        if key not in memo:
            memo[key] = solve_once(lam, coarse)
        return memo[key]

    inflow = getattr(case.flight, "inflow", None)
    if inflow is not None:
        lam, src = float(inflow), "flight.inflow"
    else:
        lam = _momentum_inflow(lambda x, coarse=False: solve(x, coarse)[2] * ct, case, hover)
        src = "momentum"
    q, res, T, err, psi = solve(lam)
    q0 = q.mean(axis=0)
    h, _, th = structure.shapes([ro.radius])
    g, _ = structure.lag_shapes([ro.radius])
    return ElasticLagEquilibrium(case=case, q0=q0, labels=tuple(structure.labels), inflow=lam,
                                 inflow_source=src, C_T=T * ct, residual=res,
                                 hinge_angle=float(phi @ q0), psi=psi,
                                 samples=None if hover else q, interpolation_error=err,
                                 theta_0=float(getattr(case.flight, "theta_0", 0.0) or 0.0),
                                 tip_shapes=np.stack([h[:, 0], g[:, 0], th[:, 0]]))


def _momentum_inflow(C_T, case: Case, hover: bool) -> float:
    """The uniform momentum inflow of the blade's own thrust: the root of
    ``g(lambda) = 2 lambda sqrt(mu^2 + lambda^2) - C_T(lambda)`` by the secant method
    (``C_T(lambda)`` of the equilibrium; nearly affine: exactly so when the inflow does not
    change the static stiffness, which it does through the in-plane couplings). In forward
    flight the iteration runs on the first collocation level and is then corrected with the
    converged ``C_T`` until ``|g| <= 1e-13``."""
    mu = case.mu

    def g(x, coarse):
        return 2.0 * x * math.hypot(mu, x) - C_T(x, coarse)

    a = C_T(0.0, not hover)
    if hover and a < 0:
        raise CaseError("flight.theta_0", case.flight.theta_0,
                        "a collective that gives the blade a positive thrust (momentum "
                        f"inflow of its own thrust; C_T at zero inflow is {a:.4g}), or give "
                        "flight.inflow")
    x0, g0 = 0.0, -a
    x1 = math.copysign(math.sqrt(abs(a) / 2.0), a) if a else 0.01
    if mu > 0:
        x1 = a / (2.0 * math.hypot(mu, x1)) if a else 0.01
    coarse = not hover
    slope = None
    for it in range(60):
        g1 = g(x1, coarse)
        if abs(g1) <= 1e-13 or abs(x1 - x0) <= 1e-13:
            if not coarse:
                return x1
            coarse = False                   # converged on the first level: refine
            continue
        if coarse and abs(g1) <= 1e-12 and slope is not None:
            # converged on the first collocation level: correct with the converged C_T,
            # Newton steps with that level's slope (the two levels' C_T nearly agree)
            coarse = False
            continue
        if coarse or slope is None:
            slope = (g1 - g0) / (x1 - x0)
        x0, x1, g0 = x1, x1 - g1 / slope, g1
        if not math.isfinite(x1) or abs(x1) > 1.0:
            break
    raise CaseError("flight.inflow", None,
                    "a uniform inflow: the momentum inflow of the blade's own thrust did not "
                    f"converge (C_T at zero inflow {a:.4g}, mu = {mu:g})")


_SINGULAR = ("a blade that its springs, offset or damper hold in the plane: the elastic "
             "blade's equilibrium equations are singular (no lag stiffness, or a neutral "
             "once-per-rev mode)")


def _solve_static(K, Q, case):
    """``K^-1 Q`` (hover), a singular ``K`` named by the case's field."""
    try:
        x = np.linalg.solve(K, Q)
    except np.linalg.LinAlgError:
        x = None
    if x is None or not np.all(np.isfinite(x)):
        raise CaseError("rotor.lag_spring", case.rotor.lag_spring, _SINGULAR)
    return x


def _solve(C, K, M, Q, Om, damper, case):
    """:func:`.collocation.solve_periodic`, a singular system named by the case's field."""
    try:
        x, res, _ = solve_periodic(C, K, M, Q, Om, damper)
    except np.linalg.LinAlgError:
        x = None
    if x is None or not np.all(np.isfinite(x)):
        raise CaseError("rotor.lag_spring", case.rotor.lag_spring, _SINGULAR)
    return x, res


@dataclass(frozen=True, eq=False)
class LagTerms:
    """What the lag coordinates add to one case's system (physical time, SI).

    Attributes
    ----------
    equilibrium : ElasticLagEquilibrium
    phi : ndarray ``(n,)``
        Lag hinge angle per coordinate.
    law : DamperStateSpace or None
        The lag damper (time ``t``); its internal states follow ``[q, dq/dpsi]``.
    C, K : ndarray ``(n, n)`` or None
        Hover: the constant in-plane and flap-lag aerodynamics about the equilibrium,
        Coriolis ``G(q_0)``, the damper's ``E phi phi^T`` and ``D phi phi^T``; None in
        forward flight (:meth:`at` computes them per azimuth).
    """

    equilibrium: ElasticLagEquilibrium
    phi: np.ndarray
    law: DamperStateSpace | None
    C: np.ndarray | None = None
    K: np.ndarray | None = None
    aero: LagAero | None = field(default=None, repr=False)
    G: np.ndarray | None = field(default=None, repr=False)
    P: np.ndarray | None = field(default=None, repr=False)

    @property
    def states(self) -> int:
        """Internal damper states."""
        return 0 if self.law is None else self.law.states

    @property
    def labels(self) -> tuple[str, ...]:
        """Names of the damper states ``a1 .. an``."""
        return tuple(f"a{j + 1}" for j in range(self.states))

    def at(self, psi) -> tuple[np.ndarray, np.ndarray]:
        """``(C, K)`` at azimuths ``psi``: ``(m, n, n)`` each (broadcast in hover)."""
        psi = np.atleast_1d(np.asarray(psi, dtype=float))
        if self.C is not None:
            m, n = psi.size, self.C.shape[0]
            return (np.broadcast_to(self.C, (m, n, n)), np.broadcast_to(self.K, (m, n, n)))
        eq = self.equilibrium
        q, dq = eq.state(psi)
        om = eq.case.rotor.omega
        op = OperatingPoint(inflow=eq.inflow, q0=q, q0_dot=dq * om)
        C, K = self.aero.matrices(psi, op)
        C = C + np.einsum("mk,kij->mij", q, self.G)
        # the moving slope's Coriolis force: -2 Omega P(q0_dot) (q0_dot = om dq/dpsi)
        K = K - 2.0 * om * om * np.einsum("mk,kij->mij", dq, self.P)
        if self.law is not None:
            P = np.outer(self.phi, self.phi)
            C = C + self.law.E * P
            K = K + self.law.D * P
        return C, K


#: above this collocation difference the perturbation system warns that its equilibrium is
#: inexact (an AccuracyWarning; a map compares it with its own rtol instead)
EQUILIBRIUM_WARN = 1e-6


#: how :func:`equilibrium_note` starts (maps filter the warning by it)
EQUILIBRIUM_NOTE = "the elastic blade's periodic equilibrium converged to"


def equilibrium_note(eq) -> str:
    """What a result linearized about ``eq`` says of its equilibrium's accuracy."""
    return (f"{EQUILIBRIUM_NOTE} "
            f"{eq.interpolation_error:.1e} only ({eq.psi.size} collocation points; the "
            "reversed-flow kinks slow it): the perturbation system is linearized about it")


def lag_terms(case: Case, structure, *, gauss_points: int | None = None) -> LagTerms:
    """The lag coordinates' terms of one case (module notes)."""
    if getattr(case.flight, "C_T", None) is not None:
        raise CaseError("flight.C_T", case.flight.C_T,
                        "a case at a fixed collective for the perturbation system of the "
                        "elastic blade with lag modes (its structure depends on the "
                        "collective): trim first and analyse the trimmed operating point, "
                        "fb.elastic_lag_equilibrium(case).operating_case")
    eq = elastic_lag_equilibrium(case, structure, gauss_points=gauss_points)
    if eq.interpolation_error > EQUILIBRIUM_WARN:
        import warnings

        from ..errors import AccuracyWarning

        warnings.warn(f"{case.name}: {equilibrium_note(eq)}", AccuracyWarning, stacklevel=3)
    n = len(structure.kinds)
    la = LagAero(case, structure, gauss_points=gauss_points)
    phi = np.asarray(structure.lag_hinge_angle, float)
    law = _law(case)
    if not eq.hover:
        G = np.stack([structure.coriolis(e) for e in np.eye(n)])   # G(q0) linear in q0
        P = np.stack([structure.coriolis_moments(e) for e in np.eye(n)])
        return LagTerms(equilibrium=eq, phi=phi, law=law, aero=la, G=G, P=P)
    psi = np.array([0.0])
    op = OperatingPoint(inflow=eq.inflow, q0=eq.q0[None], q0_dot=np.zeros((1, n)))
    C, K = la.matrices(psi, op)
    C, K = C[0] + structure.coriolis(eq.q0), K[0]
    if law is not None:
        P = np.outer(phi, phi)
        C = C + law.E * P
        K = K + law.D * P
    return LagTerms(equilibrium=eq, phi=phi, law=law, C=C, K=K)


def extend(A: np.ndarray, Minv: np.ndarray, terms: LagTerms, omega: float) -> np.ndarray:
    """``A (m, 2n, 2n)`` of one case with the damper's internal states appended:
    ``(m, 2n + nd, 2n + nd)`` (module notes)."""
    law = terms.law
    nd = terms.states
    if nd == 0:
        return A
    m, N, _ = A.shape
    n = N // 2
    out = np.zeros((m, N + nd, N + nd))
    out[:, :N, :N] = A
    out[:, n:N, N:] = Minv @ (-np.outer(terms.phi, law.C)) / omega ** 2
    out[:, N:, :n] = np.outer(law.B, terms.phi) / omega
    out[:, N:, N:] = law.A / omega
    return out
