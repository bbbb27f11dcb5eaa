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
from floquet_blade.rotor.quartic import (characteristic_polynomial, coupling_ratio, frozen_quartic,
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
    labels = fig.axes[2].get_legend_handles_labels()[1]
    assert "general form" in labels and "JA 21 (R11 + s S11)" in labels
    with pytest.raises(InputError):
        characteristic_polynomial(np.eye(3), np.eye(3), np.eye(3))


def test_ja21_coupling_ratio_on_ch34_follows_ja():
    """CH-34, kappa = 0.5 (EA on the quarter chord), mu = 0.22, x_theta = 0.

    JA 21 as the seed writes it, ``eta = -(R11 + s S11) / (a_T s^2 + (b_T + p11) s + g_T
    + q11)``: (i) it is the same number built from the named coefficients of
    ``fb.aero_coefficients`` and the structural diagonal; (ii) it is exactly zero wherever
    the flow is forward on the whole lifting span (R11 = S11 = 0 there, docs/model.md section 4);
    (iii) JA reports the coupling ratio largest near psi = 270 deg (reference README,
    qualitative: the seed's figure is not readable numerically)."""
    case = fb.load_case("ch34")
    psi = np.linspace(0.0, 2 * np.pi, 73)
    fq = frozen_quartic(case, psi=psi)
    st = fb.generalized(case)
    co = fb.aero_coefficients(case, psi=psi)
    om = case.rotor.omega
    X, Y = st.kinds.index("bending"), st.kinds.index("torsion")
    s = fq.roots
    col = lambda a: np.asarray(a)[:, None]  # noqa: E731
    want = ja21_coupling_ratio(s, (st.M[Y, Y] + co.M_a[Y, Y]), st.C[Y, Y] / om,
                               st.K[Y, Y] / om ** 2, p11=col(co.p11[0] / om),
                               q11=col(co.q11[0] / om ** 2), R11=col(co.R11[0] / om ** 2),
                               S11=col(co.S11[0] / om))
    np.testing.assert_allclose(fq.eta_ja, want, rtol=1e-10, atol=1e-15)
    r0 = max(case.rotor.hinge_offset, case.blade.root_cutout)
    forward = -case.mu * case.rotor.radius * np.sin(psi) <= r0
    assert forward.sum() > 40 and not np.all(forward)
    assert np.all(np.abs(fq.eta_ja[forward]) <= 1e-12 * np.max(np.abs(fq.eta_ja)))
    # the bending root (lowest positive frequency): largest |eta| on the retreating side
    k = np.argmin(np.where(s.imag > 0, s.imag, np.inf), axis=1)
    eta_b = np.abs(fq.eta_ja[np.arange(psi.size), k])
    assert 240.0 <= np.degrees(psi[np.argmax(eta_b)]) <= 300.0


class _TorsionFirst:
    """A generalized structure with its coordinates listed torsion first: the same blade,
    the coordinates permuted (M, C, K and the shapes alike)."""

    def __init__(self, st):
        self._st = st
        self.order = [list(st.kinds).index("torsion"), list(st.kinds).index("bending")]
        ix = np.ix_(self.order, self.order)
        self.M, self.C, self.K = (np.asarray(x, float)[ix] for x in (st.M, st.C, st.K))
        self.kinds = tuple(st.kinds[i] for i in self.order)
        self.labels = tuple(st.labels[i] for i in self.order)

    def shapes(self, r):
        return tuple(np.asarray(x)[self.order] for x in self._st.shapes(r))


def test_quartic_with_torsion_listed_before_bending(two_mode):
    """The quartic picks its bending and torsion coordinates by kind, not by position: a
    structure listing torsion first gives the same roots, matrices (in bending, torsion
    order), coupling ratios and JA 21 ratios as the usual order, at x_theta != 0 so that the
    structural couplings are non-zero too."""
    from floquet_blade.structure import generalized

    case = two_mode.with_(x_theta=0.03)
    st = generalized(case)
    flipped = _TorsionFirst(st)
    assert flipped.kinds == ("torsion", "bending")
    psi = np.linspace(0, 2 * np.pi, 13)
    a = frozen_quartic(case, mu=0.45, kappa=0.6, psi=psi, structure=st)
    b = frozen_quartic(case, mu=0.45, kappa=0.6, psi=psi, structure=flipped)
    assert a.labels == b.labels
    for x, y in ((a.M, b.M), (a.C, b.C), (a.K, b.K), (a.roots, b.roots), (a.eta, b.eta),
                 (a.eta_ja, b.eta_ja)):
        np.testing.assert_allclose(y, x, rtol=1e-12, atol=1e-12 * np.max(np.abs(x)))
