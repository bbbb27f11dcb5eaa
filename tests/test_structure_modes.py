"""Modes of the finite-element blade against analytic and published results."""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from scipy.optimize import brentq

from floquet_blade.case.data import Aero, BladeProperties, Case, ModelSettings, Rotor
from floquet_blade.errors import InputError
from floquet_blade.structure import fan_plot, fe_model, modes
from rounding import EPS, P_N, eig_rtol, spectrum, vec_err


def make_case(rotor=None, blade=None, **model):
    ro = dict(radius=1.0, hinge_offset=0.0, omega=1.0, root="cantilever")
    ro.update(rotor or {})
    bl = dict(mass=1.0, EI=1.0, GJ=1.0, I_theta=1.0, chord=0.1)
    bl.update(blade or {})
    model.setdefault("elements", 20)
    return Case(name="test", rotor=Rotor(**ro), blade=BladeProperties(**bl),
                aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5), model=ModelSettings(**model))


def test_nonrotating_cantilever_beta_L():
    """Euler-Bernoulli clamped-free beam: beta L = 1.87510, 4.69409, 7.85476."""
    L, m, EI = 6.0, 8.0, 2.0e5
    res = modes(make_case({"radius": L}, {"mass": m, "EI": EI}), n_bending=3, n_torsion=0, omega=0.0)
    bl = np.array([1.87510, 4.69409, 7.85476])
    np.testing.assert_allclose(res.frequencies, bl**2 * np.sqrt(EI / (m * L**4)), rtol=2e-5)
    assert res.kinds == ("bending",) * 3


def test_nonrotating_hinged_beam():
    """Pinned-free beam: a rigid mode at 0 and tan(beta L) = tanh(beta L)."""
    L, m, EI = 5.0, 3.0, 1.0e4
    res = modes(make_case({"radius": L, "root": "hinged"}, {"mass": m, "EI": EI}),
                n_bending=4, n_torsion=0, omega=0.0)
    roots = [brentq(lambda b: np.tan(b) - np.tanh(b), (k + 0.25) * np.pi - 0.3, (k + 0.25) * np.pi + 0.3)
             for k in (1, 2, 3)]
    # the rigid mode's omega^2 = 0 is resolved to rounding: |omega_0^2| <= p(n) eps |M^-1 K|
    M, _, K = fe_model(res.case).matrices(omega=0.0)
    assert abs(res.omega_squared[0]) <= P_N * EPS * np.max(spectrum(K, M))
    np.testing.assert_allclose(res.frequencies[1:], np.array(roots)**2 * np.sqrt(EI / (m * L**4)),
                               rtol=5e-5)


@pytest.mark.parametrize("elements", [10, 20, 40])
def test_torsion_bar_converges_quadratically(elements):
    """Fixed-free torsion bar: omega_n = (2n-1) pi/(2L) sqrt(GJ/I_theta); linear elements
    with a consistent mass overestimate omega^2 by (k h)^2/12 to leading order."""
    L, GJ, I = 7.0, 4.0e4, 0.08
    res = modes(make_case({"radius": L}, {"GJ": GJ, "I_theta": I}, elements=elements),
                n_bending=0, n_torsion=3, omega=0.0)
    k = (2 * np.arange(1, 4) - 1) * np.pi / (2 * L)
    exact = k * np.sqrt(GJ / I)
    h = L / elements
    err2 = (res.frequencies / exact)**2 - 1
    np.testing.assert_allclose(err2, (k * h)**2 / 12, rtol=0.05)
    assert res.kinds == ("torsion",) * 3


def test_rotation_adds_omega_squared_to_uniform_torsion():
    """The propeller moment Omega^2 I_theta theta^2: omega^2 = omega_0^2 + Omega^2 exactly."""
    case = make_case({"radius": 7.0, "omega": 30.0}, {"GJ": 4e4, "I_theta": 0.08})
    r0 = modes(case, 0, 3, omega=0.0)
    r1 = modes(case, 0, 3)
    fem = fe_model(case)
    tol = sum(eig_rtol(K, M, r.omega_squared) * r.omega_squared
              for (M, _, K), r in ((fem.matrices(omega=0.0), r0), (fem.matrices(), r1)))
    assert np.all(np.abs(r1.omega_squared - (r0.omega_squared + 30.0**2)) <= tol)


def test_pitch_spring_root():
    """Torsion bar with a root spring: beta tan(beta L) = k_theta / GJ."""
    L, GJ, I, kt = 4.0, 2.0e4, 0.05, 1.5e4
    res = modes(make_case({"radius": L, "pitch_spring": kt}, {"GJ": GJ, "I_theta": I}, elements=60),
                n_bending=0, n_torsion=2, omega=0.0)
    f = lambda b: b * np.tan(b * L) - kt / GJ                         # noqa: E731
    b = [brentq(f, 1e-6, np.pi / (2 * L) - 1e-9), brentq(f, np.pi / L + 1e-9, 1.5 * np.pi / L - 1e-9)]
    np.testing.assert_allclose(res.frequencies, np.array(b) * np.sqrt(GJ / I), rtol=1e-3)


# Wright, Smith, Thresher & Wang, J. Appl. Mech. 1982 (docs/reference-data.md):
# uniform rotating cantilever, units sqrt(EI/(m L^4)); the table has 5 significant digits.
WRIGHT = [(0, 3.5160, 22.0345), (1, 3.6816, 22.1810), (2, 4.1373, 22.6149), (3, 4.7973, 23.3203),
          (4, 5.5850, 24.2734), (5, 6.4495, 25.4461), (6, 7.3604, 26.8091), (8, 9.2568, 29.9954),
          (10, 11.2023, 33.6404), (12, 13.1702, 37.6031)]


def test_wright_rotating_cantilever():
    case = make_case()                      # L = m = EI = 1: frequencies in the table's units
    fan = fan_plot(case, [w[0] for w in WRIGHT], n_bending=2, n_torsion=0)
    np.testing.assert_allclose(fan.frequencies, [[w[1], w[2]] for w in WRIGHT], rtol=5e-5)


def test_hinged_blade_flap_frequency_is_omega_without_offset():
    """w = r is an exact mode of a hinged blade with e = 0 for any EI, mass and tip mass:
    -(T w')' = Omega^2 m r and T(R) = Omega^2 M_tip R."""
    case = make_case({"radius": 7.0, "root": "hinged", "omega": 25.0, "tip_mass": 1.5},
                     {"mass": (12.0, 9.0, 7.0), "EI": (3e5, 1e5, 4e4), "r": (0.0, 3.5, 7.0),
                      "GJ": 5e4, "I_theta": 0.2, "x_theta": 0.0}, elements=10)
    res = modes(case, n_bending=1, n_torsion=1)
    assert_rigid_flap_mode(res, 25.0)


def assert_rigid_flap_mode(res, Om):
    """The first mode of ``res`` is (w, theta) = (r / R, 0) at omega = Omega, to the
    rounding its conditioning allows (tests/rounding.py)."""
    fem = res.fem
    M, _, K = fem.matrices(res.case.model.formulation)
    exact = np.zeros(fem.expand(np.zeros(fem.n_dofs)).size)
    n = fem.n_nodal
    exact[0:n:3], exact[1:n:3] = fem.nodes / fem.nodes[-1], 1.0 / fem.nodes[-1]
    exact = exact[fem.free]
    tol = eig_rtol(K, M, Om**2)[0]
    assert res.omega_squared[0] == pytest.approx(Om**2, rel=tol)
    err, bound = vec_err(K, M, res.vectors[:, 0], exact, Om**2)
    assert err <= bound
    # the same in physical units along the span (shapes() interpolates the FE field):
    # |dv|_inf <= |dv|_M / sqrt(lambda_min(M)), with the normalised mode's M-norm
    v = res.vectors[:, 0]
    phys = bound * np.sqrt(v @ M @ v) / np.sqrt(np.min(np.linalg.eigvalsh(M)))
    r = np.linspace(fem.nodes[0], fem.nodes[-1], 9)
    w, _, th = res.shapes(r)
    np.testing.assert_allclose(w[0], r / r[-1], rtol=0, atol=phys)   # unit tip value
    np.testing.assert_allclose(th[0], 0.0, rtol=0, atol=phys)


def test_rigid_flap_with_offset_and_spring():
    """Rigid hinged blade: omega^2 = Omega^2 (1 + e S_b / I_b) + k_beta / I_b, with a tip mass.

    The rigid limit EI -> inf is not solved as an eigenproblem with a huge EI (its
    condition number EI / (m l^4 Omega^2) ~ 3e11 at EI = 1e12 leaves 1e-5 of the answer to
    the BLAS kernel). Instead: (1) the rigid mode w = r - e is strain-free in the FE space,
    so the FE Rayleigh quotient on it is the rigid-blade value, exactly (rounding of a few
    sums); (2) for finite EI the FE root lies below it by c / EI + O(1/EI^2): at EI = 1e7
    and 3e7 (conditioning 3e6 and 9e6: the rounding bound of tests/rounding.py is below
    1 % of the defect) the defect times EI agrees within 5 %."""
    R, e, m, Om, kb, Mt = 8.0, 0.4, 9.0, 23.0, 5e4, 2.0
    L = R - e
    S = m * L**2 / 2 + Mt * L
    Ib = m * L**3 / 3 + Mt * L**2
    exact = Om**2 * (1 + e * S / Ib) + kb / Ib

    def case(EI):
        return make_case({"radius": R, "hinge_offset": e, "root": "hinged", "omega": Om,
                          "flap_spring": kb, "tip_mass": Mt}, {"mass": m, "EI": EI}, elements=6)

    fem = fe_model(case(1e7))
    M, _, K = fem.matrices()
    u = np.zeros(3 * fem.nodes.size)
    u[0::3], u[1::3] = fem.nodes - e, 1.0
    u = u[fem.free]
    K_el = fem.parts["K_el"][np.ix_(fem.free, fem.free)]
    assert np.max(np.abs(K_el @ u)) <= 1e3 * EPS * np.max(np.abs(K_el)) * np.max(np.abs(u))
    K_cf = fem.parts["K_cf"][np.ix_(fem.free, fem.free)]
    slope = u[fem.free == 1][0]                                   # w'(e), the hinge rotation
    quotient = (Om**2 * (u @ K_cf @ u) + kb * slope**2) / (u @ M @ u)
    assert quotient == pytest.approx(exact, rel=1e-13)
    defects = []
    for EI in (1e7, 3e7):
        res = modes(case(EI), 1, 0)
        M, _, K = res.fem.matrices()
        assert eig_rtol(K, M, exact)[0] < 1e-2 * (exact - res.omega_squared[0]) / exact
        defects.append((exact - res.omega_squared[0]) * EI)
    assert defects[0] > 0 and defects[1] == pytest.approx(defects[0], rel=0.05)


def test_convergence_with_element_count():
    errs = []
    for ne in (2, 4, 8, 16):
        res = modes(make_case(elements=ne), 2, 0, omega=6.0)
        errs.append(abs(res.frequencies[1] / 26.8091 - 1))
    assert all(b < a for a, b in zip(errs, errs[1:]))
    assert errs[-1] < 1e-4


def test_zero_modes_of_one_kind_and_classification():
    case = make_case({"radius": 8.0, "root": "hinged", "omega": 23.0},
                     {"mass": 9.0, "EI": 1e5, "GJ": 5e4, "I_theta": 0.1, "x_theta": 0.01})
    both = modes(case, 3, 2)
    assert both.kinds.count("bending") == 3 and both.kinds.count("torsion") == 2
    assert np.all(np.diff(both.frequencies) > 0)
    assert modes(case, 0, 2).kinds == ("torsion", "torsion")
    np.testing.assert_allclose(modes(case, 0, 2).frequencies, both.frequencies[[k == "torsion" for k in both.kinds]])
    assert both.labels[:1] == ("B1",)
    np.testing.assert_allclose(both.per_rev, both.frequencies / 23.0)
    assert "B1" in both.table()


def test_bad_input_names_the_field():
    case = make_case()
    with pytest.raises(InputError, match="n_bending"):
        modes(case, -1, 1)
    with pytest.raises(InputError, match="n_bending"):
        modes(case, 0, 0)
    with pytest.raises(InputError, match="omegas"):
        fan_plot(case, [-1.0, 2.0])
    res = modes(case, 1, 1)
    with pytest.raises(InputError, match=r"^r = "):
        res.shapes([1.5])


def test_plots_return_figures():
    from matplotlib.figure import Figure

    case = make_case(elements=6)
    assert isinstance(modes(case, 2, 1).plot(), Figure)
    assert isinstance(fan_plot(case, [0.0, 1.0, 2.0], 2, 1).plot(), Figure)


def test_fan_series_keep_their_kind_through_a_bending_torsion_crossing():
    """Uniform blade, x_theta = 0: the torsion modes obey omega_T^2 = omega_T0^2 + Omega^2
    exactly (propeller moment) while the third flap mode rises through T1; the series of the
    fan plot must follow each kind, not the frequency order."""
    case = make_case({"radius": 8.534, "hinge_offset": 0.3048, "root": "hinged", "omega": 23.1},
                     {"mass": 9.23, "EI": 8.5e4, "GJ": 9.75e4, "I_theta": 0.12}, elements=12)
    om = np.linspace(0.0, 60.0, 7)
    fan = fan_plot(case, om, n_bending=3, n_torsion=1)
    s = fan.series()
    assert list(s) == ["B1", "B2", "B3", "T1"]
    t0 = modes(case, 0, 1, omega=0.0).frequencies[0]
    fem = fe_model(case)
    tol = max(eig_rtol(K, M, t0**2)[0] for M, _, K in (fem.matrices(omega=o) for o in om))
    np.testing.assert_allclose(s["T1"], np.sqrt(t0**2 + om**2), rtol=tol)
    assert s["B3"][0] < s["T1"][0] and s["B3"][-1] > s["T1"][-1]       # they do cross
    assert np.all(np.diff(s["B3"]) > 0)
    from matplotlib.figure import Figure
    assert isinstance(fan.plot(), Figure)


@pytest.mark.parametrize("formulation", ["houbolt-brooks", "second-order"])
def test_rigid_flap_stays_at_one_per_rev_with_a_centre_of_mass_offset(formulation):
    """Hinged at the axis, (w, theta) = (r, 0) solves the coupled equations at omega = Omega
    for any x_theta(r): the torsion equation's inertial coupling -omega^2 m x_theta r and
    the centrifugal one +Omega^2 m r x_theta w' cancel (docs/model.md's sign of the
    Omega^2 m r x_theta theta w' term; the opposite sign would leave 2 Omega^2 m x_theta r)."""
    case = make_case({"radius": 7.0, "root": "hinged", "omega": 25.0},
                     {"mass": (12.0, 9.0, 7.0), "EI": (3e5, 1e5, 4e4), "GJ": 5e4,
                      "I_theta": (0.3, 0.2, 0.1), "x_theta": (0.02, 0.04, 0.05), "r": (0.0, 3.5, 7.0)},
                     elements=10, formulation=formulation)
    res = modes(case, n_bending=1, n_torsion=1)
    assert_rigid_flap_mode(res, 25.0)


def test_escaped_houbolt_brooks_roots_are_torsion():
    """Uniform hinged blade: the Houbolt-Brooks mass is singular at x_theta = sqrt(I/m)
    exactly (docs/structure.md). Just beyond it the roots with omega^2 < 0 are torsion roots
    that escaped through infinity (CR-2379 Table 3 lists them as omega_T^2); their kinetic
    split would call them bending (w ~ -x theta, m x^2 > I_theta), the strain split does not."""
    xc = np.sqrt(0.081 / 9.0)
    base = make_case({"radius": 8.0, "hinge_offset": 0.3, "root": "hinged", "omega": 23.0},
                     {"mass": 9.0, "EI": 1e5, "GJ": 5e4, "I_theta": 0.081, "chord": 0.4}, elements=8)
    below = modes(base.with_(x_theta=0.99 * xc), 100, 100)
    assert np.all(below.omega_squared > 0)
    above = modes(base.with_(x_theta=1.05 * xc), 100, 100)
    neg = above.omega_squared < 0
    assert neg.any()
    assert all(k == "torsion" for k, n in zip(above.kinds, neg) if n)
    so = modes(base.with_(x_theta=1.05 * xc, formulation="second-order"), 100, 100)
    assert np.all(so.omega_squared > 0)


def test_flap_inertia_reduces_the_propeller_moment():
    """Uniform torsion bar with a thick section: the propeller moment is
    Omega^2 (I_edge - I_flap) theta^2 = Omega^2 (I_theta - 2 I_flap) theta^2 while the
    rotary inertia stays I_theta, so omega^2 = omega_0^2 + Omega^2 (1 - 2 I_flap / I_theta)
    (the FE matrices satisfy it exactly; to rounding, tests/rounding.py)."""
    I, If, Om = 0.08, 0.01, 30.0
    case = make_case({"radius": 7.0, "omega": Om}, {"GJ": 4e4, "I_theta": I, "I_flap": If})
    r0 = modes(case, 0, 3, omega=0.0)
    r1 = modes(case, 0, 3)
    fem = fe_model(case)
    tol = sum(eig_rtol(K, M, r.omega_squared) * r.omega_squared
              for (M, _, K), r in ((fem.matrices(omega=0.0), r0), (fem.matrices(), r1)))
    assert np.all(np.abs(r1.omega_squared - (r0.omega_squared + Om**2 * (1 - 2 * If / I))) <= tol)


def test_quadratic_torsion_elements_converge_as_h4():
    """Fixed-free uniform torsion bar, omega_n = (2n-1) pi/(2L) sqrt(GJ/I_theta): linear
    elements put the third mode 0.64 % high at 20 elements ((k h)^2 / 24 on omega); the
    hierarchical quadratic ones converge as h^4 (the error falls by 16 from 10 to 20
    elements, within 25 %; at 20 elements (k h)^4 / 1440 bounds it, 1.7e-5 for mode 3)."""
    L, GJ, I = 7.0, 4.0e4, 0.08
    k = (2 * np.arange(1, 4) - 1) * np.pi / (2 * L)
    exact = k * np.sqrt(GJ / I)
    lin = modes(make_case({"radius": L}, {"GJ": GJ, "I_theta": I}, elements=20), 0, 3, omega=0.0)
    assert lin.frequencies[2] / exact[2] - 1 == pytest.approx(0.0064, abs=0.0002)
    errs = []
    for ne in (10, 20):
        res = modes(make_case({"radius": L}, {"GJ": GJ, "I_theta": I}, elements=ne,
                              torsion_elements="quadratic"), 0, 3, omega=0.0)
        assert res.kinds == ("torsion",) * 3
        errs.append(res.frequencies / exact - 1)
    errs = np.array(errs)
    assert np.all(errs > 0)                                  # Rayleigh-Ritz: from above
    np.testing.assert_allclose(errs[0] / errs[1], 16.0, rtol=0.25)
    assert np.all(errs[1] < (k * L / 20) ** 4 / 1440 * 2)


def test_quadratic_torsion_keeps_the_exact_identities():
    """The twist bubble leaves the exact identities of the linear elements: the propeller
    shift omega^2 = omega_0^2 + Omega^2 and the rigid flap at 1/rev with x_theta(r)."""
    case = make_case({"radius": 7.0, "omega": 30.0}, {"GJ": 4e4, "I_theta": 0.08},
                     torsion_elements="quadratic", elements=8)
    r0, r1 = modes(case, 0, 3, omega=0.0), modes(case, 0, 3)
    fem = fe_model(case)
    assert fem.n_dofs == 3 * 8 + 8           # w, w', theta at the 8 free nodes + 8 bubbles
    tol = sum(eig_rtol(K, M, r.omega_squared) * r.omega_squared
              for (M, _, K), r in ((fem.matrices(omega=0.0), r0), (fem.matrices(), r1)))
    assert np.all(np.abs(r1.omega_squared - (r0.omega_squared + 900.0)) <= tol)
    flap = make_case({"radius": 7.0, "root": "hinged", "omega": 25.0},
                     {"mass": (12.0, 9.0, 7.0), "EI": (3e5, 1e5, 4e4), "GJ": 5e4,
                      "I_theta": (0.3, 0.2, 0.1), "x_theta": (0.02, 0.04, 0.05), "r": (0.0, 3.5, 7.0)},
                     elements=10, formulation="second-order", torsion_elements="quadratic")
    assert_rigid_flap_mode(modes(flap, 1, 1), 25.0)
