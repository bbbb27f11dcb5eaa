"""The 2-mode frozen-azimuth quartic (JA 22) and coupling ratio (JA 21).

Truths: for the 2-mode blade the roots of det(s^2 M + s C(psi) + K(psi)) are the
eigenvalues of A(psi) (exact identity of the companion form); the polynomial evaluated at
any s equals the 2 x 2 determinant; JA 22 is the general form with only aerodynamic
couplings; eta makes [1, eta] a null vector of the frozen matrix at each root.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.errors import InputError
from floquet_blade.quartic import (characteristic_polynomial, coupling_ratio, frozen_quartic,
                                   ja21_coupling_ratio, ja22_polynomial, polynomial_roots)

CASES = Path(__file__).resolve().parents[1] / "cases"


@pytest.fixture(scope="module")
def two_mode():
    case = fb.load_case(CASES / "uniform.toml")
    return case.with_(bending_modes=1, torsion_modes=1, elements=10)


@pytest.mark.parametrize("mu,kappa,x_theta", [(0.22, 0.5, 0.0), (0.45, 0.4, 0.03),
                                              (0.8, 0.6, -0.02)])
def test_quartic_roots_are_eigenvalues_of_A(two_mode, mu, kappa, x_theta):
    case = two_mode.with_(x_theta=x_theta)
    psi = np.linspace(0, 2 * np.pi, 25)
    fq = frozen_quartic(case, mu=mu, kappa=kappa, psi=psi)
    A = fb.build_system(case, mu=mu, kappa=kappa)(psi)
    for k in range(psi.size):
        eig = np.linalg.eigvals(A[k])
        for s in fq.roots[k]:
            assert np.min(np.abs(eig - s)) < 1e-9 * max(1.0, abs(s))


def test_polynomial_is_the_determinant():
    rng = np.random.default_rng(1)
    M, C, K = (rng.normal(size=(5, 2, 2)) for _ in range(3))
    p = characteristic_polynomial(M, C, K)
    for s in (0.3 + 1.2j, -2.0 + 0.1j, 4.0):
        det = np.linalg.det(s * s * M + s * C + K)
        val = np.array([np.polyval(p[i], s) for i in range(5)])
        np.testing.assert_allclose(val, det, rtol=1e-12, atol=1e-12)


def test_ja22_is_the_special_case():
    rng = np.random.default_rng(2)
    a_B, b_B, g_B, a_T, b_T, g_T = rng.uniform(0.5, 2.0, size=6)
    P11, Q11, p11, q11, m11, R11, S11 = rng.normal(size=(7, 4))
    M = np.zeros((4, 2, 2))
    M[:, 0, 0], M[:, 1, 1] = a_B, a_T
    C = np.zeros((4, 2, 2))
    C[:, 0, 0], C[:, 1, 1], C[:, 1, 0] = b_B + P11, b_T + p11, S11
    K = np.zeros((4, 2, 2))
    K[:, 0, 0], K[:, 1, 1], K[:, 0, 1], K[:, 1, 0] = g_B + Q11, g_T + q11, m11, R11
    ja = ja22_polynomial(a_B, b_B, g_B, a_T, b_T, g_T, P11=P11, Q11=Q11, p11=p11, q11=q11,
                         m11=m11, R11=R11, S11=S11)
    np.testing.assert_allclose(ja, characteristic_polynomial(M, C, K), rtol=1e-13, atol=1e-13)
    s = polynomial_roots(ja)
    eta_ja = ja21_coupling_ratio(s, a_T, b_T, g_T, p11=p11[:, None], q11=q11[:, None],
                                 R11=R11[:, None], S11=S11[:, None])
    np.testing.assert_allclose(eta_ja, coupling_ratio(s, M, C, K), rtol=1e-12)


def test_coupling_ratio_gives_the_mode_shape(two_mode):
    fq = frozen_quartic(two_mode.with_(x_theta=0.02), mu=0.4, kappa=0.45,
                        psi=np.linspace(0, 2 * np.pi, 13))
    for k in range(fq.psi.size):
        for s, eta in zip(fq.roots[k], fq.eta[k]):
            D = s * s * fq.M + s * fq.C[k] + fq.K[k]
            v = np.array([1.0, eta])
            assert np.linalg.norm(D @ v) < 1e-7 * np.linalg.norm(D) * np.linalg.norm(v)


def test_quartic_needs_two_modes_and_plots(two_mode):
    with pytest.raises(InputError):
        frozen_quartic(two_mode.with_(bending_modes=2))
    fig = frozen_quartic(two_mode, mu=0.3).plot()
    assert isinstance(fig, matplotlib.figure.Figure)
    with pytest.raises(InputError):
        characteristic_polynomial(np.eye(3), np.eye(3), np.eye(3))
