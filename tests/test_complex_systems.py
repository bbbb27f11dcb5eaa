"""A complex ``A(t)`` (a system written in complex coordinates, e.g. a forward/backward
whirl pair) goes through ``fb.floquet`` with automatic steps like a real one.

Checked against exact answers: a constant diagonal system (exponents known in closed
form, including the branch of their imaginary parts), and the real form of a complex
system, ``x = u + i v``, ``[u; v]' = [[Re A, -Im A], [Im A, Re A]] [u; v]``, whose
multipliers are those of ``A`` and their conjugates (an exact change of coordinates)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import floquet_blade as fb

T = 2 * np.pi


def whirl(t):
    """A complex periodic system: harmonic +1 only in one entry (not conjugate-symmetric)."""
    return np.array([[-0.2 + 0.5j * np.exp(1j * t), 1.0], [-1.0 + 0.3j, -0.1 + 0.2j * np.cos(t)]])


def real_form(t):
    a = whirl(t)
    return np.block([[a.real, -a.imag], [a.imag, a.real]])


def test_constant_complex_system_has_its_exponents_exactly():
    # x' = diag(3.2 i, -0.1 + 0.4 i) x: exponents 3.2 i and -0.1 + 0.4 i, the periodic
    # parts constant; the principal logarithm would give 0.2 i for the first
    res = fb.floquet(lambda t: np.diag([3.2j, -0.1 + 0.4j]), T)
    assert res.status == 0
    got = np.sort_complex(res.exponents)
    want = np.sort_complex(np.array([3.2j, -0.1 + 0.4j]))
    assert np.allclose(got, want, rtol=0, atol=1e-12)


def test_complex_system_against_dop853_with_automatic_steps():
    rtol = 1e-9
    res = fb.floquet(whirl, T, rtol=rtol)
    sol = solve_ivp(lambda t, y: (whirl(t) @ y.reshape(2, 2)).ravel(), (0, T),
                    np.eye(2, dtype=complex).ravel(), method="DOP853", rtol=1e-13, atol=1e-15)
    Q = sol.y[:, -1].reshape(2, 2)
    err = np.linalg.norm(res.monodromy - Q) / np.linalg.norm(Q)
    assert res.status == 0 and np.iscomplexobj(res.monodromy)
    # the truth's own error is ~1e-13; the engine's estimate bounds its error
    assert err <= res.error_estimate + 1e-12 and res.error_estimate <= 10 * rtol


@pytest.mark.parametrize("steps", [None, 48])
def test_real_form_has_the_multipliers_and_their_conjugates(steps):
    c = fb.floquet(whirl, T, steps=steps)
    r = fb.floquet(real_form, T, steps=steps)
    want = np.sort_complex(np.concatenate([c.multipliers, np.conj(c.multipliers)]))
    got = np.sort_complex(r.multipliers)
    # both are the same integration in two coordinates: agreement to the larger of
    # their error estimates (times the conditioning of a 2 x 2 eigenproblem, ~1)
    tol = 10 * max(c.error_estimate, r.error_estimate) + 1e-13
    assert np.allclose(got, want, rtol=0, atol=tol)
    # exponents: the complex system's are among the real form's (the real form has each
    # with its conjugate as well), to the multipliers' tolerance through s = ln(lambda) / T
    tol_s = tol / (np.min(np.abs(c.multipliers)) * T)
    for s in c.exponents:
        assert np.min(np.abs(r.exponents - s)) < tol_s
