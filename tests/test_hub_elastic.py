"""Elastic lag blades on the hub (rotor/hub_elastic.py) against independent truth: the
rigid-blade rotor it reduces to, the isolated blade's frequencies, the multiblade identity,
Coleman & Feingold's quartic for the equivalent one-mode blade, and Liouville's formula on
an independently assembled mass matrix."""

import math

import numpy as np
import pytest
import scipy.linalg
from scipy.integrate import quad
from scipy.optimize import brentq, linear_sum_assignment

import floquet_blade as fb
from floquet_blade.errors import CaseError
from floquet_blade.rotor.hub import lag_frequency, rotor_blades
from floquet_blade.rotor.hub_elastic import (ElasticBlade, build_elastic_rotor,
                                             elastic_blades, elastic_lag_frequencies)
from floquet_blade.rotor.multiblade import to_multiblade
from rounding import eig_rtol

HAMMOND = fb.load_case("hammond1974")
HE = fb.load_case("hammond1974_elastic")
# every term non-zero: lag hinge outboard of the flap hinge, lag spring, tip mass, a point
# mass, tapered mass and EI_lag, a centre of mass off the elastic axis (no pitch, so flap
# and torsion stay uncoupled from the in-plane motion)
FULL = HE.with_(**{"rotor.lag_hinge_offset": 0.6, "rotor.tip_mass": 3.0,
                   "rotor.lag_spring": 2.0e4, "blade.point_mass_r": (2.0,),
                   "blade.point_mass": (5.0,), "blade.EI_lag": (9.0e5, 6.0e5, 3.0e5),
                   "blade.x_theta": 0.02, "model.elements": 12})


def _wrap(s):
    """Exponents per rev with the imaginary part reduced to [-1/2, 1/2)."""
    return s.real + 1j * (np.mod(s.imag + 0.5, 1.0) - 0.5)


def _match(a, b):
    cost = np.abs(a[:, None] - b[None, :])
    i, j = linear_sum_assignment(cost)
    return cost[i, j]


def _as_elastic(case):
    """Each rigid blade as one lag coordinate that IS its lag angle: M = I_b, S = S_b,
    dg = 1, K = Omega^2 e_l S_b + k_zeta (the rigid blade's data of rotor.hub)."""
    om = case.rotor.omega
    out = []
    for b in rotor_blades(case):
        out.append(ElasticBlade(M=[[b.I_b]], C=[[0.0]], K=[[om ** 2 * b.e_l * b.S_b + b.k_spring]],
                                S=[b.S_b], dg=[1.0], m_blade=b.m_b, labels=("L1",), k=b.k,
                                c=b.c, branches=b.branches))
    return out


@pytest.mark.parametrize("changes", [
    {},
    {"blades.4.lag_damper.c": 0.0, "rotor.lag_spring": 3.0e4},
    {"lag_damper.model": "elastomeric", "lag_damper.c": (4000.0, 3000.0),
     "lag_damper.k": (2.0e4, 1.0e4), "lag_damper.k_inf": 1.0e4},
    {"lag_damper.model": "hydraulic", "lag_damper.k": 3.0e5, "hub.I_roll": 4000.0,
     "hub.k_roll": 2.0e6, "hub.c_roll": 1.0e4, "hub.I_pitch": 9000.0, "hub.k_pitch": 5.0e6,
     "hub.height": 1.5, "blades.2.lag_damper.c": 1000.0},
    {"k_y": 9.0e5, "m_y": 5000.0, "c_y": 4.0e4, "blades.2.mass_scale": 1.07},
], ids=["hammond", "one-off-spring", "elastomer", "roll-pitch", "anisotropic-mistuned"])
def test_one_rigid_mode_is_the_rigid_rotor_exactly(changes):
    case = HAMMOND.with_(**changes)
    rigid = fb.build_rotor(case)
    el = build_elastic_rotor(case, _as_elastic(case))
    assert el.n == rigid.n and el.isotropic == rigid.isotropic
    psi = np.linspace(0.0, 2 * np.pi, 13)
    Ar, Ae = rigid.sample(psi), el.sample(psi)
    # the same equations, operations in another order: round-off of the largest entries
    assert np.max(np.abs(Ae - Ar)) < 1e-13 * np.max(np.abs(Ar))
    # and the multiblade analysis sees the same rotor (Hammond's cases)
    mr, me = fb.multiblade(rigid), fb.multiblade(el)
    assert mr.method == me.method
    assert np.max(_match(me.exponents, mr.exponents)) < 1e-9 * np.max(np.abs(mr.exponents))
    # the same names, for the simple eigenvalues (a repeated one's eigenvectors, e.g.
    # collective and differential lag, are any basis of its eigenspace)
    def names(res, suffix=""):
        s = np.array([m.exponent for m in res.modes])
        return sorted(m.name.replace(suffix, "") for m, z in zip(res.modes, s)
                      if np.sum(np.abs(s - z) < 1e-6) == 1)
    if me.method == "eigenvalues":
        assert names(me, " L1") == names(mr)


def _moments(case):
    """m_bl, S_b, I_b of the case's blade about its lag hinge by adaptive quadrature of the
    mass table, the tip mass and the point masses (independent of the FE)."""
    b, ro = case.blade, case.rotor
    el, R = ro.e_lag, ro.radius
    m = lambda r: float(np.interp(r, b.r, b.mass))  # noqa: E731
    pts = [x for x in b.r if el < x < R]
    mbl = quad(m, ro.hinge_offset, R, points=list(b.r[1:-1]))[0] + ro.tip_mass + sum(b.point_mass or ())
    S = quad(lambda r: m(r) * (r - el), el, R, points=pts)[0] + ro.tip_mass * (R - el)
    I = quad(lambda r: m(r) * (r - el) ** 2, el, R, points=pts)[0] + ro.tip_mass * (R - el) ** 2
    for rp, mp in zip(b.point_mass_r or (), b.point_mass or ()):
        if rp > el:
            S, I = S + mp * (rp - el), I + mp * (rp - el) ** 2
    return mbl, S, I


def test_a_stiff_elastic_blade_tends_to_the_rigid_rotor():
    # the FE blade with one lag coordinate and EI_lag -> inf: its mode is the rigid rotation
    # (r - e_l), strain-free, and the rotor tends to the rigid rotor of the same m_bl, S_b,
    # I_b about the lag hinge with the error of the mode's flexibility, O(1 / EI_lag)
    mbl, S, I = _moments(FULL)
    b = elastic_blades(FULL.with_(**{"model.lag_modes": 1}))[0]
    assert b.m_blade == pytest.approx(mbl, rel=1e-12)
    rigid = HAMMOND.with_(**{"blade.m_b": mbl, "blade.S_b": S, "blade.I_b": I,
                             "rotor.lag_hinge_offset": 0.6, "rotor.lag_spring": 2.0e4})
    ref = fb.multiblade(rigid).exponents
    errs = []
    for EI in (1e9, 1e10):
        c = FULL.with_(**{"model.lag_modes": 1, "blade.EI_lag": EI})
        bl = elastic_blades(c)[0]
        # the shape's scale: a unit tip displacement, q = (R - e_l) zeta in the limit, so
        # dg -> 1 / L, S -> S_b / L, M -> I_b / L^2, K -> (Omega^2 e_l S_b + k_zeta) / L^2
        L = c.rotor.radius - c.rotor.e_lag
        errs.append([abs(bl.dg[0] * L - 1), abs(bl.S[0] * L / S - 1),
                     abs(bl.M[0, 0] * L ** 2 / I - 1),
                     abs(bl.K[0, 0] * L ** 2 / (21.0 ** 2 * 0.6 * S + 2.0e4) - 1),
                     np.max(_match(fb.multiblade(c).exponents, ref)) / np.max(np.abs(ref))])
    errs = np.array(errs)
    # first order in 1 / EI_lag (a factor 10 per decade; rounding is far below at 1e10)
    assert np.all(errs[1] < errs[0] / 5) and np.all(errs[1] < 1e-4)


def test_hub_fixed_each_blade_has_the_isolated_blade_lag_frequencies():
    case = FULL.with_(**{"lag_damper.c": 0.0})
    om = case.rotor.omega
    iso = fb.modes(case, 0, 0, 2)
    assert iso.kinds == ("lag", "lag")
    nu_fe = np.sqrt(iso.omega_squared) / om              # the FE's lag frequencies, per rev
    # the blade's lag coordinates (the lag-only eigenproblem) have them exactly: the FE's
    # full eigen solution (flap, torsion, lag) differs by its rounding (tests/rounding;
    # measured 3e-10, the bound is 2e-5 from the FE mass matrix's conditioning)
    nu = elastic_lag_frequencies(case)
    M, _, K = iso.fem.matrices(case.model.formulation, omega=om)
    assert np.all(np.abs(nu / nu_fe - 1) < eig_rtol(K, M, iso.omega_squared))
    # collective and differential lag never move the hub (Nb = 4): exactly the isolated
    # blade's frequencies whatever the hub
    res = fb.multiblade(case)
    f = sorted(m.exponent.imag for m in res.modes if "collective" in m.name
               or "differential" in m.name)
    assert f == pytest.approx(np.repeat(nu, 2), rel=1e-10)
    # a hub of (almost) infinite mass: every blade on a fixed hub, the cyclic modes at
    # nu_j -+ 1 per rev; the coupling is of order Nb S^2 / (M_jj M_hub) ~ 1e-12 here
    fixed = fb.multiblade(case.with_(m_x=1e14, m_y=1e14))
    lag = np.array(sorted(m.exponent.imag for m in fixed.modes if "hub" not in m.name))
    want = np.sort(np.concatenate([nu, nu, np.abs(1 - nu), 1 + nu]))
    assert lag == pytest.approx(want, rel=1e-8)
    # and the rotating-frame system, blade by blade: each blade's Floquet exponents are
    # +-i nu_j modulo i
    fl = fb.floquet(fb.build_rotor(case.with_(m_x=1e14, m_y=1e14)), rtol=1e-12)
    s = _wrap(fl.exponents)
    hub = np.sqrt(case.hub.k_x / (1e14 + 4 * _moments(case)[0])) / om
    want = _wrap(np.concatenate([1j * np.tile(nu, 4), -1j * np.tile(nu, 4),
                                 1j * np.array([hub, -hub, hub, -hub])]))
    assert np.max(_match(s, want)) < 1e-8 * np.max(nu)


@pytest.mark.parametrize("case", [HE, FULL, FULL.with_(**{"lag_damper.c": 0.0}, c_x=0.0, c_y=0.0,
                                                       omega=17.0)],
                         ids=["hammond-elastic", "full", "undamped"])
def test_isotropic_rotor_rotating_floquet_equals_multiblade_eigenvalues(case):
    mb = fb.multiblade(case)
    assert mb.method == "eigenvalues" and mb.variation < 1e-12
    sys = fb.build_rotor(case)
    assert sys.n == 2 * (4 * 2 + 2)
    fl = fb.floquet(sys, rtol=1e-12)
    assert fl.status == 0
    AF = to_multiblade(sys.sample(np.array([0.0])), np.array([0.0]), sys.layout)[0]
    s_mbc, yl, xr = scipy.linalg.eig(AF, left=True, right=True)
    kappa = np.linalg.norm(yl, axis=0) * np.linalg.norm(xr, axis=0) / np.abs(
        np.einsum("ij,ij->j", yl.conj(), xr))
    s_rot = _wrap(np.log(fl.multipliers.astype(complex)) / (2 * np.pi))
    cost = np.abs(_wrap(s_mbc)[:, None] - s_rot[None, :])
    i, j = linear_sum_assignment(cost)
    assert np.all(cost[i, j] < 1e-8 + kappa[i] * 1e-10 * np.max(np.abs(s_mbc)))
    assert np.sum(kappa < 10) >= 12


def _closed_form_unstable(case, omega):
    """Coleman & Feingold's quartic for the equivalent rigid blade of a one-mode elastic
    blade (I_b -> M_11, S_b -> S_1, e_l S_b Omega^2 -> K_11, exact for one mode): its
    discriminant (negative: two complex roots, unstable)."""
    c = case.with_(omega=omega)
    b = elastic_blades(c)[0]
    M = c.hub.m_x + 4 * b.m_blade
    nu2 = b.K[0, 0] / (b.M[0, 0] * omega ** 2)
    mu = 4 * b.S[0] ** 2 / (2 * b.M[0, 0] * M)
    W2 = c.hub.k_x / M / omega ** 2
    P = np.polynomial.Polynomial
    x = P([0, 1])
    r = (((x - 1) ** 2 - nu2) * (W2 - x ** 2) + mu * x ** 4).roots()
    d = np.prod([(r[i] - r[j]) ** 2 for i in range(4) for j in range(i + 1, 4)])
    return float(d.real), math.sqrt(nu2)


def test_coleman_instability_of_the_elastic_rotor_is_coleman_and_feingolds():
    # one soft elastic lag mode (lag hinge, spring, tip and point masses, tapered EI_lag):
    # nu depends on Omega through the spring and the blade's stiffness
    case = FULL.with_(**{"model.lag_modes": 1, "lag_damper.c": 0.0, "blade.EI_lag": 6.0e4},
                      c_x=0.0, c_y=0.0, m_y=FULL.hub.m_x)
    f = lambda w: fb.multiblade(case.with_(omega=w)).max_real - 1e-7 * w  # noqa: E731
    g = lambda w: _closed_form_unstable(case, w)[0]                       # noqa: E731
    w = np.linspace(8.0, 30.0, 23)
    fv, gv = np.array([f(x) for x in w]), np.array([g(x) for x in w])
    cf = [brentq(g, w[i], w[i + 1], xtol=1e-12) for i in np.flatnonzero(np.sign(gv[:-1]) != np.sign(gv[1:]))]
    comp = [brentq(f, w[i], w[i + 1], xtol=1e-12) for i in np.flatnonzero(np.sign(fv[:-1]) != np.sign(fv[1:]))]
    assert len(cf) == 2 and len(comp) == 2
    # as the rigid test: a double root, the threshold moves a boundary by ~1e-14 relative
    assert comp == pytest.approx(cf, rel=1e-7)
    # the instability sits where the regressive lag (1 - nu) Omega meets the hub mode
    lo, hi = comp
    b = elastic_blades(case)[0]
    wh = math.sqrt(case.hub.k_x / (case.hub.m_x + 4 * b.m_blade))
    cross = brentq(lambda W: (1 - _closed_form_unstable(case, W)[1]) * W - wh, lo, hi)
    assert lo < cross < hi
    # nu of the closed form is the isolated elastic blade's first lag frequency
    assert _closed_form_unstable(case, cross)[1] == pytest.approx(
        lag_frequency(case.with_(omega=cross)), rel=1e-12)


def _independent_A(case, psi):
    """``A(psi)`` assembled from the documented equations with a full mass matrix and
    ``numpy.linalg.solve`` (no Schur complement), for a hub without rotations."""
    bl = elastic_blades(case)
    nb, nl = len(bl), bl[0].n
    om = case.rotor.omega
    hub = case.hub
    N = nb * nl + 2
    na = sum(len(b.branches) for b in bl)
    n = 2 * N + na
    M = np.zeros((N, N))
    K = np.zeros((N, N))
    C = np.zeros((N, N))
    Ka = np.zeros((N, na))
    Da = np.zeros((na, n))
    mb = sum(b.m_blade for b in bl)
    M[-2, -2], M[-1, -1] = hub.m_x + mb, hub.m_y + mb
    K[-2, -2], K[-1, -1] = hub.k_x, hub.k_y
    C[-2, -2], C[-1, -1] = hub.c_x, hub.c_y
    for k, b in enumerate(bl):
        q = [i * nb + k for i in range(nl)]
        pk = psi + 2 * np.pi * k / nb
        sn, cs = math.sin(pk), math.cos(pk)
        dd = np.outer(b.dg, b.dg)
        M[np.ix_(q, q)] = b.M
        ksum = sum(kj for kj, _ in b.branches)
        K[np.ix_(q, q)] = b.K + (b.k + ksum) * dd
        C[np.ix_(q, q)] = b.C + b.c * dd
        # blade: + S (-x'' sin + y'' cos); hub x: - S.(q'' sin + 2 Om q' cos - Om^2 q sin);
        # hub y: + S.(q'' cos - 2 Om q' sin - Om^2 q cos)
        M[q, -2], M[q, -1] = -b.S * sn, b.S * cs
        M[-2, q], M[-1, q] = -b.S * sn, b.S * cs
        C[-2, q], C[-1, q] = -2 * om * b.S * cs, -2 * om * b.S * sn
        K[-2, q], K[-1, q] = om ** 2 * b.S * sn, -om ** 2 * b.S * cs
    # damper states, branch-major
    nbr = len(bl[0].branches)
    for j in range(nbr):
        for k, b in enumerate(bl):
            s = j * nb + k
            kj, cj = b.branches[j]
            q = [i * nb + k for i in range(nl)]
            Ka[q, s] = -kj * b.dg
            Da[s, q] = kj / cj * b.dg
            Da[s, 2 * N + s] = -kj / cj
    # in psi: M x'' + C/Om x' + K/Om^2 x + Ka/Om^2 a = 0, a' = Da / Om
    A = np.zeros((n, n))
    A[:N, N:2 * N] = np.eye(N)
    A[N:2 * N, :N] = -np.linalg.solve(M, K / om ** 2)
    A[N:2 * N, N:2 * N] = -np.linalg.solve(M, C / om)
    if na:
        A[N:2 * N, 2 * N:] = -np.linalg.solve(M, Ka / om ** 2)
        A[2 * N:, :] = Da / om
    return A


@pytest.mark.parametrize("changes", [
    {"blades.4.lag_damper.c": 0.0},
    {"lag_damper.model": "elastomeric", "lag_damper.c": (4000.0, 2000.0),
     "lag_damper.k": (2.0e4, 1.0e4), "lag_damper.k_inf": 1.0e4,
     "blades.3.lag_damper.c": (400.0, 200.0)},
], ids=["viscous", "elastomer"])
def test_one_damper_inoperative_is_anisotropic_and_obeys_liouville(changes):
    check_anisotropic_rotor(FULL.with_(**changes))


def check_anisotropic_rotor(case):
    """An anisotropic rotor's A(psi) equals the independent full-mass-matrix assembly, its
    Floquet exponents obey Liouville's formula and its multiblade system is Floquet over
    one revolution with the same exponents (modulo i)."""
    sys = fb.build_rotor(case)
    assert not sys.isotropic
    psi = np.linspace(0.0, 2 * np.pi, 64, endpoint=False)
    A = sys.sample(psi)
    Ai = np.array([_independent_A(case, p) for p in psi])
    assert np.max(np.abs(A - Ai)) < 1e-11 * np.max(np.abs(Ai))
    fl = fb.floquet(sys, rtol=1e-11)
    assert fl.status == 0
    # Liouville: sum of the exponents' real parts = mean trace of A over the revolution
    # (the trace is a smooth periodic function: the trapezoid rule on 64 points is exact
    # to round-off for its few harmonics), here from the independent assembly
    tr = np.mean(np.trace(Ai, axis1=1, axis2=2))
    assert float(np.sum(fl.exponents.real)) == pytest.approx(tr, rel=1e-9, abs=1e-12)
    # no blade-shift symmetry: the multiblade system stays periodic, Floquet over one
    # revolution, with the rotating frame's exponents
    mb = fb.multiblade(sys)
    assert mb.method == "floquet" and mb.period == pytest.approx(2 * np.pi)
    assert np.max(_match(_wrap(mb.exponents), _wrap(fl.exponents))) < 1e-7


def test_lag_shapes_vanish_inboard_of_the_lag_hinge():
    # between the flap hinge (0.3048 m) and the lag hinge (0.6 m) the blade is rigid in
    # the plane: v = 0 there, so the in-plane first moment is the integral outboard only
    gs = fb.generalized(FULL)
    idx = [i for i, k in enumerate(gs.kinds) if k == "lag"]
    g, dg = gs.lag_shapes([0.31, 0.45, 0.5999])
    assert np.all(g[idx] == 0.0) and np.all(dg[idx] == 0.0)
    g, dg = gs.lag_shapes([0.6])
    assert np.all(g[idx] == 0.0) and np.all(dg[idx, 0] == gs.lag_hinge_angle[idx])


def test_multiblade_layout_of_two_lag_coordinates():
    sys = fb.build_rotor(HE)
    lay = sys.layout
    assert lay.positions == [[0, 1, 2, 3], [4, 5, 6, 7]]
    assert lay.rates == [[10, 11, 12, 13], [14, 15, 16, 17]]
    assert lay.firsts == []
    psi = np.array([0.3, 1.7])
    L, _ = lay.transform(psi)
    assert np.allclose(lay.inverse(psi) @ L, np.eye(sys.n), atol=1e-14)
    labels = lay.labels(sys.labels)
    assert labels[:8] == ["L1_0", "L1_1c", "L1_1s", "L1_d", "L2_0", "L2_1c", "L2_1s", "L2_d"]
    res = fb.multiblade(HE)
    names = {m.name for m in res.modes}
    assert {"collective lag L1", "progressive lag L1", "regressive lag L1", "hub x",
            "progressive lag L2", "regressive lag L2"} <= names
    for m in res.modes:
        assert sum(m.shares.values()) == pytest.approx(1.0)


def test_two_bladed_elastic_rotor_uses_its_symmetry_with_two_coordinate_groups():
    # Nb = 2: no cyclic coordinates, the transformed system stays periodic; relabelling
    # the blades (both lag coordinates' groups permuted together) is a symmetry, so
    # fb.multiblade integrates half a revolution; the exponents are the rotating frame's
    case = HE.with_(**{"rotor.blades": 2})
    mb = fb.multiblade(case)
    assert mb.method == "floquet" and mb.period == pytest.approx(np.pi)
    fl = fb.floquet(fb.build_rotor(case), rtol=1e-11)
    assert np.max(_match(_wrap(mb.exponents), _wrap(fl.exponents))) < 1e-8


def test_bad_elastic_rotor_input_names_the_key():
    with pytest.raises(CaseError) as e:
        fb.build_rotor(HE.with_(**{"model.lag_modes": 0, "model.bending_modes": 1}))
    assert e.value.field == "model.lag_modes"
    with pytest.raises(CaseError) as e:
        fb.build_rotor(HE.with_(**{"blades.2.I_b": 1000.0}))
    assert e.value.field == "blades.2.I_b"
    # a cantilever root has no hinge angle: a damper there would silently do nothing
    with pytest.raises(CaseError) as e:
        fb.build_rotor(HE.with_(**{"rotor.root": "cantilever"}))
    assert e.value.field == "rotor.lag_damper"
    assert fb.build_rotor(HE.with_(**{"rotor.root": "cantilever", "lag_damper.c": 0.0})).n == 20
    # damper overrides keep working
    assert not fb.build_rotor(HE.with_(**{"blades.2.lag_damper.c": 100.0})).isotropic


def test_elastic_map_batch_is_the_rotors_of_rebuilt_cases():
    # a map's batch (build_rotor_batch) holds each point's rotor exactly as built alone:
    # rotor speed (a new structure), damper coefficients (the structure reused), hub keys
    from floquet_blade.rotor.hub import build_rotor_batch

    one_off = HE.with_(**{"blades.4.lag_damper.c": 0.0})
    pts = [{"omega": 17.0, "lag_damper.c": 1000.0}, {"omega": 26.0, "c_x": 1000.0},
           {"omega": 26.0, "blades.2.lag_damper.c": 50.0}, {}]
    psi = np.linspace(0.0, 6.0, 7)
    batch = build_rotor_batch(one_off, pts)
    slow = np.stack([fb.build_rotor(one_off.with_(**p)).sample(psi) for p in pts])
    assert batch.n == 20 and np.array_equal(batch.A_batch(psi), slow)


def test_elastic_rotor_map_and_coleman_command(tmp_path, capsys):
    one_off = HE.with_(**{"blades.4.lag_damper.c": 0.0})
    m = fb.stability_map(one_off, omega=[18.0, 26.0], rtol=1e-10, progress=False)
    assert not m.failed.any()
    want = [fb.multiblade(one_off.with_(omega=w)).max_real / w for w in (18.0, 26.0)]
    # per rev; both Floquet analyses (rotating frame, multiblade) asked 1e-10
    assert m.max_real_exponent == pytest.approx(want, abs=1e-9)
    from floquet_blade.cli import main

    assert main(["coleman", "hammond1974_elastic", "--omega", "15:30:4",
                 "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "unstable rotor speeds" in out
    assert (tmp_path / "hammond1974_elastic-coleman.png").exists()


def test_a_structural_case_out_of_range_gets_a_finding_not_a_traceback():
    # an elastic blade without [aero] (the rotor on its hub): the unit hints of a key out of
    # its range used to read the aerodynamic groups' rho and raise AttributeError
    from floquet_blade.case import plausibility

    case = HE.with_(**{"blade.mass": (0.0068383, 0.0229987, 0.0138169)})
    (f,) = plausibility.findings(case)
    assert f.key == "blade.mass" and "kg/m" in f.hint



@pytest.mark.parametrize("base", [FULL, HAMMOND], ids=["elastic", "rigid"])
def test_lag_frequency_counts_the_dampers_parallel_stiffness(base):
    """``fb.lag_frequency`` (the isolated blade's lag frequencies with the damper's parallel
    stiffness ``k``) against the rotor's own collective and differential lag modes, which
    never move the hub (Nb = 4): with a hydraulic damper's ``k`` and no viscous part they
    are undamped at exactly those frequencies; the spring raises them."""
    from floquet_blade.rotor.hub import lag_frequency

    case = base.with_(**{"lag_damper.model": "hydraulic", "lag_damper.c": 0.0,
                         "lag_damper.k": 6.0e4})
    res = fb.multiblade(case)
    f = sorted(m.exponent.imag for m in res.modes if "collective" in m.name
               or "differential" in m.name)
    nu = (elastic_lag_frequencies(case) if base is FULL
          else np.array([lag_frequency(case)]))
    assert f == pytest.approx(np.repeat(nu, 2), rel=1e-10)
    plain = base.with_(**{"lag_damper.c": 0.0})
    nu0 = elastic_lag_frequencies(plain) if base is FULL else np.array([lag_frequency(plain)])
    assert nu[0] > nu0[0] * (1 + 1e-3)


def test_structural_damping_of_the_lag_coordinates_reaches_the_rotor():
    """``model.damping_ratio`` (modal viscous damping of the generalized coordinates): the
    collective and differential lag modes (hub-free, Nb = 4, no lag damper) have the
    isolated blade's damped roots ``nu (-z +- i sqrt(1 - z^2))`` per rev (the lag block's
    ``M``, ``K`` are diagonal to 1e-10 of their entries, so the modal closed form holds to
    that order), and every blade's quadratic eigenvalues ``det(s^2 M + s C + K) = 0``
    exactly."""
    z = 0.03
    case = HE.with_(**{"model.damping_ratio": z, "lag_damper.c": 0.0})
    b = elastic_blades(case)[0]
    om = case.rotor.omega
    assert np.abs(b.C).max() > 0
    nu = elastic_lag_frequencies(case)
    res = fb.multiblade(case)
    s = np.array([m.exponent for m in res.modes if "collective" in m.name
                  or "differential" in m.name])
    s = s[np.argsort(s.imag)]
    want = np.repeat(nu * (-z + 1j * math.sqrt(1 - z * z)), 2)
    assert np.max(np.abs(s - want) / np.abs(want)) < 1e-8
    n = b.n
    Z, I = np.zeros((n, n)), np.eye(n)
    A = np.block([[Z, I], [-np.linalg.solve(b.M, b.K), -np.linalg.solve(b.M, b.C)]]) / om
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(lam.imag)]
    assert np.max(np.abs(np.repeat(lam, 2) - s) / np.abs(s)) < 1e-10


def test_the_damper_acts_on_every_lag_coordinate_through_its_hinge_angle():
    """The damper's moment loads each lag coordinate ``i`` by its hinge angle
    ``g_i'(e_l)``, taken here from the structure's lag shapes just outboard of the lag
    hinge (the shapes vanish inboard; their slope is linear on an element, so 1e-9 m out
    changes it by about 1e-9 relative): the rotor's collective and differential lag modes
    (hub-free, Nb = 4) are the roots of ``det(s^2 M + s (C + c g' g'^T) + K + k g' g'^T)``
    of one blade, both coordinates damped."""
    case = FULL.with_(**{"lag_damper.model": "hydraulic", "lag_damper.c": 2500.0,
                         "lag_damper.k": 3.0e4})
    gs = fb.generalized(case)
    el = case.rotor.e_lag
    lag = [i for i, k in enumerate(gs.kinds) if k == "lag"]
    dg = np.asarray(gs.lag_shapes([el + 1e-9])[1], float)[lag, 0]
    assert np.all(np.abs(dg) > 1e-3 * np.abs(dg).max())
    b = elastic_blades(case)[0]
    np.testing.assert_allclose(b.dg, dg, rtol=1e-7)
    om, n = case.rotor.omega, b.n
    Z, I = np.zeros((n, n)), np.eye(n)
    P = np.outer(dg, dg)
    A = np.block([[Z, I], [-np.linalg.solve(b.M, b.K + b.k * P),
                           -np.linalg.solve(b.M, b.C + b.c * P)]]) / om
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(lam.imag)]
    assert np.all(lam.real < -1e-4 * np.abs(lam))                 # each one damped
    res = fb.multiblade(case)
    s = np.array([m.exponent for m in res.modes if "collective" in m.name
                  or "differential" in m.name])
    s = s[np.argsort(s.imag)]
    assert np.max(np.abs(np.repeat(lam, 2) - s) / np.abs(s)) < 1e-7
