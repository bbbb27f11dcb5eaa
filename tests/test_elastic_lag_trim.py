"""Thrust trim on ``flight.C_T`` of the elastic blade in flap, lag and torsion (docs/lag.md
section 12) against independent truth.

- hover: the inflow is momentum theory's ``lambda = sqrt(C_T / 2)`` exactly, and the trimmed
  collective is blade-element theory's closed form ``C_T = sigma a / 2 int_{x0}^{B}
  ((theta_0 + t_0) x^2 + t_1 x^3 - lambda x) dx`` (linear twist ``t_0 + t_1 x``, root cutout
  ``x0``, tip loss ``B``), written out here. In the elastic model's hover thrust the section
  sees ``U_T = Omega r``, ``U_P = lambda Omega R`` and the pitch ``theta_0 + twist +
  theta_el(r)``: the coning and the steady lag are left out of the thrust (higher order,
  docs/lag.md), so without torsion coordinates the closed form is exact (to the trim
  tolerance, 1e-12 on C_T ~ 5e-3, and rounding); with a torsion mode the closed form gains
  the elastic twist ``theta_el(r) = th(r) . q0`` (the structure's own twist shapes,
  integrated here by Gauss-Legendre on each element: exact for its polynomials);
- the stiff blade hinged on the axis is the rigid flap-lag blade (fb.equilibrium, an
  independent model with exact nonlinear kinematics and its own collective trim at the same
  momentum inflow): halving (theta, lambda, c_d0) -> (s, s, s^2) through the target
  (C_T -> s^2 C_T), the collectives' difference falls at least like eps^3 (ratio 8; the
  flap equation is kept to O(eps), the thrust's left-out coning terms are O(eps^3)), in
  hover and at mu = 0.2;
- an unreachable thrust (a collective beyond max_pitch) is an EquilibriumError naming
  flight.C_T; analysing a C_T case names the trimmed operating point.
"""

import math

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.case.data import Aero, BladeProperties, Case, Flight, ModelSettings, Rotor
from floquet_blade.errors import CaseError
from floquet_blade.rotor.elastic_lag import elastic_lag_equilibrium
from floquet_blade.rotor.equilibrium_solvers import EquilibriumError
from floquet_blade.rotor.flap_lag_case import flap_lag_from_case

from test_elastic_lag_system import OM, rigid_like

R, E, CUT, B, CHORD, NB, A = 6.0, 0.3, 0.9, 0.96, 0.35, 4, 5.7
TW_E, TW_R = 0.05, -0.09            # built-in twist at the hinge and the tip (rad)


def bem_case(C_T=0.006, torsion_modes=0, mu=0.0):
    """An elastic hinged blade with hinge offset, root cutout, tip loss, linear twist and
    a lag spring; stiffnesses with EI_lag != EI so that the collective couples flap and lag
    in the structure."""
    return Case(name="bem",
                rotor=Rotor(radius=R, hinge_offset=E, omega=OM, root="hinged",
                            lag_spring=4.0e4, blades=NB),
                blade=BladeProperties(mass=8.0, EI=3.0e5, EI_lag=2.0e6, GJ=2.0e4,
                                      I_theta=0.05, chord=CHORD, root_cutout=CUT,
                                      r=(E, R), twist=(TW_E, TW_R)),
                aero=Aero(rho=1.2, lift_slope=A, kappa=0.45, x_ea=0.3, c_d0=0.01,
                          tip_loss=B, noncirculatory=False),
                flight=Flight(mu=mu, theta_0=0.1, C_T=C_T),
                model=ModelSettings(elements=12, bending_modes=2, torsion_modes=torsion_modes,
                                    lag_modes=1))


def closed_form_theta(C_T, lam, mean_elastic_twist=0.0):
    """theta_0 from C_T = sigma a / 2 int_{x0}^{B} ((theta_0 + t0 + th_el) x^2 + t1 x^3
    - lambda x) dx, th_el entering through its x^2-weighted integral."""
    sigma = NB * CHORD / (math.pi * R)
    t1 = (TW_R - TW_E) * R / (R - E)
    t0 = TW_E - t1 * E / R
    x0 = CUT / R
    i2, i3, i1 = ((B ** k - x0 ** k) / k for k in (3, 4, 2))
    return (2 * C_T / (sigma * A) - t1 * i3 + lam * i1 - mean_elastic_twist) / i2 - t0


def elastic_twist_integral(eq):
    """int_{x0}^{B} th_el(x) x^2 dx with th_el = th(r) . q0 of the operating structure:
    Gauss-Legendre (8 points) between the FE nodes, exact for the element polynomials."""
    gs = fb.generalized(eq.operating_case)
    r0, r1 = CUT, B * R
    br = np.unique(np.concatenate([[r0, r1], gs.fem.nodes[(gs.fem.nodes > r0)
                                                          & (gs.fem.nodes < r1)]]))
    xg, wg = np.polynomial.legendre.leggauss(8)
    a, b = br[:-1, None], br[1:, None]
    r = (0.5 * (b - a) * xg + 0.5 * (a + b)).ravel()
    w = (0.5 * (b - a) * wg).ravel()
    _, _, th = gs.shapes(r)
    th_el = eq.q0 @ th
    return float(np.sum(w * th_el * (r / R) ** 2)) / R


def test_hover_trim_is_momentum_and_blade_element_theory():
    eq = elastic_lag_equilibrium(bem_case())
    assert eq.C_T_target == 0.006 and eq.inflow_source == "momentum (C_T target)"
    assert abs(eq.C_T - 0.006) <= 1e-12 and eq.trim_residual <= 1e-12
    assert eq.inflow == pytest.approx(math.sqrt(0.006 / 2), rel=1e-15)
    # no torsion coordinates: no elastic twist, the closed form is exact
    assert eq.theta_0 == pytest.approx(closed_form_theta(0.006, eq.inflow), rel=1e-9)
    # the record: each iterate's collective and thrust; the last is the result
    assert eq.trim_iterations == len(eq.trim_history) >= 2
    assert eq.trim_history[-1] == (eq.theta_0, eq.C_T)
    # the operating point reproduces the thrust at the trimmed collective, inflow given
    again = elastic_lag_equilibrium(eq.operating_case)
    assert again.inflow_source == "flight.inflow"
    assert again.C_T == pytest.approx(0.006, rel=1e-10)
    np.testing.assert_allclose(again.q0, eq.q0, rtol=1e-10, atol=1e-14)
    text = eq.table()
    assert "trim: theta_0" in text and "equilibrium solves" in text


def test_hover_trim_with_elastic_twist_is_the_closed_form_with_that_twist():
    """A torsion mode loaded by the lift about an aft elastic axis (x_ea = 0.3, kappa =
    0.45): the elastic twist shifts the collective by its x^2-weighted mean over the
    lifting span, which the closed form then carries."""
    eq = elastic_lag_equilibrium(bem_case(torsion_modes=1))
    assert abs(eq.C_T - 0.006) <= 1e-12
    J = elastic_twist_integral(eq)
    plain = closed_form_theta(0.006, eq.inflow)
    full = closed_form_theta(0.006, eq.inflow, J)
    assert eq.theta_0 == pytest.approx(full, rel=1e-9)
    # the elastic twist matters here: the plain closed form is off by far more
    assert abs(plain - eq.theta_0) > 1e3 * abs(full - eq.theta_0)
    assert abs(plain - eq.theta_0) > 1e-4


def _rigid_trim(case, target):
    gs = fb.generalized(case)
    nu = np.sqrt(gs.omega_squared) / OM
    blade, flight, _, _ = flap_lag_from_case(case, nu_zeta=float(nu[1]))
    # the rigid flapping shape w = r is an exact mode of the hinged uniform blade
    blade = blade.with_(nu_beta=max(1.0, float(nu[0])))
    return fb.equilibrium(blade, flight, C_T=target)


@pytest.mark.parametrize("mu", [0.0, 0.2], ids=["hover", "mu0.2"])
def test_stiff_blade_trim_approaches_the_rigid_blade_at_the_ordering_rate(mu):
    diffs = []
    for s in (1.0, 0.5, 0.25):
        target = 0.005 * s * s
        case = rigid_like(0.2 * s, 0.0, 0.01 * s * s, EI=1e10).with_(
            **{"flight.inflow": None, "flight.C_T": target, "rotor.blades": 4, "mu": mu})
        eq = elastic_lag_equilibrium(case)
        assert abs(eq.C_T - target) <= 1e-12
        # Glauert's momentum inflow of the target, the rigid blade's formula
        assert 2 * eq.inflow * math.hypot(mu, eq.inflow) == pytest.approx(target, rel=1e-12)
        if mu > 0:
            assert not eq.hover and eq.interpolation_error < 1e-6
        rig = _rigid_trim(eq.operating_case, target)
        assert rig.flight.inflow == pytest.approx(eq.inflow, rel=1e-12)
        diffs.append(abs(eq.theta_0 - rig.flight.theta_0))
        if s == 1.0:
            assert diffs[0] < 5e-3 * rig.flight.theta_0
    diffs = np.array(diffs)
    assert np.all(diffs[:-1] / diffs[1:] > 6.0), diffs


def test_forward_flight_trim_reaches_the_thrust_on_the_converged_equilibrium():
    """mu = 0.2 with cyclic pitch: the iteration runs on coarse collocation levels and is
    corrected on the converged one; the thrust of the converged periodic equilibrium at
    the trimmed collective (recomputed from the operating point) is the target."""
    case = bem_case(C_T=0.005, mu=0.2).with_(**{"flight.theta_1s": -0.03})
    eq = elastic_lag_equilibrium(case)
    assert not eq.hover and eq.interpolation_error < 1e-6
    assert abs(eq.C_T - 0.005) <= 1e-12
    assert 2 * eq.inflow * math.hypot(0.2, eq.inflow) == pytest.approx(0.005, rel=1e-12)
    again = elastic_lag_equilibrium(eq.operating_case)
    assert again.C_T == pytest.approx(0.005, rel=1e-9)
    t = eq.tip(np.linspace(0, 2 * np.pi, 7))
    assert t.shape == (7, 3) and np.ptp(t[:, 0]) > 0     # the tip flaps once per rev


def test_unreachable_thrust_names_flight_C_T():
    case = bem_case(C_T=0.1)        # sigma a / 6 ~ 0.07: theta_0 ~ 1.5 rad needed
    with pytest.raises(EquilibriumError) as e:
        elastic_lag_equilibrium(case)
    assert e.value.what == "flight.C_T" and "max_pitch" in str(e.value)
    with pytest.raises(EquilibriumError) as e:     # a tighter bound
        elastic_lag_equilibrium(bem_case(C_T=0.006), max_pitch=0.05)
    assert e.value.what == "flight.C_T"
    # the perturbation system is the trimmed operating point's: fb.analyze trims first
    # (bitwise the analysis of operating_case); with a structure given (built at some
    # collective) it cannot, and names the operating point to analyse instead
    eq = elastic_lag_equilibrium(bem_case())
    res = fb.analyze(eq.operating_case)
    assert res.status == 0
    direct = fb.analyze(bem_case())
    assert direct.case == eq.operating_case
    np.testing.assert_array_equal(direct.multipliers, res.multipliers)
    np.testing.assert_array_equal(fb.build_system(bem_case())(0.7),
                                  fb.build_system(eq.operating_case)(0.7))
    fz = fb.frozen_azimuth(bem_case(), psi=np.array([0.3]))
    np.testing.assert_array_equal(
        fz.roots, fb.frozen_azimuth(eq.operating_case, psi=np.array([0.3])).roots)
    with pytest.raises(CaseError) as e:
        fb.analyze(bem_case(), structure=fb.generalized(eq.operating_case))
    assert e.value.field == "flight.C_T" and "operating_case" in str(e.value)


def test_plot_and_cli_trim_of_the_elastic_case(tmp_path, capsys):
    import matplotlib

    matplotlib.use("Agg")
    from floquet_blade.cli import main

    eq = elastic_lag_equilibrium(bem_case())
    fig = eq.plot()
    assert len(fig.axes[0].lines) == 3
    rc = main(["trim", "ch34_lag", "--C_T", "0.005", "--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert rc == 0 and "lambda = 0.05 (momentum (C_T target))" in out
    assert "trim: theta_0" in out and (tmp_path / "ch34_lag-trim-mu0.png").exists()
    assert main(["trim", "ch34_lag", "--zero-flapping", "--no-plot"]) != 0
    assert "--zero-flapping" in capsys.readouterr().err


def test_map_over_the_thrust_trims_each_point():
    # a map of an elastic lag blade over flight.C_T (and the damper): each point is trimmed
    # and built on the structure of its own collective, so the map equals fb.analyze of the
    # points (which trims first) to the map's accuracy: MAP_RTOL = 1e-4 on the
    # multipliers, Re s to 1e-4 / (2 pi) = 1.6e-5
    case = bem_case()
    cts, cs = [0.005, 0.007], [0.0, 300.0]
    case = case.with_(**{"rotor.lag_damper.model": "viscous", "rotor.lag_damper.c": 0.0})
    m = fb.stability_map(case, **{"flight.C_T": cts, "rotor.lag_damper.c": cs},
                         progress=False, workers=1)
    assert m.shape == (2, 2) and np.all(m.status == "ok")
    for i, ct in enumerate(cts):
        for j, c in enumerate(cs):
            res = fb.analyze(case.with_(**{"flight.C_T": ct, "rotor.lag_damper.c": c}))
            assert res.case.flight.C_T is None and res.case.flight.theta_0 != 0.1
            assert m.max_real_exponent[i, j] == pytest.approx(
                float(res.exponents.real.max()), abs=3e-5)
    # more thrust, more collective: the points were trimmed apart
    th = [fb.elastic_lag_equilibrium(case.with_(**{"flight.C_T": ct})).theta_0 for ct in cts]
    assert th[1] > th[0] + 0.01
