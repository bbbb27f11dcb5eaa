"""The first step guess's spectral radius from as few eigenvalue problems as the bounds
allow (``steps._largest_radius``): the same number as ``eigvals`` of every sample."""

import numpy as np
import pytest

from floquet_blade.engine import methods, steps


def _stack(rng, m, n, nonnormal):
    """``m`` samples whose spectral radii are close, some strongly non-normal (a large
    bound far above the radius) so that the largest bound is not the largest radius."""
    out = []
    for k in range(m):
        lam = rng.uniform(-4.0, -0.1, n) * (1.0 + 0.02 * k)
        S = np.eye(n) + nonnormal * rng.standard_normal((n, n)) / np.sqrt(n)
        out.append(S @ np.diag(lam) @ np.linalg.inv(S))
    return np.array(out)


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("nonnormal", [0.1, 3.0])
def test_largest_radius_is_the_largest_eigenvalue_magnitude(seed, nonnormal):
    rng = np.random.default_rng(seed)
    X = _stack(rng, 4, 20, nonnormal)
    balance = methods._balance(X)
    bounds = steps._power_bound(X, balance) * (1.0 + 1e-10)
    rho = np.max(np.abs(np.linalg.eigvals(X)), axis=-1)
    assert np.all(bounds >= rho)
    assert steps._largest_radius(X, balance, bounds) == np.max(rho)
    deep = steps._deep_bound(X, np.broadcast_to(balance, X.shape[:-1]))
    assert np.all(deep * (1.0 + 1e-10) >= rho)
    assert np.all(deep <= bounds)            # 256th power: tighter than the 16th


def test_largest_radius_when_the_largest_bound_is_not_the_largest_radius():
    n = 20
    rng = np.random.default_rng(7)
    A = np.diag(np.linspace(-1.0, -0.5, n)) + np.triu(rng.standard_normal((n, n)) * 4.0, 1)
    B = np.diag(np.linspace(-1.2, -0.1, n))          # normal: its bound is its radius
    X = np.array([A, B])
    balance = np.ones((1, n))                         # no balancing: A keeps a large bound
    bounds = steps._power_bound(X, balance) * (1.0 + 1e-10)
    assert bounds[0] > bounds[1]
    assert steps._largest_radius(X, balance, bounds) == pytest.approx(1.2, rel=1e-14)
    bounds[0] = np.inf                                # a bound that overflowed
    assert steps._largest_radius(X, balance, bounds) == pytest.approx(1.2, rel=1e-14)


@pytest.mark.parametrize("n", [16, 24, 40])
def test_first_guess_unchanged(n):
    """``_initial_steps`` with the bounds gives the count of the radius of all samples."""
    rng = np.random.default_rng(n)
    A0 = _stack(rng, 1, n, 0.5)[0]
    A1 = rng.standard_normal((n, n)) / np.sqrt(n)
    t = 2 * np.pi * np.arange(64) / 64
    probe = A0 + np.cos(t)[:, None, None] * A1 + np.sin(3 * t)[:, None, None] * A1.T
    meth = methods.METHODS["magnus6"]
    for rtol in (1e-6, 1e-8, 1e-10):
        got = steps._initial_steps(probe, 2 * np.pi, meth, rtol, methods._balance(probe))
        assert got == steps._initial_steps(probe, 2 * np.pi, meth, rtol, None)
