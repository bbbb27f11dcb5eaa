"""Fourier collocation of linear periodic forced systems (floquet_blade/rotor/collocation.py):
the solve behind the elastic lag blade's equilibrium.

Independent truth used here:
- the FFT derivative against Trefethen's differentiation matrix (exact identity, round-off);
- a constant-coefficient oscillator with a damper state forced at a few harmonics: the
  collocation is exact for band-limited forcing, the answer is each harmonic's frequency
  response in closed form;
- a smooth periodic-coefficient system (Mathieu-like, coupled, with a damper state)
  against the periodic solution found by shooting with scipy's DOP853 at rtol 1e-12;
- the matrix-free GMRES path against the dense LAPACK path on the same equations, within
  what the equations' condition number allows.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from floquet_blade.rotor import collocation as co
from floquet_blade.rotor.collocation import Damper, derivative, diff_matrix, solve_periodic

OMEGA = 1.7


def _system(N, eps, rng_seed=3):
    """``n = 3`` coordinates with coefficients ``C(psi), K(psi)`` of two harmonics of size
    ``eps`` about a stable mean, a damper state on the first coordinate (``nd = 1``), and a
    load of three harmonics; returns the sampled data and the continuous functions."""
    rng = np.random.default_rng(rng_seed)
    n = 3
    M = np.diag([1.0, 1.4, 0.8]) + 0.05 * np.ones((n, n))
    K0 = np.diag([4.0, 9.0, 30.0]) * OMEGA ** 2
    C0 = np.diag([0.3, 0.2, 0.5]) * OMEGA
    K1, K2 = (eps * OMEGA ** 2 * rng.normal(size=(n, n)) for _ in range(2))
    C1 = eps * OMEGA * rng.normal(size=(n, n))
    phi = np.array([1.0, 0.0, 0.2])
    dmp = Damper(A=np.array([[-2.0]]), b=np.array([1.5]), c=np.array([0.7]), phi=phi)

    def C(psi):
        return C0 + np.multiply.outer(np.sin(psi), C1)

    def K(psi):
        return K0 + np.multiply.outer(np.cos(psi), K1) + np.multiply.outer(np.sin(2 * psi), K2)

    def Q(psi):
        return np.stack([np.cos(psi), 0.5 * np.sin(2 * psi) + 0.2, 0.1 * np.cos(3 * psi)], axis=-1)

    psi = 2 * np.pi * np.arange(N) / N
    return dict(C=C(psi), K=K(psi), M=M, Q=Q(psi), damper=dmp, psi=psi,
                funcs=(C, K, Q), n=n)


def test_fft_derivative_is_trefethens_matrix():
    rng = np.random.default_rng(0)
    for N in (8, 64, 256):
        y = rng.normal(size=(N, 3))
        want = diff_matrix(N) @ y
        # both are sums of N terms of size ~N |y|: round-off ~ eps N log N
        assert np.abs(derivative(y) - want).max() <= 1e-13 * N * np.abs(y).max()


def test_constant_coefficients_give_each_harmonics_response():
    """``Om^2 M q'' + Om C q' + K q + phi c a = Q``, ``Om a' = A a + b phi.q``: for ``Q =
    Re(F e^(i m psi))`` the response is ``Re(H_m^-1 [F, 0] e^(i m psi))`` with ``H_m`` the
    harmonic's block. Both paths, dense (N = 16) and GMRES (N = 256)."""
    for N in (16, 256):
        s = _system(N, eps=0.0)
        psi, n, d = s["psi"], s["n"], s["damper"]
        want = np.zeros((N, n + 1))
        for m, F in ((1, [1.0, 0, 0]), (2, [0, -0.5j, 0]), (3, [0, 0, 0.1]), (0, [0, 0.2, 0])):
            F = np.array(F, complex)
            H = np.zeros((n + 1, n + 1), complex)
            H[:n, :n] = -(OMEGA * m) ** 2 * s["M"] + 1j * m * OMEGA * s["C"][0] + s["K"][0]
            H[:n, n:] = np.outer(d.phi, d.c)
            H[n:, :n] = -np.outer(d.b, d.phi)
            H[n:, n:] = 1j * m * OMEGA - d.A
            X = np.linalg.solve(H, np.concatenate([F, [0]]))
            want += (np.exp(1j * m * psi)[:, None] * X[None, :]).real
        x, res, how = solve_periodic(s["C"], s["K"], s["M"], s["Q"], OMEGA, s["damper"])
        assert how == ("dense" if N == 16 else "gmres")
        assert np.abs(x - want).max() < 1e-12 * np.abs(want).max(), how
        assert res < 1e-12


def test_periodic_coefficients_against_shooting():
    """A smooth periodic system: Fourier collocation converges exponentially, so at N = 128
    it must match the periodic solution found by shooting (DOP853 at rtol 1e-12: its
    transition matrix and particular solution over one period, then x0 from (I - Phi) x0 =
    x_p) to about the shooting's own accuracy."""
    N = 256
    s = _system(N, eps=0.3)
    Cf, Kf, Qf = s["funcs"]
    n, d, Minv = s["n"], s["damper"], np.linalg.inv(s["M"])
    S = 2 * n + 1

    def rhs(psi, y):
        Y = y.reshape(S, -1)
        q, v, a = Y[:n], Y[n:2 * n], Y[2 * n:]
        # Om^2 M q'' = -Om C q' - K q - phi c.a (+ Q, rhs_forced), q' = v: in psi
        acc = Minv @ (-OMEGA * Cf(psi) @ v - Kf(psi) @ q - np.outer(d.phi, d.c) @ a) / OMEGA ** 2
        da = (d.A @ a + np.outer(d.b, d.phi) @ q) / OMEGA
        return np.concatenate([v, acc, da]).ravel()

    def rhs_forced(psi, y):
        out = rhs(psi, y[:, None]).ravel()
        out[n:2 * n] += Minv @ Qf(psi) / OMEGA ** 2
        return out

    kw = dict(method="DOP853", rtol=1e-12, atol=1e-14)
    Phi = solve_ivp(rhs, (0, 2 * np.pi), np.eye(S).ravel(), **kw).y[:, -1].reshape(S, S)
    xp = solve_ivp(rhs_forced, (0, 2 * np.pi), np.zeros(S), **kw).y[:, -1]
    x0 = np.linalg.solve(np.eye(S) - Phi, xp)
    x, res, how = solve_periodic(s["C"], s["K"], s["M"], s["Q"], OMEGA, s["damper"])
    assert how == "gmres"
    got = np.concatenate([x[0, :n], derivative(x[:, :n])[0], x[0, n:]])
    scale = np.abs(x0).max()
    # DOP853 at 1e-12 over a period, amplified by (I - Phi)^-1 (multipliers well inside the
    # unit circle here): 1e-9 relative leaves a margin of ~100
    assert np.abs(got - x0).max() < 1e-9 * scale


def test_gmres_and_dense_paths_agree_within_the_conditioning():
    N = 256
    for eps in (0.0, 0.3, 1.0):
        s = _system(N, eps)
        args = (s["C"], s["K"], s["M"], s["Q"], OMEGA, s["damper"])
        x, res, how = solve_periodic(*args)
        A = co._dense(s["C"], s["K"], s["M"], OMEGA, s["damper"], N, s["n"], s["n"] + 1)
        b = np.zeros((N, s["n"] + 1))
        b[:, :s["n"]] = s["Q"]
        want = np.linalg.solve(A, b.ravel()).reshape(N, -1)
        cond = np.linalg.cond(A)
        assert how == "gmres" and res <= co.ACCEPT
        # the difference of two solutions with relative residuals <= ACCEPT is bounded by
        # cond * (their residuals); both are far below that here
        bound = cond * (res + 1e-15)
        assert np.abs(x - want).max() <= bound * np.abs(want).max(), (eps, cond)
        assert np.abs(x - want).max() < 1e-9 * np.abs(want).max(), (eps, cond)


def test_a_singular_mean_falls_back_to_the_dense_solve():
    """``K(psi) = K1 cos psi`` has a zero mean, so the preconditioner's harmonic-0 block is
    singular (no damping, no mass term at m = 0): the dense path takes over and still
    solves the (regular) equations."""
    N = 256
    psi = 2 * np.pi * np.arange(N) / N
    n = 2
    M = np.eye(n)
    C = np.zeros((N, n, n))
    K = np.multiply.outer(np.cos(psi), np.diag([1.0, 2.0])) + np.diag([0.0, 0.0])
    Q = np.stack([np.cos(2 * psi), np.sin(psi)], axis=-1)
    x, res, how = solve_periodic(C, K, M, Q, 1.0)
    assert how == "dense"
    A = co._dense(C, K, M, 1.0, None, N, n, n)
    assert np.linalg.norm(A @ x.ravel() - Q.ravel()) <= 1e-10 * np.linalg.norm(Q)


def test_singular_equations_raise():
    N = 16
    C = np.zeros((N, 1, 1))
    K = np.zeros((N, 1, 1))                 # q'' = Q: no periodic solution for a mean load
    with pytest.raises(np.linalg.LinAlgError):
        solve_periodic(C, K, np.eye(1), np.ones((N, 1)), 1.0)
