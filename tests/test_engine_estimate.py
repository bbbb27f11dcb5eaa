"""The default result's ``error_estimate`` is an honest bound, on systems whose [Q] is known.

For every system below the reported ``error_estimate`` (relative Frobenius error of [Q])
must be at least the true error, and an accepted result (``status`` 0) must meet the
requested ``rtol``. Truth, independent of the engine:

* closed forms: a scalar periodic system and a diagonal one (``Q = exp(int a)``, the
  integral of ``exp(cos t)`` being ``2 pi I_0(1)``), a commuting family
  ``A = f(t) M + g(t) M^2`` (``Q = expm(F M + G M^2)``), a constant ``A``
  (``Q = expm(T A)``) and a periodic coordinate change ``A = P' P^-1 + P B P^-1`` with
  ``P(0) = P(T) = I`` (``Q = expm(T B)``; Liouville: ``int tr A = T tr B``);
* the benchmark's two classes (``benchmarks/bench_floquet.py``: oscillatory and smooth,
  strongly damped) at n = 4, 20 and 80, against scipy's DOP853 at rtol 1e-13 (error about
  1e-13, five orders below the 1e-8 asked);
* a blade and a rotor on its hub (CH-34 flap-torsion at mu = 0.3; Hammond's rotor with one
  lag damper inoperative), against the same DOP853 reference.

A commuting ``A`` is the case where an embedded Magnus pair built on the same three Gauss
samples (the 4th-order exponent ``a1 + a3/12 - [a1, a2]/12`` inside Magnus-6) says nothing:
both exponents are then the same 3-point Gauss quadrature, so their difference is zero
while the error is not (``docs/engine.md``, "Why the comparison run stays").
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
import scipy.special
from scipy.integrate import solve_ivp

import floquet_blade as fb

T = 2 * np.pi
ROOT = Path(__file__).resolve().parents[1]


def rel_err(Q, Qref):
    return float(np.linalg.norm(Q - Qref) / np.linalg.norm(Qref))


def check(res, Qref, rtol, ref_err=0.0):
    """``ref_err``: the truth's own relative error (0 for closed forms), the resolution to
    which the estimate can be checked."""
    err = rel_err(res.monodromy, Qref)
    est = res.error_estimate
    assert est is not None and err <= est + ref_err, (res.steps, err, est, ref_err)
    assert res.status == 1 or (err <= rtol and est <= rtol), (res.steps, err, est, rtol)
    return err, est


def scalar(kappa=0.7, a=-0.05):
    """``x' = (a + kappa exp(cos t) + 0.3 sin 3t) x``: Q = exp(T a + T kappa I0(1))."""
    def A(t):
        t = np.atleast_1d(np.asarray(t, float))
        return (a + kappa * np.exp(np.cos(t)) + 0.3 * np.sin(3 * t))[:, None, None]

    return fb.PeriodicSystem(A, T, vectorized=True), np.array(
        [[math.exp(T * a + T * kappa * scipy.special.i0(1.0))]])


def diagonal():
    """Three uncoupled rows with different harmonic content and decay."""
    a = np.array([0.02, -0.3, -1.1])
    k = np.array([0.5, 1.2, -0.8])
    w = np.array([1.0, 2.0, 3.0])

    def A(t):
        t = np.atleast_1d(np.asarray(t, float))
        out = np.zeros((t.size, 3, 3))
        for i in range(3):
            out[:, i, i] = a[i] + k[i] * np.exp(np.cos(w[i] * t)) + 0.4 * np.cos(5 * t)
        return out

    exact = np.diag(np.exp(T * a + T * k * scipy.special.i0(1.0)))
    return fb.PeriodicSystem(A, T, vectorized=True), exact


def commuting(n=4, seed=3):
    """``A = f(t) M + g(t) M^2``, ``M`` non-normal: ``Q = expm(F M + G M^2)``."""
    rng = np.random.default_rng(seed)
    M = rng.standard_normal((n, n)) / np.sqrt(n) - 0.4 * np.eye(n)
    M2 = M @ M

    def A(t):
        t = np.atleast_1d(np.asarray(t, float))
        f = 1.0 + 0.6 * np.exp(np.sin(t))           # int f = T (1 + 0.6 I0(1))
        g = 0.3 * np.cos(2 * t) ** 2                # int g = 0.15 T
        return f[:, None, None] * M + g[:, None, None] * M2

    F = T * (1.0 + 0.6 * scipy.special.i0(1.0))
    return fb.PeriodicSystem(A, T, vectorized=True), scipy.linalg.expm(F * M + 0.15 * T * M2)


def coordinate_change(n=4, seed=5):
    """``A = P' P^-1 + P B P^-1`` with ``P = expm(S sin t)``: ``Q = expm(T B)``."""
    rng = np.random.default_rng(seed)
    S = 0.5 * rng.standard_normal((n, n)) / np.sqrt(n)
    B = rng.standard_normal((n, n)) / np.sqrt(n) - 0.2 * np.eye(n)

    def A(t):
        t = np.atleast_1d(np.asarray(t, float))
        out = np.empty((t.size, n, n))
        for i, ti in enumerate(t):
            P = scipy.linalg.expm(S * math.sin(ti))
            out[i] = math.cos(ti) * S + P @ B @ np.linalg.inv(P)   # P' P^-1 = cos t S
        return out

    return fb.PeriodicSystem(A, T, vectorized=True), scipy.linalg.expm(T * B), T * np.trace(B)


def reference(sys):
    n = sys.n
    sol = solve_ivp(lambda t, y: (sys(t) @ y.reshape(n, n)).ravel(), (0.0, T),
                    np.eye(n).ravel(), method="DOP853", rtol=1e-13, atol=1e-16)
    assert sol.success
    return sol.y[:, -1].reshape(n, n)


@pytest.mark.parametrize("rtol", [1e-6, 1e-8, 1e-10])
@pytest.mark.parametrize("make", [scalar, diagonal, commuting])
def test_closed_form_monodromy(make, rtol):
    sys, exact = make()
    res = fb.floquet(sys, rtol=rtol, warn=False)
    check(res, exact, rtol)


def test_constant_A_is_exact_and_says_so():
    rng = np.random.default_rng(11)
    A0 = rng.standard_normal((5, 5)) - np.eye(5)
    res = fb.floquet(lambda t: A0, T, warn=False)
    err, est = check(res, scipy.linalg.expm(T * A0), 1e-9)
    # Magnus is exact for a constant A: what is left is round-off of the exponentials and
    # of the product (the estimate's floor is eps times the step count)
    assert err < 1e-12 and est < 1e-9


@pytest.mark.parametrize("rtol", [1e-7, 1e-9])
def test_coordinate_change_monodromy_and_liouville(rtol):
    sys, exact, trace = coordinate_change()
    res = fb.floquet(sys, rtol=rtol, warn=False)
    check(res, exact, rtol)
    # Liouville: int tr A = T tr B exactly (tr P' P^-1 integrates to ln det P(T) = 0), and
    # ln det Q agrees with it as far as [Q] is right (det Q's relative error is at most
    # n times [Q]'s relative error times cond(Q), ~10 here)
    assert abs(res.trace_integral - trace) < 1e-11 * max(1.0, abs(trace))
    assert res.liouville_residual <= 100 * sys.n * res.error_estimate


def _bench():
    spec = importlib.util.spec_from_file_location("bench_floquet",
                                                  ROOT / "benchmarks" / "bench_floquet.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("cls", ["oscillatory", "damped"])
@pytest.mark.parametrize("n", [4, 20, 80])
def test_benchmark_families_meet_the_goal_accuracy(cls, n):
    # the systems the speed goal is measured on (issue: <= 1e-8 with the evidence attached)
    bench = _bench()
    sys = fb.PeriodicSystem(bench.CLASSES[cls](n), T, vectorized=True)
    res = fb.floquet(sys, rtol=1e-8, warn=False)
    err, est = check(res, reference(sys), 1e-8)
    assert res.status == 0
    # not wildly pessimistic either: a loose bound costs steps (ESTIMATE_SAFETY is 1.5)
    assert est <= 4 * err, (err, est)


def test_blade_and_rotor_estimates_bound_their_errors():
    ch34 = fb.build_system(fb.load_case("ch34"), mu=0.3)
    rotor = fb.build_rotor(fb.load_case("hammond1974").with_(**{"blades.4.lag_damper.c": 0.0}))
    for sys in (ch34, rotor):
        # the truth's own error: one DOP853 run over the period against 16 runs over its
        # sixteenths. For CH-34 it is 2e-14 with one OpenBLAS kernel and 2.2e-12 with
        # another (Sandybridge), above the 3e-13 the engine reaches (and says) at rtol 1e-9
        # with 717 steps: the estimate is checked to that resolution.
        ref = reference(sys)
        ref16 = fb.floquet(sys, method="scipy", chunks=16, rtol=1e-13, atol=1e-16,
                           warn=False).monodromy
        spread = rel_err(ref, ref16)
        assert spread < 1e-11
        for rtol in (1e-6, 1e-9):
            res = fb.floquet(sys, rtol=rtol, warn=False)
            check(res, ref, rtol, ref_err=spread)


def _damped_batch(n, seeds):
    """``A0 + A1 cos t + B1 sin t`` of the benchmark's damped class for several seeds,
    sampled together (``floquet_batch``'s ``(P, m, n, n)``)."""
    mats = []
    for seed in seeds:
        rng = np.random.default_rng(seed)
        Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
        S = Q @ (np.eye(n) + 0.3 * rng.standard_normal((n, n)) / np.sqrt(n))
        A0 = S @ np.diag(np.linspace(-4.0, -0.1, n)) @ np.linalg.inv(S)
        # a lightly damped oscillating pair, so that conjugate modes are present
        A0[:2, :2] += np.array([[0.0, 3.0], [-3.0, 0.0]])
        mats.append((A0, *(rng.standard_normal((n, n)) / np.sqrt(n) for _ in range(2))))
    A0, A1, B1 = (np.array(x)[:, None] for x in zip(*mats))

    def A(t):
        t = np.asarray(t, float)[None, :, None, None]
        return A0 + np.cos(t) * A1 + np.sin(t) * B1

    return A


def test_paired_mode_resolution_is_batch_independent_and_agrees_mode_by_mode():
    # from PAIRED_FROM states on, a conjugate pair's mode is resolved once and mirrored:
    # the result must be what the mode-by-mode rule gives, and the same in any batch
    from floquet_blade.engine import exponents

    n = exponents.PAIRED_FROM + 2
    seeds = (21, 22, 23)
    together = fb.floquet_batch(_damped_batch(n, seeds), T, n=n, rtol=1e-8)
    for i, seed in enumerate(seeds):
        alone = fb.floquet_batch(_damped_batch(n, (seed,)), T, n=n, rtol=1e-8)[0]
        assert np.array_equal(alone.exponents, together[i].exponents)
        assert np.array_equal(alone.mode_mean_square, together[i].mode_mean_square)
    sys = fb.PeriodicSystem(lambda t: _damped_batch(n, (21,))(t)[0], T, vectorized=True)
    res = fb.floquet(sys, rtol=1e-8)
    assert np.iscomplexobj(res.multipliers) and np.any(res.multipliers.imag != 0)
    s_direct, ms_direct = exponents._resolve_direct(res.factors, res.grid, res.eigenvectors,
                                                    res.exponents_principal, T)
    order = np.lexsort((-s_direct.imag, -np.round(np.abs(res.multipliers), 12)))
    assert np.array_equal(s_direct[order], res.exponents)
    # the mean squares agree to the round-off of each mode's trajectory: carried through
    # the period, a mode of multiplier lambda picks up about eps * rho / |lambda| of the
    # others relative to itself (the multipliers here reach 1e-11 rho)
    mags = np.abs(res.multipliers)
    tol = 1e-13 * mags.max() / mags + 1e-12
    assert np.all(np.abs(ms_direct[order] - res.mode_mean_square) <= tol[:, None])


@pytest.mark.parametrize("t0", [0.0, 1.0])
def test_single_system_trace_integral_with_a_seam_jump(t0):
    # a sawtooth a(t) = -0.1 - 0.3 (t mod T) / T jumps at the seam: the 64-sample trapezoid
    # rule of the first guess is then not trusted and the Gauss rule, split at the seam
    # (and at the call's edges), integrates it exactly: int a = -0.25 T
    def A(t):
        t = np.atleast_1d(np.asarray(t, float))
        return (-0.1 - 0.3 * np.mod(t, T) / T)[:, None, None] * np.eye(2)

    sys = fb.PeriodicSystem(A, T, vectorized=True)
    res = fb.floquet(sys, t0=t0, warn=False)
    assert res.trace_integral == pytest.approx(-0.5 * T, rel=1e-13)
    assert res.status == 0 and res.liouville_residual < 1e-9
    smooth = fb.floquet(diagonal()[0])
    assert smooth.trace_integral == pytest.approx(
        float(np.sum(T * np.array([0.02, -0.3, -1.1])
                     + T * np.array([0.5, 1.2, -0.8]) * scipy.special.i0(1.0))), rel=1e-13)


def test_spread_multipliers_from_few_well_conditioned_groups(monkeypatch):
    # 30 damped modes of a non-normal constant A: multipliers exp(T lambda_k) exactly, from
    # 0.53 down to 1.2e-11. The Liouville bound of the spread (the sum over all modes)
    # asks for a group per step; groups of condition <= GROUP_COND do as well, and each
    # multiplier is still right relative to its own size
    from floquet_blade.engine import spectra

    n = 30
    rng = np.random.default_rng(7)
    S = np.eye(n) + 0.3 * rng.standard_normal((n, n)) / np.sqrt(n)
    lam = np.linspace(-4.0, -0.1, n)
    A0 = S @ np.diag(lam) @ np.linalg.inv(S)
    exact = np.sort(np.exp(T * lam))
    seen = []
    real = spectra._conditioned_groups

    def spy(F, ps, gmax):
        for g, sel, C, Cinv in real(F, ps, gmax):
            seen.append((g, gmax))
            yield g, sel, C, Cinv

    monkeypatch.setattr(spectra, "_conditioned_groups", spy)
    res = fb.floquet(lambda t: A0, T, steps=64)
    got = np.sort(np.abs(res.multipliers))
    assert np.max(np.abs(got - exact) / exact) < 1e-8
    assert seen and all(g < gmax for g, gmax in seen)


def test_comparison_run_size_and_the_estimate_from_it(monkeypatch):
    # the comparison run of a first guess of N steps has N/2 (N < 48), N/3 (48-95) or N/4
    # (N >= 96) steps, and error_estimate = ESTIMATE_SAFETY * change / (r**6 - 1)
    from floquet_blade.engine import steps as st

    calls = []
    real = st.monodromy_factors

    def spy(sampler, period, N, *args, **kwargs):
        calls.append(N)
        return real(sampler, period, N, *args, **kwargs)

    monkeypatch.setattr(st, "monodromy_factors", spy)
    sys, exact = commuting()
    seen = set()
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-10):
        calls.clear()
        res = fb.floquet(sys, rtol=rtol, warn=False)
        N = calls[1]
        r = 4 if N >= 96 else 3 if N >= 48 else 2
        seen.add(r)
        assert len(calls) == 2 and N == res.steps and calls[0] == N // r, calls
        ratio = N / calls[0]
        assert res.error_estimate == pytest.approx(
            max(st.ESTIMATE_SAFETY * res.refinement_error / (ratio ** 6 - 1), st.EPS * N),
            rel=1e-12)
        check(res, exact, rtol)
    assert seen == {2, 3, 4}
