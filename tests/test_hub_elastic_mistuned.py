"""A mistuned rotor of elastic blades on the hub (``[blades.K]`` structural keys) against
independent truth: the tuned rotor a common change makes, each blade's own tuned case,
the isolated blades on a fixed hub, an independent assembly with Liouville's formula, the
multiblade identity, and the rigid mistuned rotor (exactly, and as the stiff-blade limit)."""

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.case.rotor_tables import blade_case
from floquet_blade.errors import CaseError
from floquet_blade.rotor import hub_elastic
from floquet_blade.rotor.hub import build_rotor_batch
from floquet_blade.rotor.hub_elastic import (build_elastic_rotor, elastic_blades,
                                             elastic_lag_frequencies)
from rounding import eig_rtol
from test_hub_elastic import FULL, HAMMOND, HE, _as_elastic, _independent_A, _match, _moments, _wrap

# every blade different, each through another key: a stiffer (tapered) blade 2, a 5 %
# heavier blade 3 (every mass), a tip weight and a stiffer lag hinge spring on blade 4
MISTUNED = {"blades.2.EI_lag": (1.2e6, 8.0e5, 4.0e5), "blades.3.mass_scale": 1.05,
            "blades.4.tip_mass": 6.0, "blades.4.lag_spring": 4.0e4}


def _own_case(base, k, changes):
    """Blade ``k``'s properties written into ``[blade]`` / ``[rotor]`` of the tuned case
    (the independent route: no override machinery), from the ``blades.k.*`` changes."""
    mine = {key.split(".", 2)[2]: v for key, v in changes.items()
            if key.startswith(f"blades.{k}.")}
    s = mine.pop("mass_scale", None)
    out = {}
    for key, v in mine.items():
        out[("rotor." if key in ("tip_mass", "lag_spring", "lag_hinge_offset") else "blade.")
            + key] = v
    if s is not None:                    # every mass of the blade times s
        b, ro = base.blade, base.rotor
        out["blade.mass"] = tuple(x * s for x in b.mass)
        out["blade.I_theta"] = b.I_theta * s
        out["blade.I_flap"] = b.I_flap * s
        if b.point_mass:
            out["blade.point_mass"] = tuple(x * s for x in b.point_mass)
        out["rotor.tip_mass"] = ro.tip_mass * s
        out["rotor.tip_inertia"] = ro.tip_inertia * s
    return base.with_(**out)


def _fresh_blades(case):
    """The case's elastic blades with the structure cache emptied (a new FE build)."""
    hub_elastic._STRUCTURES.clear()
    return elastic_blades(case)


@pytest.mark.parametrize("change", [
    {"EI_lag": (1.2e6, 8.0e5, 4.0e5)},
    {"mass_scale": 1.05},
    {"mass": 15.0, "EI_lag": 7.0e5},                  # a scalar for a table
    {"tip_mass": 6.0, "lag_spring": 4.0e4, "lag_hinge_offset": 0.7,
     "point_mass_r": (3.0,), "point_mass": (4.0,)},
], ids=["stiffer", "heavier", "uniform", "tip-and-hinge"])
def test_one_change_on_every_blade_is_the_tuned_rotor_with_it(change):
    over = {f"blades.{k}.{key}": v for k in range(1, 5) for key, v in change.items()}
    mistuned = FULL.with_(**over)
    tuned = _own_case(FULL, 1, {f"blades.1.{k}": v for k, v in change.items()})
    a, b = _fresh_blades(mistuned), _fresh_blades(tuned)
    # the same blade four times, built twice from the same numbers: the same data
    assert all(x == b[0] for x in a) and all(x == b[0] for x in b)
    sa, sb = build_elastic_rotor(mistuned, a), build_elastic_rotor(tuned, b)
    assert sa.isotropic and sb.isotropic
    psi = np.linspace(0.0, 2 * np.pi, 9)
    assert np.array_equal(sa.sample(psi), sb.sample(psi))
    ma, mb = fb.multiblade(mistuned), fb.multiblade(tuned)
    assert ma.method == mb.method == "eigenvalues"
    assert np.array_equal(ma.exponents, mb.exponents)
    # and it is a change: the tuned rotor without it differs
    assert not np.allclose(sa.sample(psi), fb.build_rotor(FULL).sample(psi), rtol=1e-6)


def test_each_blade_is_its_own_tuned_blade_and_mass_scale_scales_its_masses():
    case = FULL.with_(**MISTUNED)
    bl = _fresh_blades(case)
    for k in range(1, 5):
        own = _fresh_blades(_own_case(FULL, k, MISTUNED))[0]
        assert bl[k - 1] == own, k
    assert bl[0] == _fresh_blades(FULL)[0]
    # blade 3, every mass times 1.05 and the stiffness unchanged: the generalized mass and
    # first moments scale with it (exactly, to rounding: the same shapes, 1.05 m), the
    # blade's mass too; the bending part of K does not, the centrifugal part does
    m0, S0, I0 = _moments(FULL)
    m3, S3, I3 = _moments(_own_case(FULL, 3, MISTUNED))
    assert (m3 / m0, S3 / S0, I3 / I0) == pytest.approx((1.05,) * 3, rel=1e-12)
    assert bl[2].m_blade == pytest.approx(1.05 * bl[0].m_blade, rel=1e-12)
    assert np.array_equal(case.get("blades.3.mass"), tuple(x * 1.05 for x in FULL.blade.mass))
    assert case.get("blades.3.mass_scale") == 1.05 and case.get("blades.1.mass_scale") == 1.0
    assert case.get("blades.2.EI_lag") == (1.2e6, 8.0e5, 4.0e5) and case.get("blades.1.EI_lag") \
        == FULL.blade.EI_lag
    assert case.get("blades.4.tip_mass") == 6.0
    # blade_case: blade k alone, with its damper
    one = blade_case(case.with_(**{"blades.4.lag_damper.c": 0.0}), 4)
    assert one.blades == () and one.rotor.tip_mass == 6.0 and one.rotor.lag_damper.c == 0.0


def test_hub_fixed_each_blade_has_its_own_isolated_blade_lag_frequencies():
    case = FULL.with_(**MISTUNED, **{"lag_damper.c": 0.0})
    om = case.rotor.omega
    nus = []
    for k in range(1, 5):
        # blade k's isolated frequencies: the FE of the tuned case with its properties
        own = _own_case(case, k, MISTUNED)
        iso = fb.modes(own, 0, 0, 2)
        assert iso.kinds == ("lag", "lag")
        nu_fe = np.sqrt(iso.omega_squared) / om
        nu = elastic_lag_frequencies(case, k)
        # the lag-only eigenproblem against the FE's full one: its rounding bound
        # (tests/rounding.py; as tests/test_hub_elastic.py)
        M, _, K = iso.fem.matrices(case.model.formulation, omega=om)
        assert np.all(np.abs(nu / nu_fe - 1) < eig_rtol(K, M, iso.omega_squared)), k
        nus.append(nu)
    nus = np.array(nus)
    # the blades are distinct: their frequencies differ by far more than the test's bound
    assert np.min([np.max(np.abs(nus[i] - nus[j])) for i in range(4) for j in range(i)]) > 1e-4
    # a hub of (almost) infinite mass: every blade on its own, s = +-i nu_kj mod i
    fixed = case.with_(m_x=1e14, m_y=1e14)
    fl = fb.floquet(fb.build_rotor(fixed), rtol=1e-12)
    assert fl.status == 0
    mbl = sum(b.m_blade for b in elastic_blades(fixed))
    hub = np.sqrt(case.hub.k_x / (1e14 + mbl)) / om
    want = _wrap(np.concatenate([1j * nus.ravel(), -1j * nus.ravel(),
                                 1j * np.array([hub, -hub, hub, -hub])]))
    # the coupling through the hub is of order Nb S^2 / (M_jj M_hub) ~ 1e-12
    assert np.max(_match(_wrap(fl.exponents), want)) < 1e-8 * np.max(nus)


@pytest.mark.parametrize("changes", [
    MISTUNED,
    {**MISTUNED, "lag_damper.model": "elastomeric", "lag_damper.c": (4000.0, 2000.0),
     "lag_damper.k": (2.0e4, 1.0e4), "lag_damper.k_inf": 1.0e4,
     "blades.3.point_mass_r": (4.0,), "blades.3.point_mass": (8.0,),
     "blades.1.lag_hinge_offset": 0.5},
], ids=["viscous", "elastomer"])
def test_mistuned_rotor_obeys_liouville_and_multiblade_is_its_floquet(changes):
    case = FULL.with_(**changes)
    sys = fb.build_rotor(case)
    assert not sys.isotropic
    psi = np.linspace(0.0, 2 * np.pi, 64, endpoint=False)
    A = sys.sample(psi)
    Ai = np.array([_independent_A(case, p) for p in psi])
    assert np.max(np.abs(A - Ai)) < 1e-11 * np.max(np.abs(Ai))
    fl = fb.floquet(sys, rtol=1e-11)
    assert fl.status == 0
    # Liouville: the sum of the exponents is the mean trace of A (trapezoid rule on 64
    # points: exact to round-off for the trace's few harmonics), of the independent A
    tr = np.mean(np.trace(Ai, axis1=1, axis2=2))
    assert float(np.sum(fl.exponents.real)) == pytest.approx(tr, rel=1e-9, abs=1e-12)
    # no blade-shift symmetry: the multiblade system is Floquet over one revolution, with
    # the rotating frame's exponents modulo i
    mb = fb.multiblade(sys)
    assert mb.method == "floquet" and mb.period == pytest.approx(2 * np.pi)
    assert np.max(_match(_wrap(mb.exponents), _wrap(fl.exponents))) < 1e-7


def test_rigid_equivalent_blades_reproduce_the_rigid_mistuned_rotor_exactly():
    # each rigid blade as one lag coordinate equal to its lag angle (M = I_b, S = S_b,
    # dg = 1, K = Omega^2 e_l S_b + k_zeta): the elastic assembly of these per-blade data is
    # the rigid mistuned rotor's A(psi), term by term
    case = HAMMOND.with_(**{"blades.2.I_b": 1150.0, "blades.3.m_b": 101.0,
                            "blades.3.S_b": 305.0, "blades.4.mass_scale": 1.05,
                            "blades.4.lag_damper.c": 1500.0, "rotor.lag_spring": 2.0e4})
    assert case.rigid_blade(4) == pytest.approx((1.05 * 94.9, 1.05 * 289.1, 1.05 * 1084.7),
                                                rel=1e-15)
    rigid = fb.build_rotor(case)
    el = build_elastic_rotor(case, _as_elastic(case))
    assert not rigid.isotropic and not el.isotropic
    psi = np.linspace(0.0, 2 * np.pi, 13)
    Ar, Ae = rigid.sample(psi), el.sample(psi)
    assert np.max(np.abs(Ae - Ar)) < 1e-13 * np.max(np.abs(Ar))
    mr, me = fb.multiblade(rigid), fb.multiblade(el)
    assert mr.method == me.method == "floquet"
    assert np.max(_match(me.exponents, mr.exponents)) < 1e-8 * np.max(np.abs(mr.exponents))


def test_stiff_mistuned_elastic_blades_tend_to_the_rigid_mistuned_rotor():
    # the FE path end to end: one lag mode, EI_lag -> inf; blade 3 5 % heavier, blade 2
    # with a tip weight, blade 4 with its point mass moved out. The limit is the rigid rotor
    # whose blades have the m_bl, S_b, I_b of each blade's own tuned case (adaptive
    # quadrature, independent of the FE), at first order in 1 / EI_lag
    ch = {"blades.3.mass_scale": 1.05, "blades.2.tip_mass": 8.0,
          "blades.4.point_mass_r": (5.0,), "blades.4.point_mass": (5.0,)}
    rig = {}
    for k in range(1, 5):
        m, S, I = _moments(_own_case(FULL, k, ch))
        rig.update({f"blades.{k}.m_b": m, f"blades.{k}.S_b": S, f"blades.{k}.I_b": I})
    rigid = HAMMOND.with_(**rig, **{"rotor.lag_hinge_offset": 0.6, "rotor.lag_spring": 2.0e4})
    ref = fb.multiblade(rigid, rtol=1e-12)
    assert ref.method == "floquet"
    errs = []
    # EI_lag 1e8, 1e9: flexibility errors about 2e-4, 2e-5. Not stiffer: the FE's K_11 is
    # a Rayleigh quotient of bending stiffness ~ EI / h^3 that nearly cancels, its rounding
    # grows like EI (measured 2e-6 at 1e9, 4e-5 at 1e10 for blade 4, on one machine)
    for EI in (1e8, 1e9):
        c = FULL.with_(**ch, **{"model.lag_modes": 1, "blade.EI_lag": EI})
        got = fb.multiblade(c, rtol=1e-12)
        errs.append(np.max(_match(got.exponents, ref.exponents)) / np.max(np.abs(ref.exponents)))
    # a factor 10 per decade (first order), far above both Floquet analyses' 1e-12
    assert errs[1] < errs[0] / 5 and errs[1] < 1e-4


def test_a_map_batch_of_mistuned_rotors_is_the_rebuilt_rotors():
    base = HE.with_(**{"blades.4.mass_scale": 1.05})
    pts = [{"omega": 17.0}, {"blades.4.mass_scale": 1.1, "blades.2.EI_lag": 7.0e5},
           {"blades.4.lag_damper.c": 0.0}, {}]
    psi = np.linspace(0.0, 6.0, 7)
    batch = build_rotor_batch(base, pts)
    slow = np.stack([fb.build_rotor(base.with_(**p)).sample(psi) for p in pts])
    assert np.array_equal(batch.A_batch(psi), slow)


def test_mistuned_case_file_round_trip(tmp_path):
    case = HE.with_(**MISTUNED, **{"blades.1.lag_damper.c": 0.0})
    p = fb.save_case(case, tmp_path / "m.toml")
    text = p.read_text()
    assert "[blades.3]" in text and "mass_scale" in text
    back = fb.load_case(p)
    assert back.blades == case.blades
    assert np.array_equal(fb.build_rotor(back).sample(np.array([0.4])),
                          fb.build_rotor(case).sample(np.array([0.4])))


@pytest.mark.parametrize("case, changes, field", [
    (HE, {"blades.3.EI_lgg": 7.0e5}, "blades.3.EI_lgg"),           # no such key
    (HE, {"blades.3.mass": (7.0, 24.0)}, "blades.3.mass"),        # 2 values, 3 stations
    (HE, {"blades.3.EI_lag": -1.0}, "blades.3.EI_lag"),
    (HE, {"blades.3.EI_lag": None}, "blades.3.EI_lag"),           # no lag modes left
    (HE, {"blades.3.radius": 7.0}, "blades.3.radius"),            # the whole rotor's
    (HE, {"blades.3.omega": 7.0}, "blades.3.omega"),
    (HE, {"blades.3.lag_hinge_offset": 6.5}, "blades.3.lag_hinge_offset"),
    (HE, {"blades.3.mass_scale": 0.0}, "blades.3.mass_scale"),
    (HE, {"blades.3.point_mass": (2.0,)}, "blades.3.point_mass"),  # no radius for it
    (HE, {"blades.3.point_mass_r": (7.0,), "blades.3.point_mass": (2.0,)},
     "blades.3.point_mass_r[0]"),                                   # off the blade
    (HE, {"blades.5.EI_lag": 7.0e5}, "blades.5"),                 # Nb = 4
    (HAMMOND, {"blades.2.EI_lag": 7.0e5}, "blades.2.EI_lag"),     # a rigid blade
    (HAMMOND, {"blades.2.tip_mass": 1.0}, "blades.2.tip_mass"),
    (HAMMOND, {"blades.2.mass_scale": -1.0}, "blades.2.mass_scale"),
])
def test_bad_per_blade_structure_names_the_key(case, changes, field):
    with pytest.raises(CaseError) as e:
        case.with_(**changes)
    assert e.value.field == field


def test_bad_per_blade_structure_in_a_file_names_the_key_and_line(tmp_path):
    base = (fb.load_case("hammond1974_elastic").source or "")
    text = open(base).read() if base else None
    assert text
    p = tmp_path / "bad.toml"
    p.write_text(text + "\n[blades.3]\nmass = [7.18, 24.15]\n")
    with pytest.raises(CaseError) as e:
        fb.load_case(p)
    assert e.value.field == "blades.3.mass" and "one value per station (3)" in str(e.value)
    assert "line" in str(e.value)
    p.write_text(text + "\n[blades.3]\nEI_lgg = 7e5\n")
    with pytest.raises(CaseError) as e:
        fb.load_case(p)
    assert e.value.field == "blades.3.EI_lgg" and "did you mean blades.3.EI_lag" in str(e.value)
    # a rigid blade's mass property on an elastic blade: named when the rotor is built
    with pytest.raises(CaseError) as e:
        fb.build_rotor(HE.with_(**{"blades.2.S_b": 300.0}))
    assert e.value.field == "blades.2.S_b" and "mass_scale" in str(e.value)


def test_rigid_blade_overrides_unchanged():
    # the rigid per-blade keys work in Case.with_ and get (blades.K.m_b used to fail there)
    case = HAMMOND.with_(**{"blades.4.m_b": 100.0, "blades.2.I_b": 1200.0})
    assert case.rigid_blade(4) == (100.0, 289.1, 1084.7)
    assert case.get("blades.2.I_b") == 1200.0 and case.get("blades.1.I_b") == 1084.7
    assert not fb.build_rotor(case).isotropic


def test_implausible_per_blade_values_are_warned_with_the_blade_key(tmp_path):
    # a per cent for a factor, and a blade's mass table in g/m: warnings naming blades.K.key
    from floquet_blade.case import plausibility
    from floquet_blade.errors import PlausibilityWarning

    f = plausibility.findings(HE.with_(**{"blades.3.mass_scale": 105.0}))
    assert [x.key for x in f] == ["blades.3.mass_scale"] and "per cent" in f[0].hint
    heavy = tuple(1e3 * m for m in HE.blade.mass)
    f = plausibility.findings(HE.with_(**{"blades.2.mass": heavy}))
    assert [x.key for x in f] == ["blades.2.mass"] and "g/m" in f[0].hint
    assert plausibility.findings(HE.with_(**MISTUNED)) == []
    text = open(HE.source).read() + "\n[blades.4]\nmass_scale = 105\n"
    p = tmp_path / "pc.toml"
    p.write_text(text)
    with pytest.warns(PlausibilityWarning, match="blades.4.mass_scale = 105"):
        fb.load_case(p)
    with pytest.warns(PlausibilityWarning, match="1 of 3 values of the axis blades.4.mass_scale"):
        assert plausibility.check_axis(HE, "blades.4.mass_scale", [1.0, 1.05, 105.0]) == [105.0]
