"""The compiled kernels (``floquet_blade.engine.kernels``) against independent truth: the matrix
exponential of a constant system (scipy), Magnus' exactness for commuting ``A(t)``, the
numpy code they replace, explicit products, and results that do not depend on the batch."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sl

pytest.importorskip("numba")

import floquet_blade as fb  # noqa: E402
from floquet_blade.engine import kernels  # noqa: E402
from floquet_blade.engine.expm import expm_batch  # noqa: E402

from floquet_blade.engine import methods  # noqa: E402
GL3 = np.array([0.5 - math.sqrt(15) / 10, 0.5, 0.5 + math.sqrt(15) / 10])


def rel_fro(got, want):
    return np.linalg.norm(got - want, axis=(-2, -1)) / np.linalg.norm(want, axis=(-2, -1))


def blade_like(rng, n2=5):
    """A companion matrix [[0, I], [-K, -C]] with frequencies 1..20 (a stiff torsion mode)."""
    w2 = np.linspace(1.0, 20.0, n2) ** 2
    K = np.diag(w2) + 0.3 * rng.normal(size=(n2, n2))
    C = 0.05 * np.eye(n2) + 0.2 * rng.normal(size=(n2, n2))
    return np.block([[np.zeros((n2, n2)), np.eye(n2)], [-K, -C]])


@pytest.fixture(autouse=True)
def _kernels_on(monkeypatch):
    monkeypatch.delenv(kernels.ENV, raising=False)
    assert kernels.enabled()


# ----------------------------------------------------------------------------------------
# magnus6_factors
@pytest.mark.parametrize("h", [1e-3, 0.02, 0.05, 0.2, 0.6])
def test_constant_system_factor_is_expm(h):
    """A constant A: every Magnus commutator vanishes and the factor is exp(h A); h up to
    0.6 needs up to 5 squarings here (||h A||_1 ~ 250). scipy's expm is the reference;
    both are backward stable, 1e-12 relative allows for the conditioning of exp(h A)."""
    rng = np.random.default_rng(3)
    A = blade_like(rng)
    S = np.broadcast_to(A, (4, 3) + A.shape)                  # 4 steps, 3 nodes
    want = sl.expm(h * A)
    for scale in (None, methods._balance(A[None])):
        F = kernels.magnus6_factors(S, np.full(4, h), scale)
        assert rel_fro(F, want).max() < 1e-12


def test_commuting_polynomial_system_is_exact():
    """A(t) = f(t) M with f a quintic: A commutes with itself, Omega = (int f) M exactly,
    and the 3-node Gauss rule integrates a quintic exactly (Magnus-6 is then exact)."""
    rng = np.random.default_rng(5)
    M = blade_like(rng, 3) * 0.05
    f = np.polynomial.Polynomial([0.3, -1.0, 2.0, 0.5, -0.7, 0.2])
    grid = np.array([0.0, 0.4, 0.7, 1.3, 2.0])
    h = np.diff(grid)
    t = grid[:-1, None] + h[:, None] * GL3[None, :]
    S = f(t)[..., None, None] * M
    F = kernels.magnus6_factors(S, h)
    Fi = f.integ()
    want = np.array([sl.expm((Fi(b) - Fi(a)) * M) for a, b in zip(grid[:-1], grid[1:])])
    assert rel_fro(F, want).max() < 1e-13


def _numpy_magnus6(S, h, scale):
    """The numpy path of methods._magnus6 on given samples (kernels switched off)."""
    A1, A2, A3 = S[..., 0, :, :], S[..., 1, :, :], S[..., 2, :, :]
    hh = h[:, None, None]
    a1 = hh * A2
    a2 = (math.sqrt(15) / 3) * hh * (A3 - A1)
    a3 = (10.0 / 3.0) * hh * (A3 - 2.0 * A2 + A1)
    c1 = methods._comm(a1, a2)
    c2 = -(1.0 / 60.0) * methods._comm(a1, 2.0 * a3 + c1)
    omega = a1 + a3 / 12.0 + (1.0 / 240.0) * methods._comm(-20.0 * a1 - a3 + c1, a2 + c2)
    return expm_batch(omega, scale)


@pytest.mark.parametrize("N", [1, 5, 32, 37, 70])
def test_magnus6_kernel_equals_the_numpy_formula(N):
    """Non-commuting samples, tiles of 32 with a remainder: the same formula as numpy's,
    so the two agree to rounding (1e-13 relative: a few hundred eps through ~15 products)."""
    rng = np.random.default_rng(N)
    A = blade_like(rng)
    S = A + 2.0 * rng.normal(size=(3, N, 3) + A.shape)       # 3 systems
    h = rng.uniform(0.01, 0.08, size=N)
    scale = methods._balance(S.reshape(3, 3 * N, 10, 10))
    got = kernels.magnus6_factors(S, h, scale)
    want = _numpy_magnus6(S, h, scale)
    assert got.shape == (3, N, 10, 10)
    assert rel_fro(got, want).max() < 1e-13


def test_magnus6_kernel_is_batch_independent_bitwise():
    """Each matrix is computed on its own: a system alone, in a batch, or with its steps
    split differently into tiles gives the same bits."""
    rng = np.random.default_rng(8)
    A = blade_like(rng)
    S = A + 2.0 * rng.normal(size=(5, 45, 3) + A.shape)
    h = rng.uniform(0.01, 0.08, size=45)
    scale = methods._balance(S.reshape(5, 135, 10, 10))
    all5 = kernels.magnus6_factors(S, h, scale)
    one = kernels.magnus6_factors(S[2], h, scale[2])
    split = np.concatenate([kernels.magnus6_factors(S[2, :13], h[:13], scale[2]),
                            kernels.magnus6_factors(S[2, 13:], h[13:], scale[2])])
    assert np.array_equal(all5[2], one)
    assert np.array_equal(one, split)


def test_magnus6_kernel_nonfinite_input_gives_nonfinite_output():
    """Overflowing or non-finite exponents come back non-finite (and the call returns):
    the engine's checks then report them, as they do for the numpy path."""
    A = np.zeros((3, 2, 3, 2, 2))
    A[0, :, :, 0, 1] = np.inf
    A[1, :, :, 0, 0] = 1e3           # exp(1000) overflows after 11 squarings
    A[2] = 1e305                     # a norm beyond any squaring
    F = kernels.magnus6_factors(A, np.array([1.0, 1.0]))
    for p in range(3):
        assert not np.all(np.isfinite(F[p]))


def test_magnus6_kernel_rejects_bad_shapes():
    with pytest.raises(ValueError, match=r"\(\.\.\., N, 3, n, n\)"):
        kernels.magnus6_factors(np.zeros((4, 2, 3, 3)), np.ones(4))


# ----------------------------------------------------------------------------------------
# ordered_product
@pytest.mark.parametrize("N", [1, 2, 3, 5, 32, 33, 65, 130])
def test_ordered_product_equals_the_explicit_product(N):
    """Against the product formed left to right; factors near the identity keep the
    product's condition moderate, so 1e-13 is a few hundred eps at N = 130."""
    rng = np.random.default_rng(N)
    F = np.eye(6) + 0.1 * rng.normal(size=(3, N, 6, 6))
    want = F[:, 0]
    for j in range(1, N):
        want = F[:, j] @ want
    got = kernels.ordered_product(F)
    assert rel_fro(got, want).max() < 1e-13


def test_ordered_product_is_batch_independent_bitwise():
    rng = np.random.default_rng(2)
    F = np.eye(4) + 0.3 * rng.normal(size=(7, 21, 4, 4))
    all7 = kernels.ordered_product(F)
    for p in (0, 3, 6):
        assert np.array_equal(all7[p], kernels.ordered_product(F[p]))
    assert np.array_equal(all7[1:4], kernels.ordered_product(F[1:4]))


def test_ordered_product_rejects_no_factors():
    with pytest.raises(ValueError, match="N >= 1"):
        kernels.ordered_product(np.zeros((2, 0, 3, 3)))


# ----------------------------------------------------------------------------------------
# the engine with and without the kernels
def mathieu(c):
    """Damped Mathieu x'' + c x' + (2 - 0.4 cos 2t) x = 0 for several c."""
    c = np.asarray(c, dtype=float)

    def A(t):
        out = np.zeros((c.size, t.size, 2, 2))
        out[:, :, 0, 1] = 1
        out[:, :, 1, 0] = -(2 - 0.4 * np.cos(2 * t))
        out[:, :, 1, 1] = -c[:, None]
        return out
    return A


def test_floquet_batch_same_with_and_without_kernels(monkeypatch):
    """The two paths agree to rounding, and both give Liouville's exact spectral radius
    exp(-c pi / 2) inside the stability region (the multipliers are a complex pair)."""
    c = np.array([0.0, 0.1, 0.2])
    on = fb.floquet_batch(mathieu(c), np.pi, n=2, steps=64)
    monkeypatch.setenv(kernels.ENV, "0")
    assert not kernels.enabled()
    off = fb.floquet_batch(mathieu(c), np.pi, n=2, steps=64)
    for a, b, ci in zip(on, off, c):
        assert np.allclose(a.multipliers, b.multipliers, rtol=1e-13, atol=1e-15)
        assert abs(a.spectral_radius - math.exp(-ci * np.pi / 2)) < 1e-12


def test_switched_off_kernels_are_not_called(monkeypatch):
    def boom(*a, **k):
        raise AssertionError("kernel called while switched off")
    monkeypatch.setattr(kernels, "magnus6_factors", boom)
    monkeypatch.setattr(kernels, "ordered_product", boom)
    monkeypatch.setenv(kernels.ENV, "0")
    res = fb.floquet_batch(mathieu([0.1]), np.pi, n=2, steps=32)
    assert abs(res[0].spectral_radius - math.exp(-0.1 * np.pi / 2)) < 1e-12
    monkeypatch.delenv(kernels.ENV)
    with pytest.raises(AssertionError, match="switched off"):
        fb.floquet_batch(mathieu([0.1]), np.pi, n=2, steps=32)


# ----------------------------------------------------------------------------------------
# first_order, trajectory
def test_first_order_form():
    """[[0, I], [L R]] against its blocks built by numpy."""
    rng = np.random.default_rng(4)
    L, R = rng.normal(size=(3, 4, 4)), rng.normal(size=(3, 7, 4, 8))
    A = kernels.first_order(L, R)
    assert A.shape == (3, 7, 8, 8)
    assert np.all(A[:, :, :4, :4] == 0.0) and np.all(A[:, :, :4, 4:] == np.eye(4))
    assert rel_fro(A[:, :, 4:, :], L[:, None] @ R).max() < 1e-15


def test_first_order_rejects_mismatched_shapes():
    with pytest.raises(ValueError, match=r"L \(P, a, b\) and R \(P, m, b, 2a\)"):
        kernels.first_order(np.zeros((2, 3, 4)), np.zeros((2, 5, 3, 6)))
    with pytest.raises(ValueError, match=r"R \(P, m, b, 2a\)"):
        kernels.first_order(np.zeros((2, 3, 3)), np.zeros((2, 5, 3, 5)))


def test_blade_sampler_same_with_and_without_kernels(monkeypatch):
    """The blade's A(psi) through the kernel and through numpy: equal to rounding."""
    from floquet_blade.rotor import blade_system as model
    case = fb.load_case("uniform").with_(mu=0.8)
    bb = model.build_batch(case, [{"kappa": k} for k in (0.35, 0.5, 0.65)])
    psi = np.linspace(0.0, 2 * np.pi, 23)
    on = np.array(bb.A_batch(psi))
    monkeypatch.setenv(kernels.ENV, "0")
    bb2 = model.build_batch(case, [{"kappa": k} for k in (0.35, 0.5, 0.65)])
    off = np.array(bb2.A_batch(psi))
    assert rel_fro(on, off).max() < 1e-14


def test_trajectory_equals_the_explicit_sequence():
    rng = np.random.default_rng(6)
    G, X0 = np.eye(5) + 0.2 * rng.normal(size=(4, 9, 5, 5)), rng.normal(size=(4, 5, 3))
    X = kernels.trajectory(G, X0, 10)
    want = X0
    for i in range(10):
        assert rel_fro(X[:, i], want).max() < 1e-14
        if i < 9:
            want = G[:, i] @ want
    with pytest.raises(ValueError, match=r"m >= 1"):
        kernels.trajectory(G, X0, 11)


def test_floquet_modes_same_with_and_without_kernels(monkeypatch):
    """Floquet modes go through ``trajectory``: the periodic parts agree to rounding."""
    sys = fb.PeriodicSystem(lambda t: np.array([[0.0, 1.0], [-(2 - 0.4 * np.cos(2 * t)), -0.1]]),
                            np.pi)
    on = fb.floquet(sys, steps=64).modes()
    monkeypatch.setenv(kernels.ENV, "0")
    off = fb.floquet(sys, steps=64).modes()
    assert np.allclose(on.periodic, off.periodic, rtol=1e-12, atol=1e-13)
    assert np.array_equal(on.harmonic_numbers, off.harmonic_numbers)


def test_large_systems_use_numpy(monkeypatch):
    """Above MAX_STATES (one OpenBLAS call per matrix is then faster) the numpy path runs;
    its result is the uncoupled oscillators' exact multipliers exp(+-i w T)."""
    def boom(*a, **k):
        raise AssertionError("kernel called for a large system")
    monkeypatch.setattr(kernels, "magnus6_factors", boom)
    monkeypatch.setattr(kernels, "ordered_product", boom)
    n2 = (kernels.MAX_STATES + 2) // 2
    w = np.linspace(0.5, 2.0, n2)
    A = np.block([[np.zeros((n2, n2)), np.eye(n2)], [-np.diag(w ** 2), np.zeros((n2, n2))]])
    res = fb.floquet(lambda t: A, 2 * np.pi, steps=128)
    want = np.exp(1j * np.concatenate([w, -w]) * 2 * np.pi)
    got = np.asarray(res.multipliers)
    assert all(np.min(np.abs(got - z)) < 1e-9 for z in want)


def test_import_without_a_writable_cache_directory():
    """numba refuses ``cache=True`` when it finds no writable cache directory (a read-only
    install without a home directory); the kernels then compile without a cache instead
    of breaking the import of the package."""
    import subprocess
    import sys
    code = (
        "import numba\n"
        "orig = numba.njit\n"
        "def njit(*a, **k):\n"
        "    if k.get('cache'):\n"
        "        raise RuntimeError('cannot cache function: no locator available')\n"
        "    return orig(*a, **k)\n"
        "numba.njit = njit\n"
        "import numpy as np\n"
        "from floquet_blade.engine import kernels\n"
        "F = np.array([[[2.0, 0.0], [0.0, 1.0]], [[1.0, 1.0], [0.0, 1.0]]])\n"
        "print(kernels.ordered_product(F).tolist())\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[[2.0, 1.0], [0.0, 1.0]]"


@pytest.mark.parametrize("n", [3, 20, 40])
def test_fused_passes_give_the_numpy_factors_bit_for_bit(monkeypatch, n):
    # engine/fused.py replaces the elementwise work of the numpy Magnus-6 step (n above
    # MAX_STATES) and of the Taylor blocks of expm_batch: same operations, same order, so
    # the factors and exponentials are the same with the kernels on or off
    from floquet_blade.engine import fused

    rng = np.random.default_rng(n)
    A0, A1 = (rng.standard_normal((n, n)) / np.sqrt(n) for _ in range(2))
    grid = np.linspace(0.0, 2 * np.pi, 38)
    t = methods._nodes(grid, GL3)
    A = A0 + np.cos(t)[:, None, None] * A1 - 0.5 * np.eye(n)
    scale = methods._balance(A)
    X = 0.4 * rng.standard_normal((2, 9, n, n)) / np.sqrt(n)
    d = 2.0 ** rng.integers(-3, 4, size=(2, 1, n))
    # the numpy Magnus-6 path (the tiles' kernel off), with the fused passes ...
    monkeypatch.setattr(kernels, "enabled", lambda m=None, limit=kernels.MAX_STATES: m is None)
    assert fused.enabled(A)
    F_on, _ = methods._magnus6(lambda s: A, grid, scale)
    E_on = expm_batch(X, scale=d)
    # ... and without them
    monkeypatch.setattr(fused, "enabled", lambda X: False)
    F_off, _ = methods._magnus6(lambda s: A, grid, scale)
    E_off = expm_batch(X, scale=d)
    assert np.array_equal(F_on, F_off)
    assert np.array_equal(E_on, E_off)
    # and right: the degree-16 Taylor polynomial with squaring, to round-off of the norm
    assert rel_fro(E_on[1, 4], sl.expm(X[1, 4])) < 1e-13 * n
