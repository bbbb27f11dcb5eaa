"""The step exponential at a degree chosen from a tolerance (``expm_batch(..., tol=)``):
its error against scipy's ``expm`` stays below the tolerance (plus round-off), the tail
bound it is chosen from bounds the true truncation error, and without ``tol`` (or where it
saves nothing) the result is the degree-16 one bit for bit."""

import math

import numpy as np
import pytest
import scipy.linalg

from floquet_blade.engine import expm

EPS = np.finfo(float).eps


def _stack(rng, B, n, norm, nonnormal=1.0):
    X = rng.standard_normal((B, n, n)) / np.sqrt(n)
    X += nonnormal * np.triu(rng.standard_normal((B, n, n)), 1) / np.sqrt(n)
    return X * (norm / np.abs(X).sum(axis=-2).max(axis=-1))[:, None, None]


@pytest.mark.parametrize("norm", [0.9, 1.5, 3.0, 11.0])
@pytest.mark.parametrize("tol", [1e-6, 1e-10, 1e-13])
def test_error_below_the_tolerance(norm, tol):
    rng = np.random.default_rng(int(norm * 10) + int(-math.log10(tol)))
    X = _stack(rng, 12, 40, norm)
    got = expm.expm_batch(X, tol=tol)
    for k in range(X.shape[0]):
        ref = scipy.linalg.expm(X[k])
        err = np.abs(got[k] - ref).sum(axis=0).max() / np.abs(ref).sum(axis=0).max()
        # truncation (the bound: tol) plus the round-off of the evaluation and squarings
        assert err <= tol + 1e3 * EPS, (k, err)


@pytest.mark.parametrize("m", [8, 12, 16])
def test_tail_bound_bounds_the_truncation(m):
    rng = np.random.default_rng(m)
    X = _stack(rng, 6, 12, 1.4, nonnormal=3.0)
    for x in X:
        X4 = np.linalg.matrix_power(x, 4)
        n1 = np.abs(x).sum(axis=0).max()
        n4 = np.abs(X4).sum(axis=0).max()
        bound = expm._tail_bound(np.array([n1]), np.array([n4]), m)[0]
        taylor = sum(np.linalg.matrix_power(x, k) / math.factorial(k) for k in range(m + 1))
        true = np.abs(scipy.linalg.expm(x) - taylor).sum(axis=0).max()
        assert true <= bound * (1 + 1e-12) + 1e3 * EPS
        assert bound <= n1 ** (m + 1) / math.factorial(m + 1) * math.exp(n1)  # never looser


def test_degree_and_squarings_follow_the_tolerance():
    """A loose tolerance takes a lower degree (fewer products) and still meets it."""
    rng = np.random.default_rng(5)
    X = _stack(rng, 8, 40, 1.5)
    ref = np.array([scipy.linalg.expm(x) for x in X])
    errs = {}
    for tol in (1e-4, 1e-8, 1e-14):
        got = expm.expm_batch(X, tol=tol)
        errs[tol] = np.max(np.abs(got - ref)) / np.max(np.abs(ref))
        assert errs[tol] <= tol + 1e3 * EPS
    assert errs[1e-4] > errs[1e-14]          # the loose one truncates visibly more


def test_without_a_saving_the_result_is_the_default_bit_for_bit():
    rng = np.random.default_rng(2)
    small = _stack(rng, 5, 40, 0.7)           # no squaring at degree 16: nothing to save
    np.testing.assert_array_equal(expm.expm_batch(small, tol=1e-12), expm.expm_batch(small))
    few = _stack(rng, 5, 8, 1.5)              # below TOL_FROM states
    np.testing.assert_array_equal(expm.expm_batch(few, tol=1e-12), expm.expm_batch(few))
    d = 2.0 ** rng.integers(-3, 4, size=40)
    big = _stack(rng, 5, 40, 1.5)
    got = expm.expm_batch(big, scale=d, tol=1e-12)
    ref = np.array([scipy.linalg.expm(x) for x in big])
    assert np.max(np.abs(got - ref)) <= 1e-12 * np.max(np.abs(ref)) + 1e3 * EPS
