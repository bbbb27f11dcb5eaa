"""Time-domain response (fb.simulate) against closed-form solutions and Floquet multipliers."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest
from scipy.special import mathieu_a

import floquet_blade as fb


def const_system(A, period):
    A = np.asarray(A, dtype=float)
    return fb.PeriodicSystem(lambda t: A.copy(), period)


def mathieu(a, q, damping=0.0):
    """x'' + damping x' + (a - 2 q cos 2t) x = 0, period pi."""
    return fb.PeriodicSystem(
        lambda t: np.array([[0.0, 1.0], [-(a - 2 * q * np.cos(2 * t)), -damping]]), np.pi, name="Mathieu"
    )


def test_undamped_oscillator_matches_cos():
    # x'' + x = 0, x(0) = 1, x'(0) = 0: x = cos t, x' = -sin t. DOP853 at rtol 1e-10 over
    # 5 periods (global error ~ a few 1e-10): tolerance 1e-8.
    sim = fb.simulate(const_system([[0, 1], [-1, 0]], 2 * np.pi), [1.0, 0.0], periods=5, samples_per_period=32)
    assert sim.t.shape == (5 * 32 + 1,) and sim.x.shape == (161, 2)
    np.testing.assert_allclose(sim.t[-1], 10 * np.pi, rtol=1e-15)
    np.testing.assert_allclose(sim.x[:, 0], np.cos(sim.t), atol=1e-8)
    np.testing.assert_allclose(sim.x[:, 1], -np.sin(sim.t), atol=1e-8)
    assert sim.growth_per_period == pytest.approx(1.0, abs=1e-8)


def test_hover_flap_growth_is_exp_of_real_part():
    # beta'' + gamma/8 beta' + beta = 0, gamma = 12: s = -0.75 +- 0.6614i per rev, so the
    # response decays by exp(-0.75 * 2 pi) = 8.98e-3 per rev (a complex pair: order-2 fit).
    sim = fb.simulate(const_system([[0, 1], [-1, -1.5]], 2 * np.pi), [1.0, 0.0], periods=30)
    assert sim.growth_per_period == pytest.approx(np.exp(-0.75 * 2 * np.pi), rel=1e-6)
    assert sim.growth_rate == pytest.approx(-0.75, rel=1e-6)
    assert "order-2" in sim.growth_method
    # 30 revs decay by 1e-61 but the scaled integration keeps full relative accuracy
    assert sim.log_norm[-1] == pytest.approx(sim.log_norm[0] - 0.75 * 60 * np.pi, abs=0.5)


def test_no_underflow_over_a_long_decay():
    # x' = -5 x, period 1, 200 periods: |x| = exp(-1000) underflows double precision, the
    # log norm is exact to the integrator's tolerance.
    sim = fb.simulate(const_system([[-5.0]], 1.0), [1.0], periods=200, samples_per_period=4)
    assert sim.log_norm[-1] == pytest.approx(-1000.0, rel=1e-8)
    assert sim.x[-1, 0] == 0.0  # the plain state underflows, as it must
    assert sim.growth_per_period == pytest.approx(np.exp(-5.0), rel=1e-8)


def test_forced_response_matches_closed_form():
    # x' = -x + cos t: x(t) = (cos t + sin t)/2 + (x0 - 1/2) exp(-t).
    sim = fb.simulate(const_system([[-1.0]], 2 * np.pi), [2.0], periods=3, forcing=lambda t: np.array([np.cos(t)]))
    exact = 0.5 * (np.cos(sim.t) + np.sin(sim.t)) + 1.5 * np.exp(-sim.t)
    np.testing.assert_allclose(sim.x[:, 0], exact, atol=1e-9)
    assert "slope" in sim.growth_method


def test_growth_matches_floquet_spectral_radius_in_mathieu_tongue():
    # Inside the first instability tongue of the Mathieu equation (a between b1(q) and a1(q))
    # the dominant multiplier is real, > 1; the free response grows by spectral_radius per
    # period. Independent paths: solve_ivp on the trajectory vs the Floquet engine's [Q].
    q = 0.4
    a = 0.5 * (mathieu_a(1, q) + 1.0)  # between b1 < 1 < a1 for small q: inside the tongue
    sys = mathieu(a, q, damping=0.02)
    res = fb.floquet(sys)
    assert res.spectral_radius > 1.1
    sim = fb.simulate(sys, [1.0, 0.3], periods=24)
    assert sim.growth_per_period == pytest.approx(res.spectral_radius, rel=1e-7)


def test_growth_matches_spectral_radius_for_a_complex_pair():
    # Stable Mathieu (a = 2, q = 0.3, light damping): a complex pair of multipliers on a circle
    # of radius exp(-damping/2 * pi) (Liouville: |lambda|^2 = det Q = exp(-damping pi)).
    c = 0.1
    sys = mathieu(2.0, 0.3, damping=c)
    sim = fb.simulate(sys, [1.0, 0.0], periods=16)
    assert sim.growth_per_period == pytest.approx(np.exp(-c * np.pi / 2), rel=1e-7)
    res = fb.floquet(sys)
    assert sim.growth_per_period == pytest.approx(res.spectral_radius, rel=1e-7)


def test_plain_callable_needs_period():
    f = lambda t: np.array([[-1.0]])
    with pytest.raises(fb.InputError) as e:
        fb.simulate(f, [1.0])
    assert e.value.field == "period"
    sim = fb.simulate(f, [1.0], periods=2, period=1.0)
    assert sim.growth_per_period == pytest.approx(np.exp(-1.0), rel=1e-8)


def test_plot_returns_figure():
    from matplotlib.figure import Figure

    sim = fb.simulate(const_system([[0, 1], [-1, -0.1]], 2 * np.pi), [1.0, 0.0], periods=3, samples_per_period=16)
    fig = sim.plot()
    assert isinstance(fig, Figure) and len(fig.axes) == 2


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"x0": [1.0]}, "x0"),
        ({"x0": [1.0, np.nan]}, "x0"),
        ({"x0": ["a", "b"]}, "x0"),
        ({"periods": 0}, "periods"),
        ({"periods": 2.5}, "periods"),
        ({"samples_per_period": 0}, "samples_per_period"),
        ({"method": "Euler"}, "method"),
        ({"rtol": -1.0}, "rtol"),
        ({"forcing": 3.0}, "forcing"),
        ({"forcing": lambda t: np.zeros(3)}, "forcing"),
        ({"t0": np.inf}, "t0"),
    ],
)
def test_bad_input_names_the_field(kwargs, field):
    args = {"x0": [1.0, 0.0]} | kwargs
    with pytest.raises(fb.InputError) as e:
        fb.simulate(const_system([[0, 1], [-1, 0]], 2 * np.pi), **args)
    assert e.value.field == field
