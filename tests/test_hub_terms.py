"""Every term of the rigid rotor on its hub (floquet_blade/rotor/hub.py) against Lagrange's
equations, with all of them non-zero at once.

Independent truth: the kinetic energy of ``Nb`` rigid lag blades, each a line of mass
(``int m = m_b``, ``int m rho = S_b``, ``int m rho^2 = I_b``) at ``rho`` from a lag hinge at
``e`` on an arm turning with the shaft, the shaft at the hub point ``(x + h theta,
y + h phi)`` (``docs/ground-resonance.md``: roll ``phi`` and pitch ``theta`` move the hub
point through the hub's height ``h``), the hub's own mass on ``x, y`` and the fuselage's
inertias on ``phi, theta``; derived with sympy, linearized about the radial blades, plus the
springs and viscous dampers (lag spring, damper, hub) as generalized forces. The library's
``A(psi)`` (the Schur-complement assembly, both the numpy and the compiled path) must equal
``[[0, I], [-M^-1 K, -M^-1 C]]`` of those equations, solved by ``numpy.linalg.solve``.

Each case has every kind of term non-zero: a hinge offset, a lag spring, an anisotropic
hub (masses, springs and dampers differ in x and y), mistuned blades (one heavier, so the
Schur complement's cross term ``sum_k S_k^2 / I_k sin psi_k cos psi_k`` is non-zero, and
one with its own damper), and the fuselage's roll and pitch at a non-zero height.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.engine import kernels
from floquet_blade.rotor.hub import rotor_blades

import sympy as sp
from lagrange import total_derivative

TWO_PI = 2 * math.pi


@pytest.fixture(scope="module")
def lagrange():
    """``f(m_b, S_b, I_b, e, h, psi_k) -> (M, C, K)`` (5 x 5 in ``zeta, x, y, phi, theta``):
    one blade's linearized Lagrange equations at azimuth ``psi_k`` (time in azimuth,
    ``Omega = 1``)."""
    t = sp.symbols("t")
    mb, Sb, Ib, e, h, p0 = sp.symbols("m_b S_b I_b e h psi0")
    Q0 = sp.symbols("z X Y F H")
    Q1 = sp.symbols("zd Xd Yd Fd Hd")
    Q2 = sp.symbols("zdd Xdd Ydd Fdd Hdd")
    zeta, x, y, phi, theta = Q0
    psi = t + p0
    hub = sp.Matrix([x + h * theta, y + h * phi])
    P = hub + e * sp.Matrix([sp.cos(psi), sp.sin(psi)])           # the lag hinge
    n = sp.Matrix([sp.cos(psi + zeta), sp.sin(psi + zeta)])        # along the blade

    def ddt(f):
        return total_derivative(f, t, Q0, Q1, Q2)

    vP, vn = ddt(P), ddt(n)
    T = mb / 2 * vP.dot(vP) + Sb * vP.dot(vn) + Ib / 2 * vn.dot(vn)
    zero = {q: 0 for q in Q0 + Q1 + Q2}
    M, C, K = sp.zeros(5, 5), sp.zeros(5, 5), sp.zeros(5, 5)
    for i in range(5):
        Ei = ddt(T.diff(Q1[i])) - T.diff(Q0[i])
        for j in range(5):
            M[i, j] = sp.simplify(Ei.diff(Q2[j]).xreplace(zero))
            C[i, j] = sp.simplify(Ei.diff(Q1[j]).xreplace(zero))
            K[i, j] = sp.simplify(Ei.diff(Q0[j]).xreplace(zero))
    return sp.lambdify((mb, Sb, Ib, e, h, p0, t), [M, C, K], "numpy")


def _reference(case, lagrange, psi):
    """``A(psi)`` of Lagrange's equations plus the springs and dampers (state
    ``[zeta_k, x, y, (roll), (pitch), rates]``, the library's order)."""
    blades = rotor_blades(case)
    hub, om, nb = case.hub, case.rotor.omega, case.rotor.blades
    rot = list(hub.rotations)
    u = ["x", "y"] + rot
    nh = len(u)
    N = nb + nh
    # the sympy coordinates (zeta, x, y, phi, theta) -> the library's columns
    where = {"x": nb, "y": nb + 1}
    for i, a in enumerate(rot):
        where["phi" if a == "roll" else "theta"] = nb + 2 + i
    M, C, K = np.zeros((N, N)), np.zeros((N, N)), np.zeros((N, N))
    h = hub.height if rot else 0.0
    for k0, b in enumerate(blades):
        Mk, Ck, Kk = (np.array(a, dtype=float) for a in
                      lagrange(b.m_b, b.S_b, b.I_b, b.e_l, h, TWO_PI * k0 / nb, psi))
        idx = [k0] + [where.get(c, -1) for c in ("x", "y", "phi", "theta")]
        keep = [i for i, c in enumerate(idx) if c >= 0]
        ix = np.ix_([idx[i] for i in keep], [idx[i] for i in keep])
        sub = np.ix_(keep, keep)
        M[ix] += Mk[sub]
        C[ix] += Ck[sub]
        K[ix] += Kk[sub]
        assert not b.branches
        K[k0, k0] += (b.k_spring + b.k) / om ** 2
        C[k0, k0] += b.c / om
    for i, a in enumerate(u):
        j = nb + i
        M[j, j] += {"x": hub.m_x, "y": hub.m_y}.get(a) or getattr(hub, f"I_{a}")
        K[j, j] += getattr(hub, f"k_{a}") / om ** 2
        C[j, j] += getattr(hub, f"c_{a}") / om
    A = np.zeros((2 * N, 2 * N))
    A[:N, N:] = np.eye(N)
    A[N:, :N] = -np.linalg.solve(M, K)
    A[N:, N:] = -np.linalg.solve(M, C)
    return A, np.linalg.cond(M)


HAMMOND = fb.load_case("hammond1974")
MISTUNED = {"lag_spring": 3.0e4, "k_y": 9.0e5, "m_y": 5000.0,
            "blades.2.mass_scale": 1.07, "blades.3.lag_damper.c": 1500.0}
CASES = {
    "mistuned, anisotropic": HAMMOND.with_(**MISTUNED),
    "three blades, mistuned": HAMMOND.with_(**{**MISTUNED, "rotor.blades": 3,
                                               "blades.2.mass_scale": 0.95}),
    "roll and pitch": HAMMOND.with_(**MISTUNED, I_roll=5000.0, k_roll=2.0e6, c_roll=1.0e4,
                                    I_pitch=20000.0, k_pitch=5.0e6, c_pitch=2.0e4,
                                    height=1.5),
    "pitch alone": HAMMOND.with_(**MISTUNED, I_pitch=12000.0, k_pitch=4.0e6,
                                 c_pitch=3.0e4, height=0.8),
}


@pytest.mark.parametrize("compiled", [False, True])
@pytest.mark.parametrize("name", sorted(CASES))
def test_rigid_rotor_is_lagranges_equations(lagrange, name, compiled, monkeypatch):
    """Every entry of ``A(psi)`` at five azimuths (bound: the conditioning of the mass
    matrix times a few hundred round-offs of the largest entry)."""
    if compiled and not kernels.enabled():
        pytest.skip("the compiled kernels are off (FLOQUET_BLADE_NUMBA=0)")
    if not compiled:
        monkeypatch.setattr(kernels, "enabled", lambda: False)
    case = CASES[name]
    b = rotor_blades(case)
    assert b[0].e_l > 0 and b[0].k_spring > 0 and len({x.S_b for x in b}) == 2
    sys = fb.build_rotor(case)
    for psi in (0.0, 0.37, 1.9, 3.3, 5.2):
        ref, cond = _reference(case, lagrange, psi)
        got = np.asarray(sys.A(psi)).reshape(ref.shape)
        tol = 200 * cond * np.finfo(float).eps * np.abs(ref).max()
        assert np.abs(got - ref).max() < tol, (psi, np.abs(got - ref).max() / np.abs(ref).max())


def test_the_reference_has_every_coupling(lagrange):
    """The Lagrangian's blade-hub couplings are all non-zero in these cases (so a dropped
    term cannot hide): mass ``S_b (-sin, cos)``, Coriolis ``-2 S_b (cos, sin)`` and
    centrifugal ``S_b (sin, -cos)`` on the hub rows, the hinge offset's lag stiffness
    ``e S_b``, and the Schur complement's cross term."""
    M, C, K = (np.array(a, dtype=float) for a in lagrange(6.0, 20.0, 90.0, 0.3, 1.5, 0.0, 0.7))
    s, c = math.sin(0.7), math.cos(0.7)
    np.testing.assert_allclose(M[0, 1:3], [-20.0 * s, 20.0 * c], rtol=1e-14)
    np.testing.assert_allclose(C[1:3, 0], [-40.0 * c, -40.0 * s], rtol=1e-14)
    np.testing.assert_allclose(K[1:3, 0], [20.0 * s, -20.0 * c], rtol=1e-14)
    assert abs(K[0, 0] - 0.3 * 20.0) < 1e-14 * 6
    assert abs(M[3, 3] - 6.0 * 1.5 ** 2) < 1e-12 and abs(M[1, 4] - 6.0 * 1.5) < 1e-12
    b = rotor_blades(CASES["mistuned, anisotropic"])
    w = np.array([x.S_b ** 2 / x.I_b for x in b])
    pk = 0.37 + TWO_PI * np.arange(len(b)) / len(b)
    assert abs(np.sum(w * np.sin(pk) * np.cos(pk))) > 1e-3 * w.sum()
