"""The dominant-harmonic rule without the full transform (``exponents._certain_dominant``):
the harmonic it settles by Parseval's identity is the one the full transform's rule picks,
and the exponent resolution returns the same harmonics as the full transform of every mode.
"""

import numpy as np
import pytest

from floquet_blade.engine import exponents


def _full_rule(Z, t, period, s):
    """The rule on the full transform: :func:`exponents._dominant` of every harmonic."""
    js, power, msq = exponents._harmonic_power(Z, t, period, s)
    return exponents._dominant(js, power), msq


def _modes(rng, K, n, m, spread):
    """Trajectories ``(K, n, m)`` at uniform samples: a few harmonics per mode, with the
    leading one's share of the power between ``spread`` and 1."""
    i = np.arange(m)
    H = (m - 1) // 2
    Z = np.zeros((K, n, m), complex)
    for k in range(K):
        js = rng.choice(np.arange(-H, H + 1), size=4, replace=False)
        amp = rng.uniform(0.0, 1.0, size=4)
        amp[0] = rng.uniform(spread, 1.0) * 4
        for j, a in zip(js, amp):
            v = rng.standard_normal(n) + 1j * rng.standard_normal(n)
            Z[k] += a * v[:, None] * np.exp(2j * np.pi * j * i / m)[None, :]
    return Z


@pytest.mark.parametrize("m", [64, 67, 69, 77, 128])
def test_certain_harmonic_is_the_full_rules_choice(m):
    rng = np.random.default_rng(m)
    period = 2 * np.pi
    t = period * np.arange(m) / m
    K, n = 60, 7
    Z = _modes(rng, K, n, m, spread=0.2)
    s = rng.uniform(-0.5, 0.0, K) + 1j * rng.uniform(-0.5, 0.5, K)
    j_full, msq_full = _full_rule(Z, t, period, s)
    p = Z * np.exp(-s[:, None, None] * t)
    mean_square = np.mean(p.real ** 2 + p.imag ** 2, axis=-1)
    j, ok = exponents._certain_dominant(p, mean_square)
    assert ok.any() and not ok.all()         # both the shortcut and the fallback are tested
    np.testing.assert_array_equal(j[ok], j_full[ok])
    # a settled harmonic holds more than half of the mode's power (Parseval)
    js, power, _ = exponents._harmonic_power(Z, t, period, s)
    share = power[np.arange(K), j + (js.size // 2)] / power.sum(axis=-1)
    assert np.all(share[ok] > 0.5)
    j_new, msq_new = exponents._dominant_harmonics(Z, t, period, s)
    np.testing.assert_array_equal(j_new, j_full)
    np.testing.assert_array_equal(msq_new, msq_full)


def test_ties_and_non_finite_modes_go_to_the_full_transform():
    m, n = 40, 5
    period = 2 * np.pi
    t = period * np.arange(m) / m
    i = np.arange(m)
    v = np.arange(1.0, n + 1)[:, None]
    real = v * np.cos(2 * np.pi * 3 * i / m)          # equal power at j = 3 and -3
    single = v * np.exp(-2j * np.pi * 2 * i / m)      # harmonic -2 alone
    bad = np.full((n, m), np.nan)
    zero = np.zeros((n, m))
    Z = np.array([real, single, bad, zero], complex)
    s = np.zeros(4, complex)
    p = Z * np.exp(-s[:, None, None] * t)
    j, ok = exponents._certain_dominant(p, np.mean(np.abs(p) ** 2, axis=-1))
    np.testing.assert_array_equal(ok, [False, True, False, False])
    assert j[1] == -2
    j_new, _ = exponents._dominant_harmonics(Z, t, period, s)
    np.testing.assert_array_equal(j_new, _full_rule(Z, t, period, s)[0])
    assert j_new[0] == -3                    # the tie: the lowest |j|, then the negative one


def test_non_uniform_samples_use_the_full_transform():
    rng = np.random.default_rng(3)
    period = 2 * np.pi
    t = np.sort(rng.uniform(0, period, 50))
    t[0] = 0.0
    Z = rng.standard_normal((6, 4, 50)) + 1j * rng.standard_normal((6, 4, 50))
    s = 1j * rng.uniform(-0.5, 0.5, 6)
    j_new, msq_new = exponents._dominant_harmonics(Z, t, period, s)
    j_full, msq_full = _full_rule(Z, t, period, s)
    np.testing.assert_array_equal(j_new, j_full)
    np.testing.assert_array_equal(msq_new, msq_full)


def _rotating(n, seed, w_max):
    """A vectorized ``A(t)`` of ``n`` states whose modes oscillate at 0.3 .. ``w_max`` per
    unit time (several harmonics per mode), with harmonics 1 and 2."""
    rng = np.random.default_rng(seed)
    B = rng.standard_normal((n, n)) / np.sqrt(n) + np.diag(rng.uniform(-1, 0, n))
    W = np.diag(np.linspace(0.3, w_max, n // 2))
    B[: n // 2, n // 2:] += W
    B[n // 2:, : n // 2] -= W
    C = 0.4 * rng.standard_normal((n, n)) / np.sqrt(n)

    def A(t):
        t = np.atleast_1d(t)
        return B + np.cos(t)[:, None, None] * C + np.sin(2 * t)[:, None, None] * C.T

    return A


@pytest.mark.parametrize("n", [6, 30])
def test_resolution_equals_the_full_transform_of_every_mode(n):
    """Exponents of a system whose modes rotate through several harmonics, resolved with
    the shortcut, against the rule applied to every mode's full transform."""
    import floquet_blade as fb

    res = fb.floquet(fb.PeriodicSystem(_rotating(n, n, 4.7), 2 * np.pi, vectorized=True),
                     rtol=1e-8)
    modes = exponents._modes_from(res.factors, res.grid, res.eigenvectors,
                                  res.exponents_principal, res.period)
    power = np.nan_to_num(modes.harmonic_power, nan=0.0, posinf=0.0)
    j = exponents._dominant(modes.harmonic_numbers, power)
    np.testing.assert_allclose(res.exponents,
                               res.exponents_principal + 2j * np.pi * j / res.period,
                               rtol=0, atol=1e-12)
    assert np.any(j != 0)


@pytest.mark.parametrize("steps, edges", [(16, None), (31, None), (69, None), (200, None),
                                          (40, (1.0, 2.5))])
def test_direct_resolution_equals_the_modes_transform(steps, edges):
    """``_resolve_direct`` forms only the harmonics' power (DFT product up to
    ``DFT_UP_TO`` samples, else the FFT's state sums; non-uniform samples through
    :func:`exponents._harmonics`): its harmonic and mean squares equal those of the
    rule applied to :meth:`FloquetResult.modes`' full harmonics, mode by mode."""
    import floquet_blade as fb

    sys = fb.PeriodicSystem(_rotating(8, steps, 3.1), 2 * np.pi, vectorized=True, edges=edges)
    res = fb.floquet(sys, steps=steps, refine=False, warn=False)
    s, ms = exponents._resolve_direct(res.factors, res.grid, res.eigenvectors,
                                      res.exponents_principal, res.period)
    modes = exponents._modes_from(res.factors, res.grid, res.eigenvectors,
                                  res.exponents_principal, res.period)
    power = np.nan_to_num(modes.harmonic_power, nan=0.0, posinf=0.0)
    j = exponents._dominant(modes.harmonic_numbers, power)
    np.testing.assert_array_equal(s, res.exponents_principal + 2j * np.pi * j / res.period)
    ref = np.mean(np.abs(modes.periodic) ** 2, axis=-2)
    np.testing.assert_allclose(ms, ref / ref.sum(axis=-1, keepdims=True), rtol=1e-13,
                               atol=1e-15)
    assert np.any(j != 0)
