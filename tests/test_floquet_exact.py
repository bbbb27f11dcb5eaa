"""Floquet engine against independent truth: Mathieu characteristic values, constant A,
systems built by a periodic change of coordinates, the hovering flap equation, Liouville's
identity and independence of the starting phase."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sl
from scipy.integrate import solve_ivp
from scipy.special import mathieu_a, mathieu_b

import floquet_blade as fb

FIXED = ("magnus4", "magnus6", "rk4", "hsu")


def match(got, want):
    """Reorder ``got`` to be closest to ``want`` (one-to-one)."""
    from scipy.optimize import linear_sum_assignment

    r, c = linear_sum_assignment(np.abs(np.asarray(want)[:, None] - np.asarray(got)[None, :]))
    return np.asarray(got)[c[np.argsort(r)]]


def mathieu(a, q, c=0.0):
    """x'' + c x' + (a - 2 q cos 2t) x = 0 (period pi), vectorized."""

    def A(t):
        t = np.atleast_1d(t)
        out = np.zeros((t.size, 2, 2))
        out[:, 0, 1] = 1.0
        out[:, 1, 0] = -(a - 2 * q * np.cos(2 * t))
        out[:, 1, 1] = -c
        return out

    return fb.PeriodicSystem(A, np.pi, vectorized=True, name="Mathieu")


# ----------------------------------------------------------------------------------------
# Mathieu: trace [Q] = +-2 on the transition curves a_m(q), b_m(q)

CHAR = [(m, q, kind) for q in (0.5, 1.0, 3.0) for m in range(4) for kind in "ab" if not (kind == "b" and m == 0)]


@pytest.mark.parametrize("m, q, kind", CHAR)
def test_mathieu_trace_is_plus_minus_two_at_characteristic_values(m, q, kind):
    # Floquet theory of the Mathieu equation (Abramowitz & Stegun 20.3): at a = a_m(q)
    # (ce_m) or b_m(q) (se_m) one solution has period pi (m even) or 2 pi (m odd), so over
    # the period pi both multipliers equal (-1)^m and trace [Q] = 2 (-1)^m. Truth:
    # scipy.special.mathieu_a / mathieu_b (Zhang & Jin), ~1e-12 here; the engine (magnus6,
    # 256 steps) is good to ~1e-13 on the trace. Tolerance 1e-9.
    a = (mathieu_a if kind == "a" else mathieu_b)(m, q)
    res = fb.floquet(mathieu(a, q), method="magnus6", steps=256, refine=False)
    assert np.trace(res.monodromy) == pytest.approx(2 * (-1) ** m, abs=1e-9)


@pytest.mark.parametrize("m, q", [(1, 0.5), (1, 1.0), (2, 1.0), (3, 3.0)])
def test_mathieu_stable_outside_unstable_inside_the_tongue(m, q):
    # For m >= 1 and q > 0, b_m(q) < a_m(q) bound the m-th instability tongue
    # (A & S 20.2.25 / Fig. 20.1): |trace| > 2 for b_m < a < a_m, |trace| < 2 just outside.
    bm, am = mathieu_b(m, q), mathieu_a(m, q)
    d = 1e-4 * (am - bm)
    for a, unstable in [(bm - d, False), (bm + d, True), (am - d, True), (am + d, False)]:
        res = fb.floquet(mathieu(a, q), method="magnus6", steps=256, refine=False)
        tr = abs(np.trace(res.monodromy))
        if unstable:
            assert tr > 2 + 1e-8 and res.spectral_radius > 1 + 1e-5 and not res.is_stable
        else:
            assert tr < 2 - 1e-8
            # neutral: both multipliers on the unit circle (det Q = 1, complex pair)
            assert res.spectral_radius == pytest.approx(1.0, abs=1e-9)


def test_mathieu_a0_left_boundary():
    # a < a_0(q) is unstable, a slightly above a_0(q) is stable (A & S Fig. 20.1).
    q = 1.0
    a0 = mathieu_a(0, q)
    lo = fb.floquet(mathieu(a0 - 1e-4, q), method="magnus6", steps=256, refine=False)
    hi = fb.floquet(mathieu(a0 + 1e-4, q), method="magnus6", steps=256, refine=False)
    assert np.trace(lo.monodromy) > 2 + 1e-8
    assert abs(np.trace(hi.monodromy)) < 2 - 1e-8


# ----------------------------------------------------------------------------------------
# constant A


def real_block_matrix(eigs, seed=0):
    """A real matrix with the given eigenvalues (conjugate pairs as sigma +- i omega)."""
    rng = np.random.default_rng(seed)
    blocks = []
    for e in eigs:
        if abs(e.imag) > 0:
            blocks.append(np.array([[e.real, e.imag], [-e.imag, e.real]]))
        else:
            blocks.append(np.array([[e.real]]))
    D = sl.block_diag(*blocks)
    S = np.eye(D.shape[0]) + 0.3 * rng.standard_normal(D.shape)
    return S @ D @ np.linalg.inv(S)


CONST_EIGS = [-0.1 + 3.7j, -0.5 + 0.2j, 0.05 + 1.6j, -2.0 + 0j]  # |Im| T up to 23 >> pi


@pytest.mark.parametrize("method", FIXED + ("scipy",))
def test_constant_A_multipliers_are_exp_of_eigenvalues(method):
    # x' = A x: [Q] = expm(A T) exactly, multipliers exp(eig(A) T). Tolerance 1e-9
    # relative (the default target of the automatic steps; fixed-step Magnus is exact
    # for constant A up to round-off), plus the round-off of eig(Q) for the multipliers
    # the engine takes from it (down to 1e-7 of the spectral radius): an absolute error of
    # about eps * cond(V) * rho, i.e. relative 64 eps cond(V) rho / |lambda_k| with V the
    # eigenvectors (cond(V) = 91: 5e-7 for the 3e-6 multiplier, at most 4e-11 for the others;
    # measured 1.7e-9 on the small one under
    # OPENBLAS_CORETYPE=Nehalem, 5e-10 with Haswell kernels).
    T = 2 * np.pi
    A = real_block_matrix(CONST_EIGS, seed=1)
    eigA, V = np.linalg.eig(A)
    res = fb.floquet(lambda t: A, T, method=method)
    want = np.exp(eigA * T)
    got = match(res.multipliers, want)
    rounding = 64 * np.finfo(float).eps * np.linalg.cond(V) * np.abs(want).max() / np.abs(want)
    rel = np.abs(got - want) / np.abs(want)
    assert np.all(rel <= (1e-9 if method != "hsu" else 1e-8) + rounding), (rel, rounding)
    np.testing.assert_allclose(res.monodromy, sl.expm(A * T), rtol=1e-8, atol=1e-9 * np.abs(want).max())


def test_constant_A_resolved_exponents_are_eig_A():
    # Constant A: the Floquet modes are the eigenvectors, with no periodic variation, so the
    # dominant-harmonic rule must return eig(A) itself, even for |Im| T > pi.
    A = real_block_matrix(CONST_EIGS, seed=2)
    eigA = np.linalg.eigvals(A)
    res = fb.floquet(lambda t: A, 2 * np.pi)
    np.testing.assert_allclose(match(res.exponents, eigA), eigA, atol=1e-9)
    # the principal log aliases Im into (-1/2, 1/2] per unit time (T = 2 pi)
    assert np.all(np.abs(res.exponents_principal.imag) <= 0.5 + 1e-12)
    assert "harmonic" in res.exponent_rule


# ----------------------------------------------------------------------------------------
# periodic change of coordinates: x = P(t) z, z' = B z


def coordinate_change_system(n=4, seed=3, eps=(0.4, 0.2)):
    """A(t) = P' P^-1 + P B P^-1 with P(t) = expm(theta(t) K), K skew, theta periodic.

    Exact: Phi(t) = P(t) expm(B t) P(0)^-1 and P(T) = P(0) = I, so [Q] = expm(B T) and the
    exponents are eig(B); the periodic part of mode k is P(t) v_k (v_k: eigenvector of B).
    """
    rng = np.random.default_rng(seed)
    K = rng.standard_normal((n, n))
    K = K - K.T
    B = real_block_matrix([-0.1 + 1.3j, -0.3 + 2.6j][: n // 2], seed=seed)
    th = lambda t: eps[0] * np.sin(t) + eps[1] * np.cos(2 * t)
    dth = lambda t: eps[0] * np.cos(t) - 2 * eps[1] * np.sin(2 * t)
    w, U = np.linalg.eig(K)  # K = U diag(w) U^-1, w imaginary: expm(th K) = U diag(e^{th w}) U^-1
    Ui = np.linalg.inv(U)

    def P(t):
        t = np.atleast_1d(t)
        return np.real(np.einsum("ij,mj,jk->mik", U, np.exp(th(t)[:, None] * w[None, :]), Ui))

    def A(t):
        Pt = P(t)
        return dth(np.atleast_1d(t))[:, None, None] * K + Pt @ B @ np.transpose(Pt, (0, 2, 1))

    return fb.PeriodicSystem(A, 2 * np.pi, vectorized=True), B, P


@pytest.mark.parametrize("method", ("magnus4", "magnus6"))
def test_coordinate_change_exponents_are_eig_B(method):
    # Truth: exponents = eig(B) = -0.1 +- 1.3i, -0.3 +- 2.6i (outside the principal strip
    # |Im| <= 1/2 for T = 2 pi). Multipliers exp(eig(B) T): tolerance 1e-8 relative (default
    # steps target 1e-9); resolved exponents: 1e-9 absolute on Im (an error of one alias
    # would be 1.0).
    sys, B, _P = coordinate_change_system()
    eigB = np.linalg.eigvals(B)
    res = fb.floquet(sys, method=method)
    assert res.status == 0, res.message
    want = np.exp(eigB * 2 * np.pi)
    np.testing.assert_allclose(match(res.multipliers, want), want, rtol=1e-8)
    np.testing.assert_allclose(match(res.exponents, eigB), eigB, atol=1e-9)


def test_coordinate_change_modes_are_P_times_eigenvectors():
    # Periodic part of Floquet mode k is P(t) v_k up to a constant factor.
    sys, B, P = coordinate_change_system()
    res = fb.floquet(sys, method="magnus6")
    modes = res.modes(samples=32)
    assert modes.periodic.shape[0] == 4 and modes.periodic.shape[2] == 4
    eigB, VB = np.linalg.eig(B)
    for k in range(4):
        j = int(np.argmin(np.abs(eigB - modes.exponents[k])))
        want = P(modes.t) @ VB[:, j]  # (m, n)
        got = modes.periodic[k]
        c = np.vdot(want.ravel(), got.ravel()) / np.vdot(want.ravel(), want.ravel())
        np.testing.assert_allclose(got, c * want, atol=1e-7 * np.abs(got).max())
        # dominant harmonic at zero frequency (the exponent rule)
        power = modes.harmonic_power[k]
        assert modes.harmonic_numbers[np.argmax(power)] == 0


# ----------------------------------------------------------------------------------------
# hovering flap


@pytest.mark.parametrize("gamma, p", [(12.0, 1.0), (6.0, 1.15), (8.0, 2.3)])
def test_hover_flap_exponents(gamma, p):
    # beta'' + gamma/8 beta' + p^2 beta = 0 (psi time, period 2 pi): s = -gamma/16 +-
    # i sqrt(p^2 - (gamma/16)^2) per rev. gamma 12, p 1: -0.75 +- 0.66144i; the principal
    # log gives the alias Im = +-(0.66144 - 1) = -+0.33856. Tolerance 1e-9 absolute.
    A = np.array([[0.0, 1.0], [-(p**2), -gamma / 8]])
    res = fb.floquet(lambda psi: A, 2 * np.pi)
    s = -gamma / 16 + 1j * np.sqrt(p**2 - (gamma / 16) ** 2) * np.array([1, -1])
    np.testing.assert_allclose(match(res.exponents, s), s, atol=1e-9)
    alias = s.imag - np.round(s.imag)  # principal strip (-1/2, 1/2] per rev
    np.testing.assert_allclose(np.sort(res.exponents_principal.imag), np.sort(alias), atol=1e-9)
    assert res.is_stable and res.status == 0
    if (gamma, p) == (12.0, 1.0):
        assert np.sort(np.abs(res.exponents_principal.imag)) == pytest.approx([0.33856, 0.33856], abs=1e-5)
        assert np.sort(res.exponents.imag) == pytest.approx([-0.66144, 0.66144], abs=1e-5)


# ----------------------------------------------------------------------------------------
# Liouville and starting phase


def forward_flight_flap(mu=0.3, gamma=12.0):
    # docs/model.md section 4 (no reversed flow): beta'' + gamma/8 (1 + 4/3 mu sin psi) beta'
    # + (1 + gamma/8 (4/3 mu cos psi + mu^2 sin 2 psi)) beta = 0
    def A(psi):
        return np.array(
            [
                [0.0, 1.0],
                [
                    -(1 + gamma / 8 * (4 / 3 * mu * np.cos(psi) + mu**2 * np.sin(2 * psi))),
                    -gamma / 8 * (1 + 4 / 3 * mu * np.sin(psi)),
                ],
            ]
        )

    return fb.PeriodicSystem(A, 2 * np.pi, name="flap")


@pytest.mark.parametrize("method", FIXED + ("scipy",))
def test_liouville_identity(method):
    # det Q = exp(int_0^T tr A) (Liouville). Flap: tr A = -gamma/8 (1 + 4/3 mu sin psi),
    # integral -gamma/8 2 pi exactly (= -3 pi for gamma 12). Tolerance 1e-9 relative.
    res = fb.floquet(forward_flight_flap(), method=method)
    exact = np.exp(-12.0 / 8 * 2 * np.pi)
    assert np.linalg.det(res.monodromy) == pytest.approx(exact, rel=1e-9 if method != "hsu" else 1e-8)
    assert res.trace_integral == pytest.approx(-3 * np.pi, rel=1e-12)
    assert res.liouville_residual < 1e-8


def test_liouville_residual_flags_a_wrong_monodromy():
    # rk4 with 8 steps on a fast problem: [Q] is wrong and its determinant shows it.
    res = fb.floquet(mathieu(30.0, 5.0, c=0.5), method="rk4", steps=8, refine=False, warn=False)
    assert res.liouville_residual > 1e-3
    assert res.status == 1 and "Liouville" in res.message


@pytest.mark.parametrize("t0", [1.3, np.pi / 2, -0.4])
def test_multipliers_do_not_depend_on_the_starting_phase(t0):
    # Q(t0) = Phi(t0, 0) Q(0) Phi(t0, 0)^-1 is similar to Q(0): same multipliers. Tolerance
    # 1e-8 relative (two independent runs at the default 1e-9 target).
    sys = forward_flight_flap(mu=0.4)
    r0 = fb.floquet(sys)
    r1 = fb.floquet(sys, t0=t0)
    np.testing.assert_allclose(match(r1.multipliers, r0.multipliers), r0.multipliers, rtol=1e-8)
    # and [Q(t0)] is the transition matrix from t0, checked against solve_ivp
    sol = solve_ivp(lambda t, y: (sys(t) @ y.reshape(2, 2)).ravel(), (t0, t0 + 2 * np.pi), np.eye(2).ravel(),
                    method="DOP853", rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(r1.monodromy, sol.y[:, -1].reshape(2, 2), rtol=1e-8, atol=1e-10)
