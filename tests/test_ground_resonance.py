"""The rotor on its hub (ground resonance): identities, Coleman & Feingold's closed form,
Deutsch's criterion and Hammond's (JAHS 19(4), 1974) four cases."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq, linear_sum_assignment, minimize_scalar

import floquet_blade as fb
from floquet_blade.errors import CaseError, InputError
from floquet_blade.rotor.hub import lag_frequency

HAMMOND = fb.load_case("hammond1974")
NO_DAMPING = HAMMOND.with_(c_x=0.0, c_y=0.0, **{"lag_damper.c": 0.0})
ONE_OFF = HAMMOND.with_(**{"blades.4.lag_damper.c": 0.0})
HUB_ONLY = HAMMOND.with_(**{"lag_damper.c": 0.0})
# an elastomeric chain relaxing at 0.2 to 0.25 per rev: its four blades' internal modes are
# four nearly equal rotating-frame multipliers near 0.22 (a stiffer chain puts them at 1e-8,
# where their exponents carry rounding of order eps / |lambda|)
ELASTOMER = HAMMOND.with_(**{"lag_damper.model": "elastomeric", "lag_damper.c": (4000.0, 2000.0),
                             "lag_damper.k": (2.0e4, 1.0e4), "lag_damper.k_inf": 1.0e4})


def _match(a, b):
    """Largest distance between two sets of complex numbers, optimally paired."""
    cost = np.abs(a[:, None] - b[None, :])
    i, j = linear_sum_assignment(cost)
    return float(cost[i, j].max())


@pytest.mark.parametrize("case", [HAMMOND, ELASTOMER, NO_DAMPING.with_(omega=17.0)],
                         ids=["viscous", "elastomeric", "undamped-unstable"])
def test_rotating_frame_floquet_equals_multiblade_eigenvalues(case):
    import scipy.linalg

    from floquet_blade.rotor.multiblade import to_multiblade

    mb = fb.multiblade(case)
    assert mb.method == "eigenvalues"
    sys = fb.build_rotor(case)
    fl = fb.floquet(sys, rtol=1e-12)
    assert fl.status == 0
    # exponents per rev, equal modulo i (the transform is 2 pi periodic): compare them as
    # multipliers' logarithms wrapped to one strip
    AF = to_multiblade(sys.sample(np.array([0.0])), np.array([0.0]), sys.layout)[0]
    s_mbc, yl, xr = scipy.linalg.eig(AF, left=True, right=True)
    # eigenvalue condition numbers 1 / |y^H x|: the elastomer's four nearly equal internal
    # relaxation modes (one per blade, weakly coupled) are a near-defective cluster whose
    # members move by kappa times the relative error of A or [Q] (1e-12 asked)
    kappa = 1.0 / np.abs(np.einsum("ij,ij->j", yl.conj(), xr))
    kappa *= np.linalg.norm(yl, axis=0) * np.linalg.norm(xr, axis=0)
    wrap = lambda s: s.real + 1j * (np.mod(s.imag + 0.5, 1.0) - 0.5)  # noqa: E731
    s_rot = wrap(np.log(fl.multipliers.astype(complex)) / (2 * np.pi))
    s_ref = wrap(s_mbc)
    cost = np.abs(s_ref[:, None] - s_rot[None, :])
    i, j = linear_sum_assignment(cost)
    tol = 1e-8 + kappa[i] * 1e-10 * np.max(np.abs(s_mbc))
    assert np.all(cost[i, j] < tol)
    assert np.sum(kappa < 10) >= 8           # most are well conditioned: held to 1e-8
    assert _match(mb.exponents, s_mbc) < 1e-12 * np.max(np.abs(s_mbc)) * np.max(kappa)


def test_hub_fixed_gives_the_isolated_blade_lag_frequency():
    # lag hinge offset, first moment and a parallel spring (hydraulic k): every term of
    # nu^2 = e S_b / I_b + k / (I_b Omega^2) is non-zero; no damping
    case = HAMMOND.with_(**{"lag_damper.model": "hydraulic", "lag_damper.c": 0.0,
                            "lag_damper.k": 3.0e5}, c_x=0.0, c_y=0.0)
    om = case.rotor.omega
    nu = math.sqrt(0.3048 * 289.1 / 1084.7 + 3.0e5 / (1084.7 * om ** 2))
    assert lag_frequency(case) == pytest.approx(nu, rel=1e-14)
    # collective and differential lag never move the hub: exactly nu, whatever the hub
    res = fb.multiblade(case)
    f = sorted(m.exponent.imag for m in res.modes if "collective" in m.name
               or "differential" in m.name)
    assert f == pytest.approx([nu, nu], rel=1e-12)
    # a hub of (almost) infinite mass: the cyclic modes at (1 -+ nu)/rev, the coupling
    # being of order N S_b^2 / (I_b M) = 1e-7 here
    stiff = fb.multiblade(case.with_(m_x=1e12, m_y=1e12))
    lag = sorted(m.exponent.imag for m in stiff.modes if "hub" not in m.name)
    assert lag == pytest.approx(sorted([nu, nu, 1 - nu, 1 + nu]), abs=1e-6)


def _boundaries(case, lo, hi, n=41):
    """Rotor speeds (rad/s) in [lo, hi] where the largest real part crosses zero."""
    f = lambda w: fb.multiblade(case.with_(omega=w)).max_real - 1e-7 * w  # noqa: E731
    w = np.linspace(lo, hi, n)
    v = np.array([f(x) for x in w])
    out = []
    for i in np.flatnonzero(np.sign(v[:-1]) != np.sign(v[1:])):
        out.append(brentq(f, w[i], w[i + 1], xtol=1e-12, rtol=1e-13))
    return out


def test_undamped_isotropic_boundaries_are_coleman_and_feingolds():
    iso = NO_DAMPING.with_(m_y=NO_DAMPING.hub.m_x)
    closed = fb.coleman_boundaries(iso)
    assert len(closed) == 1
    lo, hi = closed[0]
    computed = _boundaries(iso, 8.0, 30.0)
    assert len(computed) == 2
    # the real part grows like sqrt(Omega - Omega_c) from a double root: a 1e-7 threshold
    # moves a boundary by ~1e-14 relative; the eigenvalues near the double root carry
    # sqrt(eps) ~ 1e-8 errors in Re s, i.e. 1e-16 in Omega_c
    assert computed[0] == pytest.approx(lo, rel=1e-7)
    assert computed[1] == pytest.approx(hi, rel=1e-7)
    # and the instability sits where the regressive lag (1 - nu) Omega meets the hub mode
    nu = lag_frequency(iso)
    wh = math.sqrt(iso.hub.k_x / (iso.hub.m_x + 4 * 94.9))
    assert lo < wh / (1 - nu) < hi


def test_deutsch_criterion_against_the_computed_boundary():
    # weak coupling (blade scaled by 0.03) and balanced light damping: the criterion's
    # range of validity; its error is of order (q / w_h)^2 (q the coupling rate)
    s = 0.03
    iso = HAMMOND.with_(m_y=HAMMOND.hub.m_x, **{"blade.S_b": 289.1 * s, "blade.I_b": 1084.7 * s,
                                                "blade.m_b": 94.9 * s})
    I, S, M = 1084.7 * s, 289.1 * s, 8026.6 + 4 * 94.9 * s
    nu = math.sqrt(0.3048 * 289.1 / 1084.7)
    wh = math.sqrt(1240481.8 / M)
    Om = wh / (1 - nu)
    q = math.sqrt(4 * S ** 2 * wh ** 3 / (8 * I * M * nu * Om))
    cz = 2 * I * q
    crit = fb.deutsch_criterion(iso)

    def worst(ch):
        cc = iso.with_(c_x=ch, c_y=ch, **{"lag_damper.c": cz})
        f = lambda w: -fb.multiblade(cc, omega=w).max_real  # noqa: E731
        ws = np.linspace(0.95 * Om, 1.05 * Om, 21)
        i = int(np.argmin([f(w) for w in ws]))
        r = minimize_scalar(f, method="bounded", bounds=(ws[max(i - 1, 0)], ws[min(i + 1, 20)]),
                            options={"xatol": 1e-9})
        return -r.fun

    ch = brentq(worst, 0.5 * crit / cz, 2 * crit / cz, xtol=1e-8, rtol=1e-10)
    assert ch * cz / crit == pytest.approx(1.0, abs=2 * (q / wh) ** 2)
    assert abs(ch * cz / crit - 1) > 0.05 * (q / wh) ** 2  # an approximation, not exact


OMEGA = np.linspace(4.0, 60.0, 57)


def test_hammond_no_damping_two_ranges():
    d = fb.coleman(NO_DAMPING, OMEGA)
    rng = d.unstable_ranges()
    # the regressive lag meets the x hub mode (w_x = 12.15 rad/s) and the y hub mode
    # (w_y = 18.40 rad/s) at Omega = w / (1 - nu): 17.0 and 25.7 rad/s
    nu = lag_frequency(NO_DAMPING)
    for m in (NO_DAMPING.hub.m_x, NO_DAMPING.hub.m_y):
        w = math.sqrt(1240481.8 / (m + 4 * 94.9))
        assert any(a < w / (1 - nu) < b for a, b in rng)
    assert len(rng) == 2


def test_hammond_all_dampers_stable_everywhere():
    d = fb.coleman(HAMMOND, OMEGA)
    assert d.unstable_ranges() == []
    assert np.all(d.max_real < 0)


def test_hammond_one_damper_inoperative_needs_floquet():
    res = fb.multiblade(ONE_OFF.with_(omega=26.0))
    assert res.method == "floquet" and res.period == pytest.approx(2 * np.pi)
    assert res.floquet.status == 0
    # the same multipliers as the rotating-frame system's
    rot = fb.floquet(fb.build_rotor(ONE_OFF.with_(omega=26.0)), rtol=1e-11)
    assert _match(rot.multipliers, res.floquet.multipliers) < 1e-8
    assert not res.is_stable
    rng = fb.coleman(ONE_OFF, OMEGA[::2]).unstable_ranges()
    assert len(rng) == 1 and rng[0][0] < 26.0 < rng[0][1]
    # all dampers on: stable there
    assert fb.multiblade(HAMMOND.with_(omega=26.0)).is_stable


def test_hub_damping_alone_destabilizes_the_regressive_lag_everywhere():
    # damping in the fixed frame acting on the regressive lag mode (whose fixed-frame
    # energy is negative below Omega) drives it unstable at every rotor speed
    d = fb.coleman(HUB_ONLY, OMEGA)
    assert np.all(d.max_real > 0)
    for r in d.results[::8]:
        worst = max(r.modes, key=lambda m: m.decay)
        assert worst.name == "regressive lag"
    # the same rotor with no damping at all is neutral outside Coleman's ranges
    assert fb.multiblade(NO_DAMPING.with_(omega=8.0)).is_stable


def test_modes_are_named_and_share_hub_and_blades():
    res = fb.multiblade(HAMMOND.with_(omega=21.0))
    names = [m.name for m in res.modes]
    for n in ("collective lag", "differential lag", "hub x", "regressive lag", "progressive lag"):
        assert n in names
    for m in res.modes:
        assert m.hub + m.blades == pytest.approx(1.0)
    assert "hub x" in res.table()
    res.plot()
    fb.coleman(HAMMOND, [15.0, 20.0]).plot()


# -- case data ----------------------------------------------------------------------------
def test_rigid_blade_integrated_from_a_mass_table():
    e, R, m0, m1 = 0.3, 7.0, 12.0, 6.0
    case = HAMMOND.with_(**{"rotor.radius": R, "rotor.hinge_offset": e, "blade.m_b": None,
                            "blade.S_b": None, "blade.I_b": None, "blade.mass": (m0, m1),
                            "blade.r": (e, R)})
    L = R - e
    # m(s) = m0 + (m1 - m0) s / L, s = r - e: moments in closed form
    mb = L * (m0 + m1) / 2
    Sb = L ** 2 * (m0 / 2 + (m1 - m0) / 3)
    Ib = L ** 3 * (m0 / 3 + (m1 - m0) / 4)
    assert case.rigid_blade() == pytest.approx((mb, Sb, Ib), rel=1e-13)


def test_hammond_file_round_trip(tmp_path):
    back = fb.load_case(fb.save_case(ONE_OFF, tmp_path / "h.toml"))
    assert dataclasses.replace(back, source=None) == dataclasses.replace(ONE_OFF, source=None)
    assert back.get("blades.4.lag_damper.c") == 0.0 and back.get("lag_damper.c") == 4067.5


@pytest.mark.parametrize("changes, field", [
    ({"m_x": 0.0}, "hub.m_x"),
    ({"c_y": -1.0}, "hub.c_y"),
    ({"lag_damper.c": -5.0}, "rotor.lag_damper.c"),
    ({"blades.5.lag_damper.c": 0.0}, "blades.5"),
    ({"blades.2.m_b": -1.0}, "blades.2.m_b"),
])
def test_bad_rotor_input_names_the_key(changes, field):
    with pytest.raises(CaseError) as e:
        HAMMOND.with_(**changes)
    assert e.value.field == field


def test_rotor_needs_blades_a_hub_and_lag_coordinates():
    with pytest.raises(CaseError) as e:
        fb.build_rotor(HAMMOND.with_(**{"rotor.blades": 1}))
    assert e.value.field == "rotor.blades"
    with pytest.raises(CaseError) as e:
        fb.build_rotor(dataclasses.replace(HAMMOND, hub=None))
    assert e.value.field == "hub.m_x"
    with pytest.raises(CaseError) as e:
        fb.build_rotor(fb.load_case("uniform"))
    assert e.value.field == "hub.m_x"
    # an elastic blade on a hub enters through its lag coordinates (tests/test_hub_elastic.py)
    with pytest.raises(CaseError) as e:
        fb.build_rotor(dataclasses.replace(fb.load_case("uniform"), hub=HAMMOND.hub))
    assert e.value.field == "model.lag_modes"


@pytest.mark.parametrize("edit, field", [
    (("m_y = 3283.6", ""), "hub.m_y"),
    (("I_b = 1084.7", ""), "blade.I_b"),
    (("[blades.4.lag_damper]", "[blades.7.lag_damper]"), "blades.7"),
    (("blade = \"rigid\"", ""), "rotor.radius"),
])
def test_bad_rotor_files_name_the_key(tmp_path, edit, field):
    text = open(HAMMOND.source).read() + "\n[blades.4.lag_damper]\nc = 0.0\n"
    p = tmp_path / "h.toml"
    p.write_text(text.replace(*edit))
    with pytest.raises(CaseError) as e:
        fb.load_case(p)
    assert e.value.field == field


def test_map_batch_writes_the_same_rotors_as_rebuilt_cases():
    from floquet_blade.rotor.hub import build_rotor_batch

    pts = [{"omega": w, "lag_damper.c": c, "c_x": 1e3 * w, "blades.2.lag_damper.c": 10.0 * w,
            "m_y": 3000.0 + w} for w in (10.0, 33.0) for c in (0.0, 5000.0)]
    psi = np.linspace(0, 6, 7)
    fast = build_rotor_batch(ONE_OFF, pts).A_batch(psi)
    slow = np.stack([fb.build_rotor(ONE_OFF.with_(**p)).sample(psi) for p in pts])
    assert np.array_equal(fast, slow)


@pytest.mark.parametrize("mixed", [False, True])
def test_map_batch_blade_damper_overrides_the_rotor_damper_in_any_key_order(mixed):
    # blade 2's own damper wins over the rotor's, as in the case, whichever axis comes
    # first (all points with one key order: the columns at once; mixed orders: per point)
    from floquet_blade.rotor.hub import build_rotor_batch

    pts = [{"blades.2.lag_damper.c": 10.0 * w, "omega": w, "lag_damper.c": c}
           for w in (10.0, 33.0) for c in (0.0, 5000.0)]
    if mixed:
        pts[1] = {"lag_damper.c": pts[1]["lag_damper.c"], "omega": pts[1]["omega"],
                  "blades.2.lag_damper.c": pts[1]["blades.2.lag_damper.c"]}
    psi = np.linspace(0, 6, 7)
    fast = build_rotor_batch(ONE_OFF, pts).A_batch(psi)
    slow = np.stack([fb.build_rotor(ONE_OFF.with_(**p)).sample(psi) for p in pts])
    assert np.array_equal(fast, slow)


def test_map_over_rotor_speed_and_damper():
    m = fb.stability_map(ONE_OFF, omega=[15.0, 26.0], **{"lag_damper.c": [0.0, 4067.5]},
                         progress=False)
    assert m.shape == (2, 2) and not m.failed.any()
    # per rev, as fb.floquet of the rotating-frame system
    ref = fb.floquet(fb.build_rotor(ONE_OFF.with_(omega=26.0)))
    assert m.spectral_radius[1, 1] == pytest.approx(ref.spectral_radius, rel=1e-4)
    assert not m.stable[1, 1] and m.stable[0, 1]


def test_compiled_assembly_matches_numpy(monkeypatch):
    from floquet_blade.rotor import hub

    psi = np.linspace(0, 2 * np.pi, 9)
    cases = [ONE_OFF.with_(omega=20.0), ELASTOMER.with_(**{"blades.3.lag_damper.c": (100.0, 50.0)})]
    a = [fb.build_rotor(c).sample(psi) for c in cases]
    monkeypatch.setattr(hub, "_kernel", lambda n: None)
    b = [fb.build_rotor(c).sample(psi) for c in cases]
    for x, y in zip(a, b):
        # the same formulas in another summation order: rounding only
        assert np.allclose(x, y, rtol=1e-13, atol=1e-13 * np.max(np.abs(y)))


def test_coleman_and_map_commands(tmp_path, capsys):
    from floquet_blade.cli import main

    assert main(["coleman", "hammond1974", "--omega", "20:30:3", "--set",
                 "blades.4.lag_damper.c=0", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "unstable rotor speeds:" in out and "regressive lag" in out
    assert (tmp_path / "hammond1974-coleman.png").exists()
    assert (tmp_path / "hammond1974-coleman.csv").read_text().count("\n") > 10
    assert main(["map", HAMMOND.source, "--axis", "omega=20:30:2", "--axis",
                 "lag_damper.c=0:8000:2", "--threads", "1", "--out", str(tmp_path)]) == 0
    assert "of 4 points stable" in capsys.readouterr().out
    assert main(["coleman", "hammond1974", "--set", "nonsense=1"]) == 2


def test_two_blade_rotor_uses_its_symmetry_over_half_a_rev():
    # a two-bladed rotor stays periodic in multiblade coordinates (no cyclic coordinates);
    # its blades' symmetry A(psi + pi) = P A(psi) P^-1 gives Q = (P^-1 Phi(pi))^2
    two = HAMMOND.with_(**{"rotor.blades": 2}, omega=20.0)
    res = fb.multiblade(two)
    assert res.method == "floquet" and res.period == pytest.approx(np.pi)
    rot = fb.floquet(fb.build_rotor(two), rtol=1e-11)
    assert _match(rot.multipliers, np.exp(2 * np.pi * res.exponents)) < 1e-8
    # the collective lag does not move the hub: exactly nu_zeta per rev (Im resolved)
    coll = [m for m in res.modes if m.name == "collective lag"]
    assert len(coll) == 1
    nu = lag_frequency(two.with_(**{"lag_damper.c": 0.0}))
    c = 4067.5 / (2 * 1084.7 * 20.0)          # per rev: c / (2 I_b Omega)
    assert coll[0].exponent == pytest.approx(complex(-c, math.sqrt(nu ** 2 - c ** 2)), abs=1e-8)
    # a mistuned two-bladed rotor has no such symmetry: a whole revolution
    assert fb.multiblade(two.with_(**{"blades.2.lag_damper.c": 0.0})).period == \
        pytest.approx(2 * np.pi)


def test_one_damper_inoperative_monodromy_against_solve_ivp():
    # the anisotropic rotor's [Q] by the default Magnus integrator and by scipy's DOP853
    sys = fb.build_rotor(ONE_OFF.with_(omega=26.0))
    a = fb.floquet(sys, rtol=1e-11)
    b = fb.floquet(sys, method="scipy")
    assert np.max(np.abs(a.monodromy - b.monodromy)) < 1e-8 * np.max(np.abs(b.monodromy))
    # Liouville: det Q = exp(int tr A dpsi)
    assert a.liouville_residual < 1e-10


def test_blade_analyses_of_a_rigid_rotor_case_say_what_is_missing(capsys):
    from floquet_blade.cli import main

    for f in (fb.modes, fb.build_system, fb.generalized):
        with pytest.raises(CaseError) as e:
            f(HAMMOND)
        assert e.value.field == "rotor.radius" and "build_rotor" in str(e.value)
    assert main(["floquet", "hammond1974", "--no-plot"]) == 2
    err = capsys.readouterr().err
    assert ("rotor.radius" in err or "aero" in err) and "coleman" in err


def test_stiff_elastomer_branch_on_the_rotor_is_the_viscous_damper():
    # the damper states wired into the rotor: a chain branch k_j -> inf is the viscous
    # damper c_j; the modes move by O(c w / k_j): first order in 1/k_j
    a = fb.multiblade(HAMMOND.with_(omega=24.0)).exponents
    diff = []
    for k in (1.0e9, 1.0e10):
        stiff = HAMMOND.with_(omega=24.0, **{"lag_damper.model": "elastomeric",
                                             "lag_damper.c": (4067.5,), "lag_damper.k": (k,)})
        b = fb.multiblade(stiff).exponents
        assert b.size == a.size + 4                 # one internal state per blade
        slow = b[np.abs(b) < 100]                   # the branches relax at k/(c Omega) per rev
        assert slow.size == a.size
        diff.append(_match(a, slow) / np.max(np.abs(a)))
    assert diff[1] < 1e-6
    assert diff[0] / diff[1] == pytest.approx(10.0, rel=0.02)


# -- fuselage roll and pitch ---------------------------------------------------------------
def _slow_match(case_a, case_b, omega=24.0):
    a = fb.multiblade(case_a, omega=omega).exponents
    b = fb.multiblade(case_b, omega=omega).exponents
    a = a[np.abs(a) < 50]                 # leave out the clamped translation's fast mode
    return _match(a, b) / np.max(np.abs(b)), a.size == b.size


@pytest.mark.parametrize("axis, trans", [("pitch", "x"), ("roll", "y")])
def test_fuselage_rotation_with_its_translation_clamped_is_a_hub_mode(axis, trans):
    # with the translation clamped (k -> inf) the hub moves only by height * angle: the
    # rotation is a hub of mass I / h^2, spring k / h^2, damper c / h^2 along that axis
    h, I, k, c = 2.0, 2.0e4, 3.0e6, 1.0e5
    equiv = HAMMOND.with_(**{f"m_{trans}": I / h ** 2, f"k_{trans}": k / h ** 2,
                             f"c_{trans}": c / h ** 2})
    err = []
    for clamp in (1e12, 1e13):
        rot = HAMMOND.with_(**{f"k_{trans}": clamp, "height": h, f"I_{axis}": I,
                               f"k_{axis}": k, f"c_{axis}": c})
        e, same = _slow_match(rot, equiv)
        assert same
        err.append(e)
    assert err[1] < 1e-6
    assert err[0] / err[1] == pytest.approx(10.0, rel=0.05)   # first order in 1/k_clamp


def test_fuselage_rotation_at_zero_height_is_uncoupled():
    I, k, c = 2.0e4, 3.0e6, 1.0e5
    res = fb.multiblade(HAMMOND.with_(I_roll=I, k_roll=k, c_roll=c, omega=24.0))
    roll = [m for m in res.modes if m.name == "roll"]
    assert len(roll) == 1 and roll[0].hub == pytest.approx(1.0)
    s = complex(-c / (2 * I), math.sqrt(k / I - (c / (2 * I)) ** 2))   # 1/s
    assert roll[0].exponent * 24.0 == pytest.approx(s, rel=1e-12)
    base = fb.multiblade(HAMMOND.with_(omega=24.0)).exponents
    others = np.array([x for x in res.exponents if abs(x * 24.0 - s) > 1e-6 and
                       abs(x * 24.0 - s.conjugate()) > 1e-6])
    assert _match(others, base) < 1e-12


def test_fuselage_rotations_on_an_anisotropic_rotor():
    case = ONE_OFF.with_(height=1.5, I_roll=1.5e4, k_roll=2e6, c_roll=5e4, I_pitch=4e4,
                         k_pitch=5e6, c_pitch=8e4, omega=26.0)
    sys = fb.build_rotor(case)
    assert sys.labels[4:8] == ("x_h", "y_h", "roll", "pitch") and sys.n == 16
    res = fb.multiblade(case)
    assert res.method == "floquet"
    rot = fb.floquet(sys, rtol=1e-11)
    assert _match(rot.multipliers, res.floquet.multipliers) < 1e-8


@pytest.mark.parametrize("changes, field", [({"k_roll": 1e5}, "hub.k_roll"),
                                            ({"I_pitch": -3.0}, "hub.I_pitch"),
                                            ({"height": -1.0}, "hub.height")])
def test_bad_fuselage_rotation_input(changes, field):
    with pytest.raises(CaseError) as e:
        HAMMOND.with_(**changes)
    assert e.value.field == field


def test_rotor_map_checkpoints_and_resumes(tmp_path):
    kw = dict(omega=[15.0, 26.0], progress=False, out=tmp_path, **{"lag_damper.c": [0.0, 4067.5]})
    first = fb.stability_map(ONE_OFF, **kw)
    again = fb.stability_map(ONE_OFF, **kw)            # every batch loaded from the store
    assert again.equals(first)
    back = fb.MapResult.load(first.save(tmp_path / "m.nc"))
    assert back.case() == ONE_OFF                       # (source is not compared)


# -- Deutsch's curve over a map ------------------------------------------------------------
def _weak_iso(ch=1500.0):
    # the weakly coupled isotropic rotor of the Deutsch test above, hub damping c_h both ways
    s = 0.03
    return HAMMOND.with_(m_y=HAMMOND.hub.m_x, c_x=ch, c_y=ch,
                         **{"blade.S_b": 289.1 * s, "blade.I_b": 1084.7 * s, "blade.m_b": 94.9 * s})


def test_deutsch_curve_on_a_map_is_the_criterion_and_the_boundary():
    iso = _weak_iso()
    s = 0.03
    I, S, M = 1084.7 * s, 289.1 * s, 8026.6 + 4 * 94.9 * s
    nu = math.sqrt(0.3048 * 289.1 / 1084.7)
    wh = math.sqrt(1240481.8 / M)
    Om = wh / (1 - nu)
    q = math.sqrt(4 * S ** 2 * wh ** 3 / (8 * I * M * nu * Om))
    # at the coalescence it is Deutsch's product criterion, c_zeta c_h = fb.deutsch_criterion
    at = fb.deutsch_boundary(iso, [Om])[0]
    assert at * 1500.0 / fb.deutsch_criterion(iso) == pytest.approx(1.0, rel=1e-12)
    omega = Om * np.array([0.99, 0.997, 1.0, 1.003, 1.01])
    curve = fb.deutsch_boundary(iso, omega)
    # the computed boundary: the lag damper where the least-damped mode is neutral. The
    # two-mode model errs by O((q/w_h)^2) (as in the product test) plus up to 3 |Delta|/w_h
    # from the coupling q^2 ~ w^3 taken at w_h rather than at the detuned pair's frequencies
    for w, c in zip(omega, curve):
        f = lambda cz: fb.multiblade(iso.with_(omega=w, **{"lag_damper.c": cz})).max_real  # noqa: E731,B023
        exact = brentq(f, 0.2 * c, 5 * c, rtol=1e-10)
        detune = abs((1 - nu) * w - wh) / wh
        assert c / exact == pytest.approx(1.0, abs=2 * (q / wh) ** 2 + 3 * detune)
    # the map drawn over (omega, lag_damper.c) carries exactly that curve, and its verdicts
    # agree with it away from the curve
    cs = np.array([0.5, 0.8, 1.25, 2.0]) * at
    m = fb.stability_map(iso, omega=omega, **{"lag_damper.c": cs}, progress=False)
    fig = m.plot("max_real_exponent")
    ax = fig.axes[0]
    (line,) = [ln for ln in ax.lines if ln.get_gid() == "deutsch"]
    assert np.array_equal(line.get_xdata(), omega)
    assert np.array_equal(line.get_ydata(), curve)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("Ground vibrations of helicopters" in t for t in labels)
    for i in range(len(omega)):
        for j, c in enumerate(cs):
            if c > 1.1 * curve[i]:
                assert m.stable[i, j]
            elif c < 0.9 * curve[i]:
                assert not m.stable[i, j]
    # and over (c_x, omega), the other way round: c_x such that (c_x + c_y)/2 = c_h
    cx = fb.deutsch_boundary(iso.with_(**{"lag_damper.c": 20.0}), omega, "c_x")
    cz = fb.deutsch_boundary(iso.with_(c_x=cx[1], **{"lag_damper.c": 20.0}), omega[1:2])
    assert cz[0] == pytest.approx(20.0, rel=1e-9)


def test_deutsch_curve_not_drawn_with_a_damper_inoperative():
    one_off = HAMMOND.with_(m_y=HAMMOND.hub.m_x, c_y=HAMMOND.hub.c_x,
                            **{"blades.4.lag_damper.c": 0.0})
    m = fb.stability_map(one_off, omega=[15.0, 20.0], c_x=[2e4, 5e4], progress=False)
    ax = m.plot().axes[0]
    assert not [ln for ln in ax.lines if ln.get_gid() == "deutsch"]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert any("not drawn" in t and "isotropic" in t for t in labels)
    with pytest.raises(InputError, match="isotropic"):
        fb.deutsch_boundary(one_off, [15.0])
    with pytest.raises(InputError, match="axis"):
        fb.deutsch_boundary(_weak_iso(), [15.0], "k_x")


def _maxwell_of_the_same_loss(case, w, eta):
    # one Maxwell branch with K* = c w (1/eta + i) at w: 1/K* = 1/k_1 + 1/(i w c_1)
    inv = 1.0 / (case.rotor.lag_damper.c * w * (1.0 / eta + 1j))
    return case.with_(**{"lag_damper.model": "elastomeric", "lag_damper.c": (-1 / (w * inv.imag),),
                         "lag_damper.k": (1 / inv.real,)})


def test_elastomeric_hammond_rotor_builds_and_tends_to_the_hydraulic_one():
    # the comparison of scripts/ground_resonance_dampers.py: same loss stiffness at w_ref
    w = lag_frequency(HAMMOND) * HAMMOND.rotor.omega
    e = _maxwell_of_the_same_loss(HAMMOND, w, 0.5)
    K = complex(fb.damper(e).complex_stiffness(w))
    assert K.imag == pytest.approx(4067.5 * w, rel=1e-12)
    assert K.real == pytest.approx(2 * 4067.5 * w, rel=1e-12)
    rotor = fb.build_rotor(e)
    assert rotor.n == 12 + 4                        # 4 blades + 2 hub coords, twice; 4 branches
    assert [lab for lab in rotor.labels if lab.startswith("a1_")] == ["a1_1", "a1_2", "a1_3", "a1_4"]
    # eta -> inf at fixed loss c w is k_1 -> inf with c_1 -> c (K' = c w / eta -> 0): the
    # hydraulic damper. The branch departs from it by O(w c / k_1) = O(1/eta), so the
    # least-damped exponent converges at first order in 1/eta
    ref = fb.multiblade(HAMMOND).max_real
    err = [abs(fb.multiblade(_maxwell_of_the_same_loss(HAMMOND, w, eta)).max_real - ref)
           for eta in (1e3, 1e4)]
    assert err[1] < 1e-3 * abs(ref)
    assert err[0] / err[1] == pytest.approx(10.0, rel=0.05)
