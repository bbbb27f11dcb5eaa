"""Equilibrium and trim of the rigid flap-lag blade; Floquet about a periodic equilibrium."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import floquet_blade as fb
from floquet_blade.rotor.equilibrium import EquilibriumError, equilibrium
from floquet_blade.rotor.equilibrium_solvers import differentiation_matrix, resample
from floquet_blade.rotor.flap_lag import FlapLagBlade, FlapLagFlight, rates

# every term non-zero: spring coupling, precone, dampers, drag, cutout, tip loss, twist
BLADE = FlapLagBlade(gamma=6.0, nu_beta=1.08, nu_zeta=0.7, coupling=0.3, precone=0.02,
                     flap_damping=0.02, lag_damping=0.03, c_d0=0.01, solidity=0.08,
                     root=0.1, tip_loss=0.97)


@pytest.fixture(scope="module")
def forward():
    """Wind-tunnel trim at mu = 0.3, C_T = 0.006."""
    return equilibrium(BLADE, FlapLagFlight(mu=0.3, twist=-0.1), C_T=0.006, zero_flapping=True)


# -- hover thrust trim against blade-element momentum -----------------------------------------

def test_hover_trim_matches_blade_element_momentum():
    # Blade-element momentum, rigid blade without coning or lag, uniform chord, linear twist
    # theta = theta_0 + theta_tw x on the lifting span [x0, B]:
    #   C_T = sigma a / 2 int_x0^B (theta_0 x^2 + theta_tw x^3 - lambda x) dx,
    #   lambda = sqrt(C_T / 2),
    # (x0 = 0, B = 1, theta_tw = 0: C_T = sigma a / 2 (theta_0 / 3 - lambda / 2)). A very stiff
    # blade (nu = 20) cones and lags by ~1e-4 rad; the terms the closed form leaves out are
    # then O(beta_0^2) (cos beta) and O(beta_0 zeta_0 / lambda) (the x sin beta sin zeta
    # downwash): the tolerance on theta_0 is ten times their size.
    x0, B, tw, sa = 0.1, 0.97, -0.15, 0.08 * 5.73
    blade = FlapLagBlade(gamma=6.0, nu_beta=20.0, nu_zeta=20.0, c_d0=0.01, solidity=0.08,
                         lift_slope=5.73, root=x0, tip_loss=B)
    for C_T in (0.004, 0.008):
        eq = equilibrium(blade, FlapLagFlight(twist=tw), C_T=C_T)
        lam = math.sqrt(C_T / 2)
        theta_0 = (2 * C_T / sa - tw * (B ** 4 - x0 ** 4) / 4 + lam * (B ** 2 - x0 ** 2) / 2) \
            * 3 / (B ** 3 - x0 ** 3)
        b0, z0 = eq.states[0, :2]
        rtol = 10 * (b0 ** 2 + abs(b0 * z0) / lam)
        assert 1e-12 < rtol < 1e-5
        assert eq.flight.inflow == pytest.approx(lam, rel=1e-15)
        assert eq.flight.theta_0 == pytest.approx(theta_0, rel=rtol)
        assert eq.C_T == pytest.approx(C_T, rel=1e-8)
        assert eq.method == "newton" and eq.trim_residuals["C_T"] < 1e-10


def test_hover_own_thrust_momentum_inflow_is_consistent():
    # the trim solves 2 lambda |lambda| = C_T to 1e-10 (tol): lambda to 1e-10 / (4 C_T) relative
    eq = equilibrium(BLADE, FlapLagFlight(theta_0=0.12), inflow="momentum")
    assert eq.flight.inflow == pytest.approx(math.sqrt(eq.C_T / 2), rel=1e-10 / (4 * eq.C_T))
    assert eq.trim_residuals["inflow"] < 1e-10
    assert eq.inflow_source == "momentum (own thrust)"


# -- periodic equilibrium ------------------------------------------------------------------------

def test_spectral_differentiation_and_resampling_are_exact_for_trig_polynomials():
    N = 16
    psi = 2 * np.pi * np.arange(N) / N
    f = np.sin(3 * psi) + 0.5 * np.cos(7 * psi)
    df = 3 * np.cos(3 * psi) - 3.5 * np.sin(7 * psi)
    np.testing.assert_allclose(differentiation_matrix(N) @ f, df, atol=1e-12)
    fine = resample(np.stack([f, df], 1), 64)
    p64 = 2 * np.pi * np.arange(64) / 64
    np.testing.assert_allclose(fine[:, 0], np.sin(3 * p64) + 0.5 * np.cos(7 * p64), atol=1e-13)


def test_forward_flight_trim_is_periodic_and_trimmed(forward):
    # The reversed-flow boundary crosses the root cutout (mu = 0.3 > x_0 = 0.1): the motion
    # has kinks in its higher derivatives, the collocation converges algebraically and its
    # error estimate (interpolation_error, ~1e-8 at 256 points) sets the tolerances here.
    eq = forward
    assert eq.method == "harmonic-balance"
    err = eq.interpolation_error
    assert 0 < err < 1e-7
    tol = 10 * err + 1e-10
    h = eq.harmonics()
    assert abs(h["beta_1c"]) < tol and abs(h["beta_1s"]) < tol
    assert eq.C_T == pytest.approx(0.006, rel=tol)
    lam = eq.flight.inflow
    assert lam - 0.006 / (2 * math.hypot(0.3, lam)) == pytest.approx(0, abs=1e-14)
    # the nonlinear equations, integrated over one revolution from X(0), return to X(0)
    x0 = eq.state(0.0)
    sol = solve_ivp(lambda t, x: rates(eq.blade, eq.flight, t, x), (0, 2 * np.pi), x0,
                    method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
    assert np.max(np.abs(sol.y[:, -1] - x0)) < tol
    # ... and follow the stored motion everywhere
    psi = np.linspace(0, 2 * np.pi, 37)
    assert np.max(np.abs(sol.sol(psi).T - eq.state(psi))) < tol


def test_harmonic_balance_and_shooting_agree():
    # two independent solvers of the same periodic equilibrium (controls fixed), with the
    # reversed-flow boundary on the span (the tolerance: the collocation's own estimate)
    # and without (smooth: spectral accuracy)
    fl = FlapLagFlight(mu=0.25, theta_0=0.1, theta_1c=0.02, theta_1s=-0.05, twist=-0.1,
                       inflow=0.02)
    for blade in (BLADE, BLADE.with_(reversed_flow=False)):
        hb = equilibrium(blade, fl, method="harmonic-balance")
        sh = equilibrium(blade, fl, method="shooting")
        assert sh.method == "shooting" and hb.method == "harmonic-balance"
        tol = 10 * hb.interpolation_error + 1e-9
        assert np.max(np.abs(hb.state(sh.psi) - sh.states)) < tol
    assert hb.interpolation_error < 1e-11                # smooth case


def test_hover_by_harmonic_balance_is_the_newton_equilibrium():
    fl = FlapLagFlight(theta_0=0.15, inflow=0.05)
    nw = equilibrium(BLADE, fl)
    hb = equilibrium(BLADE, fl, method="harmonic-balance")
    np.testing.assert_allclose(hb.states, np.tile(nw.states[0], (hb.states.shape[0], 1)),
                               atol=1e-11)


# -- Floquet in forward flight against a nonlinear simulation ----------------------------------

def test_floquet_in_forward_flight_matches_a_nonlinear_simulation(forward):
    # A small perturbation eps v of the periodic equilibrium along the least-damped Floquet
    # mode, integrated with the nonlinear equations for 12 revolutions. Projected on the
    # mode's left eigenvector u of [Q], the deviation d_k after k revolutions is
    # u^H d_k = eps u^H v lambda^k exactly for the linearized system, so the measured growth
    # per revolution (u^H d_N / u^H d_0)^(1/N) equals the Floquet multiplier up to
    # (i) the nonlinearity, a relative O(eps) (quadratic terms of O(1) size), and
    # (ii) the integration error (rtol 1e-12 per step, ~1e-10 over the run), and (iii) the
    # error of the equilibrium the system is linearized about (interpolation_error, ~1e-8:
    # a relative 1e-8 in A). The reversed-flow boundary is on the span, so its Leibniz
    # term in the Jacobian is part of what is checked.
    # Halving eps halves the discrepancy (it is the nonlinearity, not a wrong linearization;
    # measured: 3.5e-7 and 1.6e-7 relative at eps = 4e-4 and 2e-4, the floor of (iii) ~4e-8).
    eq = forward
    res = eq.floquet()
    assert res.status == 0
    Q = res.monodromy
    lam, V = np.linalg.eig(Q)
    k = int(np.argmax(np.abs(lam)))
    u = np.linalg.inv(V)[k]                  # left eigenvector: u V[:, k] = 1
    v = V[:, k] / np.linalg.norm(V[:, k])
    x_eq = eq.state(0.0)
    revs = 12

    def run(x0):
        return solve_ivp(lambda t, x: rates(eq.blade, eq.flight, t, x), (0, revs * 2 * np.pi),
                         x0, method="DOP853", rtol=1e-12, atol=1e-15,
                         t_eval=[0.0, revs * 2 * np.pi]).y

    # the unperturbed motion integrated the same way: the deviations are taken from it, so
    # that the collocation's own error (~1e-8, far below eps) cancels
    ref = run(x_eq)

    def growth(eps):
        y = run(x_eq + eps * np.real(v * np.exp(0.3j)))
        w0, wN = u @ (y[:, 0] - ref[:, 0]), u @ (y[:, -1] - ref[:, -1])
        return (wN / w0) ** (1.0 / revs)      # principal root: the multiplier's own branch

    errs = []
    floor = 100 * eq.interpolation_error + 100 * res.error_estimate
    for eps in (4e-4, 2e-4):
        g = growth(eps)
        # compare modulus and phase (the N-th root is defined up to exp(2 pi i m / N))
        m = np.round(np.angle(lam[k] / g) * revs / (2 * np.pi))
        g = g * np.exp(2j * np.pi * m / revs)
        errs.append(abs(g - lam[k]) / abs(lam[k]))
        assert errs[-1] < 20 * eps + floor
    assert errs[0] / errs[1] == pytest.approx(2.0, rel=0.25)
    assert 0.5 < abs(lam[k]) < 1.0           # a lightly damped lag mode: a real test


# -- result object, errors ---------------------------------------------------------------------

def test_result_reports_and_plots(forward):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    text = forward.summary()
    for word in ("theta_0", "theta_1c", "theta_1s", "lambda", "beta_0", "zeta_0", "converged"):
        assert word in text
    fig = forward.plot()
    assert len(fig.axes[0].lines) == 2
    plt.close(fig)
    sys = forward.system()
    assert sys.n == 4 and sys.period == pytest.approx(2 * np.pi)
    # step edges: where the reversed-flow boundary x_r = -c0/c1 (u_T = c1 x + c0 = 0) meets
    # the root x_0 = 0.1 along the motion (mu = 0.3 < B: it never reaches the tip); near the
    # rigid-blade estimates psi = pi + asin(x_0 / mu), 2 pi - asin(x_0 / mu)
    from floquet_blade.rotor.flap_lag import _boundary

    edges = np.array(sys.edges)
    assert len(edges) == 2
    xr = _boundary(forward.blade, forward.flight, edges, forward.state(edges))[2]
    np.testing.assert_allclose(xr, BLADE.root, atol=1e-12)
    est = [np.pi + math.asin(0.1 / 0.3), 2 * np.pi - math.asin(0.1 / 0.3)]
    np.testing.assert_allclose(np.sort(edges), est, atol=math.radians(2))
    smooth = equilibrium(BLADE.with_(reversed_flow=False), forward.flight)
    assert smooth.system().edges == ()


def test_unreachable_trim_names_the_key():
    with pytest.raises(EquilibriumError, match="C_T.*cannot be reached"):
        equilibrium(BLADE, FlapLagFlight(), C_T=0.5)
    case = fb.load_case("uniform").with_(C_T=0.5, mu=0.0)
    with pytest.raises(EquilibriumError, match="flight.C_T"):
        equilibrium(case, nu_zeta=0.3)


def test_lag_hinge_without_stiffness_has_no_equilibrium():
    blade = FlapLagBlade(gamma=6.0, nu_beta=1.0, nu_zeta=0.0, c_d0=0.01)
    with pytest.raises(EquilibriumError, match="no hover equilibrium|singular"):
        equilibrium(blade, FlapLagFlight(theta_0=0.1, inflow=0.05))
    case = fb.load_case("rigid_flap")          # hinge on the axis, no lag spring
    with pytest.raises(fb.CaseError, match="nu_zeta"):
        equilibrium(case)


def test_bad_arguments():
    with pytest.raises(fb.InputError, match="C_T"):
        equilibrium(BLADE, FlapLagFlight(), C_T=0.005, inflow=0.05)
    with pytest.raises(fb.InputError, match="method"):
        equilibrium(BLADE, FlapLagFlight(), method="galerkin")
    with pytest.raises(fb.InputError, match="method"):
        equilibrium(BLADE, FlapLagFlight(mu=0.2), method="newton")
    with pytest.raises(fb.InputError, match="samples"):
        equilibrium(BLADE, FlapLagFlight(mu=0.2), samples=33)
    with pytest.raises(fb.InputError, match="FlapLagBlade.coupling"):
        FlapLagBlade(gamma=5.0, nu_beta=1.0, nu_zeta=0.5, coupling=0.5)
    with pytest.raises(fb.InputError, match="FlapLagFlight.theta_0"):
        FlapLagFlight(theta_0=8.0)


def test_forward_flight_rigid_flap_limit():
    # theta = lambda = c_d0 = 0, no precone: the equilibrium is beta = zeta = 0 at every mu,
    # and about it flap and lag decouple exactly (no pitch, no downwash: the in-plane load
    # and the lag-to-flap load have zero partials). The flap perturbation is then the classic
    # rigid flapping equation (docs/model.md's rigid-flap limit)
    #   beta'' + gamma/8 (1 + 4/3 mu sin psi) beta' + (1 + gamma/8 (4/3 mu cos psi
    #                                                 + mu^2 sin 2 psi)) beta = 0
    # (nu_beta = 1, no reversed flow: the classic form), the lag mode stays at +-i nu_zeta.
    # Floquet of both to 1e-9.
    g, mu, nz = 8.0, 0.4, 0.7
    blade = FlapLagBlade(gamma=g, nu_beta=1.0, nu_zeta=nz, reversed_flow=False)
    eq = equilibrium(blade, FlapLagFlight(mu=mu), inflow=0.0)
    assert np.max(np.abs(eq.states)) < 1e-13
    res = eq.floquet()

    def A(psi):
        return np.array([[0.0, 1.0],
                         [-(1 + g / 8 * (4 / 3 * mu * np.cos(psi) + mu ** 2 * np.sin(2 * psi))),
                          -g / 8 * (1 + 4 / 3 * mu * np.sin(psi))]])

    flap = fb.floquet(A, 2 * np.pi).multipliers
    lag = np.exp(2j * np.pi * np.array([nz, -nz]))
    for m in (*flap, *lag):
        assert np.min(np.abs(res.multipliers - m)) < 1e-9
