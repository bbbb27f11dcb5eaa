"""The blade's periodic system and its Floquet analysis against independent truths.

Truths: the analytic rigid-flap equation of docs/model.md section 4 integrated directly with
scipy's DOP853 (rtol 1e-12); Liouville's formula (sum of the real parts of the exponents
= mean trace of A = -gamma/8 per rev for the rigid flap without reversed flow); the
constant-coefficient eigenvalues in hover; the time-domain response (fb.simulate); and
self-convergence with steps, elements, modes and quadrature.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import floquet_blade as fb
from floquet_blade.aero.strip import lock_number
from floquet_blade.case.data import Aero, BladeProperties, Case, ModelSettings, Rotor
from floquet_blade.errors import CaseError, InputError
from floquet_blade.rotor.blade_system import analyze, build_batch, build_system, mode_kind_shares

CASES = Path(__file__).resolve().parents[1] / "cases"
R, OMEGA, CHORD, MASS = 8.534, 23.1, 0.4167, 9.23


@dataclass(frozen=True)
class RigidFlap:
    """Rigid flap hinged on the axis: ``h = r``, ``M = I_b``, ``K = I_b Omega^2``."""

    I_b: float
    omega: float
    kinds = ("bending",)
    labels = ("B1",)

    @property
    def M(self):
        return np.array([[self.I_b]])

    @property
    def C(self):
        return np.zeros((1, 1))

    @property
    def K(self):
        return np.array([[self.I_b * self.omega ** 2]])

    def shapes(self, r):
        r = np.asarray(r, float)
        return r[None], np.ones((1, r.size)), np.zeros((1, r.size))


def rigid_case(mu=0.3, reversed_flow=False):
    return Case(
        name="rigid",
        rotor=Rotor(radius=R, hinge_offset=0.0, omega=OMEGA),
        blade=BladeProperties(mass=MASS, EI=1e8, GJ=1e5, I_theta=0.12, chord=CHORD),
        aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5, reversed_flow=reversed_flow,
                  noncirculatory=False),
        flight=fb.Flight(mu=mu),
        model=ModelSettings(elements=4, bending_modes=1, torsion_modes=0),
    )


RIGID = RigidFlap(MASS * R ** 3 / 3, OMEGA)


def analytic_flap_A(psi, gamma, mu):
    c = gamma / 8 * (1 + 4 / 3 * mu * math.sin(psi))
    k = 1 + gamma / 8 * (4 / 3 * mu * math.cos(psi) + mu ** 2 * math.sin(2 * psi))
    return np.array([[0.0, 1.0], [-k, -c]])


def direct_monodromy(Afun, n):
    sol = solve_ivp(lambda t, y: (Afun(t) @ y.reshape(n, n)).ravel(), (0.0, 2 * np.pi),
                    np.eye(n).ravel(), method="DOP853", rtol=1e-12, atol=1e-14)
    return sol.y[:, -1].reshape(n, n)


@pytest.fixture(scope="module")
def uniform():
    return fb.load_case(CASES / "uniform.toml")


# ---------------------------------------------------------------------------------------
# rigid flap
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("mu", [0.0, 0.4, 1.2])
def test_rigid_flap_system_and_multipliers(mu):
    case = rigid_case(mu)
    gamma = lock_number(case)
    sys = build_system(case, structure=RIGID)
    psi = np.linspace(0, 2 * np.pi, 17)
    for p, a in zip(psi, sys(psi)):
        np.testing.assert_allclose(a, analytic_flap_A(p, gamma, mu), rtol=1e-12, atol=1e-12)
    res = analyze(case, structure=RIGID)
    Q = direct_monodromy(lambda t: analytic_flap_A(t, gamma, mu), 2)
    want = np.linalg.eigvals(Q)
    got = res.multipliers
    for lam in want:
        assert np.min(np.abs(got - lam)) < 1e-8 * max(1.0, abs(lam))


@pytest.mark.parametrize("mu", [0.0, 0.3, 0.9, 1.7])
def test_liouville_rigid_flap_sum_of_exponents(mu):
    """Rigid flap, reversed_flow=False, e = 0, no cutout: sum Re s = -gamma/8 per rev."""
    case = rigid_case(mu)
    res = analyze(case, structure=RIGID)
    assert res.exponents.real.sum() == pytest.approx(-lock_number(case) / 8, rel=1e-10)


def test_liouville_finite_element_rigid_flap():
    """The bundled rigid_flap case (FE blade with EI = 1e8) satisfies Liouville too."""
    case = fb.load_case(CASES / "rigid_flap.toml")
    gamma = lock_number(case)
    for mu in (0.2, 0.8):
        res = analyze(case, mu=mu)
        assert res.exponents.real.sum() == pytest.approx(-gamma / 8, rel=1e-8)


# ---------------------------------------------------------------------------------------
# hover, time domain
# ---------------------------------------------------------------------------------------
def test_hover_is_constant_coefficient(uniform):
    case = uniform.with_(mu=0.0, kappa=0.45)
    sys = build_system(case)
    A = sys(np.linspace(0, 2 * np.pi, 9))
    np.testing.assert_allclose(A, np.broadcast_to(A[0], A.shape), rtol=1e-13, atol=1e-12)
    res = analyze(case)
    eig = np.linalg.eigvals(A[0])
    for s in eig:        # the resolved exponents are the eigenvalues themselves
        assert np.min(np.abs(res.exponents - s)) < 1e-8 * abs(s)
    for lam in np.exp(2 * np.pi * eig):
        assert np.min(np.abs(res.multipliers - lam)) < 1e-9
    assert res.mode_kind.count("torsion") == 2 and res.mode_kind.count("bending") == 4


@pytest.mark.parametrize("kappa", [0.45, 0.55])
def test_resolved_frequencies_continue_from_hover(uniform, kappa):
    """The frequency ambiguity (Im s known up to an integer per rev) is resolved on the
    branch that continues the hover eigenvalues: at small mu every resolved exponent is
    next to one of eig(A) at mu = 0 (within 0.1 per rev; an alias would be >= 0.9 away)."""
    hover = np.linalg.eigvals(build_system(uniform, mu=0.0, kappa=kappa)(0.0))
    for mu in (0.1, 0.2):
        s = analyze(uniform, mu=mu, kappa=kappa).exponents
        assert max(np.min(np.abs(hover - z)) for z in s) < 0.1
        assert max(np.min(np.abs(s - z)) for z in hover) < 0.1


def test_another_mu_or_kappa_does_not_reassemble_the_structure(uniform):
    """The structure is built once per [rotor]/[blade]/[model]; changing mu or kappa
    re-evaluates only the aerodynamics."""
    import importlib

    gen = importlib.import_module("floquet_blade.structure.generalized")._generalized
    build_system(uniform, mu=0.1)
    misses = gen.cache_info().misses
    for mu, kappa in ((0.2, 0.4), (0.35, 0.55), (0.0, 0.5)):
        build_system(uniform, mu=mu, kappa=kappa)
    assert gen.cache_info().misses == misses
    changed = uniform.with_(GJ=1.2345 * np.max(uniform.blade.GJ))   # a structural change
    build_system(changed, mu=0.1)                                   # does rebuild
    assert gen.cache_info().misses == misses + 1


def test_time_domain_response_is_the_monodromy_power():
    """CH-34, kappa = 0.6, mu = 0.3 (forward-flow AC ahead of the EA: torsionally unstable,
    spectral radius 1.77): the free response to a twist disturbance, integrated directly
    over 12 revolutions (DOP853, rtol 1e-8), is x(2 pi k) = Q^k x0 at every revolution, and
    grows by the spectral radius per rev."""
    res = analyze(fb.load_case("ch34"), mu=0.3, kappa=0.6)
    assert res.spectral_radius > 1.5                    # the premise: an unstable point
    x0 = np.zeros(res.system.n)
    x0[res.kinds.index("torsion")] = 0.01               # 0.01 rad of tip twist
    periods = 12                 # the second half (6 revs) fits the order-2 recurrence
    sim = fb.simulate(res.system, x0, periods=periods, rtol=1e-8)
    Q = res.floquet.monodromy
    idx = [int(np.argmin(np.abs(sim.t - 2 * np.pi * k))) for k in range(periods + 1)]
    np.testing.assert_allclose(sim.t[idx], 2 * np.pi * np.arange(periods + 1), atol=1e-12)
    xk = x0
    for k in range(1, periods + 1):
        xk = Q @ xk
        got = sim.x[idx[k]]
        assert np.linalg.norm(got - xk) < 1e-6 * np.linalg.norm(xk)
    # the dominant mode (a complex pair) over the run: its left eigenvector's component
    # of the response grows by exactly |lambda| per rev
    w, V = np.linalg.eig(Q.T)
    left = V[:, np.argmax(np.abs(w))]
    comp = np.abs(sim.x[idx] @ left)
    np.testing.assert_allclose(comp[1:] / comp[:-1], res.spectral_radius, rtol=1e-5)
    # and the simulation's own estimate from the response alone
    assert sim.growth_per_period == pytest.approx(res.spectral_radius, rel=1e-2)


# ---------------------------------------------------------------------------------------
# convergence
# ---------------------------------------------------------------------------------------
def _match_err(a, b):
    return max(np.min(np.abs(b - x)) / max(abs(x), 1e-12) for x in a)


def test_convergence_with_steps(uniform):
    case = uniform.with_(mu=0.45, kappa=0.45)
    lam = [analyze(case, method="magnus4", steps=n, refine=False, warn=False).multipliers
           for n in (200, 400, 800)]
    e1, e2 = _match_err(lam[0], lam[2]), _match_err(lam[1], lam[2])
    assert e2 < e1 / 8            # 4th-order Magnus: halving h cuts the error ~16x
    assert e2 < 1e-6


def test_convergence_with_elements_and_quadrature(uniform):
    case = uniform.with_(mu=0.3, kappa=0.45)
    rho = [analyze(case.with_(elements=ne)).spectral_radius for ne in (5, 10, 20)]
    assert abs(rho[1] - rho[2]) < abs(rho[0] - rho[2])
    assert abs(rho[1] - rho[2]) < 1e-3 * rho[2]
    a = analyze(case).multipliers
    b = analyze(case, gauss_points=8).multipliers
    assert _match_err(a, b) < 1e-8


def test_convergence_with_modes(uniform):
    """The least damped multiplier settles as bending modes are added."""
    case = uniform.with_(mu=0.3, kappa=0.45)
    rho = [analyze(case.with_(bending_modes=nb)).spectral_radius for nb in (1, 2, 3)]
    assert abs(rho[2] - rho[1]) < abs(rho[2] - rho[0])


# ---------------------------------------------------------------------------------------
# batches, results, errors
# ---------------------------------------------------------------------------------------
def test_batch_equals_single_points(uniform):
    case = uniform.with_(mu=0.35)
    pts = [{"kappa": k} for k in (0.4, 0.5, 0.6)] + [{"kappa": 0.5, "rho": 1.0}]
    batch = build_batch(case, pts, steps=600)
    A_batch, n, edges = batch
    assert n == 6 and edges == build_system(case).edges and len(batch) == 4
    results = batch.floquet(refine=False)
    for p, r in zip(pts, results):
        single = analyze(case.with_(**p), steps=600, refine=False, warn=False)
        np.testing.assert_allclose(np.sort_complex(r.multipliers),
                                   np.sort_complex(single.multipliers), rtol=1e-10, atol=1e-13)


def test_batch_rejects_points_with_other_structure_or_mu(uniform):
    with pytest.raises(InputError) as err:
        build_batch(uniform, [{"kappa": 0.5}, {"x_theta": 0.02}])
    assert err.value.field == "points[1]"
    with pytest.raises(InputError):
        build_batch(uniform, [{"mu": 0.2}, {"mu": 0.3}])
    with pytest.raises(InputError):
        build_batch(uniform, [])


def test_result_table_plot_and_units(uniform):
    res = analyze(uniform, mu=0.3, kappa=0.5)
    np.testing.assert_allclose(res.exponents_rad_s, res.exponents * uniform.rotor.omega)
    np.testing.assert_allclose(np.abs(res.multipliers), np.exp(2 * np.pi * res.exponents.real),
                               rtol=1e-9)
    assert np.all(res.damping_ratio > 0) and res.is_stable
    assert res.frozen_roots.shape == (145, 6)
    text = res.table()
    assert "B1, B2, T1" in text and "torsion" in text and "stable" in text
    fig = res.plot()
    assert isinstance(fig, matplotlib.figure.Figure)


def test_mode_kind_shares_of_pure_coordinates():
    kinds = ("bending", "torsion")
    v = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 2.0], [1.0, 1.0, 0.0, 0.0]])
    np.testing.assert_allclose(mode_kind_shares(v, kinds, np.eye(2), np.diag([1.0, 3.0]), 1.0),
                               [[1, 0], [0, 1], [0.25, 0.75]])


def test_mode_kind_shares_classify_each_vector_on_its_own():
    """A map classifies all its points in one call: a vector's kind must not depend on the
    others. A pure-velocity torsion vector (q = 0: classified by its kinetic scale) beside
    a vector 1e20 times larger keeps its own answer."""
    kinds = ("bending", "torsion")
    M, K = np.eye(2), np.diag([1.0, 3.0])
    small = np.array([0.0, 0.0, 0.0, 1.0])
    big = np.array([1e10, 0.0, 0.0, 0.0])
    alone = mode_kind_shares(small, kinds, M, K, 1.0)
    together = mode_kind_shares(np.stack([small, big]), kinds, M, K, 1.0)
    np.testing.assert_allclose(alone, [0.0, 1.0])
    np.testing.assert_array_equal(together[0], alone)
    np.testing.assert_allclose(together[1], [1.0, 0.0])


@pytest.mark.parametrize("kw,field", [(dict(mu=-0.2), "flight.mu"), (dict(kappa=0.9),
                                                                        "aero.kappa")])
def test_bad_overrides(uniform, kw, field):
    with pytest.raises(CaseError) as err:
        build_system(uniform, **kw)
    assert err.value.field == field


def test_plot_draws_every_mode_including_half_rev_locked_ones():
    """CH-34 at mu = 0.6, kappa = 0.55: the least damped mode is a real negative multiplier
    (locked at 1/2 per rev, Im s = -1/2 without a conjugate partner). The real-part panel
    must show its line at ln(spectral radius) / (2 pi), the frequency panel at 1/2 per rev."""
    res = analyze(fb.load_case("ch34"), mu=0.6, kappa=0.55)
    lam0 = res.multipliers[np.argmax(np.abs(res.multipliers))]
    assert abs(lam0.imag) < 1e-9 and lam0.real < 0          # the premise of the test
    fig = res.plot()
    ax_f, ax_r = fig.axes[1], fig.axes[2]

    def dashed_levels(ax):
        return np.array([ln.get_ydata()[0] for ln in ax.get_lines()
                         if ln.get_linestyle() == "--" and len(ln.get_ydata())])

    real_lines = dashed_levels(ax_r)
    want = math.log(res.spectral_radius) / (2 * math.pi)
    assert np.min(np.abs(real_lines - want)) < 1e-9
    assert np.min(np.abs(dashed_levels(ax_f) - 0.5)) < 1e-9
    # one line per mode: the two 1/2-per-rev modes each, the complex pair once
    assert sum(abs(abs(z.imag) - 0.5) < 1e-9 for z in res.exponents) == 2
    assert real_lines.size == 3


def test_houbolt_brooks_past_its_critical_eccentricity_reports_instead_of_raising():
    # CH-34, 1 + 1 modes: the Houbolt-Brooks generalized mass is indefinite beyond
    # x_crit = 0.0877 m (CR-2379 Eq. 18), so A(psi) has huge entries and [Q] overflows a
    # little further out. Every point must still give a result whose status says how far
    # it can be trusted (never a numpy error from inside the eigenvalue step).
    import warnings

    case = fb.load_case("ch34").with_(formulation="houbolt-brooks", mu=0.3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fb.AccuracyWarning)
        for x in (0.09, 0.095):
            res = fb.analyze(case.with_(x_theta=x))
            assert res.floquet.status == 1 and res.floquet.message


def test_batch_assembler_select_gives_the_same_rows_bit_for_bit():
    """``A_batch(psi, select=idx)`` (the engine then samples only the points still refining)
    must give exactly the rows of the whole batch: with one aerodynamic table and with
    three (lift slopes), and with lag coordinates (their terms are per point)."""
    from floquet_blade.rotor.batch import build_batch

    psi = np.linspace(0.0, 2 * np.pi, 13)
    batches = [
        (fb.load_case("ch34").with_(mu=0.8),
         [{"kappa": 0.5, "lift_slope": a} for a in (5.5, 5.7, 5.9)] + [{"kappa": 0.45}]),
        (fb.load_case("ch34_lag").with_(mu=0.4), [{"kappa": k} for k in (0.45, 0.5, 0.55)]),
    ]
    for case, points in batches:
        A = build_batch(case, points).A_batch
        full = np.array(A(psi))
        for sel in ([0], [1, len(points) - 1], list(range(len(points)))[1:]):
            part = A(psi, select=np.array(sel))
            assert part.shape == (len(sel),) + full.shape[1:]
            assert np.array_equal(part, full[sel]), (case.name, sel)
    assert len(build_batch(*batches[0]).A_batch.groups) >= 3     # premise: several tables
