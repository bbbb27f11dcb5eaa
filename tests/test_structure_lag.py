"""In-plane (lead-lag) bending of the finite-element blade against exact results.

Energies (docs/structure.md): potential 1/2 [EI_lag v''^2 + T v'^2 - Omega^2 m v^2],
kinetic 1/2 m vdot^2, the principal axes rotated by the pitch phi = theta_0 + twist(r)
(Hodges & Dowell, NASA TN D-7818, 1974), and the centre-of-mass offset x_theta along the
rotated chord coupling lag and twist.
"""

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

from floquet_blade.case.data import Aero, BladeProperties, Case, ModelSettings, Rotor
from floquet_blade.case.files import case_from_dict
from floquet_blade.errors import CaseError, InputError
from floquet_blade.structure import fan_plot, fe_model, generalized, modes
from floquet_blade.structure.elements import gauss_rule
from rounding import EPS, eig_rtol, vec_err

# Wright, Smith, Thresher & Wang, J. Appl. Mech. 1982: uniform rotating cantilever, flap
# frequencies in units of sqrt(EI/(m L^4)) at rotation speeds in the same units, five
# significant digits (tests/test_structure_modes.py uses the same table).
WRIGHT = [(0, 3.5160, 22.0345), (1, 3.6816, 22.1810), (2, 4.1373, 22.6149), (3, 4.7973, 23.3203),
          (4, 5.5850, 24.2734), (6, 7.3604, 26.8091), (8, 9.2568, 29.9954),
          (12, 13.1702, 37.6031)]


def make_case(rotor=None, blade=None, **model):
    ro = dict(radius=1.0, hinge_offset=0.0, omega=1.0, root="cantilever")
    ro.update(rotor or {})
    bl = dict(mass=1.0, EI=1.0, GJ=1.0, I_theta=1.0, chord=0.1, EI_lag=1.0)
    bl.update(blade or {})
    model.setdefault("elements", 20)
    model.setdefault("lag_modes", 3)
    return Case(name="lag", rotor=Rotor(**ro), blade=BladeProperties(**bl),
                aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5), model=ModelSettings(**model))


def lag_vector(fem, field):
    """Free-dof vector with v = field(r), v' = field'(r) at the nodes (w = theta = 0)."""
    f, df = field
    g = np.zeros(fem.n_flap_torsion + 2 * fem.nodes.size)
    g[fem.n_flap_torsion::2], g[fem.n_flap_torsion + 1::2] = f(fem.nodes), df(fem.nodes)
    return g[fem.free]


def test_in_plane_equals_flap_minus_omega_squared_for_a_uniform_cantilever():
    """EI_lag = EI, no pitch: the lag operator is the flap one minus Omega^2 m, so
    omega_lag^2 = omega_flap^2 - Omega^2 for every mode, in the FE model exactly (same
    elements) and in the continuum; with Wright et al.'s printed flap values this gives
    the in-plane frequencies sqrt(omega_F^2 - Omega^2) of the uniform rotating beam (the
    table's 5 digits: rtol 5e-5, which the 20-element model meets)."""
    case = make_case(blade={"x_theta": 0.0}, torsion_modes=0)
    om = [w[0] for w in WRIGHT]
    fan = fan_plot(case, om, n_bending=3, n_torsion=0, n_lag=3)
    s = fan.series()
    assert list(s) == ["B1", "B2", "B3", "L1", "L2", "L3"]
    fem = fe_model(case)
    for i, o in enumerate(om):
        M, _, K = fem.matrices(omega=o)
        for k in (1, 2, 3):
            fl, lg = s[f"B{k}"][i] ** 2, s[f"L{k}"][i] ** 2
            tol = eig_rtol(K, M, fl)[0] * fl + eig_rtol(K, M, max(lg, 1.0))[0] * max(lg, 1.0)
            assert abs(lg - (fl - o**2)) <= tol
    lag_exact = np.sqrt(np.array([[w[1] ** 2 - w[0] ** 2, w[2] ** 2 - w[0] ** 2] for w in WRIGHT]))
    np.testing.assert_allclose(np.column_stack([s["L1"], s["L2"]]), lag_exact, rtol=5e-5)


def rigid_lag_case(EI_lag, e=0.4, e_l=None, kz=3e4, Mt=2.0, x=0.0, twist=0.0):
    return make_case({"radius": 8.0, "hinge_offset": e, "root": "hinged", "omega": 23.0,
                      "lag_spring": kz, "tip_mass": Mt, "flap_spring": 1e4,
                      **({} if e_l is None else {"lag_hinge_offset": e_l})},
                     {"mass": 9.0, "EI": 1e5, "EI_lag": EI_lag, "GJ": 5e4, "I_theta": 0.1,
                      "x_theta": x, "twist": twist}, elements=6, lag_modes=1, torsion_modes=1)


@pytest.mark.parametrize("e_l", [None, 1.1])
def test_rigid_lag_frequency(e_l):
    """A rigid blade on a lag hinge at e_l with a spring k_zeta and a tip mass:
    nu_zeta^2 = e_l S_b / I_b + k_zeta / (I_b Omega^2), S_b and I_b about the lag hinge
    (docs/lag.md and docs/structure.md, in-plane bending). As for the flap (tests/test_structure_modes.py) the rigid limit
    is not an eigenproblem with a huge EI_lag: the strain-free mode v = r - e_l (zero
    inboard of the hinge) lies in the FE space and its FE Rayleigh quotient is the rigid
    value exactly; the FE root of a finite EI_lag lies below it by c / EI_lag."""
    R, m, Om, kz, Mt = 8.0, 9.0, 23.0, 3e4, 2.0
    el = 0.4 if e_l is None else e_l
    L = R - el
    S, Ib = m * L**2 / 2 + Mt * L, m * L**3 / 3 + Mt * L**2
    exact = Om**2 * el * S / Ib + kz / Ib
    fem = fe_model(rigid_lag_case(1e8, e_l=e_l))
    if e_l is not None:
        assert e_l in fem.nodes                       # the lag hinge is a node
    u = lag_vector(fem, (lambda r: np.maximum(r - el, 0.0), lambda r: (r >= el - 1e-12) * 1.0))
    _, dv = fem.interpolate_lag(u[:, None], [el])
    assert dv[0, 0] == pytest.approx(1.0, rel=1e-14)     # the slope just outboard of the hinge
    M, _, K = fem.matrices()
    p = fem.parts
    n = fem.n_flap_torsion
    glob = np.zeros(n + 2 * fem.nodes.size)
    glob[fem.free] = u
    gv = glob[n:]
    assert np.max(np.abs(p["VV_K_el"] @ gv)) <= 1e3 * EPS * np.max(np.abs(p["VV_K_el"])) * np.max(np.abs(gv))
    h = int(np.searchsorted(fem.nodes, el - 1e-9))
    quotient = (Om**2 * (gv @ p["VV_K_cf"] @ gv - Mt * gv[-2] ** 2) + kz * gv[2 * h + 1] ** 2) \
        / (gv @ p["VV_M"] @ gv + Mt * gv[-2] ** 2)
    assert quotient / Om**2 == pytest.approx(exact / Om**2, rel=1e-12)
    # the same through matrices(): the FE mass and stiffness on the rigid mode
    assert (u @ M @ u) == pytest.approx(Ib, rel=1e-12)
    defects = []
    for EI in (1e7, 3e7):
        res = modes(rigid_lag_case(EI, e_l=e_l), 0, 0, 1)
        assert res.kinds == ("lag",)
        M, _, K = res.fem.matrices()
        lam = res.omega_squared[0]
        assert eig_rtol(K, M, lam)[0] < 1e-2 * (exact - lam) / exact
        defects.append((exact - lam) * EI)
    assert defects[0] > 0 and defects[1] == pytest.approx(defects[0], rel=0.05)


@pytest.mark.parametrize("torsion", ["linear", "quadratic"])
def test_rigid_lag_of_a_blade_hinged_on_the_axis_is_a_zero_frequency_mode(torsion):
    """e = 0: (v, w, theta) = (r, 0, 0) has K u = 0 exactly for any pitch, twist, x_theta,
    EI_lag, tip mass and point masses: the lag block's T v'^2 - Omega^2 m v^2 balances (-(T v')' =
    Omega^2 m r), and the twist equation's centre-of-mass terms Omega^2 m x sin(phi)
    (v - r v') cancel (the opposite sign of either term leaves 2 Omega^2 m x sin(phi) r)."""
    case = make_case({"radius": 7.0, "root": "hinged", "omega": 25.0, "tip_mass": 1.5,
                      "pitch_spring": 2e4},
                     {"mass": (12.0, 9.0, 7.0), "EI": (3e5, 1e5, 4e4), "EI_lag": (9e5, 6e5, 2e5),
                      "GJ": 5e4, "I_theta": (0.3, 0.2, 0.1), "x_theta": (0.02, 0.04, 0.05),
                      "twist": (0.3, 0.1, -0.1), "I_flap": 0.01, "r": (0.0, 3.5, 7.0),
                      "point_mass_r": (2.2, 5.0), "point_mass": (3.0, 1.0)},
                     elements=10, formulation="second-order", torsion_elements=torsion)
    fem = fe_model(case)
    M, _, K = fem.matrices()
    u = lag_vector(fem, (lambda r: r / 7.0, lambda r: np.full_like(r, 1 / 7.0)))
    assert np.max(np.abs(K @ u)) <= 1e3 * EPS * np.max(np.abs(K)) * np.max(np.abs(u))
    assert np.max(np.abs(fem.parts["TV_K1"])) > 0           # the lag-twist coupling is there
    # and the eigen solver finds it as the lowest lag mode, omega^2 = 0 to rounding
    res = modes(case, 0, 0, 1)
    assert res.kinds == ("lag",)
    assert abs(res.omega_squared[0]) <= eig_rtol(K, M, 1.0)[0]


def test_pitch_rotates_the_principal_stiffnesses():
    """Hodges & Dowell: the section's principal axes pitched by phi. Without rotation the
    flap-lag problem of an isotropic mass has the principal frequencies whatever phi is
    (those of EI and of EI_lag), and the EI mode moves along the flapwise principal axis
    (-sin phi, cos phi) in (v, w): v / w = -tan(phi) (the sign of EI_wv). At phi = 90 deg
    the section is the one with EI and EI_lag swapped, also when rotating."""
    EI, EIl, phi = 2.0, 7.0, 0.35
    base = make_case({"radius": 1.0}, {"EI": EI, "EI_lag": EIl}, torsion_modes=0, elements=12)
    pitched = base.with_(**{"blade.twist": phi})
    r0 = modes(base, 3, 0, 3, omega=0.0)
    r1 = modes(pitched, 3, 0, 3, omega=0.0)
    M, _, K = r1.fem.matrices(omega=0.0)
    lam = np.sort(r0.omega_squared)
    np.testing.assert_allclose(np.sort(r1.omega_squared), lam, rtol=2 * np.max(eig_rtol(K, M, lam)))
    i = int(np.argmin(np.abs(r1.omega_squared - r0.omega_squared[0])))   # the EI mode
    w, _, _ = r1.shapes([1.0])
    v, _ = r1.lag_shapes([1.0])
    assert v[i, 0] / w[i, 0] == pytest.approx(-np.tan(phi), rel=1e-3)   # readable; sharp below
    # the same in the M-norm, to rounding: the pitched EI mode is the unpitched flap mode
    # moved along (-sin phi, cos phi); both computed modes err by the bound of rounding.py
    fem = r1.fem
    g = fem.expand(r0.vectors[:, :1])[:, 0]
    n, nodes = fem.n_nodal, fem.nodes.size
    rot = np.zeros_like(g)
    rot[0:n:3], rot[1:n:3] = np.cos(phi) * g[0:n:3], np.cos(phi) * g[1:n:3]
    rot[fem.n_flap_torsion::2] = -np.sin(phi) * g[0:n:3]
    rot[fem.n_flap_torsion + 1::2] = -np.sin(phi) * g[1:n:3]
    err, bound = vec_err(K, M, r1.vectors[:, i], rot[fem.free], r1.omega_squared[i])
    assert err <= 2 * bound and bound < 1e-5
    swapped = base.with_(**{"blade.EI": EIl, "blade.EI_lag": EI})
    quarter = base.with_(**{"blade.twist": np.pi / 2})
    a = modes(quarter, 3, 0, 3, omega=3.0)
    b = modes(swapped, 3, 0, 3, omega=3.0)
    M, _, K = a.fem.matrices(omega=3.0)
    lam = np.sort(b.omega_squared)
    np.testing.assert_allclose(np.sort(a.omega_squared), lam, rtol=2 * np.max(eig_rtol(K, M, lam)))


def test_collective_enters_through_the_flight_condition():
    """theta_0 + twist is the pitch: a twist of 0.35 and a collective of 0.35 with no twist
    give the same structure (when the flight condition has a collective)."""
    base = make_case({"radius": 1.0}, {"EI": 2.0, "EI_lag": 7.0}, torsion_modes=0, elements=6)
    if not hasattr(base.flight, "theta_0"):
        pytest.skip("this version's [flight] has no collective theta_0")
    a = fe_model(base.with_(**{"blade.twist": 0.35})).matrices()
    b = fe_model(base.with_(theta_0=0.35)).matrices()
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_flap_torsion_block_is_unchanged_by_the_lag_model():
    """Without pitch, a blade with EI_lag has exactly (bit for bit) the flap-torsion
    matrices of the same blade without it; the lag block couples to twist only through
    x_theta sin(phi), to flap only through (EI_lag - EI) sin(phi) cos(phi)."""
    ro = {"radius": 8.0, "hinge_offset": 0.3, "root": "hinged", "omega": 23.0, "flap_spring": 1e4,
          "tip_mass": 2.0}
    bl = {"mass": 9.0, "EI": 1e5, "GJ": 5e4, "I_theta": 0.1, "x_theta": 0.02}
    with_lag = fe_model(make_case(ro, {**bl, "EI_lag": 4e5}, elements=8))
    without = fe_model(make_case(ro, {**bl, "EI_lag": None}, elements=8, lag_modes=0))
    ft = np.concatenate([with_lag.w_free, with_lag.th_free])
    ft.sort()
    for a, b in zip(with_lag.matrices("second-order"), without.matrices("second-order")):
        np.testing.assert_array_equal(a[np.ix_(ft, ft)], b)
        np.testing.assert_array_equal(a[np.ix_(ft, with_lag.v_free)], 0.0)


def test_generalized_mass_is_the_kinetic_energy_with_pitch():
    """M_ij = int [m (h_i h_j + g_i g_j) + m x cos(phi) (h_i th_j + th_i h_j)
    - m x sin(phi) (g_i th_j + th_i g_j) + (I + m x^2) th_i th_j] dr + M_tip (h h + g g)(R)
    (second order, the centre of mass at x (cos phi, sin phi) from the EA), by quadrature of
    the shapes; and the in-plane first moment int m (g - x sin(phi) th) dr + M_tip g(R)."""
    R, E, m, I, x, Mt = 8.0, 0.3, 9.0, 0.1, 0.03, 2.0
    tw = (0.2, -0.1)
    case = make_case({"radius": R, "hinge_offset": E, "root": "hinged", "omega": 23.0,
                      "tip_mass": Mt},
                     {"mass": m, "EI": 1e5, "EI_lag": 5e5, "GJ": 5e4, "I_theta": I, "x_theta": x,
                      "twist": tw, "r": (E, R)},
                     elements=12, formulation="second-order", bending_modes=2, torsion_modes=2,
                     lag_modes=2, basis="coupled")
    gs = generalized(case)
    assert gs.labels == ("B1", "B2", "T1", "T2", "L1", "L2")
    xi, wq = gauss_rule(4)
    edges = np.linspace(E, R, 121)
    r = (edges[:-1, None] + np.diff(edges)[:, None] * xi).ravel()
    w = np.repeat(np.diff(edges), 4) * np.tile(wq, 120)
    phi = np.interp(r, (E, R), tw)
    h, _, th = gs.shapes(r)
    g, _ = gs.lag_shapes(r)
    q = lambda a, b, c: np.einsum("ir,jr,r->ij", a, b, c * w)           # noqa: E731
    cm = q(h, th, m * x * np.cos(phi)) - q(g, th, m * x * np.sin(phi))
    Mq = q(h, h, m) + q(g, g, m) + cm + cm.T + q(th, th, I + m * x**2)
    ht, _, _ = gs.shapes([R])
    gt, _ = gs.lag_shapes([R])
    Mq += Mt * (np.outer(ht, ht) + np.outer(gt, gt))
    np.testing.assert_allclose(gs.M, Mq, atol=1e-10 * np.max(np.abs(Mq)))
    S = (g - x * np.sin(phi) * th) @ (m * w) + Mt * gt[:, 0]
    np.testing.assert_allclose(gs.in_plane_moment, S, atol=1e-12 * np.max(np.abs(S)))
    assert np.max(np.abs(gs.in_plane_moment[4:])) > 1.0          # the lag coordinates carry it


def test_uncoupled_lag_coordinate_of_an_axis_hinged_blade_is_rigid():
    """e = 0, hinged: the lag-only problem's lowest mode is the rigid lag v = r / R at
    omega = 0 (exactly in the FE space); its in-plane moment is int m r / R dr + M_tip =
    m R / 2 + M_tip, the S_b of the rigid blade per unit tip displacement."""
    R, m, Mt = 7.0, 9.0, 1.5
    case = make_case({"radius": R, "root": "hinged", "omega": 25.0, "tip_mass": Mt},
                     {"mass": m, "EI": 1e5, "EI_lag": 6e5, "GJ": 5e4, "I_theta": 0.1},
                     elements=10, bending_modes=1, torsion_modes=0, lag_modes=2)
    gs = generalized(case)
    assert gs.kinds == ("bending", "lag", "lag")
    M, _, K = gs.fem.matrices()
    assert abs(gs.omega_squared[1]) <= 1e2 * EPS * np.max(np.abs(np.linalg.eigvalsh(K))) \
        * np.max(1 / np.abs(np.linalg.eigvalsh(M)))
    g, _ = gs.lag_shapes(np.linspace(0, R, 5))
    np.testing.assert_allclose(g[1], np.linspace(0, 1, 5), atol=1e-6)
    assert gs.in_plane_moment[1] == pytest.approx(m * R / 2 + Mt, rel=1e-6)
    assert gs.in_plane_moment[0] == 0.0 and gs.flap_moment[1] == 0.0
    assert gs.lag_hinge_angle[1] == pytest.approx(1 / R, rel=1e-6)      # rigid: v'(0) = 1 / R
    assert gs.lag_hinge_angle[0] == 0.0


def test_modes_report_lag_and_plots():
    from matplotlib.figure import Figure

    case = rigid_lag_case(5e5)
    res = modes(case, 2, 1, 2)
    assert sorted(res.kinds) == ["bending", "bending", "lag", "lag", "torsion"]
    assert "L1" in res.labels and "lag share" in res.table()
    lag = [k == "lag" for k in res.kinds]
    assert np.all(res.lag_fraction[lag] > 0.99)
    assert isinstance(res.plot(), Figure) and len(res.plot().axes) == 3
    fan = fan_plot(case, [0.0, 10.0, 23.0], 1, 0, 1)
    assert list(fan.series()) == ["B1", "L1"] and isinstance(fan.plot(), Figure)
    assert modes(case.with_(lag_modes=0), 1, 0).kinds == ("bending",)


def test_bad_input_names_the_key():
    base = {"name": "c", "rotor": {"radius": 8.0, "hinge_offset": 0.3, "omega": 23.0},
            "blade": {"r": [0.3, 4.0, 8.0], "mass": 9.0, "EI": 1e5, "GJ": 5e4, "I_theta": 0.1,
                      "chord": 0.4},
            "aero": {"rho": 1.225, "lift_slope": 5.73, "kappa": 0.5}}

    def bad(table, key, value, match):
        d = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
        d.setdefault(table, {})[key] = value
        with pytest.raises(CaseError, match=match) as err:
            case_from_dict(d)
        return err.value

    assert bad("blade", "EI_lag", [1e6, 2e6], r"^blade\.EI_lag = .*one value per station \(3\)").field \
        == "blade.EI_lag"
    assert bad("rotor", "lag_spring", -5.0, r"^rotor\.lag_spring = -5\.0 .*>= 0").field == "rotor.lag_spring"
    assert bad("model", "lag_modes", 2, r"^model\.lag_modes = 2 .*blade\.EI_lag").field == "model.lag_modes"
    assert bad("rotor", "lag_hinge_offset", 0.1, r"^rotor\.lag_hinge_offset = 0\.1 .*flap hinge").field \
        == "rotor.lag_hinge_offset"
    assert bad("blade", "I_flap", 0.2, r"^blade\.I_flap = 0\.2 .*I_theta").field == "blade.I_flap"
    assert bad("blade", "twist", "0.1", r"^blade\.twist").field == "blade.twist"
    case = case_from_dict(base)
    with pytest.raises(InputError, match=r"^n_lag = 1 .*EI_lag"):
        modes(case, 1, 0, 1)
    with pytest.raises(InputError, match="n_lag"):
        modes(make_case(), 1, 0, -1)


def test_coriolis_coupling_of_a_coned_rigid_blade():
    """A blade hinged on the axis, coned by beta_0 (the steady flap q0 = beta_0 R of the
    rigid flap shape w = r / R): the lag equation holds -2 Omega beta_0 I_b betadot and the
    flap equation +2 Omega beta_0 I_b zetadot (the classic Coriolis flap-lag terms, in
    tip units: I_b / R^2 per unit q), with I_b of the distributed, point and tip masses.
    G is antisymmetric and vanishes without coning."""
    R, m, Om, Mt, b0 = 7.0, 9.0, 25.0, 1.5, 0.05
    case = make_case({"radius": R, "root": "hinged", "omega": Om, "tip_mass": Mt},
                     {"mass": m, "EI": 1e5, "EI_lag": 6e5, "GJ": 5e4, "I_theta": 0.1,
                      "point_mass_r": (3.0,), "point_mass": (2.0,)},
                     elements=10, bending_modes=1, torsion_modes=0, lag_modes=1)
    gs = generalized(case)
    assert gs.kinds == ("bending", "lag")
    Ib = m * R**3 / 3 + Mt * R**2 + 2.0 * 3.0**2
    G = gs.coriolis([b0 * R, 0.0])
    np.testing.assert_allclose(G, -G.T, atol=1e-12 * np.max(np.abs(G)))
    # the rigid shapes are exact FE modes to rounding; the quadrature is exact
    assert G[1, 0] == pytest.approx(-2 * Om * b0 * Ib / R**2, rel=1e-6)
    assert G[0, 1] == pytest.approx(2 * Om * b0 * Ib / R**2, rel=1e-6)
    np.testing.assert_array_equal(gs.coriolis([0.0, 0.0]), 0.0)
    with pytest.raises(InputError, match="q0"):
        gs.coriolis([1.0])


def test_twisted_rotating_flap_lag_against_an_independent_ritz_solution():
    """A rotating cantilever with a linear twist (EI != EI_lag, x_theta = 0): the FE model
    against a Ritz solution written here from the energies of docs/structure.md with a
    different basis (polynomials (r/L)^k, k = 2..11, 60-point Gauss on the whole span):
    U = 1/2 int [EI_ww w''^2 + 2 EI_wv w'' v'' + EI_vv v''^2 + T (w'^2 + v'^2)
    - Omega^2 m v^2], kinetic 1/2 int m (wdot^2 + vdot^2), T = Omega^2 m (L^2 - r^2) / 2.
    The lowest four roots agree to the FE's convergence at 40 elements (2e-5)."""
    L, m, EI, EIl, Om = 1.0, 1.0, 1.0, 6.0, 5.0
    tw = (0.5, -0.3)                                        # twist at the root, at the tip
    case = make_case({"radius": L, "omega": Om}, {"mass": m, "EI": EI, "EI_lag": EIl,
                                                  "twist": tw, "r": (0.0, L)},
                     torsion_modes=0, elements=40, lag_modes=2)
    res = modes(case, 2, 0, 2)
    x, wq = np.polynomial.legendre.leggauss(60)
    r, wq = L * (x + 1) / 2, wq * L / 2
    k = np.arange(2, 12)
    d1 = k[:, None] * r ** (k[:, None] - 1) / L ** k[:, None]
    d2 = k[:, None] * (k[:, None] - 1) * r ** (k[:, None] - 2) / L ** k[:, None]
    d0 = (r / L) ** k[:, None]
    phi = np.interp(r, (0.0, L), tw)
    c, s = np.cos(phi), np.sin(phi)
    Eww, Evv, Ewv = EI * c**2 + EIl * s**2, EI * s**2 + EIl * c**2, (EIl - EI) * s * c
    T = Om**2 * m * (L**2 - r**2) / 2
    q = lambda a, b, f: (a * f * wq) @ b.T                                  # noqa: E731
    Kww = q(d2, d2, Eww) + q(d1, d1, T)
    Kvv = q(d2, d2, Evv) + q(d1, d1, T) - Om**2 * q(d0, d0, m + 0 * r)
    Kwv = q(d2, d2, Ewv)
    K = np.block([[Kww, Kwv], [Kwv.T, Kvv]])
    Mb = q(d0, d0, m + 0 * r)
    M = np.block([[Mb, 0 * Mb], [0 * Mb, Mb]])
    import scipy.linalg as sla
    ritz = sla.eigh(K, M, eigvals_only=True)[:4]
    np.testing.assert_allclose(np.sort(res.omega_squared), ritz, rtol=2e-5)
    # the twist couples: the result differs from the untwisted blade's by far more
    flat = modes(case.with_(**{"blade.twist": 0.0}), 2, 0, 2)
    assert np.max(np.abs(np.sort(flat.omega_squared) / ritz - 1)) > 1e-2


def test_the_elastic_lag_system_of_a_thrust_trim_case_names_the_trimmed_case():
    # elastic lag modes reach the blade's aeroelastic system (tests/test_elastic_lag_system.py);
    # the thrust trim is fb.elastic_lag_equilibrium (tests/test_elastic_lag_trim.py): the
    # system needs a fixed collective and names the trimmed operating point
    import floquet_blade as fb

    case = make_case(lag_modes=1, bending_modes=1, torsion_modes=1)
    assert "lag" in fb.generalized(case).kinds
    assert fb.build_system(case).n == 6
    gs = fb.generalized(case)      # a structure built at the case's own collective
    for f in (fb.build_system, fb.analyze):
        with pytest.raises(CaseError, match="operating_case") as e:
            f(case.with_(**{"flight.C_T": 0.005}), structure=gs)
        assert e.value.field == "flight.C_T"
