"""The elastic blade in flap, lag and torsion (docs/lag.md section 12) against independent truth.

- the no-aerodynamic-coupling limit (theta = lambda = c_d0 = 0 in hover): the lag roots
  are the structural lag frequencies exactly and the flap-torsion roots those of the blade
  without lag coordinates;
- a stiff elastic blade hinged on the axis is the rigid flap-lag blade (fb.equilibrium of
  floquet_blade.rotor.flap_lag, an independent model: exact nonlinear equations, linearized
  by its analytic Jacobian): with the elastic structure's own frequencies, the differences
  shrink like the ordering of the terms the elastic model keeps (flap equation to O(eps),
  lag equation to O(eps^2); Ormiston & Hodges, JAHS 17(2), 1972): error ratios on halving
  (theta, lambda, c_d0) -> (s, s, s^2) approach 4 for the flap root and 16 for the lag root;
  with viscous and elastomeric lag dampers too;
- every in-plane aerodynamic term, with twist, a tapered chord, a non-default elastic axis
  and centres, cyclic pitch, mu > 0 with reversed flow and a steady deflection with rates:
  the generalized forces of Johnson's loads written out here, integrated by
  scipy.integrate.quad and differentiated by central differences (exact: the loads are
  quadratic), against aero.matrices + aero.lag;
- an elastomeric branch k -> inf is the viscous damper; Floquet in hover is the
  eigenvalues of the constant A; bad input names its key.
"""

import math

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.aero.lag import LagAero, OperatingPoint
from floquet_blade.aero.matrices import AeroModel
from floquet_blade.case.data import (Aero, BladeProperties, Case, Flight, LagDamper,
                                     ModelSettings, Rotor)
from floquet_blade.errors import CaseError
from floquet_blade.rotor.elastic_lag import elastic_lag_equilibrium
from floquet_blade.rotor.flap_lag_case import flap_lag_from_case

R, M, OM = 6.0, 8.0, 30.0
I_B = M * R ** 3 / 3


def rigid_like(theta=0.0, lam=0.0, cd0=0.0, *, nu_zeta=0.7, damper=None, EI=1e8, **model):
    """A uniform blade hinged in flap and lag on the axis, stiff in both planes."""
    model = {"elements": 8, "bending_modes": 1, "torsion_modes": 0, "lag_modes": 1, **model}
    return Case(name="rigid-like",
                rotor=Rotor(radius=R, hinge_offset=0.0, omega=OM, root="hinged",
                            lag_spring=nu_zeta ** 2 * I_B * OM ** 2, lag_damper=damper),
                blade=BladeProperties(mass=M, EI=EI, EI_lag=EI, GJ=1e5, I_theta=0.05,
                                      chord=0.35),
                aero=Aero(rho=1.2, lift_slope=5.7, kappa=0.5, c_d0=cd0, noncirculatory=False),
                flight=Flight(theta_0=theta, inflow=lam), model=ModelSettings(**model))


def upper(ev):
    ev = np.asarray(ev)
    ev = ev[ev.imag > 1e-9]
    return ev[np.argsort(ev.imag)]


def elastic_and_rigid(case):
    """Roots (per rev, Im > 0) of the elastic blade and of the rigid flap-lag blade with
    the elastic structure's own frequencies (so the difference is the model's, not the
    finite stiffness's)."""
    gs = fb.generalized(case)
    nu = np.sqrt(gs.omega_squared) / OM
    blade, flight, _, _ = flap_lag_from_case(case, nu_zeta=float(nu[1]))
    # the rigid flapping shape w = r is an exact mode of the hinged uniform blade: its
    # frequency is 1/rev up to the eigensolution's rounding (which may fall below 1)
    blade = blade.with_(nu_beta=max(1.0, float(nu[0])))
    rig = fb.equilibrium(blade, flight, inflow=flight.inflow)
    A = np.asarray(fb.build_system(case)(0.0))
    return (upper(np.linalg.eigvals(A)), upper(np.linalg.eigvals(rig.system()(0.0))), rig,
            blade)


# ---------------------------------------------------------------------------------------
# no aerodynamic coupling
# ---------------------------------------------------------------------------------------
def test_without_pitch_inflow_and_drag_the_lag_roots_are_the_structural_lag_frequencies():
    """theta = lambda = c_d0 = 0 in hover: no steady load (q0 = 0: no Coriolis, no tilt),
    every in-plane partial vanishes (dF_x/dU_T = theta U_P + 2 c_d0/a U_T, dF_x/dU_P =
    theta U_T - 2 U_P, dF_z/dU_T = 2 theta U_T - U_P, dF_x/dtheta = U_T U_P): the lag block
    is the structure's, roots +-i omega_lag / Omega, exactly (an eigenvalue problem of the
    lag block alone), and the flap-torsion roots are those of the blade without lag."""
    case = Case(name="flex", rotor=Rotor(radius=7.0, hinge_offset=0.4, omega=25.0,
                                         root="hinged", lag_spring=2e4),
                blade=BladeProperties(mass=9.0, EI=2e5, EI_lag=8e5, GJ=6e4, I_theta=0.15,
                                      chord=0.45, x_theta=0.02),
                aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.45, x_ea=0.3),
                model=ModelSettings(elements=10, bending_modes=2, torsion_modes=1,
                                    lag_modes=2))
    gs = fb.generalized(case)
    assert gs.kinds == ("bending", "bending", "torsion", "lag", "lag")
    lag = [i for i, k in enumerate(gs.kinds) if k == "lag"]
    w2 = np.linalg.eigvals(np.linalg.solve(gs.M[np.ix_(lag, lag)], gs.K[np.ix_(lag, lag)]))
    # no structural flap-lag or lag-torsion coupling without pitch
    assert np.max(np.abs(gs.K[np.ix_(lag, [0, 1, 2])])) == 0.0
    ev = np.linalg.eigvals(np.asarray(fb.build_system(case)(0.0)))
    want = np.sort(np.sqrt(w2.real)) / 25.0
    got = np.sort(ev.imag[(np.abs(ev.real) < 1e-9) & (ev.imag > 0)])
    np.testing.assert_allclose(got, want, rtol=1e-11)
    ft = np.linalg.eigvals(np.asarray(fb.build_system(case.with_(lag_modes=0))(0.0)))
    rest = ev[np.abs(ev.real) >= 1e-9]
    np.testing.assert_allclose(np.sort_complex(rest), np.sort_complex(ft), rtol=1e-11)


# ---------------------------------------------------------------------------------------
# the rigid blade limit
# ---------------------------------------------------------------------------------------
def test_stiff_blade_without_pitch_is_the_rigid_blade_exactly():
    """theta = lambda = c_d0 = 0: flap roots -gamma/16 +- i sqrt(nu_beta^2 - (gamma/16)^2),
    lag roots +-i nu_zeta in both models (the aerodynamic integrals are exact for the
    rigid flapping shape, an exact mode of the hinged uniform blade; the lag block has no
    aerodynamics here, and the rigid model is given the elastic lag frequency)."""
    ev, er, _, blade = elastic_and_rigid(rigid_like())
    g16 = blade.gamma / 16
    np.testing.assert_allclose(er[1], -g16 + 1j * math.sqrt(blade.nu_beta ** 2 - g16 ** 2),
                               rtol=1e-9)
    np.testing.assert_allclose(ev, er, rtol=1e-8, atol=1e-8)


@pytest.mark.parametrize("damper", [None,
                                    LagDamper(model="hydraulic", c=2.0e4, k=3.0e4),
                                    LagDamper(model="elastomeric", k_inf=2.0e4, k=[6.0e4],
                                              c=[3.0e3])],
                         ids=["none", "hydraulic", "elastomeric"])
def test_stiff_blade_approaches_the_rigid_flap_lag_blade_at_the_ordering_rate(damper):
    """Halving (theta, lambda, c_d0) -> (s, s, s^2): the elastic model keeps the flap
    equation to O(eps) and the lag equation to O(eps^2) (in-plane aerodynamics, Coriolis,
    the kinematic pitch-lag downwash Omega v w_0' and the tilt of the normal load), so the
    flap root differs from the rigid blade's by O(eps^2) (ratio 4) and the lag root by
    O(eps^4) (ratio 16, the lag damping itself being O(eps^2)). The first level's
    differences are small: 2.5 % of the lag damping, 0.6 % of the flap frequency. The
    difference without aerodynamic coupling (theta = lambda = c_d0 = 0: the stiffness's
    error in the lag shape's slope at the hinge, the damper's gear ratio, ~ 1e-4 at
    EI = 1e10) is taken out of each level."""
    ev0, er0, _, _ = elastic_and_rigid(rigid_like(damper=damper, EI=1e10))
    zero = ev0 - er0
    assert np.max(np.abs(zero)) < 2e-4
    errs = []
    for s in (1.0, 0.5, 0.25):
        # stiff enough that the lag shape is rigid to 1e-4 at the hinge, where the damper
        # acts (its slope there is the damper's gear ratio)
        ev, er, rig, _ = elastic_and_rigid(rigid_like(0.2 * s, 0.05 * s, 0.01 * s * s,
                                                      damper=damper, EI=1e10))
        # lag root first (lowest frequency); the damper states' real roots are not in Im > 0
        assert ev.size == er.size == 2
        errs.append(np.abs(ev - er - zero))
        if s == 1.0:
            assert abs(ev[0].real - er[0].real) < 0.03 * abs(er[0].real)
            assert abs(ev[1].imag - er[1].imag) < 0.006 * er[1].imag
            # and the steady deflection: coning and lag angle of the rigid blade
            eq = elastic_lag_equilibrium(rigid_like(0.2, 0.05, 0.01, damper=damper, EI=1e10))
            h = rig.harmonics()
            assert eq.q0[0] / R == pytest.approx(h["beta_0"], rel=0.01)
            assert eq.hinge_angle == pytest.approx(h["zeta_0"], rel=0.01)
    errs = np.array(errs)
    lag_ratio = errs[:-1, 0] / errs[1:, 0]
    flap_ratio = errs[:-1, 1] / errs[1:, 1]
    np.testing.assert_allclose(flap_ratio, 4.0, rtol=0.1)
    assert np.all(lag_ratio > 12.0), lag_ratio


def test_momentum_inflow_of_the_blades_own_thrust():
    """Neither inflow nor C_T: lambda = sqrt(C_T / 2) with the thrust the blade produces
    (C_T = N_b int F_z dr / (rho pi R^2 (Omega R)^2)); for the rigid-like blade the thrust
    of an untwisted blade on the full span is sigma a / 2 (theta / 3 - lambda / 2)."""
    case = rigid_like(0.15, 0.0, 0.01).with_(**{"flight.inflow": None, "rotor.blades": 4})
    eq = elastic_lag_equilibrium(case)
    assert eq.inflow_source == "momentum"
    assert eq.inflow == pytest.approx(math.sqrt(eq.C_T / 2), rel=1e-12)
    sigma = 4 * 0.35 / (math.pi * R)
    assert eq.C_T == pytest.approx(sigma * 5.7 / 2 * (0.15 / 3 - eq.inflow / 2), rel=1e-12)
    # a torsion mode loaded by the lift (x_ea = 0.3, kappa = 0.45): C_T(lambda) is then
    # not affine (the inflow enters the in-plane stiffness); and forward flight, Glauert's
    # lambda = C_T / (2 sqrt(mu^2 + lambda^2)) with the mean thrust
    for c, mu in ((case.with_(torsion_modes=1, EI=3e6, **{"aero.x_ea": 0.3,
                                                          "aero.kappa": 0.45}), 0.0),
                  (case.with_(mu=0.2), 0.2)):
        e = elastic_lag_equilibrium(c)
        assert 2 * e.inflow * math.hypot(mu, e.inflow) == pytest.approx(e.C_T, rel=1e-10)


# ---------------------------------------------------------------------------------------
# every aerodynamic term against an independent quadrature
# ---------------------------------------------------------------------------------------
def _term_case():
    return Case(name="terms",
                rotor=Rotor(radius=7.0, hinge_offset=0.35, omega=24.0, root="hinged",
                            lag_spring=1e4),
                blade=BladeProperties(mass=(11.0, 7.0), EI=(3e5, 1.5e5), EI_lag=(9e5, 5e5),
                                      GJ=(7e4, 4e4), I_theta=(0.2, 0.1), chord=(0.5, 0.3),
                                      twist=(0.1, -0.12), x_theta=0.01, r=(0.35, 7.0)),
                aero=Aero(rho=1.1, lift_slope=6.0, kappa=0.42, x_ea=0.3, c_d0=0.012,
                          noncirculatory=False),
                flight=Flight(mu=0.4, theta_0=0.12, theta_1c=0.03, theta_1s=-0.05,
                              inflow=0.04),
                model=ModelSettings(elements=6, bending_modes=2, torsion_modes=1,
                                    lag_modes=2))


def _term_setup():
    case = _term_case()
    gs = fb.generalized(case)
    n = gs.n
    psi = math.radians(250.0)                   # reversed flow inboard of 0.376 R
    q0 = np.array([0.06, -0.02, 0.03, 0.01, -0.004])
    q0d = np.array([0.3, -0.1, 0.15, 0.05, 0.2])
    op = OperatingPoint(inflow=0.04, q0=q0[None], q0_dot=q0d[None])
    ro, a, fl = case.rotor, case.aero, case.flight
    Om, mu, Rr, xea = ro.omega, 0.4, ro.radius, 0.3
    x_ac, x_cp = xea + 0.5 - 0.42, xea + 0.42           # kappa sets the centres
    V = mu * Om * Rr * math.cos(psi)
    r0, r1 = max(ro.hinge_offset, case.blade.root_cutout), a.tip_loss * Rr
    rstar = -mu * Rr * math.sin(psi)
    breaks = sorted(set(gs.fem.nodes[1:-1]) | {rstar})

    def local(r, q, qd, side=None):
        """Johnson's loads at r with the perturbation (q, qd) about (q0, q0d), and the
        arms and shapes there; on the flow side of the operating point, or on ``side``
        (True: forward) when given."""
        h, dh, th = (x[:, 0] for x in gs.shapes([r]))
        g, dg = (x[:, 0] for x in gs.lag_shapes([r]))
        c = np.interp(r, (0.35, 7.0), (0.5, 0.3))
        UT0 = Om * (r + mu * Rr * math.sin(psi))
        fwd = UT0 >= 0 if side is None else side
        s_arm = (0.75 - xea) * c if fwd else (0.25 - xea) * c
        e_arm = (xea - x_ac) * c if fwd else (xea - x_cp) * c
        w0p = dh @ q0
        theta = (fl.theta_0 + np.interp(r, (0.35, 7.0), (0.1, -0.12))
                 + fl.theta_1c * math.cos(psi) + fl.theta_1s * math.sin(psi) + th @ (q0 + q))
        UT = UT0 + g @ qd + V * (dg @ q)
        UP = (0.04 * Om * Rr + h @ (q0d + qd) + V * (dh @ (q0 + q)) - s_arm * (th @ (q0d + qd))
              + Om * w0p * (g @ q))
        f = 0.5 * a.rho * a.lift_slope * c
        d = a.c_d0 / a.lift_slope
        # on the flow side of the operating point (|U_T| = sigma_0 U_T: the linearization
        # does not see the boundary move within the perturbation)
        if fwd:
            Fz = f * (theta * UT ** 2 - UP * UT)
            Fx = f * (theta * UT * UP - UP ** 2 + d * UT ** 2)
        else:                                           # reversed flow: |U_T| = -U_T
            Fz = f * (-theta * UT ** 2 + UP * UT)
            Fx = f * (-theta * UT * UP + UP ** 2 - d * UT ** 2)
        return Fz, Fx, e_arm, h, th, g, dg, w0p

    return case, gs, n, psi, op, r0, r1, breaks, local


def test_every_in_plane_term_against_johnsons_loads_integrated_by_quad():
    """C and K of the flap-torsion aerodynamics plus the in-plane terms are minus the
    derivatives of the generalized forces Q_i = int [(h_i + e_sigma th_i) F_z - g_i F_x] dr
    of Johnson's loads (written out here for both flow directions) with the perturbation
    velocities dU_T = vdot + V v', dU_P = wdot + V w' - s_sigma thetadot + Omega w_0' v,
    about a steady deflection with rates, with twist, a tapered chord, x_ea = 0.3 and
    kappa = 0.42, cyclic pitch and mu = 0.4 at psi = 250 deg (reversed flow inboard).
    Central differences of the quadratic loads are exact; the adaptive quadrature
    (scipy quad_vec, rtol 1e-11, split at the element nodes and the reversed-flow radius)
    and rounding set the bound."""
    from scipy.integrate import quad_vec

    case, gs, n, psi, op, r0, r1, breaks, local = _term_setup()
    # 8 Gauss points per interval integrate the piecewise polynomials exactly (degree 15;
    # the default 4 is exact to degree 7, and a tapered chord, a twisted operating point
    # and the cubic steady deflection make the in-plane integrands of degree up to 11:
    # at 6 elements the default is within 1e-5 of these)
    la = LagAero(case, gs, gauss_points=8)
    Cl, Kl = la.matrices(np.array([psi]), op, tilt=False, leibniz=False)
    _, Ca, Ka = AeroModel(case, gs, gauss_points=8).matrices(mu=0.4, psi=np.array([psi]))
    C, K = Ca[0] + Cl[0], Ka[0] + Kl[0]
    eps = 1e-3

    def integrand(r):
        out = np.zeros((2, n, n))
        for j in range(n):
            dq = np.zeros(n)
            dq[j] = eps
            for k, (qp, qdp) in enumerate(((0 * dq, dq), (dq, 0 * dq))):
                Qs = []
                for sgn in (1, -1):
                    Fz, Fx, e_arm, h, th, g, _, _ = local(r, sgn * qp, sgn * qdp)
                    Qs.append((h + e_arm * th) * Fz - g * Fx)
                out[k, :, j] = -(Qs[0] - Qs[1]) / (2 * eps)
        return out

    CK = quad_vec(integrand, r0, r1, points=breaks, epsabs=0, epsrel=1e-11, limit=400)[0]
    Cq, Kq = CK
    # every in-plane block is non-zero here (so a dropped term would show)
    lag = [i for i, k in enumerate(gs.kinds) if k == "lag"]
    ft = [i for i, k in enumerate(gs.kinds) if k != "lag"]
    for A in (Cl[0], Kl[0]):
        for blk in (np.ix_(lag, lag), np.ix_(lag, ft), np.ix_(ft, lag)):
            assert np.min(np.abs(A[blk])) > 1e-4 * np.max(np.abs(A))
    np.testing.assert_allclose(C, Cq, rtol=1e-8, atol=1e-9 * np.max(np.abs(Cq)))
    np.testing.assert_allclose(K, Kq, rtol=1e-8, atol=1e-9 * np.max(np.abs(Kq)))


def test_steady_generalized_loads_and_thrust_against_johnsons_loads_integrated_by_quad():
    """The equilibrium's right-hand side ``Q_i = int [(h_i + e_sigma th_i) F_z0 - g_i F_x0] dr``
    and the thrust ``int F_z0 dr`` at the operating point of the terms' case (steady
    deflection with rates, twist, a tapered chord, x_ea = 0.3 and kappa = 0.42 so that the
    lift's arm ``e_sigma`` is non-zero on both flow sides, cyclic pitch, mu = 0.4 with
    reversed flow inboard), against Johnson's loads written out here and integrated by
    scipy quad_vec (rtol 1e-11; 8 Gauss points per interval are exact for these
    polynomials)."""
    from scipy.integrate import quad_vec

    case, gs, n, psi, op, r0, r1, breaks, local = _term_setup()
    la = LagAero(case, gs, gauss_points=8)
    Q = la.generalized_loads(np.array([psi]), op)[0]
    T = la.thrust(np.array([psi]), op)[0]

    def integrand(r):
        Fz, Fx, e_arm, h, th, g, _, _ = local(r, np.zeros(n), np.zeros(n))
        assert e_arm != 0.0
        return np.concatenate([(h + e_arm * th) * Fz - g * Fx, [Fz]])

    want = quad_vec(integrand, r0, r1, points=breaks, epsabs=0, epsrel=1e-11, limit=400)[0]
    # every kind of coordinate is loaded (the torsion rows by the arm e_sigma)
    assert np.min(np.abs(want[:n])) > 1e-6 * np.max(np.abs(want[:n]))
    np.testing.assert_allclose(Q, want[:n], rtol=1e-9, atol=1e-10 * np.max(np.abs(want[:n])))
    assert abs(T - want[n]) < 1e-9 * abs(want[n])


def test_hover_equilibrium_balances_the_loads_at_its_own_deflection():
    """Hover: the steady deflection ``q_0`` balances the structure against Johnson's loads
    evaluated at ``q_0`` itself (pitch ``theta_0 + twist + th . q_0``, inflow ``lambda``):
    ``K_s q_0 = Q(q_0)``, with ``Q`` the generalized loads (checked against quad above).
    The loads are linear in the pitch at a fixed ``U_P``, so this holds exactly when the
    equilibrium's linear solve carries every aerodynamic stiffness of ``q`` (flap-torsion,
    in-plane); its residual is the solve's round-off, ``n eps |K| |q_0|``. The terms' case
    in hover: torsion loaded through the lift's arm, so the elastic twist changes the loads
    (by 3.6 % here)."""
    case = _term_case().with_(mu=0.0, theta_1c=0.0, theta_1s=0.0)
    gs = fb.generalized(case)
    eq = elastic_lag_equilibrium(case, gs)
    assert eq.hover
    n = gs.n
    la = LagAero(case, gs)
    zero = np.zeros((1, n))
    Q = la.generalized_loads(np.array([0.0]), OperatingPoint(eq.inflow, eq.q0[None], zero))[0]
    Q0 = la.generalized_loads(np.array([0.0]), OperatingPoint(eq.inflow, zero, zero))[0]
    Ks = np.asarray(gs.K)
    scale = np.abs(Ks).max() * np.abs(eq.q0).max()
    assert np.abs(Q - Q0).max() > 1e-2 * np.abs(Q).max()          # the twist matters
    assert np.abs(Ks @ eq.q0 - Q).max() < 64 * n * np.finfo(float).eps * scale


@pytest.mark.parametrize("damper, noncirc", [
    (LagDamper(model="viscous", c=3.0e3, k=4.0e4), False),
    (LagDamper(model="elastomeric", k_inf=2.0e4, k=(6.0e4,), c=(2.5e3,)), False),
    (LagDamper(model="viscous", c=3.0e3, k=4.0e4), True),
], ids=["viscous", "elastomeric", "viscous-noncirculatory"])
def test_forward_flight_equilibrium_is_the_periodic_solution_in_the_time_domain(damper,
                                                                                noncirc):
    """Forward flight: the collocation (harmonic balance) solution ``q_0(psi)`` of
    ``Omega^2 M q'' + Omega C(psi) q' + K(psi) q + phi C_d a = Q(psi)``,
    ``Omega a' = A_d a + B_d phi . q`` (the blade and its loads linearized at ``q = 0``:
    structure, flap-torsion and in-plane aerodynamics, the lag damper's
    ``E phi phi^T``, ``D phi phi^T`` and internal states) against the same equations
    integrated in the time domain by DOP853 from ``q_0(0)``, ``q_0'(0)`` (and the damper
    states' periodic value, found by the same integration's monodromy) over one
    revolution: the trajectory is ``q_0(psi)`` (bound: the collocation's own interpolation
    error, at least 1e-9, times the growth of an initial error over a revolution, a factor
    of 10). The terms' case with a lag damper, reversed flow off (a smooth A: fast
    convergence of both methods), without and with the non-circulatory loads (the
    aerodynamic mass ``M_a`` then adds to ``M``)."""
    import dataclasses

    from scipy.integrate import solve_ivp

    from floquet_blade.rotor.elastic_lag import _law

    base = _term_case()
    case = dataclasses.replace(
        base, rotor=dataclasses.replace(base.rotor, lag_damper=damper),
        aero=dataclasses.replace(base.aero, reversed_flow=False, noncirculatory=noncirc))
    gs = fb.generalized(case)
    eq = elastic_lag_equilibrium(case, gs)
    assert not eq.hover and eq.interpolation_error < 1e-9
    n, Om, mu = gs.n, case.rotor.omega, case.mu
    la, am = LagAero(case, gs), AeroModel(case, gs)
    Ma = am.matrices(mu=mu, psi=np.array([0.0]))[0]
    assert np.any(Ma) == noncirc
    Ms, Cs, Ks = (np.asarray(x, float) for x in (gs.M, gs.C, gs.K))
    phi = np.asarray(gs.lag_hinge_angle, float)
    P = np.outer(phi, phi)
    law = _law(case)
    nd = law.states
    zero = np.zeros((1, n))
    op = OperatingPoint(eq.inflow, zero, zero)

    def rhs(psi, y):
        p = np.array([psi])
        _, Ca, Ka = am.matrices(mu=mu, psi=p)
        Cl, Kl = la.matrices(p, op, tilt=False)
        C = Cs + Ca[0] + Cl[0] + law.E * P
        K = Ks + Ka[0] + Kl[0] + law.D * P
        Q = la.generalized_loads(p, op)[0]
        q, dq, a = y[:n], y[n:2 * n], y[2 * n:]
        f = Q - Om * C @ dq - K @ q - phi * float(np.dot(law.C, a)) if nd else \
            Q - Om * C @ dq - K @ q
        da = (law.A @ a + law.B * float(phi @ q)) / Om if nd else np.zeros(0)
        return np.concatenate([dq, np.linalg.solve(Ms + Ma, f) / Om ** 2, da])

    q, dq = eq.state(np.array([0.0]))
    a0 = np.zeros(nd)
    if nd:   # the damper states' periodic value: a(2 pi) = a(0) along the periodic q_0
        T = 2 * np.pi

        def ode_a(psi, a):
            qq, _ = eq.state(np.array([psi]))
            return (law.A @ a + law.B * float(phi @ qq[0])) / Om
        Phi = solve_ivp(lambda t, x: (law.A @ x.reshape(nd, nd)).ravel() / Om, (0, T),
                        np.eye(nd).ravel(), rtol=1e-12, atol=1e-14).y[:, -1].reshape(nd, nd)
        part = solve_ivp(ode_a, (0, T), np.zeros(nd), rtol=1e-12, atol=1e-16).y[:, -1]
        a0 = np.linalg.solve(np.eye(nd) - Phi, part)
    psi = np.linspace(0.0, 2 * np.pi, 9)
    scale = np.abs(eq.samples).max()
    sol = solve_ivp(rhs, (0.0, 2 * np.pi), np.concatenate([q[0], dq[0], a0]), method="DOP853",
                    rtol=1e-11, atol=1e-13 * scale, t_eval=psi)
    want, _ = eq.state(psi)
    assert np.abs(eq.samples.max(axis=0) - eq.samples.min(axis=0)).max() > 1e-3 * scale
    assert np.abs(sol.y[:n].T - want).max() < 10 * max(eq.interpolation_error, 1e-9) * scale


def test_forward_flight_terms_tend_to_the_hover_terms_at_first_order():
    """The perturbation terms of forward flight (``LagTerms.at``: in-plane aerodynamics
    about the periodic equilibrium, its Coriolis ``G(q_0)`` and moving-slope terms, the
    lag damper's ``E phi phi^T``, ``D phi phi^T``) tend to the hover path's constant
    ``C``, ``K`` (built separately, ``lag_terms`` of the hover case) as ``mu -> 0``, with
    an error of first order in ``mu`` (a factor of 10 per decade). The terms' case with a
    viscous lag damper with a parallel spring, reversed flow and cyclic pitch off."""
    import dataclasses

    from floquet_blade.rotor.elastic_lag import lag_terms

    base = _term_case()

    def at(mu):
        case = dataclasses.replace(
            base, rotor=dataclasses.replace(base.rotor, lag_damper=LagDamper(
                model="viscous", c=3.0e3, k=4.0e4)),
            aero=dataclasses.replace(base.aero, reversed_flow=False),
            flight=dataclasses.replace(base.flight, mu=mu, theta_1c=0.0, theta_1s=0.0))
        t = lag_terms(case, fb.generalized(case))
        assert (t.C is None) == (mu > 0)
        return t.at(np.array([0.3, 2.0]))

    C0, K0 = at(0.0)
    errs = []
    for mu in (1e-4, 1e-5):
        C, K = at(mu)
        errs.append([np.abs(C - C0).max() / np.abs(C0).max(),
                     np.abs(K - K0).max() / np.abs(K0).max()])
    errs = np.array(errs)
    assert np.all(errs[1] < 1e-4)
    assert np.all((8 < errs[0] / errs[1]) & (errs[0] / errs[1] < 12))


def test_the_reversed_flow_boundary_term_against_a_moving_boundary_quadrature():
    """F_x jumps at U_T = 0 (reversed flow: sigma U_P^2); a lag perturbation moves the
    boundary. The generalized in-plane forces integrated by quad_vec on either side of the
    perturbed boundary (found by brentq), differentiated by central differences, are
    C_a + C_l, K_a + K_l with the boundary's Leibniz term (h = 1e-5: the boundary's motion
    makes Q(h) non-polynomial, O(h^2) relative error)."""
    from scipy.integrate import quad_vec
    from scipy.optimize import brentq

    case, gs, n, psi, op, r0, r1, breaks, local = _term_setup()
    la = LagAero(case, gs, gauss_points=8)
    Cl, Kl = la.matrices(np.array([psi]), op, tilt=False)
    C0, K0 = la.matrices(np.array([psi]), op, tilt=False, leibniz=False)
    _, Ca, Ka = AeroModel(case, gs, gauss_points=8).matrices(mu=0.4, psi=np.array([psi]))
    C, K = Ca[0] + Cl[0], Ka[0] + Kl[0]
    assert np.max(np.abs(Cl[0] - C0[0])) > 1e-4 * np.max(np.abs(Cl[0]))   # it matters
    ro = case.rotor
    Om, Rr = ro.omega, ro.radius
    V = 0.4 * Om * Rr * math.cos(psi)

    def Qvec(q, qd):
        def UT(r):
            g, dg = (x[:, 0] for x in gs.lag_shapes([r]))
            return Om * (r + 0.4 * Rr * math.sin(psi)) + g @ qd + V * (dg @ q)
        rb = brentq(UT, r0 + 0.5, r1 - 0.5, xtol=1e-15, rtol=1e-15)

        def integrand(r):
            Fz, Fx, e_arm, h, th, g, _, _ = local(r, q, qd, side=UT(r) >= 0)
            return (h + e_arm * th) * Fz - g * Fx
        pts = sorted(set([b for b in breaks if abs(b - rb) > 1e-9]) | {rb})
        return quad_vec(integrand, r0, r1, points=pts, epsabs=0, epsrel=1e-12, limit=400)[0]

    eps = 1e-5
    Cq, Kq = np.zeros((n, n)), np.zeros((n, n))
    for j in range(n):
        dq = np.zeros(n)
        dq[j] = eps
        Cq[:, j] = -(Qvec(0 * dq, dq) - Qvec(0 * dq, -dq)) / (2 * eps)
        Kq[:, j] = -(Qvec(dq, 0 * dq) - Qvec(-dq, 0 * dq)) / (2 * eps)
    np.testing.assert_allclose(C, Cq, rtol=1e-6, atol=1e-7 * np.max(np.abs(Cq)))
    np.testing.assert_allclose(K, Kq, rtol=1e-6, atol=1e-7 * np.max(np.abs(Kq)))


def test_load_tilt_against_a_nested_quadrature():
    """K_tilt_ij = int F_z0 w_0'(r) int_e^r g_i' g_j' ds dr with the steady normal load
    F_z0 of Johnson's model at the same operating point, the inner integral by quad_vec
    from the lag hinge, the outer by quad_vec."""
    from scipy.integrate import quad_vec

    case, gs, n, psi, op, r0, r1, breaks, local = _term_setup()
    T = LagAero(case, gs, gauss_points=8).load_tilt(np.array([psi]), op)[0]
    e = case.rotor.e_lag
    nodes = list(gs.fem.nodes[1:-1])

    def dgdg(s):
        dg = gs.lag_shapes([s])[1][:, 0]
        return np.outer(dg, dg)

    def outer(r):
        Fz, _, _, _, _, _, _, w0p = local(r, np.zeros(n), np.zeros(n))
        inner = quad_vec(dgdg, e, r, points=[x for x in nodes if x < r] or None, epsabs=0,
                         epsrel=1e-12)[0]
        return Fz * w0p * inner

    want = quad_vec(outer, r0, r1, points=breaks, epsabs=0, epsrel=1e-10, limit=400)[0]
    lag = [i for i, k in enumerate(gs.kinds) if k == "lag"]
    assert np.min(np.abs(want[np.ix_(lag, lag)])) > 0
    np.testing.assert_allclose(T, want, rtol=1e-8, atol=1e-10 * np.max(np.abs(want)))


# ---------------------------------------------------------------------------------------
# dampers, Floquet, labels
# ---------------------------------------------------------------------------------------
def test_stiff_elastomer_branch_is_the_viscous_damper_on_the_elastic_blade():
    """A Zener branch (k, c) in series: as k -> inf the blade's roots approach those with
    the viscous damper c (difference O(1/k): ten times stiffer, ten times closer); the
    branch state adds one real root near -k/(c Omega)."""
    c = 2.0e4
    visc = upper(np.linalg.eigvals(np.asarray(fb.build_system(
        rigid_like(0.1, 0.03, 0.005, damper=LagDamper(model="viscous", c=c)))(0.0))))
    diffs = []
    for k in (1e8, 1e9):
        sysk = fb.build_system(rigid_like(0.1, 0.03, 0.005, damper=LagDamper(
            model="elastomeric", k_inf=0.0, k=[k], c=[c])))
        ev = np.linalg.eigvals(np.asarray(sysk(0.0)))
        assert sysk.n == 5
        real = ev[np.abs(ev.imag) < 1e-9].real
        assert real.min() == pytest.approx(-k / (c * OM), rel=0.01)
        diffs.append(np.max(np.abs(upper(ev) - visc)))
    assert diffs[1] < 0.15 * diffs[0]
    assert diffs[1] < 1e-3


def test_floquet_in_hover_is_the_constant_eigenvalues_and_modes_are_named():
    """Hover: A is constant, Floquet exponents = eig(A) (exactly, up to the engine's
    integration error), damper states included; fb.analyze names the lag mode 'lag'."""
    case = rigid_like(0.15, 0.04, 0.01, damper=LagDamper(model="elastomeric", k_inf=2e4,
                                                         k=[6e4], c=[3e3]),
                      torsion_modes=1, EI=3e6)
    res = fb.analyze(case)
    A = np.asarray(res.system(0.0))
    assert A.shape == (7, 7)
    np.testing.assert_allclose(np.sort_complex(res.exponents),
                               np.sort_complex(np.linalg.eigvals(A)), atol=1e-9)
    assert res.kinds == ("bending", "torsion", "lag")
    assert res.kind_shares.shape == (7, 3)
    lag_root = int(np.argmin(np.abs(res.exponents.imag - 0.7)))
    assert res.mode_kind[lag_root] == "lag"
    assert "a1" in fb.rotor.system._Assembler([res.case], fb.generalized(res.case)).state_labels
    text = res.table()
    assert "lag damper states" in text and " lag " in text


def test_bad_input_names_the_key():
    case = rigid_like(0.1, 0.03, 0.01)
    with pytest.raises(CaseError) as e:      # a thrust trim with a structure given
        fb.analyze(case.with_(**{"flight.inflow": None, "flight.C_T": 0.005}),
                   structure=fb.generalized(case))
    assert e.value.field == "flight.C_T"
    with pytest.raises(CaseError) as e:      # negative thrust: no momentum inflow
        elastic_lag_equilibrium(case.with_(**{"flight.inflow": None, "flight.theta_0": -0.1}))
    assert e.value.field == "flight.theta_0"
    with pytest.raises(CaseError) as e:      # nothing holds the blade in the plane
        elastic_lag_equilibrium(case.with_(**{"rotor.lag_spring": 0.0}))
    assert e.value.field == "rotor.lag_spring"


# ---------------------------------------------------------------------------------------
# forward flight
# ---------------------------------------------------------------------------------------
def test_forward_flight_approaches_the_rigid_flap_lag_blade_at_the_ordering_rate():
    """mu = 0.3 with the reversed-flow boundary on the span (hinges on the axis): the
    periodic equilibrium (harmonic balance of the linear forced blade) and the Floquet
    exponents about it against the rigid flap-lag blade (its harmonic-balance equilibrium
    of the exact nonlinear equations, Floquet of its Jacobian). Halving (theta, lambda,
    c_d0) -> (s, s, s^2): the flap exponent's difference falls by 4, the lag exponent's by
    more than 10 (measured 16.5, 13.8); the flap harmonics (beta_0, beta_1c, beta_1s) by
    8 (O(eps^3): the flap equation to O(eps)). The lag equilibrium is the linear one (its
    O(eps^2) quadratic forcing left out: it enters the perturbation only through dropped
    terms), so zeta's harmonics are not compared."""
    errs, herr = [], []
    for s in (1.0, 0.5, 0.25):
        case = rigid_like(0.2 * s, 0.05 * s, 0.01 * s * s, EI=1e10).with_(mu=0.3)
        gs = fb.generalized(case)
        nu = np.sqrt(gs.omega_squared) / OM
        blade, flight, _, _ = flap_lag_from_case(case, nu_zeta=float(nu[1]))
        rig = fb.equilibrium(blade.with_(nu_beta=max(1.0, float(nu[0]))), flight,
                             inflow=flight.inflow)
        res = fb.analyze(case)
        assert res.status == 0
        eq = elastic_lag_equilibrium(case)
        assert eq.interpolation_error < 1e-7 and not eq.hover
        h, he = rig.harmonics(), eq.harmonics()
        herr.append(np.abs(np.array([he["0"][0], he["1c"][0], he["1s"][0]]) / R
                           - [h["beta_0"], h["beta_1c"], h["beta_1s"]]))
        e = np.sort_complex(res.exponents)[::2]            # flap, lag (Im < 0 members)
        er = np.sort_complex(rig.floquet().exponents)[::2]
        errs.append(np.abs(e - er))
        if s == 1.0:
            assert abs(e[1].real - er[1].real) < 0.06 * abs(er[1].real)
    errs, herr = np.array(errs), np.array(herr)
    np.testing.assert_allclose(errs[:-1, 0] / errs[1:, 0], 4.0, rtol=0.1)
    assert np.all(errs[:-1, 1] / errs[1:, 1] > 10.0)
    assert np.all(herr[:-1] / herr[1:] > 6.0), herr


def test_forward_flight_floquet_equals_the_time_domain_growth_per_rev():
    """The monodromy's least-stable multiplier against fb.simulate of the same periodic
    system over 4 revolutions (DOP853, rtol 1e-11), the state at each revolution projected
    on the mode's left eigenvector: the ratios are the multiplier (a linear system: to the
    integrators' errors), with an elastomeric damper's state in the state vector."""
    case = rigid_like(0.15, 0.04, 0.01, EI=3e6,
                      damper=LagDamper(model="elastomeric", k_inf=2e4, k=[6e4],
                                       c=[3e3])).with_(mu=0.25)
    res = fb.analyze(case)
    sysp = res.system
    assert sysp.n == 5 and sysp.edges
    Q = np.asarray(res.floquet.monodromy)
    lam, W = np.linalg.eig(Q.T)                                   # left eigenvectors
    k = int(np.argmax(np.abs(lam)))
    assert abs(lam[k]) == pytest.approx(res.spectral_radius, rel=1e-12)
    x0 = np.linspace(1.0, -0.5, sysp.n)
    sim = fb.simulate(sysp, x0, periods=4, samples_per_period=4, rtol=1e-11)
    xs = sim.x[::4]
    c = xs @ W[:, k]
    ratios = c[1:] / c[:-1]
    np.testing.assert_allclose(ratios, lam[k], rtol=1e-7)


def test_forward_flight_equilibrium_converges_and_hover_is_its_limit():
    """The collocation levels agree to the tolerance; a vanishing cyclic pitch in hover
    takes the periodic path and gives the constant equilibrium and the hover exponents."""
    case = rigid_like(0.15, 0.04, 0.01, EI=3e6, torsion_modes=1)
    hov = elastic_lag_equilibrium(case)
    per = elastic_lag_equilibrium(case.with_(**{"flight.theta_1s": 1e-12}))
    assert not per.hover and per.interpolation_error < 1e-9
    np.testing.assert_allclose(per.samples, np.broadcast_to(hov.q0, per.samples.shape),
                               rtol=1e-9, atol=1e-12 * np.max(np.abs(hov.q0)))
    e0 = np.sort_complex(fb.analyze(case).exponents)
    e1 = np.sort_complex(fb.analyze(case.with_(**{"flight.theta_1s": 1e-12})).exponents)
    np.testing.assert_allclose(e1, e0, atol=1e-9)
    ff = elastic_lag_equilibrium(case.with_(mu=0.3))
    assert ff.interpolation_error < 1e-7
    q, dq = ff.state(ff.psi)
    np.testing.assert_allclose(q, ff.samples, atol=1e-12 * np.max(np.abs(ff.samples)))
    assert "forward flight" in ff.table()


# ---------------------------------------------------------------------------------------
# the bundled case, maps and the command line
# ---------------------------------------------------------------------------------------
def test_bundled_elastic_lag_case_map_equals_its_points_and_names_the_lag_mode():
    case = fb.load_case("ch34_lag")
    assert fb.generalized(case).kinds == ("bending", "bending", "torsion", "lag")
    cs, th = [0.0, 4000.0], [0.08, 0.14]
    m = fb.stability_map(case, **{"rotor.lag_damper.c": cs, "flight.theta_0": th},
                         progress=False, workers=1)
    assert m.shape == (2, 2) and np.all(m.status == "ok")
    for i, c in enumerate(cs):
        for j, t in enumerate(th):
            res = fb.analyze(case.with_(**{"rotor.lag_damper.c": c, "flight.theta_0": t}))
            # the map's multipliers to MAP_RTOL = 1e-4: Re s to 1.6e-5 (fb.analyze: 1e-9)
            assert m.max_real_exponent[i, j] == pytest.approx(
                float(res.exponents.real.max()), abs=3e-5)
    assert np.all(m.kind == "lag")
    # the damper damps the lag mode
    assert np.all(m.max_real_exponent[1] < m.max_real_exponent[0] - 0.03)


def test_steps_edge_where_the_reversed_flow_boundary_passes_a_node():
    """The in-plane loads' spanwise quadrature splits the element that holds the reversed-
    flow boundary, so ``A(psi)`` has a kink where the boundary passes a finite-element node
    (seen at mu = 1: the Richardson estimate of order 6 then said 1.7e-7 for a [Q] 9.7e-7
    off, and the trace integral was 2e-3 off). Those azimuths are step edges: the estimate
    must bound the error against a run of 8192 steps (whose own error is below 1e-12 by
    the method's order from the 2000-step error), and the node crossings are edges."""
    from floquet_blade.aero.inputs import boundary_crossings

    case = fb.load_case("ch34_lag").with_(mu=0.99, kappa=0.5)
    sysm = fb.build_system(case)
    nodes = fb.generalized(case).fem.nodes
    cross = boundary_crossings(case, nodes)
    assert cross.size >= 20                                   # premise: many nodes passed
    assert np.all(np.min(np.abs(np.subtract.outer(cross, np.asarray(sysm.edges))), axis=1)
                  < 1e-12)
    ref = fb.floquet(sysm, steps=8192)
    r = fb.floquet(sysm, rtol=1e-6)
    err = np.linalg.norm(r.monodromy - ref.monodromy) / np.linalg.norm(ref.monodromy)
    assert err <= r.error_estimate <= 1e-6, (err, r.error_estimate)
    # the trace integral (Liouville's check) is split at the same edges: within 5e-4 of a
    # 512-interval rule (it was 2e-3 off with the kinks inside its intervals). The check
    # itself may still fail here: the smallest multiplier, 27 orders below the largest, is
    # beyond what the product of 833 step factors resolves (status 1 says so)
    fine = sysm.trace_integral(intervals=512)
    assert abs(r.trace_integral - fine) < 5e-4


def test_a_boundary_tangent_to_the_tip_leaves_no_spike_in_a():
    """At mu = 1 (no tip loss) the reversed-flow boundary touches the tip at psi = 270 deg.
    The boundary's Leibniz term counts there as on the span (its limit from either side):
    it was off at that one azimuth, a spike of 12.14 -> 3.38 in the lag damping entry that
    a Gauss node or a collocation point on 270 deg picks up (rho of [Q] 2.4 % off at 2048
    steps)."""
    sysm = fb.build_system(fb.load_case("ch34_lag").with_(mu=1.0, kappa=0.5))
    c = 1.5 * np.pi
    a, mid, b = sysm(c - 1e-8), sysm(c), sysm(c + 1e-8)
    # A is smooth here: the one-sided values straddle the middle one to O(1e-8)
    assert np.abs(mid - 0.5 * (a + b)).max() < 1e-6 * np.abs(mid).max()


def test_an_inexact_equilibrium_warns_in_analyze_and_is_recorded_per_point_in_a_map():
    """At mu = 1.2 the reversed-flow kinks leave the collocation at about 1e-5 after 512
    azimuths (at 0.3 below 1e-6): fb.analyze warns (an AccuracyWarning naming the
    difference); a map prints no warning but marks the points whose difference exceeds its
    rtol ``inaccurate`` and says why in ``error``."""
    import warnings

    case = fb.load_case("ch34_lag")
    eq = elastic_lag_equilibrium(case.with_(mu=1.2))
    assert 1e-6 < eq.interpolation_error < 1e-3          # premise
    with pytest.warns(fb.AccuracyWarning, match="converged to"):
        fb.analyze(case, mu=1.2)
    low = elastic_lag_equilibrium(case.with_(mu=0.3)).interpolation_error
    rtol = 0.1 * eq.interpolation_error
    assert low < rtol                                    # premise: only mu = 1.2 is flagged
    with warnings.catch_warnings():
        warnings.simplefilter("error", fb.AccuracyWarning)
        m = fb.stability_map(case, mu=[0.3, 1.2], kappa=[0.5], rtol=rtol, progress=False,
                             workers=1)
    status, error = np.asarray(m.status).ravel(), np.asarray(m.error).ravel()
    assert status[0] == "ok" and error[0] == ""
    assert status[1] == "inaccurate" and f"{eq.interpolation_error:.1e}" in error[1]
    assert np.all(np.isfinite(m.spectral_radius))        # a result all the same


def test_map_command_counts_inaccurate_points_without_a_warning_a_point(tmp_path, capfd):
    from floquet_blade.cli import main

    assert main(["map", "ch34_lag", "--mu", "0.3,1.2", "--kappa", "0.5", "--rtol", "1e-6",
                 "--threads", "1", "--no-progress", "--out", str(tmp_path)]) == 0
    out, err = capfd.readouterr()
    assert "1 inaccurate (the CSV's error column says why)" in out
    assert "periodic equilibrium converged" not in err
    assert "periodic equilibrium converged" in (tmp_path / "ch34_lag-map.csv").read_text()


def test_bundled_elastomeric_variant_has_the_hydraulic_loss_stiffness_at_the_lag_frequency():
    """cases/ch34_lag_elastomeric.toml: the elastomer of the hydraulic damper's loss
    stiffness at the elastic blade's first lag frequency (damper off), loss factor 0.5. Its
    storage stiffness K' > 0 stiffens the hinge: the lag frequency must rise (0.21 -> 0.33
    per rev in hover), and the lag mode stays damped and named lag."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        hyd, ela = fb.load_case("ch34_lag"), fb.load_case("ch34_lag_elastomeric")
    gs = fb.generalized(hyd)
    w = float(gs.frequencies[list(gs.kinds).index("lag")])
    # The file prints the frequency to 9 digits, computed on one machine. The FE eigenvalue
    # w^2 is the smallest of a problem whose largest is ~1e9 times larger, so its rounding
    # error is ~eps lam_max / w^2 relative (2.5e-7 here: kernels differ by 5e-8 in w); the
    # comparison is to that bound, in w (half the relative error of w^2), times 4.
    M, _, Kfe = gs.fem.matrices(hyd.model.formulation)
    lam_max = float(np.linalg.eigvalsh(Kfe / np.sqrt(np.outer(np.diag(M), np.diag(M)))).max())
    lam_max = max(lam_max, float(np.abs(np.linalg.eigvals(np.linalg.solve(M, Kfe))).max()))
    rounding = 4 * 0.5 * np.finfo(float).eps * lam_max / w**2
    assert 1e-8 < rounding < 1e-5
    assert ela.rotor.lag_damper.frequencies[0] == pytest.approx(w, rel=rounding)
    dh, de = fb.damper(hyd), fb.damper(ela)
    K = complex(de.complex_stiffness(w))
    assert abs(K.imag - dh.c * w) <= (de.fit.max_residual + 2 * rounding) * abs(K)
    # the loss factor is fitted at the file's frequency (exactly 0.5 there; at the computed
    # w the ratio moves by its slope times the rounding above)
    Kf = complex(de.complex_stiffness(ela.rotor.lag_damper.frequencies[0]))
    assert Kf.real / Kf.imag == pytest.approx(2.0, rel=1e-8)
    def lag_mode(res):      # the oscillatory lag mode (the elastomer adds a real root)
        s = np.asarray(res.exponents)
        pick = [i for i, k in enumerate(res.mode_kind) if k == "lag" and abs(s[i].imag) > 1e-3]
        assert pick, res.mode_kind
        return s[pick[0]]

    rh, re_ = fb.analyze(hyd), fb.analyze(ela)
    lh, le = lag_mode(rh), lag_mode(re_)
    assert abs(le.imag) > abs(lh.imag) + 0.05 and le.real < 0 and lh.real < 0
    assert re_.status == rh.status == 0


def test_cli_floquet_of_the_elastic_lag_case(tmp_path, capsys):
    from floquet_blade.cli import main

    assert main(["floquet", "ch34_lag", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "q = B1, B2, T1, L1" in out and " lag " in out
    assert (tmp_path / "ch34_lag-floquet-mu0-kappa0.5.png").exists()

