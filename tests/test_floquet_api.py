"""Floquet engine API: the registry, input errors, step edges, batches, modes, results."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import control
import numpy as np
import pytest
import scipy.linalg as sl

import floquet_blade as fb


def damped_mathieu(a=2.0, q=0.2, c=0.1):
    return fb.PeriodicSystem(lambda t: np.array([[0.0, 1.0], [-(a - 2 * q * np.cos(2 * t)), -c]]), np.pi)


def test_registry_lists_the_methods():
    assert {"magnus4", "magnus6", "rk4", "hsu", "scipy"} <= set(fb.METHODS)


def test_callable_and_system_forms_agree():
    f = lambda t: np.array([[0.0, 1.0], [-(2.0 - 0.4 * np.cos(2 * t)), -0.1]])
    r1 = fb.floquet(f, np.pi, steps=256)
    r2 = fb.floquet(fb.PeriodicSystem(f, np.pi), steps=256)
    np.testing.assert_allclose(r1.monodromy, r2.monodromy, rtol=1e-14, atol=1e-15)
    assert r1.system.period == np.pi and r1.steps == 256 and r1.method == "magnus6"
    assert r1.nfev > 0


@pytest.mark.parametrize(
    "call, field",
    [
        (lambda: fb.floquet(lambda t: np.ones((2, 3)), 1.0), "A"),
        (lambda: fb.floquet(lambda t: np.array([[np.nan]]), 1.0), "A"),
        (lambda: fb.floquet(lambda t: np.eye(2), 0.0), "period"),
        (lambda: fb.floquet(lambda t: np.eye(2), -1.0), "period"),
        (lambda: fb.floquet(lambda t: np.eye(2), np.inf), "period"),
        (lambda: fb.floquet(lambda t: np.eye(2)), "period"),
        (lambda: fb.floquet(lambda t: np.eye(2) * (1 + t), 1.0), "A"),  # not periodic
        (lambda: fb.floquet(lambda t: np.eye(2), 1.0, method="euler"), "method"),
        (lambda: fb.floquet(lambda t: np.eye(2), 1.0, bogus=3), "options"),
        (lambda: fb.floquet(lambda t: np.eye(2), 1.0, steps=0), "steps"),
        (lambda: fb.floquet(lambda t: np.eye(2), 1.0, steps=2.5), "steps"),
        (lambda: fb.floquet(lambda t: np.eye(2), 1.0, steps=True), "steps"),
        (lambda: fb.floquet(lambda t: np.eye(2), 1.0, schur="sometimes"), "schur"),
        (lambda: fb.PeriodicSystem(3.0, 1.0), "A"),
        (lambda: fb.floquet_batch(lambda t: np.zeros((2, t.size, 3, 3)), 1.0, n=2), "A_batch"),
        (lambda: fb.floquet_batch(lambda t: np.zeros((2, t.size, 2, 2)), 0.0, n=2), "period"),
        (lambda: fb.floquet(lambda t: np.eye(2), "1"), "period"),   # text is not a number
        (lambda: fb.floquet(lambda t: np.eye(2), True), "period"),
        # a t0 of nan made every sample nan: reported as an overflow of [Q] before
        (lambda: fb.floquet(lambda t: np.eye(2), 1.0, t0=np.nan), "t0"),
        (lambda: fb.floquet(lambda t: np.eye(2), 1.0, t0="0"), "t0"),
        (lambda: fb.floquet_batch(lambda t: np.zeros((2, t.size, 2, 2)), 1.0, n=2, t0=np.inf),
         "t0"),
    ],
)
def test_bad_input_names_the_field(call, field):
    with pytest.raises(fb.InputError) as e:
        call()
    assert e.value.field == field
    assert str(e.value)  # a readable one-line message


def piecewise_constant(tau=1.1, T=2 * np.pi):
    A1 = np.array([[-0.2, 1.0], [-1.0, -0.1]])
    A2 = np.array([[0.3, 0.5], [-2.0, -0.6]])
    return (lambda t: A1 if (t % T) < tau else A2), A1, A2, tau, T


@pytest.mark.parametrize("method", ["magnus4", "magnus6", "hsu"])
def test_edges_make_a_jump_exact(method):
    # A jumps at t = tau: [Q] = expm(A2 (T - tau)) expm(A1 tau) exactly. With the jump on
    # a step edge every exponential method is exact on each constant piece (round-off,
    # tolerance 1e-12); without the edge the error is first order in h.
    f, A1, A2, tau, T = piecewise_constant()
    exact = sl.expm(A2 * (T - tau)) @ sl.expm(A1 * tau)
    sys = fb.PeriodicSystem(f, T, check=False)
    with_edge = fb.floquet(sys, method=method, steps=64, edges=[tau], refine=False)
    np.testing.assert_allclose(with_edge.monodromy, exact, rtol=1e-12, atol=1e-12)
    assert np.any(np.isclose(with_edge.grid, tau, rtol=0, atol=1e-14))
    on_system = fb.floquet(fb.PeriodicSystem(f, T, check=False, edges=[tau]), method=method, steps=64, refine=False)
    np.testing.assert_allclose(on_system.monodromy, exact, rtol=1e-12, atol=1e-12)
    without = fb.floquet(sys, method=method, steps=64, refine=False, warn=False)
    assert np.max(np.abs(without.monodromy - exact)) > 1e-4


def test_batch_matches_single_runs_and_liouville():
    # Damped Mathieu for three damping values; det Q = exp(-c pi) (Liouville, exact).
    c = np.array([0.0, 0.1, 0.3])

    def A(t):
        out = np.zeros((3, t.size, 2, 2))
        out[:, :, 0, 1] = 1.0
        out[:, :, 1, 0] = -(2.0 - 0.4 * np.cos(2 * t))
        out[:, :, 1, 1] = -c[:, None]
        return out

    batch = fb.floquet_batch(A, np.pi, n=2)
    assert len(batch) == 3
    for ck, rb in zip(c, batch):
        single = fb.floquet(damped_mathieu(2.0, 0.2, ck))
        np.testing.assert_allclose(np.sort_complex(rb.multipliers), np.sort_complex(single.multipliers), rtol=1e-8)
        assert np.linalg.det(rb.monodromy) == pytest.approx(np.exp(-ck * np.pi), rel=1e-9)
        assert rb.status == 0


def test_modes_are_periodic_parts():
    # x_k(t) = exp(s_k t) p_k(t); p_k has period T, so p_k(t0 + T) = p_k(t0): check it
    # through the monodromy, Q v_k = lambda_k v_k, and the sample layout.
    res = fb.floquet(damped_mathieu())
    modes = res.modes(samples=32)
    k, m, n = modes.periodic.shape
    # the engine samples every L-th step boundary: between `samples` and 2 `samples` of them
    assert (k, n) == (2, 2) and 32 <= m < 64 and modes.t.shape == (m,)
    assert modes.t[0] == 0.0 and modes.t[-1] < np.pi
    V = modes.periodic[:, 0, :]  # p_k(0) = v_k
    for j in range(2):
        np.testing.assert_allclose(res.monodromy @ V[j], res.multipliers[j] * V[j], atol=1e-9 * np.abs(V[j]).max())
    assert modes.harmonics.shape[0] == 2 and modes.harmonic_numbers.size == modes.harmonics.shape[1]


def test_result_summary_plot_and_statespace():
    from matplotlib.figure import Figure

    res = fb.floquet(damped_mathieu())
    assert isinstance(res.plot(), Figure)
    assert isinstance(res.modes().plot(0), Figure)
    assert "spectral radius" in res.summary()
    ss = res.to_statespace()
    assert isinstance(ss, control.StateSpace) and ss.dt == pytest.approx(np.pi)
    np.testing.assert_allclose(np.sort_complex(control.poles(ss)), np.sort_complex(res.multipliers), rtol=1e-10)


def test_scipy_reference_method_options():
    sys = damped_mathieu()
    a = fb.floquet(sys, method="scipy", rtol=1e-12, integrator="DOP853")
    b = fb.floquet(sys, method="magnus6", steps=256)
    np.testing.assert_allclose(a.monodromy, b.monodromy, rtol=1e-10, atol=1e-12)
    assert a.refinement_error is None and a.method == "scipy"


@pytest.mark.parametrize("kwargs", [{"method": "scipy"}, {"steps": 64, "refine": False}])
def test_message_without_refinement_is_well_formed(kwargs):
    res = fb.floquet(damped_mathieu(), **kwargs)
    assert res.status == 0
    assert "(," not in res.message and "Liouville" in res.message


def test_edge_at_the_period_boundary_is_kept_when_t0_is_not_zero():
    # The piecewise-constant A jumps at tau = 1.1 and at 0 = 2 pi. Starting at t0 = 0.5
    # both jumps lie inside [t0, t0 + T]; with both on step edges [Q(t0)] is a product of
    # exact exponentials and its multipliers equal those of expm(A2 (T - tau)) expm(A1 tau).
    f, A1, A2, tau, T = piecewise_constant()
    want = np.linalg.eigvals(sl.expm(A2 * (T - tau)) @ sl.expm(A1 * tau))
    sys = fb.PeriodicSystem(f, T, check=False, edges=[0.0, tau])
    res = fb.floquet(sys, method="magnus4", steps=64, refine=False, t0=0.5)
    np.testing.assert_allclose(np.sort_complex(res.multipliers), np.sort_complex(want), rtol=1e-12)


def test_unflagged_jump_is_accurate_or_flagged():
    # A result must be right to its own estimate, or say it is not (issue 2: "a result that
    # fails its own check says so").
    f, A1, A2, tau, T = piecewise_constant()
    Q0 = sl.expm(A2 * (T - tau)) @ sl.expm(A1 * tau)
    # transition matrix from t0 = 0.5: Phi(0.5 + T, 0.5) = E1(0.5) Q0 E1(-0.5) (A = A1 on [0, 0.5])
    Q = sl.expm(A1 * 0.5) @ Q0 @ sl.expm(-A1 * 0.5)
    res = fb.floquet(fb.PeriodicSystem(f, T, check=False, edges=[tau]), method="magnus6", t0=0.5, warn=False)
    err = np.linalg.norm(res.monodromy - Q) / np.linalg.norm(Q)
    assert res.status == 1 or err <= 10 * res.error_estimate


def test_least_stable_resolution_matches_the_full_rule_on_the_top_pair():
    # constant A with exponents known exactly: -0.05 +- 3.3i (aliased by the principal
    # logarithm for T = 2 pi) and -0.5 +- 1.7i; "least-stable" resolves the pair with the
    # largest multipliers exactly as the full dominant-harmonic rule does and leaves the
    # others principal (|Im| <= pi / T), saying so in the exponent rule
    def block(sigma, w):
        return np.array([[sigma, w], [-w, sigma]])

    A0 = sl.block_diag(block(-0.05, 3.3), block(-0.5, 1.7))
    T = 2 * np.pi
    A_batch = lambda t: np.broadcast_to(A0, (2, t.size, 4, 4)).copy()
    full = fb.floquet_batch(A_batch, T, n=4, steps=64)
    top = fb.floquet_batch(A_batch, T, n=4, steps=64, resolve="least-stable")
    for f, r in zip(full, top):
        np.testing.assert_allclose(np.sort_complex(f.exponents[:2]), [-0.05 - 3.3j, -0.05 + 3.3j],
                                   atol=1e-9)
        np.testing.assert_allclose(np.sort_complex(r.exponents[:2]), [-0.05 - 3.3j, -0.05 + 3.3j],
                                   atol=1e-9)
        np.testing.assert_allclose(np.sort_complex(f.exponents[2:]), [-0.5 - 1.7j, -0.5 + 1.7j],
                                   atol=1e-9)
        assert np.all(np.abs(r.exponents[2:].imag) <= 0.5 + 1e-12)  # principal: 0.3/rev alias
        np.testing.assert_allclose(np.abs(r.exponents[2:].imag), 0.3, atol=1e-9)
        assert "2 largest multipliers only" in r.exponent_rule
        assert np.all(np.isnan(r.mode_mean_square[2:])) and np.isfinite(r.mode_mean_square[:2]).all()
