"""Periodic aerodynamic matrices (docs/model.md section 4) against independent truths.

Truths used: the closed-form rigid-flap equation of docs/model.md section 4 (exact identity),
closed-form spanwise integrals of the strip loads for rigid flap / rigid pitch shapes
(polynomials integrated by numpy.polynomial, split by hand at the reversed-flow radius),
and an adaptive quadrature (scipy.integrate.quad_vec) of the strip loads written out term
by term from docs/model.md for the finite-element shapes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from numpy.polynomial import Polynomial as Poly
from scipy.integrate import quad_vec

import floquet_blade as fb
from floquet_blade.aero.strip import AeroModel, aero_coefficients, lock_number, reversed_flow_edges
from floquet_blade.case.data import Aero, BladeProperties, Case, ModelSettings, Rotor
from floquet_blade.errors import CaseError

R, OMEGA, CHORD, MASS = 8.534, 23.1, 0.4167, 9.23
RHO, A_LIFT = 1.225, 5.73


@dataclass(frozen=True)
class RigidBlade:
    """Rigid flap about a hinge at ``e`` (``h = r - e``) and optionally rigid pitch (``th = 1``)."""

    e: float
    pitch: bool = False

    @property
    def kinds(self):
        return ("bending", "torsion") if self.pitch else ("bending",)

    @property
    def labels(self):
        return ("B1", "T1") if self.pitch else ("B1",)

    def shapes(self, r):
        r = np.asarray(r, float)
        h = [r - self.e] + ([np.zeros_like(r)] if self.pitch else [])
        dh = [np.ones_like(r)] + ([np.zeros_like(r)] if self.pitch else [])
        th = [np.zeros_like(r)] + ([np.ones_like(r)] if self.pitch else [])
        return np.array(h), np.array(dh), np.array(th)


def make_case(*, e=0.0, cutout=0.0, mu=0.3, kappa=0.5, x_ea=None, reversed_flow=True,
              noncirculatory=True, tip_loss=1.0, chord=CHORD, r=None, bending=1, torsion=0):
    aero = dict(rho=RHO, lift_slope=A_LIFT, reversed_flow=reversed_flow,
                noncirculatory=noncirculatory, tip_loss=tip_loss)
    aero.update(x_ea=x_ea) if x_ea is not None else aero.update(kappa=kappa)
    return Case(
        name="test",
        rotor=Rotor(radius=R, hinge_offset=e, omega=OMEGA),
        blade=BladeProperties(mass=MASS, EI=1e5, GJ=9.75e4, I_theta=0.12, chord=chord, r=r,
                              root_cutout=cutout),
        aero=Aero(**aero),
        flight=fb.Flight(mu=mu),
        model=ModelSettings(elements=8, bending_modes=bending, torsion_modes=torsion),
    )


PSI = np.linspace(0.0, 2 * np.pi, 37)


def _centres(aero, x_ea):
    """(x_ac, x_cp_rev) by the rule of docs/model.md section 1, written out independently of
    the library: kappa sets the arms about the elastic axis, else the geometric centres."""
    if aero.kappa is not None:
        return x_ea + 0.5 - aero.kappa, x_ea + aero.kappa
    return (0.25 if aero.x_ac is None else aero.x_ac,
            0.75 if aero.x_cp_rev is None else aero.x_cp_rev)


def _switches(aero):
    """(f_am, f_nv) as 0/1: each its own key, else the ``noncirculatory`` shorthand."""
    am = aero.noncirculatory if aero.f_am is None else aero.f_am
    nv = aero.noncirculatory if aero.f_nv is None else aero.f_nv
    return float(am), float(nv)


# ---------------------------------------------------------------------------------------
# rigid-flap limit: the exact equation of docs/model.md section 4
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("mu", [0.0, 0.3, 0.8, 1.6])
def test_rigid_flap_limit_coefficients_exact(mu):
    case = make_case(mu=mu, reversed_flow=False, noncirculatory=False)
    I_b = MASS * R ** 3 / 3
    gamma = RHO * A_LIFT * CHORD * R ** 4 / I_b
    assert lock_number(case) == pytest.approx(gamma, rel=1e-12)
    M_a, C_a, K_a = AeroModel(case, RigidBlade(0.0)).matrices(psi=PSI)
    # beta'' + gamma/8 (1 + 4/3 mu sin psi) beta' + gamma/8 (4/3 mu cos psi + mu^2 sin 2psi) beta
    damping = gamma / 8 * (1 + 4 / 3 * mu * np.sin(PSI))
    stiffness = gamma / 8 * (4 / 3 * mu * np.cos(PSI) + mu ** 2 * np.sin(2 * PSI))
    np.testing.assert_allclose(C_a[:, 0, 0] / (I_b * OMEGA), damping, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(K_a[:, 0, 0] / (I_b * OMEGA ** 2), stiffness, rtol=1e-12,
                               atol=1e-12)
    assert M_a[0, 0] == 0.0


# ---------------------------------------------------------------------------------------
# reversed flow: closed-form integrals split at r* = -mu R sin psi
# ---------------------------------------------------------------------------------------
def _split_integral(poly_fwd, poly_rev, r0, r1, rstar):
    """int_{r0}^{r1} of poly_rev on r < r*, poly_fwd on r > r*."""
    rs = min(max(rstar, r0), r1)
    Pf, Pr = poly_fwd.integ(), poly_rev.integ()
    return (Pr(rs) - Pr(r0)) + (Pf(r1) - Pf(rs))


@pytest.mark.parametrize("mu,cutout,tip_loss", [(0.3, 0.0, 1.0), (0.45, 1.366, 0.97),
                                                (1.2, 0.5, 1.0)])
def test_rigid_flap_reversed_flow_closed_form(mu, cutout, tip_loss):
    """C_a, K_a of a rigid flap with |U_T| against hand-split polynomial integrals."""
    e = 0.3048
    case = make_case(e=e, cutout=cutout, mu=mu, noncirculatory=False, tip_loss=tip_loss)
    model = AeroModel(case, RigidBlade(e), panels=1)        # one panel: only the split helps
    psi = np.linspace(0, 2 * np.pi, 73)
    _, C_a, K_a = model.matrices(psi=psi)
    r0, r1 = max(e, cutout), tip_loss * R
    q = 0.5 * RHO * A_LIFT * CHORD
    for k, p in enumerate(psi):
        d = mu * R * math.sin(p)
        U = OMEGA * Poly([d, 1.0])                           # U_T(r)
        h = Poly([-e, 1.0])
        V = mu * OMEGA * R * math.cos(p)
        # C = int q |U| h^2 ; K = int q |U| V h  (w' = 1)
        c_ref = _split_integral(q * U * h * h, -q * U * h * h, r0, r1, -d)
        k_ref = _split_integral(q * U * V * h, -q * U * V * h, r0, r1, -d)
        assert C_a[k, 0, 0] == pytest.approx(c_ref, rel=1e-11, abs=1e-9)
        assert K_a[k, 0, 0] == pytest.approx(k_ref, rel=1e-11, abs=1e-9)


def test_quarter_chord_ea_forward_flow_couplings_vanish():
    """x_ea = 0.25: R11 = S11 = 0 and no circulatory moment wherever the flow is forward."""
    case = make_case(e=0.3048, cutout=1.366, mu=0.3, kappa=0.5, torsion=1)
    co = aero_coefficients(case, mu=[0.0, 0.1, 0.3, 0.6], psi=PSI, structure=RigidBlade(0.3048,
                                                                                     True))
    r0 = 1.366
    for i, mu in enumerate(co.mu):
        forward = -mu * R * np.sin(PSI) <= r0 + 1e-12      # no reversed flow on the span
        assert forward.any()
        scale = np.max(np.abs(co.P11[i]))
        np.testing.assert_allclose(co.R11[i, forward], 0.0, atol=1e-13 * scale)
        np.testing.assert_allclose(co.S11[i, forward], 0.0, atol=1e-13 * scale)
        # rigid pitch: q11 is the whole circulatory moment per unit pitch
        np.testing.assert_allclose(co.q11[i, forward], 0.0, atol=1e-13 * scale)
        if mu > 0.2:
            assert np.max(np.abs(co.R11[i, ~forward])) > 1e-6 * scale


def test_quarter_chord_ea_reversed_flow_pitch_damping_and_stiffness():
    """x_ea = 0.25: p11 only from the forward part, q11 < 0 (JA Fig. 7), vs closed forms."""
    e, cut = 0.3048, 1.366
    psi = np.radians([200.0, 240.0, 270.0, 300.0, 330.0])
    b = CHORD / 2
    q = 0.5 * RHO * A_LIFT * CHORD
    nc = math.pi * RHO * b ** 2
    for mu in (0.4, 1.3):
        case = make_case(e=e, cutout=cut, mu=mu, kappa=0.5, torsion=1)
        co = aero_coefficients(case, psi=psi, structure=RigidBlade(e, True))
        for k, p in enumerate(psi):
            d = mu * R * math.sin(p)
            U = OMEGA * Poly([d, 1.0])
            # p11 = int_{forward} nc |U| b (1/2 - a_h) with a_h = -1/2; zero where reversed
            p_ref = _split_integral(nc * b * U, 0 * U, cut, R, -d)
            # q11 = -int q |U| U e_sigma: e_+ = 0, e_- = (0.25 - 0.75) c
            q_ref = _split_integral(0 * U, -q * (-U) * U * (-0.5 * CHORD), cut, R, -d)
            assert co.p11[0, k] == pytest.approx(p_ref, rel=1e-11, abs=1e-10)
            assert co.q11[0, k] == pytest.approx(q_ref, rel=1e-11, abs=1e-10)
            if -d > cut:
                assert co.q11[0, k] < 0.0
        # the whole span reversed at psi = 270 deg for mu = 1.3 > 1: no pitch damping at all
        if mu > 1:
            assert co.p11[0, 2] == pytest.approx(0.0, abs=1e-12 * np.max(co.p11))


def test_hover_matrices_constant_in_azimuth():
    case = make_case(e=0.3048, mu=0.0, kappa=0.4, torsion=1)
    _, C_a, K_a = AeroModel(case, RigidBlade(0.3048, True)).matrices(psi=PSI)
    np.testing.assert_allclose(C_a, np.broadcast_to(C_a[0], C_a.shape), rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(K_a, np.broadcast_to(K_a[0], K_a.shape), rtol=1e-13, atol=1e-12)


# ---------------------------------------------------------------------------------------
# full matrices for the finite-element shapes, against adaptive quadrature of docs/model.md
# ---------------------------------------------------------------------------------------
def _strip_matrices_reference(case, structure, mu, psi, x_ea, kinks=()):
    """(M_a, C_a, K_a) at one azimuth by quad_vec of the docs/model.md loads, term by term.

    ``x_ea`` is a number or a function of ``r`` (a spanwise elastic axis); ``kinks`` are
    extra radii where the integrand is not smooth (split points of the quadrature)."""
    a = case.aero
    om, Rr = case.rotor.omega, case.rotor.radius
    f_am, f_nv = _switches(a)
    r0 = max(case.rotor.hinge_offset, case.blade.root_cutout)
    r1 = a.tip_loss * Rr

    def integrand(r):
        h, dh, th = (x[:, 0] for x in structure.shapes(np.array([r])))
        c = float(case.blade.at("chord", r))
        b = c / 2
        xe = float(x_ea(r)) if callable(x_ea) else x_ea
        ah = 2 * xe - 1
        U = om * (r + mu * Rr * math.sin(psi))
        sig = (1.0 if U >= 0 else -1.0) if a.reversed_flow else 1.0
        absU = abs(U) if a.reversed_flow else U
        s = (0.75 - xe) * c if sig > 0 else (0.25 - xe) * c
        x_ac, x_cp_rev = _centres(a, xe)
        e_ = (xe - x_ac) * c if sig > 0 else (xe - x_cp_rev) * c
        V = mu * om * Rr * math.cos(psi)
        qc = 0.5 * a.rho * a.lift_slope * c * absU
        am = f_am * math.pi * a.rho * b ** 2
        nv = f_nv * math.pi * a.rho * b ** 2
        # loads per unit q_j (stiffness), qdot_j (damping), qddot_j (mass)
        L_k = qc * (U * th - V * dh)
        L_c = qc * (-h + s * th) + nv * U * th
        L_m = am * (-h - b * ah * th)
        M_k = e_ * qc * (U * th - V * dh)
        M_c = e_ * qc * (-h + s * th) + nv * (-absU * b * (0.5 - sig * ah) * th)
        M_m = am * (-b * ah * h - b ** 2 * (1 / 8 + ah ** 2) * th)
        out = [np.outer(h, Lx) + np.outer(th, Mx) for Lx, Mx in
               ((L_m, M_m), (L_c, M_c), (L_k, M_k))]
        return -np.array(out)

    rstar = -mu * Rr * math.sin(psi)
    pts = sorted({x for x in list(structure.fem.nodes) + [rstar, *kinks] if r0 < x < r1})
    edges = [r0] + pts + [r1]
    total = 0.0
    for lo, hi in zip(edges[:-1], edges[1:]):
        val, _ = quad_vec(integrand, lo, hi, epsabs=1e-12, epsrel=1e-12)
        total = total + val
    return total


@pytest.fixture(scope="module")
def fe_structure():
    from floquet_blade.structure.generalized import generalized

    case = make_case(e=0.3048, cutout=1.366, bending=2, torsion=1,
                     chord=(0.45, 0.38), r=(0.3048, R))
    return case, generalized(case)


@pytest.mark.parametrize("mu,psi_deg,x_ea,switches", [
    (0.35, 250.0, 0.37, {}), (0.8, 300.0, 0.18, {}), (0.25, 60.0, 0.25, {}),
    (0.35, 250.0, 0.37, {"kappa": 0.62}), (0.8, 300.0, 0.18, {"kappa": 0.41}),
    (0.35, 250.0, 0.37, {"kappa": None}),                          # geometric 0.25 / 0.75
    (0.8, 300.0, 0.31, {"kappa": None, "x_ac": 0.22, "x_cp_rev": 0.81}),
    (0.8, 300.0, 0.18, {"reversed_flow": False, "kappa": 0.57}),
    (0.6, 270.0, 0.42, {"noncirculatory": False}),
    (0.6, 270.0, 0.42, {"f_am": False, "kappa": 0.45}),             # f_nv alone
    (0.6, 270.0, 0.42, {"f_nv": False, "kappa": 0.45}),             # f_am alone
    (0.6, 270.0, 0.42, {"noncirculatory": False, "f_nv": True}),    # shorthand, then one on
    (0.6, 230.0, 0.3, {"reversed_flow": False, "noncirculatory": False, "tip_loss": 0.97}),
])
def test_fe_shapes_against_adaptive_quadrature(fe_structure, mu, psi_deg, x_ea, switches):
    """Tapered chord, cutout, reversed flow, non-circulatory terms; any x_ea; kappa with
    the elastic axis off the quarter chord, the geometric and explicit centres; each switch
    of docs/model.md section 4 (the reference applies it term by term)."""
    case, st = fe_structure
    case = case.with_(x_ea=x_ea, **switches)
    psi = math.radians(psi_deg)
    ref = _strip_matrices_reference(case, st, mu, psi, x_ea)
    M_a, C_a, K_a = AeroModel(case, st).matrices(mu=mu, psi=np.array([psi]))
    for got, want in zip((M_a, C_a[0], K_a[0]), ref):
        scale = np.max(np.abs(want))
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-10 * scale)


@pytest.mark.parametrize("mu,psi_deg,x_ea_table,switches", [
    (0.35, 250.0, (0.15, 0.40), {}),                        # linear over the span
    (0.8, 300.0, (0.45, 0.20), {}),
    (0.8, 300.0, (0.45, 0.20), {"kappa": 0.53}),            # centres follow x_ea(r)
    (0.35, 250.0, (0.15, 0.40), {"kappa": None}),           # geometric centres
    (0.6, 230.0, (0.30, 0.18), {"reversed_flow": False, "tip_loss": 0.97}),
    (0.6, 270.0, (0.20, 0.42, 0.30), {"noncirculatory": False}),   # kink at a station
    (0.45, 200.0, (0.35, 0.25, 0.40), {}),
])
def test_spanwise_x_ea_against_adaptive_quadrature(fe_structure, mu, psi_deg, x_ea_table,
                                                   switches):
    """A spanwise elastic axis x_ea(r) (linear, or piecewise linear with a kink at a
    station): the matrices against quad_vec of docs/model.md section 4's loads with x_ea(r) put
    into a_h, s_sigma and e_sigma at every radius. Same tolerance as the scalar test (the
    4-point Gauss rule on each element is exact to degree 7; the integrands reach degree 8
    with the taper, so agreement is to round-off of a nearly exact rule, not bitwise)."""
    case, st = fe_structure
    e = case.rotor.hinge_offset
    stations = (e, R) if len(x_ea_table) == 2 else (e, 4.1, R)
    chord = tuple(float(np.interp(s, (e, R), case.blade.chord)) for s in stations)
    case = case.with_(**{"blade.r": stations, "blade.chord": chord, "blade.x_ea": x_ea_table},
                      **switches)
    assert case.aero.x_ea is None and case.spanwise_ea

    def x_of_r(r):
        return np.interp(r, stations, x_ea_table)

    psi = math.radians(psi_deg)
    ref = _strip_matrices_reference(case, st, mu, psi, x_of_r, kinks=stations)
    M_a, C_a, K_a = AeroModel(case, st).matrices(mu=mu, psi=np.array([psi]))
    for got, want in zip((M_a, C_a[0], K_a[0]), ref):
        scale = np.max(np.abs(want))
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-10 * scale)


def test_spanwise_x_ea_refuses_a_scalar_override(fe_structure):
    case, st = fe_structure
    case = case.with_(**{"blade.x_ea": (0.2, 0.3)})
    with pytest.raises(fb.InputError) as err:
        AeroModel(case, st).matrices(mu=0.3, psi=PSI, x_ea=0.25)
    assert err.value.field == "x_ea" and "blade.x_ea" in str(err.value)


def test_quadrature_converged_at_default_points(fe_structure):
    """Default Gauss points are exact for the element shapes: doubling them changes nothing."""
    case, st = fe_structure
    psi = np.linspace(0, 2 * np.pi, 25)
    m4 = AeroModel(case, st).matrices(mu=0.45, psi=psi)
    m8 = AeroModel(case, st, gauss_points=8).matrices(mu=0.45, psi=psi)
    for a, b in zip(m4, m8):
        np.testing.assert_allclose(a, b, rtol=1e-10, atol=1e-10 * np.max(np.abs(b)))


def test_kappa_sweep_reuses_quadrature(fe_structure):
    """matrices(x_ea=..., aero=...) from one model equals a model built for that case: a
    kappa (or x_ea) sweep costs one quadrature."""
    case, st = fe_structure
    model = AeroModel(case, st)
    for kappa, x_ea in ((0.3, 0.25), (0.45, 0.33), (0.6, 0.2)):
        other = case.with_(kappa=kappa, x_ea=x_ea)
        direct = AeroModel(other, st).matrices(mu=0.3, psi=PSI)
        reused = model.matrices(mu=0.3, psi=PSI, x_ea=x_ea, aero=other.aero)
        for a, b in zip(direct, reused):
            np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.max(np.abs(a)))
    # a model built with kappa refuses the data of a case without (its tables differ)
    with pytest.raises(fb.InputError):
        model.matrices(mu=0.3, psi=PSI, aero=case.with_(kappa=None).aero)


# ---------------------------------------------------------------------------------------
# edges, errors, plot
# ---------------------------------------------------------------------------------------
def test_reversed_flow_edges_are_where_the_circle_meets_the_span():
    case = make_case(e=0.3048, cutout=1.366, mu=0.4)
    edges = reversed_flow_edges(case)
    assert len(edges) == 2
    np.testing.assert_allclose(-0.4 * R * np.sin(edges), 1.366, rtol=1e-12)
    assert len(reversed_flow_edges(case, mu=1.2)) == 4       # also where it covers the tip
    assert len(reversed_flow_edges(case, mu=0.1)) == 0       # mu R < cutout
    assert len(reversed_flow_edges(case.with_(reversed_flow=False))) == 0


@pytest.mark.parametrize("kwargs,field", [
    (dict(mu=-0.1), "flight.mu"),
    (dict(kappa=1.0), "aero.kappa"),
    (dict(kappa=-0.3), "aero.kappa"),
    (dict(mu=[0.2, -0.3]), "flight.mu"),
])
def test_bad_overrides_name_the_key(kwargs, field):
    case = make_case()
    with pytest.raises(CaseError) as err:
        aero_coefficients(case, structure=RigidBlade(0.0), **kwargs)
    assert err.value.field == field


@pytest.mark.parametrize("change,field", [
    (dict(rho=0.0), "aero.rho"), (dict(lift_slope=-5.7), "aero.lift_slope"),
    (dict(x_ea=1.2), "aero.x_ea"),
])
def test_bad_aero_data_name_the_key(change, field):
    with pytest.raises(CaseError) as err:
        make_case().with_(**change)
    assert err.value.field == field


def test_empty_lifting_span_is_an_error():
    case = make_case(cutout=5.0, tip_loss=0.5)
    with pytest.raises(CaseError) as err:
        AeroModel(case, RigidBlade(0.0))
    assert err.value.field == "aero.tip_loss"


def test_named_coefficients_and_plot():
    case = make_case(e=0.3048, cutout=1.366, torsion=1)
    co = aero_coefficients(case, mu=[0.1, 0.3], psi=PSI, structure=RigidBlade(0.3048, True))
    assert co.Q11.shape == (2, PSI.size)
    np.testing.assert_array_equal(co.m11, co.K_a[:, :, 0, 1])
    np.testing.assert_array_equal(co.S11, co.C_a[:, :, 1, 0])
    fig = co.plot()
    assert isinstance(fig, matplotlib.figure.Figure)
    assert len([ax for ax in fig.axes if ax.get_visible()]) == 7
    flap_only = aero_coefficients(case, psi=PSI, structure=RigidBlade(0.3048))
    with pytest.raises(CaseError):
        flap_only.q11


def test_ch34_trends_reported_by_ja():
    """JA Figs. 5, 7 (text): with kappa = 0.5, q11 is a negative feathering spring in the
    reversed-flow region that grows with mu, and P11 varies more with azimuth as mu grows.
    Qualitative (the seed's figures are not readable numerically)."""
    case = fb.load_case("ch34")
    co = aero_coefficients(case, mu=[0.22, 0.4, 0.6, 0.8], psi=PSI)
    q_min = co.q11.min(axis=1)
    assert np.all(q_min < 0) and np.all(np.diff(q_min) < 0)
    assert np.all(co.q11 <= 1e-12 * np.abs(q_min).max())
    spread = co.P11.max(axis=1) / co.P11.min(axis=1)
    assert np.all(np.diff(spread) > 0)


# ---------------------------------------------------------------------------------------
# many azimuths in one call: closed-form integrals, r* anywhere on or off the span
# ---------------------------------------------------------------------------------------
def _rigid_closed_form(case, mu, psi, chord, x_ea, e):
    """``(C_a, K_a)`` (2 x 2) of a rigid flap ``h = r - e`` and rigid pitch ``th = 1`` at one
    azimuth: the docs/model.md section 4 loads with a linear chord ``chord`` and a linear elastic
    axis ``x_ea`` (Polynomials in ``r``), integrated exactly on each side of ``r*``."""
    a = case.aero
    r0, r1 = max(e, case.blade.root_cutout), a.tip_loss * R
    d = mu * R * math.sin(psi)
    U = OMEGA * Poly([d, 1.0])
    V = mu * OMEGA * R * math.cos(psi)
    c, b, ah = chord, chord / 2, 2 * x_ea - 1
    ncf = _switches(a)[1] * math.pi * a.rho
    one, zero = Poly([1.0]), Poly([0.0])
    shapes = [(Poly([-e, 1.0]), one, zero), (zero, zero, one)]       # (h, dh, th) per coordinate
    C, K = np.zeros((2, 2)), np.zeros((2, 2))
    for i, (hi, _, thi) in enumerate(shapes):
        for j, (hj, dhj, thj) in enumerate(shapes):
            sides = []
            for sig in ((1.0, -1.0) if a.reversed_flow else (1.0, 1.0)):
                absU = sig * U
                s_ = ((0.75 if sig > 0 else 0.25) - x_ea) * c
                x_ac, x_cp_rev = _centres(a, x_ea)
                e_ = (x_ea - (x_ac if sig > 0 else x_cp_rev)) * c
                qc = 0.5 * a.rho * a.lift_slope * c * absU
                L_k = qc * (U * thj - V * dhj)
                L_c = qc * (-hj + s_ * thj) + ncf * b ** 2 * U * thj
                M_k = e_ * L_k
                M_c = e_ * qc * (-hj + s_ * thj) - ncf * b ** 2 * absU * b * (0.5 - sig * ah) * thj
                sides.append((-(hi * L_c + thi * M_c), -(hi * L_k + thi * M_k)))
            (c_f, k_f), (c_r, k_r) = sides
            C[i, j] = _split_integral(c_f, c_r, r0, r1, -d)
            K[i, j] = _split_integral(k_f, k_r, r0, r1, -d)
    return C, K


@pytest.mark.parametrize("mu", [0.45, 1.2])
@pytest.mark.parametrize("switches", [{}, {"reversed_flow": False},
                                      {"noncirculatory": False}, {"kappa": 0.62},
                                      {"kappa": None}, {"reversed_flow": False, "kappa": 0.4}])
def test_many_azimuths_in_one_call_against_closed_form(mu, switches):
    """One call over azimuths where r* = -mu R sin psi is off the span (advancing side),
    inside a panel, on a panel break, at the span ends (the reversed-flow edges) and, for
    mu = 1.2, beyond the tip (the whole span reversed): tapered chord, spanwise x_ea(r),
    cutout and tip loss, kappa with its centres following x_ea(r) or the geometric ones,
    against the exact integrals split by hand at r*."""
    e, cut, tip = 0.3048, 1.366, 0.97
    kappa = switches.pop("kappa", 0.5)
    case = make_case(e=e, cutout=cut, tip_loss=tip, mu=mu, torsion=1, chord=(0.45, 0.38),
                     r=(e, R), **switches).with_(**{"blade.x_ea": (0.30, 0.20), "kappa": kappa})
    lin = Poly.fit((e, R), (0.0, 1.0), 1, domain=[e, R], window=[e, R]).convert()

    def linear(v0, v1):
        return v0 + (v1 - v0) * lin

    chord, x_ea = linear(0.45, 0.38), linear(0.30, 0.20)
    model = AeroModel(case, RigidBlade(e, True), panels=4)
    breaks = np.linspace(cut, tip * R, 5)
    on_break = [math.pi + math.asin(x / (mu * R)) for x in breaks if x < mu * R]
    edges = list(reversed_flow_edges(case.with_(reversed_flow=True), mu))
    psi = np.concatenate([np.linspace(0.0, 2 * np.pi, 61), on_break, edges,
                          np.random.default_rng(3).uniform(0, 2 * np.pi, 40)])
    _, C_a, K_a = model.matrices(psi=psi)
    ref = [_rigid_closed_form(case, mu, p, chord, x_ea, e) for p in psi]
    C_ref, K_ref = (np.array(x) for x in zip(*ref))
    for got, want in ((C_a, C_ref), (K_a, K_ref)):
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * np.max(np.abs(want)))
    # and the per-entry scale: each coefficient to 1e-11 of its own largest value
    for got, want in ((C_a, C_ref), (K_a, K_ref)):
        scale = np.max(np.abs(want), axis=0)
        assert np.all(np.abs(got - want) <= 1e-11 * scale + 1e-300)


# ---------------------------------------------------------------------------------------
# the two non-circulatory switches, each alone, against closed-form integrals
# ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("mu", [0.0, 0.45, 1.2])
def test_apparent_mass_alone_closed_form(mu):
    """f_am only (docs/model.md section 4): M_a = pi rho b^2 int [[h^2, b a_h h],
    [b a_h h, b^2 (1/8 + a_h^2)]] dr for a rigid flap h = r - e and rigid pitch th = 1, with
    x_ea = 0.37 (a_h = -0.26) so that every term is non-zero; C_a and K_a are those of the
    circulatory loads alone (f_am has no velocity term)."""
    e, cut, tip, x_ea = 0.3048, 1.366, 0.97, 0.37
    base = make_case(e=e, cutout=cut, tip_loss=tip, mu=mu, torsion=1, x_ea=x_ea)
    on = base.with_(noncirculatory=False, f_am=True)
    off = base.with_(noncirculatory=False)
    assert on.aero.apparent_mass and not on.aero.noncirculatory_velocity
    st = RigidBlade(e, True)
    M_on, C_on, K_on = AeroModel(on, st).matrices(psi=PSI)
    M_off, C_off, K_off = AeroModel(off, st).matrices(psi=PSI)
    b, ah = CHORD / 2, 2 * x_ea - 1
    r0, r1 = cut, tip * R
    h = Poly([-e, 1.0])
    I_hh, I_h, I_1 = ((p.integ()(r1) - p.integ()(r0)) for p in (h * h, h, Poly([1.0])))
    k = math.pi * RHO * b ** 2
    want = k * np.array([[I_hh, b * ah * I_h], [b * ah * I_h, b ** 2 * (1 / 8 + ah ** 2) * I_1]])
    np.testing.assert_allclose(M_on, want, rtol=1e-13)
    np.testing.assert_array_equal(M_off, 0.0)
    np.testing.assert_array_equal(C_on, C_off)
    np.testing.assert_array_equal(K_on, K_off)


@pytest.mark.parametrize("mu", [0.0, 0.45, 1.2])
def test_noncirculatory_velocity_terms_alone_closed_form(mu):
    """f_nv only (docs/model.md section 4): C_a gains -pi rho b^2 int U_T h dr in (h, th)
    and pi rho b^2 b int |U_T| (1/2 - sigma a_h) dr in (th, th), split by hand at
    r* = -mu R sin psi; no aerodynamic mass. x_ea = 0.37 (a_h = -0.26): every term non-zero."""
    e, cut, tip, x_ea = 0.3048, 1.366, 0.97, 0.37
    base = make_case(e=e, cutout=cut, tip_loss=tip, mu=mu, torsion=1, x_ea=x_ea)
    on = base.with_(f_am=False)                        # noncirculatory = true: f_nv on
    off = base.with_(noncirculatory=False)
    assert on.aero.noncirculatory_velocity and not on.aero.apparent_mass
    st = RigidBlade(e, True)
    M_on, C_on, K_on = AeroModel(on, st).matrices(psi=PSI)
    _, C_off, K_off = AeroModel(off, st).matrices(psi=PSI)
    np.testing.assert_array_equal(M_on, 0.0)
    np.testing.assert_array_equal(K_on, K_off)
    b, ah = CHORD / 2, 2 * x_ea - 1
    k = math.pi * RHO * b ** 2
    r0, r1 = cut, tip * R
    h = Poly([-e, 1.0])
    for j, p in enumerate(PSI):
        d = mu * R * math.sin(p)
        U = OMEGA * Poly([d, 1.0])
        want = np.zeros((2, 2))
        want[0, 1] = -k * _split_integral(U * h, U * h, r0, r1, -d)
        # |U| (1/2 - sigma a_h): forward U (1/2 - a_h), reversed -U (1/2 + a_h)
        want[1, 1] = k * b * _split_integral(U * (0.5 - ah), -U * (0.5 + ah), r0, r1, -d)
        np.testing.assert_allclose(C_on[j] - C_off[j], want, rtol=1e-11,
                                   atol=1e-12 * np.max(np.abs(C_off[j])))


# ---------------------------------------------------------------------------------------
# the quadrature nodes and the default azimuth grid
# ---------------------------------------------------------------------------------------
def test_nodes_integrate_polynomials_and_the_kink_exactly(fe_structure):
    """AeroModel.nodes: on the lifting span [r0, r1], split at r* = -mu R sin psi, so a
    polynomial of degree <= 2 G - 1 and the kinked |r - r*| are integrated exactly."""
    case, st = fe_structure
    model = AeroModel(case, st)
    G = model.gauss_points
    r0, r1 = model.r0, model.r1
    psi = np.radians([30.0, 200.0, 250.0, 270.0, 300.0])
    mu = 0.6
    r, w = model.nodes(mu, psi)
    assert r.shape == w.shape and r.shape[0] == psi.size
    # (where r* is clipped to a span end the empty piece has nodes of zero weight)
    assert np.all((r >= r0) & (r <= r1)) and np.all(w >= 0)
    for k in range(2 * G):
        want = (r1 ** (k + 1) - r0 ** (k + 1)) / (k + 1)
        np.testing.assert_allclose((w * r ** k).sum(axis=1), want, rtol=1e-13)
    rs = np.clip(-mu * R * np.sin(psi), r0, r1)
    want = ((rs - r0) ** 2 + (r1 - rs) ** 2) / 2
    np.testing.assert_allclose((w * np.abs(r - rs[:, None])).sum(axis=1), want, rtol=1e-13)


def test_aero_coefficients_default_azimuth_grid():
    """Without psi: 181 azimuths over one revolution, both ends included (the matrices at
    0 and 2 pi agree), the same values as the grid given explicitly."""
    e = 0.3048
    case = make_case(e=e, cutout=1.366, mu=0.4, torsion=1, kappa=0.6)
    co = aero_coefficients(case, structure=RigidBlade(e, True))
    np.testing.assert_array_equal(co.psi, np.linspace(0.0, 2 * np.pi, 181))
    assert co.K_a.shape == (1, 181, 2, 2)
    np.testing.assert_allclose(co.K_a[0, -1], co.K_a[0, 0], rtol=1e-12,
                               atol=1e-12 * np.max(np.abs(co.K_a)))
    given = aero_coefficients(case, psi=co.psi, structure=RigidBlade(e, True))
    np.testing.assert_array_equal(given.C_a, co.C_a)


# ---------------------------------------------------------------------------------------
# flap inertia and Lock number with every term non-zero
# ---------------------------------------------------------------------------------------
def test_flap_inertia_and_lock_number_with_offset_tip_mass_and_taper():
    """I_b = int_e^R m (r - e)^2 dr + M_tip (R - e)^2 with a hinge offset, a tip mass and a
    mass table with a kink (closed-form integrals of each linear piece), and
    gamma = rho a c(0.75 R) R^4 / I_b with a tapered chord: a sign of e, of the tip term or
    the radius of the reference chord changed gives another number."""
    from floquet_blade.aero.strip import flap_inertia

    e, tip = 0.6, 3.5
    stations, mass, chord = (e, 5.0, R), (12.0, 9.0, 8.0), (0.50, 0.45, 0.30)
    case = Case(
        name="taper",
        rotor=Rotor(radius=R, hinge_offset=e, omega=OMEGA, tip_mass=tip),
        blade=BladeProperties(mass=mass, EI=1e5, GJ=9.75e4, I_theta=0.12, chord=chord,
                              r=stations),
        aero=Aero(rho=RHO, lift_slope=A_LIFT, kappa=0.5),
    )
    I_b = tip * (R - e) ** 2
    for (a, b), (ma, mb) in zip(zip(stations, stations[1:]), zip(mass, mass[1:])):
        m = Poly([ma - (mb - ma) / (b - a) * a, (mb - ma) / (b - a)])
        P = (m * Poly([-e, 1.0]) ** 2).integ()
        I_b += P(b) - P(a)
    assert flap_inertia(case) == pytest.approx(I_b, rel=1e-13)
    c75 = chord[1] + (chord[2] - chord[1]) * (0.75 * R - stations[1]) / (R - stations[1])
    assert lock_number(case) == pytest.approx(RHO * A_LIFT * c75 * R ** 4 / I_b, rel=1e-13)
