"""The batched engine against independent truth: the balanced matrix exponential
(``expm.expm_batch``), the balancing diagonal (``methods._balance``), batched periodic
deflation (``spectra._deflated_eigvals_batch``), and results that do not depend on how
systems are batched or how steps are blocked (``floquet_batch``, ``monodromy_factors``)."""

from __future__ import annotations


import numpy as np
import pytest
import scipy.linalg as sl
from scipy.optimize import linear_sum_assignment

import floquet_blade as fb
from floquet_blade.engine.expm import expm_batch

from floquet_blade.engine import kernels, methods, spectra, steps as engine_steps  # noqa: E402

def rel_fro(got, want):
    """Relative Frobenius error over the last two axes."""
    return np.linalg.norm(got - want, axis=(-2, -1)) / np.linalg.norm(want, axis=(-2, -1))


def random_with_norm(rng, shape, norm):
    """Random normal matrices scaled to the given 1-norm (the norm expm_batch scales by)."""
    X = rng.normal(size=shape)
    return X * (norm / np.abs(X).sum(axis=-2).max(axis=-1))[..., None, None]


def match(got, want):
    """``got`` reordered one-to-one to be closest to ``want`` (relative distance)."""
    got, want = np.asarray(got), np.asarray(want)
    cost = np.abs(want[:, None] - got[None, :]) / np.abs(want)[:, None]
    r, c = linear_sum_assignment(cost)
    return got[c[np.argsort(r)]]


# ----------------------------------------------------------------------------------------
# 1. expm_batch


# ||X||_1 = 0.8 is the threshold: 0.79 needs no squaring, 0.81 one, 5 three. Larger norms
# are checked against mpmath: scipy's expm is off by ~1e-13 already at norm 8 here.
NORMS = [1e-3, 0.5, 0.79, 0.81, 3.0, 5.0]


@pytest.mark.parametrize("norm", NORMS)
def test_expm_batch_matches_scipy(norm):
    rng = np.random.default_rng(11)
    X = random_with_norm(rng, (6, 5, 5), norm)
    want = np.array([sl.expm(x) for x in X])
    # both are backward stable; for ||X|| <= 5 both agree to a few eps, 1e-13 is ~500 eps
    assert rel_fro(expm_batch(X), want).max() < 1e-13


@pytest.mark.parametrize("norm", [8.0, 25.0, 60.0])
def test_expm_batch_large_norm_against_high_precision(norm):
    # at these norms scipy's expm itself drifts to ~1e-13 relative for random matrices
    # (expm_batch stays near 1e-15), so the truth is mpmath at 40 digits
    mp = pytest.importorskip("mpmath")
    rng = np.random.default_rng(12)
    X = random_with_norm(rng, (3, 5, 5), norm)
    with mp.workdps(40):
        want = np.array([np.array(mp.expm(mp.matrix(x.tolist())).tolist(), dtype=float)
                         for x in X])
    # squaring error ~ ||X|| eps: 60 * 2.2e-16 = 1.3e-14; tolerance 1e-13
    assert rel_fro(expm_batch(X), want).max() < 1e-13


@pytest.mark.parametrize("norm", NORMS)
def test_expm_batch_scale_undoes_a_power_of_two_imbalance(norm):
    # X = D Z D^-1 with D = diag(2^k), k in [-10, 10] (entries spread by up to 2^40):
    # exp(X) = D exp(Z) D^-1 exactly, and D^-1 E D is exact arithmetic (powers of two), so
    # the error of expm_batch(X, scale=diag D) measured in Z's coordinates must be that of
    # a well-scaled exponential.
    rng = np.random.default_rng(13)
    B, n = 6, 5
    Z = random_with_norm(rng, (B, n, n), norm)
    d = 2.0 ** rng.integers(-10, 11, size=(B, n))
    d[:, 0], d[:, 1] = 2.0 ** -10, 2.0 ** 10  # the full range in every matrix
    ratio = d[:, None, :] / d[:, :, None]  # (D^-1 Z D)_ij = Z_ij d_j / d_i
    X = Z / ratio  # = D Z D^-1, exact
    want = np.array([sl.expm(z) for z in Z])
    E = expm_batch(X, scale=d)
    assert rel_fro(E * ratio, want).max() < 1e-13  # same tolerance as the unscaled test
    # one scale per matrix or one for all: the same numbers
    E0 = expm_batch(X[:1], scale=d[0])
    assert np.array_equal(E0, E[:1])
    # only the ratios d_j / d_i matter, and 2^k d has exactly the same ratios
    assert np.array_equal(expm_batch(X, scale=d * 2.0 ** 7), E)


def test_expm_batch_unit_scale_and_batch_independence():
    rng = np.random.default_rng(14)
    # norms spread so that the members need 0 to 6 squarings
    X = np.concatenate([random_with_norm(rng, (1, 4, 4), v)
                        for v in (0.1, 0.7, 1.0, 5.0, 40.0)])
    E = expm_batch(X)
    assert np.array_equal(expm_batch(X, scale=np.ones(4)), E)
    for i in range(len(X)):  # each member alone: bitwise the same as in the batch
        assert np.array_equal(expm_batch(X[i]), E[i])
        assert np.array_equal(expm_batch(X[i:i + 1]), E[i:i + 1])
    # leading axes are kept
    assert expm_batch(X.reshape(5, 1, 4, 4)).shape == (5, 1, 4, 4)


# blade state [q, dq/dpsi] of uncoupled modes q_i'' + c_i q_i' + k_i q_i = 0
K_BLADE = np.array([1.0, 40.0, 150.0, 600.0])
C_BLADE = np.array([0.02, 0.1, 0.3, 1.0])


def blade_matrix(k=K_BLADE, c=C_BLADE):
    m = k.size
    A = np.zeros((2 * m, 2 * m))
    A[:m, m:] = np.eye(m)
    A[m:, :m] = -np.diag(k)
    A[m:, m:] = -np.diag(c)
    return A


def blade_exp(h, k=K_BLADE, c=C_BLADE):
    """exp(h A) in closed form: per mode the underdamped oscillator's transition matrix."""
    m = k.size
    E = np.zeros((2 * m, 2 * m))
    for i in range(m):
        w = np.sqrt(k[i] - c[i] ** 2 / 4)
        g = np.exp(-c[i] * h / 2)
        cs, sn = np.cos(w * h), np.sin(w * h)
        E[i, i] = g * (cs + c[i] / (2 * w) * sn)
        E[i, m + i] = g * sn / w
        E[m + i, i] = -g * k[i] * sn / w
        E[m + i, m + i] = g * (cs - c[i] / (2 * w) * sn)
    return E


@pytest.mark.parametrize("h", [0.02, 0.05, 0.2])
def test_expm_batch_balanced_blade_state_is_accurate(h):
    A = blade_matrix()
    X = h * A
    assert np.abs(X).sum(axis=0).max() >= 12  # unscaled: 600 h, 4 to 8 squarings
    d = methods._balance(A[None])  # (1, n): the engine's own balancing
    assert np.abs(X * d[0][None, :] / d[0][:, None]).sum(axis=0).max() < 0.2 * 600 * h
    want = blade_exp(h)
    nz = want != 0
    E = expm_batch(X, scale=d[0])
    # every entry to ~10 eps of itself (entries span 1e-3 .. 1e2); the closed form has a
    # few eps of its own. Zeros of the structure stay exactly zero.
    assert np.max(np.abs(E - want)[nz] / np.abs(want[nz])) < 2e-14
    assert np.all(E[~nz] == 0)
    assert rel_fro(E, sl.expm(X)) < 1e-13
    # in a batch of steps, with the (..., 1, n) shape _balance gives for a system
    Xs = np.stack([X, 0.5 * X, 0.25 * X])[None]  # (1, 3, n, n)
    Es = expm_batch(Xs, scale=methods._balance(A[None, None]))
    for j, hj in enumerate((h, h / 2, h / 4)):
        w = blade_exp(hj)
        assert np.max(np.abs(Es[0, j] - w)[nz] / np.abs(w[nz])) < 2e-14


# ----------------------------------------------------------------------------------------
# 2. _balance


def is_power_of_two(x):
    mant, _ = np.frexp(x)
    return np.all(x > 0) & np.all(mant == 0.5)


def test_balance_powers_of_two_and_shape():
    rng = np.random.default_rng(21)
    P, m, n = 3, 7, 6
    sample = rng.normal(size=(P, m, n, n)) * 2.0 ** rng.integers(-12, 12, size=(P, 1, n, 1))
    d = methods._balance(sample)
    assert d.shape == (P, 1, n)
    assert is_power_of_two(d)
    # each system is balanced on its own: the same diagonal alone as in the batch
    for p in range(P):
        assert np.array_equal(methods._balance(sample[p:p + 1]), d[p:p + 1])
    # a single system (m, n, n) gives (1, n)
    assert methods._balance(sample[0]).shape == (1, n)


def test_balance_undoes_a_known_imbalance():
    # M = D0 Z D0^-1 with Z > 0 of order one and D0 = diag(2^k), k in [-12, 12]: the
    # balancing diagonal must be D0 up to a common factor, within LAPACK's radix-2
    # steps and its 0.95 stopping rule (a factor of 4 overall); the imbalance was 2^24.
    rng = np.random.default_rng(22)
    P, m, n = 8, 3, 6
    D0 = 2.0 ** rng.integers(-12, 13, size=(P, n))
    Z = np.abs(rng.normal(size=(P, m, n, n))) + 0.5
    sample = D0[:, None, :, None] * Z / D0[:, None, None, :]
    r = methods._balance(sample)[:, 0, :] / D0
    assert np.all(r.max(axis=-1) / r.min(axis=-1) <= 4)


def test_balance_blade_scales_q_by_its_frequency():
    m = K_BLADE.size
    d = methods._balance(np.stack([blade_matrix(), 0.5 * blade_matrix()]))  # (1, 2m)
    assert d.shape == (1, 2 * m)
    assert is_power_of_two(d)
    # D^-1 A D has the blocks (d_v/d_q) and k (d_q/d_v): balanced when d_v/d_q = sqrt(k);
    # LAPACK balances in powers of two, so within a factor of 2
    ratio = d[0, m:] / d[0, :m]
    w = np.sqrt(K_BLADE)
    assert np.all(ratio >= w / 2) and np.all(ratio <= 2 * w)


def test_balance_zero_and_nonfinite_samples():
    n = 4
    zero = np.zeros((2, 5, n, n))
    d = methods._balance(zero)
    assert d.shape == (2, 1, n) and np.all(d == 1.0)
    # a zero system beside a non-trivial one: ones for it, the other balanced alone
    mixed = np.stack([np.zeros((5, 2 * n, 2 * n)), np.broadcast_to(blade_matrix(), (5, 8, 8))])
    dm = methods._balance(mixed)
    assert np.all(dm[0] == 1.0)
    assert np.array_equal(dm[1], methods._balance(mixed[1]))
    assert not np.all(dm[1] == 1.0)
    for bad in (np.nan, np.inf, -np.inf):
        s = np.ones((2, 5, n, n))
        s[1, 3, 2, 1] = bad
        assert methods._balance(s) is None


# ----------------------------------------------------------------------------------------
# 3. _deflated_eigvals_batch


def cyclic_factors(rng, blocks, N):
    """Factors ``F_j = U_{j+1} B U_j^T`` (random orthogonal ``U_j``, ``U_N = U_0``), so that
    ``F_{N-1} ... F_0 = U_0 B^N U_0^T``. ``blocks``: per-factor diagonal entries (real) or
    ``(r, theta)`` pairs (a 2x2 block ``r R(theta)``, multipliers ``r^N exp(+-i N theta)``).
    Returns the factors and the exact multipliers."""
    mats, exact = [], []
    for b in blocks:
        if isinstance(b, tuple):
            r, th = b
            mats.append(r * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]]))
            exact += [r ** N * np.exp(1j * N * th), r ** N * np.exp(-1j * N * th)]
        else:
            mats.append(np.array([[b]]))
            exact.append(b ** N + 0j)
    Bm = sl.block_diag(*mats)
    n = Bm.shape[0]
    U = [np.linalg.qr(rng.normal(size=(n, n)))[0] for _ in range(N)]
    U.append(U[0])
    F = np.array([U[j + 1] @ Bm @ U[j].T for j in range(N)])
    return F, np.array(exact)


def assert_multipliers(got, exact, rtol):
    got = match(got, exact)
    err = np.abs(got - exact) / np.abs(exact)  # relative to each multiplier's own size
    assert err.max() < rtol, (got, exact, err)


def test_deflated_eigvals_spread_over_74_orders():
    # d = (0.01, 1, 2) per factor over 32 factors: multipliers 1e-64, 1, 2^32. eig of the
    # product alone gets 1e-64 wrong by ~70 orders.
    rng = np.random.default_rng(31)
    Fs, exact = zip(*[cyclic_factors(rng, [0.01, 1.0, 2.0], 32) for _ in range(3)])
    F = np.stack(Fs)
    W = spectra._deflated_eigvals_batch(F)
    assert W.shape == (3, 3)
    for b in range(3):
        # factor round-off eps * 200 (the per-factor spread) over 32 factors: ~1e-12
        assert_multipliers(W[b], exact[b], 1e-8)
        assert np.array_equal(W[b], spectra._deflated_eigvals(F[b]))
    # the premise: the plain product's eigenvalues miss the smallest multiplier
    lam = np.linalg.eigvals(methods._ordered_product(F[0]))
    assert np.min(np.abs(match(lam, exact[0]) - exact[0]) / np.abs(exact[0])) < 1e-8
    assert np.max(np.abs(match(lam, exact[0]) - exact[0]) / np.abs(exact[0])) > 1e-3


N_MIX = 64


def per_factor(total_exponents):
    """Per-factor magnitudes whose N_MIX-th powers are 10^e."""
    return [10.0 ** (e / N_MIX) for e in total_exponents]


def mixed_batch():
    """Products needing different treatment (n = 4, 64 factors each)."""
    rng = np.random.default_rng(32)
    cases = {
        # spread 1e-3 > SPREAD: eig of the product is used as is
        "no spread": [(1.0, 0.3)] + per_factor([-1.0, -3.0]),
        # 1, 1, 1e-30, 3e-31: the two-sided path (both ends within reach 1e-7)
        "two-sided": [(1.0, 0.2)] + per_factor([-30.0, -30.5]),
        # 1e40 | 1, 0.1 | 1e-40: a middle gap, periodic deflation with one dominant
        # multiplier, 32 factor groups
        "deflation k=1": per_factor([40.0, 0.0, -1.0, -40.0]),
        # 1e20, 1e19 | 1 | 1e-20: two dominant, 16 groups
        "deflation k=2": per_factor([20.0, 19.0, 0.0, -20.0]),
        # a complex pair in the middle of the gap: 1e35 | |1| (pair) | 1e-45
        "deflation pair": per_factor([35.0]) + [(1.0, 0.7)] + per_factor([-45.0]),
        # 1e10 | 1, 0.3 | 1e-10: 8 groups alone (16 if sized by the batch's largest rho)
        "deflation G=8": per_factor([10.0, 0.0, -0.5, -10.0]),
    }
    out = {name: cyclic_factors(rng, blocks, N_MIX) for name, blocks in cases.items()}
    return list(out), np.stack([f for f, _ in out.values()]), [e for _, e in out.values()]


def test_deflated_eigvals_mixed_batch_accuracy_and_independence(monkeypatch):
    names, F, exact = mixed_batch()
    # record which products the two-sided path accepted / handed on to deflation
    calls = []
    real_pick = spectra._pick_two_sided

    def spy(lam, small, reach):
        vals, sm = real_pick(lam, small, reach)
        calls.append((np.sort(np.abs(lam))[::-1].copy(), vals is not None))
        return vals, sm

    monkeypatch.setattr(spectra, "_pick_two_sided", spy)
    W = spectra._deflated_eigvals_batch(F)
    monkeypatch.undo()
    for b, name in enumerate(names):
        # per-factor spread at most 10^(80/64) = 18 -> round-off ~ 64 * 18 eps ~ 3e-13
        assert_multipliers(W[b], exact[b], 1e-8)
    # premises: the paths named above are taken (top-level calls come first, in order)
    top = calls[:5]
    assert [ok for _, ok in top] == [True, False, False, False, False]
    assert len(calls) > 5  # the deflated tails go through the two-sided path again
    # batch independence: alone, in reverse order, and in a partial batch, bitwise equal
    for b in range(len(names)):
        assert np.array_equal(spectra._deflated_eigvals(F[b]), W[b]), names[b]
    Wr = spectra._deflated_eigvals_batch(F[::-1].copy())
    assert np.array_equal(Wr[::-1], W)
    sub = [5, 0, 2]
    assert np.array_equal(spectra._deflated_eigvals_batch(F[sub]), W[sub])
    # duplicates in one bucket: each the same as alone
    dup = spectra._deflated_eigvals_batch(F[[2, 2, 3, 3]])
    assert np.array_equal(dup, W[[2, 2, 3, 3]])


def test_deflated_eigvals_singular_member_leaves_the_others_alone():
    # a product with an exact zero multiplier (every factor singular): inverting the stack
    # fails, the two-sided path falls back member by member; the others must not notice
    names, F, exact = mixed_batch()
    rng = np.random.default_rng(34)
    Fs, ex = cyclic_factors(rng, per_factor([40.0, 0.0, -20.0]) + [0.0], N_MIX)
    B = np.concatenate([F, Fs[None]])
    with np.errstate(all="ignore"):  # the singular member's inverse side is inf / nan
        W = spectra._deflated_eigvals_batch(B)
        alone = [spectra._deflated_eigvals(B[b]) for b in range(len(B))]
    for b in range(len(B)):
        assert np.array_equal(W[b], alone[b])
    for b in range(len(F)):
        assert_multipliers(W[b], exact[b], 1e-8)
    got = W[-1][np.argsort(-np.abs(W[-1]))]
    assert_multipliers(got[:3], ex[:3], 1e-8)
    # the zero multiplier: deflated off the others, not round-off of 1e40 (~1e24)
    assert abs(got[3]) < 1e-30


def test_deflated_eigvals_40_orders_either_side():
    # the brief's three well separated magnitudes, n = 3: 1e-40, 1, 1e40
    rng = np.random.default_rng(33)
    F, exact = cyclic_factors(rng, per_factor([-40.0, 0.0, 40.0]), N_MIX)
    W = spectra._deflated_eigvals(F)
    assert_multipliers(W, exact, 1e-8)
    lam = np.linalg.eigvals(methods._ordered_product(F))
    assert np.max(np.abs(match(lam, exact) - exact) / np.abs(exact)) > 1e-3  # needed


# ----------------------------------------------------------------------------------------
# 4. floquet_batch: batch composition, Liouville

T = 2 * np.pi
STEPS = 256
# states [x, y, x', y']: x'' + c1 (1 + 0.5 cos t) x' + (1.3 + 0.4 cos t) x + mu cos t y = 0,
#                        y'' + c2 y' + k2 y + mu cos t x = 0
#                 c1     c2     k2    mu
FAMILY = np.array([
    [0.02, 0.2, 4.0, 0.3],     # no spread (all multipliers > 0.5)
    [0.02, 3.5, 40.0, 0.3],    # y pair ~1.7e-5: two-sided
    [0.02, 14.65, 40.3, 0.3],  # y overdamped: 1e-10, 1e-30 beside ~0.94: deflation
    [0.0, 6.0, 50.0, 0.5],     # y pair ~6.5e-9: two-sided
    [0.05, 12.0, 20.0, 0.3],   # 3.5e-6, 5e-28: deflation
    [0.02, 1.0, 9.0, 0.2],     # no spread (y pair 0.043)
    [0.02, 14.65, 40.3, 0.0],  # uncoupled: y multipliers exp(r T) known exactly
    [0.02, 2.0, 400.0, 0.3],   # stiff y: balancing saves 3 squarings per step
])
UNCOUPLED = 6


def family(par):
    par = np.asarray(par, float)

    def A(t):
        t = np.asarray(t, float)
        P = par.shape[0]
        c1, c2, k2, mu = (par[:, i][:, None] for i in range(4))
        ct = np.cos(t)[None, :]
        out = np.zeros((P, t.size, 4, 4))
        out[:, :, 0, 2] = 1.0
        out[:, :, 1, 3] = 1.0
        out[:, :, 2, 0] = -(1.3 + 0.4 * ct)
        out[:, :, 2, 2] = -c1 * (1 + 0.5 * ct)
        out[:, :, 2, 1] = -mu * ct
        out[:, :, 3, 0] = -mu * ct
        out[:, :, 3, 1] = -k2
        out[:, :, 3, 3] = -c2
        return out

    return A


def run(idx):
    return fb.floquet_batch(family(FAMILY[list(idx)]), T, n=4, steps=STEPS)


@pytest.fixture(scope="module")
def family_results():
    return run(range(len(FAMILY)))


def test_floquet_batch_is_independent_of_batch_composition(family_results):
    full = family_results
    P = len(FAMILY)
    # premises: both kinds of products are present
    assert [r.used_schur for r in full] == [False, True, True, True, True, False, True, False]
    compositions = [[2, 4], [4, 2], [0, 1, 2, 3, 4, 5], [6, 3, 7]] + [[p] for p in range(P)]
    # 4 copies: 32 systems make the step blocks smaller (2048 // 32 = 64 steps, not 256)
    tiled = list(range(P)) * 4
    for idx in compositions + [tiled]:
        part = run(idx)
        for r, p in zip(part, idx):
            assert np.array_equal(r.multipliers, full[p].multipliers), (idx, p)
            assert r.spectral_radius == full[p].spectral_radius, (idx, p)
            assert np.array_equal(r.monodromy, full[p].monodromy), (idx, p)


def test_automatic_steps_do_not_depend_on_the_batch():
    # steps=None: every system gets its own first guess, comparison and refinements, so a
    # system's result is the same bit for bit in any batch (the issue-14 map: batch size 7
    # against the default changed 97 of 861 points by up to 8.9e-6). The family spans
    # spread and unspread products and step counts from 46 to 320.
    P = len(FAMILY)

    def auto(idx, **kw):
        return fb.floquet_batch(family(FAMILY[list(idx)]), T, n=4, rtol=1e-8, **kw)

    full = auto(range(P))
    assert len({r.steps for r in full}) > 1  # premise: the systems need different counts
    for idx in ([3, 1], [7, 0, 5], [p for p in range(P)][::-1], [2] * 3, [6]):
        part = auto(idx)
        for r, p in zip(part, idx):
            assert r.steps == full[p].steps, (idx, p)
            assert np.array_equal(r.monodromy, full[p].monodromy), (idx, p)
            assert np.array_equal(r.multipliers, full[p].multipliers), (idx, p)
            assert np.array_equal(r.exponents, full[p].exponents), (idx, p)
            assert r.error_estimate == full[p].error_estimate, (idx, p)
    for r in full:  # and each meets the tolerance it was asked for
        assert r.status == 0 and r.error_estimate <= 1e-8, r.message
    # resolve="least-stable" (what a map asks for) keeps the independence too
    top = auto(range(P), resolve="least-stable")
    for p in (0, 4, 6):
        one = auto([p], resolve="least-stable")[0]
        assert np.array_equal(one.exponents, top[p].exponents)


def test_floquet_batch_multipliers_satisfy_liouville(family_results):
    for par, r in zip(FAMILY, family_results):
        c1, c2 = par[0], par[1]
        trace_int = -(c1 + c2) * T  # the cos t term of the damping integrates to zero
        logdet = np.sum(np.log(np.abs(r.multipliers)))
        # Magnus keeps det exact (3-point Gauss is exact for the trace); what is tested is
        # that each tiny multiplier is right relative to itself. 1e-9 relative in log.
        assert abs(logdet - trace_int) <= 1e-9 * abs(trace_int), (par, logdet, trace_int)
        assert r.status == 0


def test_floquet_batch_uncoupled_small_multipliers_exact(family_results):
    # mu = 0: the y mode has constant coefficients, its multipliers are exp(r T) with
    # r the roots of r^2 + c2 r + k2 = 0 (here 1.0e-10 and 1.1e-30, below 0.94 from x)
    c1, c2, k2, mu = FAMILY[UNCOUPLED]
    assert mu == 0
    disc = np.sqrt(c2 ** 2 / 4 - k2)
    exact = np.exp(np.array([-c2 / 2 + disc, -c2 / 2 - disc]) * T)
    got = np.sort(np.abs(family_results[UNCOUPLED].multipliers))[:2][::-1]
    # constant A: each step factor is exp(h A) to round-off; 256 steps -> ~1e-13.
    # Relative to each multiplier's own size (eig(Q) alone would miss 1e-30 entirely).
    assert np.all(np.abs(got - exact) / exact < 1e-9), (got, exact)


# ----------------------------------------------------------------------------------------
# 5. step blocks do not change the factors


def blade_family(P=20, seed=51):
    rng = np.random.default_rng(seed)
    par = np.column_stack([rng.uniform(0, 0.1, P), rng.uniform(0.5, 3, P),
                           rng.uniform(20, 600, P), rng.uniform(0, 0.5, P)])
    return family(par)


@pytest.mark.parametrize("method", ["magnus6", "magnus4", "hsu", "rk4"])
@pytest.mark.parametrize("edges", [(), (1.0, 4.5)])
def test_monodromy_factors_do_not_depend_on_step_blocks(monkeypatch, method, edges):
    sampler = blade_family()
    scale = methods._balance(sampler(T * np.arange(16) / 16))
    assert scale.shape == (20, 1, 4)
    ref, grid, nfev = methods.monodromy_factors(sampler, T, 300, method, edges, 0.0, scale)
    N = grid.size - 1
    assert ref.shape == (20, N, 4, 4) and N >= 300
    # default: 16 steps, then 2**20 // (20 * 16 * 8) = 409 -> 256 per block; 64 bytes -> 16
    monkeypatch.setattr(methods, "FACTOR_BLOCK_BYTES", 64)
    F64, grid64, nfev64 = methods.monodromy_factors(sampler, T, 300, method, edges, 0.0, scale)
    assert np.array_equal(grid64, grid) and nfev64 == nfev
    assert np.array_equal(F64, ref)
    # a block size given by the caller (as floquet and floquet_batch do)
    F7, _, _ = methods.monodromy_factors(sampler, T, 300, method, edges, 0.0, scale, 7)
    assert np.array_equal(F7, ref)
    # all steps in one call of the step map
    monkeypatch.setattr(methods, "FACTOR_MIN_BLOCK", N)
    F1, _, _ = methods.monodromy_factors(sampler, T, 300, method, edges, 0.0, scale)
    assert np.array_equal(F1, ref)
    # and one system alone gives its own factors, bitwise

    def one(t):
        return sampler(t)[7:8]

    Fo, _, _ = methods.monodromy_factors(one, T, 300, method, edges, 0.0, scale[7:8])
    assert np.array_equal(Fo[0], ref[7])


# ----------------------------------------------------------------------------------------
# the first step guess: the balanced-norm shortcut gives the same count
@pytest.mark.parametrize("mu", [0.0, 0.1, 0.6, 1.2])
def test_initial_steps_shortcut_gives_the_same_count(mu, monkeypatch):
    """rho(A) <= ||(D^-1 A D)^16||_1^(1/16): when that bound already implies no more steps
    than the harmonic content does, the eigenvalues are skipped; the count must be the
    same as with them (low mu: the spectral radius decides; reversed flow: the harmonics
    do, and the eigenvalues are skipped)."""
    from floquet_blade.rotor import blade_system as model
    case = fb.load_case("uniform").with_(bending_modes=2, torsion_modes=1)
    bb = model.build_batch(case.with_(mu=mu), [{"kappa": k} for k in (0.3, 0.5, 0.7)])
    probe = np.asarray(bb.A_batch(2 * np.pi * np.arange(64) / 64))
    meth = methods.METHODS["magnus6"]
    full = engine_steps._initial_steps(probe, 2 * np.pi, meth, 1e-4)
    calls = []
    real = np.linalg.eigvals
    monkeypatch.setattr(np.linalg, "eigvals", lambda a: calls.append(1) or real(a))
    fast = engine_steps._initial_steps(probe, 2 * np.pi, meth, 1e-4, methods._balance(probe))
    assert fast == full
    if mu == 0.0:   # constant A: only the spectral radius can set the count
        assert calls
    if mu == 1.2:   # reversed flow: the harmonic content sets it, no eigenvalues needed
        assert not calls


# ----------------------------------------------------------------------------------------
# the batch path's shortcuts: compiled balancing, the first guess of each system, the trace


@pytest.mark.skipif(not kernels.enabled(), reason="compiled kernels off")
def test_compiled_balance_is_lapacks():
    # the compiled scaling loop must give LAPACK dgebal's diagonal (job "S", no
    # permutation), exactly: imbalances up to 2^30, zero rows and columns, zero matrices
    import scipy.linalg
    rng = np.random.default_rng(61)
    for trial in range(200):
        n = int(rng.integers(1, 18))
        M = np.abs(rng.normal(size=(n, n))) * 2.0 ** rng.integers(-15, 16, size=(n, 1)) \
            / 2.0 ** rng.integers(-15, 16, size=(1, n))
        if trial % 3 == 0:
            M[rng.random((n, n)) < 0.3] = 0.0
        if trial % 50 == 0:
            M[:] = 0.0
        gebal = scipy.linalg.get_lapack_funcs("gebal", (M,))
        _B, _lo, _hi, d, info = gebal(M, scale=1, permute=0)
        assert info == 0
        assert np.array_equal(kernels.balance(M[None])[0], d), trial


def test_first_guess_of_each_system_is_its_own():
    # _initial_steps_each (vectorized, transforms only the entries that vary) against
    # _initial_steps on each system alone: systems with constant entries, a constant
    # system, and harmonics 1 to 9
    rng = np.random.default_rng(62)
    m, n = 64, 6
    t = 2 * np.pi * np.arange(m) / m
    probes = []
    for p in range(7):
        A0 = rng.normal(size=(n, n)) * 2.0 ** rng.integers(-4, 5)
        A = np.broadcast_to(A0, (m, n, n)).copy()
        if p:
            k = 1 + (p * 3) % 9
            A[:, 1, 2] += rng.normal() * np.cos(k * t)
            A[:, 4, 0] += 1e-3 * rng.normal() * np.sin(p * t)
        probes.append(A)
    probe = np.stack(probes)
    for rtol in (1e-4, 1e-9):
        for name in ("magnus6", "rk4"):
            meth = methods.METHODS[name]
            each = engine_steps._initial_steps_each(probe, 2 * np.pi, meth, rtol,
                                                    methods._balance(probe))
            alone = [engine_steps._initial_steps(probe[p], 2 * np.pi, meth, rtol)
                     for p in range(len(probes))]
            assert each.tolist() == alone, (rtol, name)


def test_batch_trace_integral_with_and_without_a_seam_jump():
    # smooth A, no edges: the trapezoid rule on the first-guess samples is used; it is
    # exact for tr A = -(c + e cos t + f sin 3t): int = -2 pi c. A with a jump at the seam
    # (tr A = -c - s (t mod 2 pi)): the 32/64-sample check fails and the Gauss rule on
    # the edge-split intervals (exact for a linear trace) gives -2 pi c - s 2 pi^2.
    c = np.array([0.1, 0.3, 0.7])

    def smooth(t):
        A = np.zeros((3, t.size, 2, 2))
        A[:, :, 0, 1] = 1.0
        A[:, :, 1, 0] = -(1.0 + 0.2 * np.cos(t))
        A[:, :, 1, 1] = -(c[:, None] + 0.05 * np.cos(t) + 0.02 * np.sin(3 * t))
        return A

    def jump(t):
        A = smooth(t)
        A[:, :, 1, 1] = -c[:, None] - 0.01 * np.mod(t, 2 * np.pi)
        return A

    for r, cp in zip(fb.floquet_batch(smooth, 2 * np.pi, n=2, rtol=1e-8), c):
        assert r.trace_integral == pytest.approx(-2 * np.pi * cp, rel=1e-13, abs=1e-14)
        assert r.status == 0 and r.liouville_residual < 1e-9
    for r, cp in zip(fb.floquet_batch(jump, 2 * np.pi, n=2, rtol=1e-6), c):
        exact = -2 * np.pi * cp - 0.01 * 2 * np.pi ** 2
        assert r.trace_integral == pytest.approx(exact, rel=1e-12)


def test_a_batch_with_select_is_sampled_only_for_the_systems_still_refining():
    # A_batch(t, select=idx) (the protocol of evaluate.BatchSampler): the engine then samples
    # only the systems it still integrates. Each system's result must be bit for bit that of
    # the same batch without ``select`` (its rows are the same numbers), and the systems
    # sampled must be fewer: the family's step counts differ (46 to 320), so refining the
    # slow ones alone leaves the others out.
    P = len(FAMILY)
    A_all = family(FAMILY)
    sampled = {"plain": 0, "select": 0}
    seen = []

    def plain(t):
        a = A_all(t)
        sampled["plain"] += a.shape[0] * a.shape[1]
        return a

    def selecting(t, select=None):
        idx = np.arange(P) if select is None else np.asarray(select)
        seen.append(idx)
        a = family(FAMILY[idx])(t)
        sampled["select"] += a.shape[0] * a.shape[1]
        return a

    want = fb.floquet_batch(plain, T, n=4, rtol=1e-8)
    got = fb.floquet_batch(selecting, T, n=4, rtol=1e-8)
    assert len({r.steps for r in want}) > 1            # premise: different step counts
    for r, w in zip(got, want):
        assert r.steps == w.steps
        assert np.array_equal(r.monodromy, w.monodromy)
        assert np.array_equal(r.multipliers, w.multipliers)
        assert r.error_estimate == w.error_estimate
        assert r.nfev == w.nfev                         # instants of one system, as before
    assert any(idx.size < P for idx in seen)
    assert all(np.all(np.diff(idx) > 0) and idx.min() >= 0 and idx.max() < P for idx in seen)
    assert sampled["select"] < 0.8 * sampled["plain"], sampled


def test_a_batch_select_of_the_wrong_size_is_refused():
    def bad(t, select=None):
        return family(FAMILY)(t)                       # ignores select: all 8 systems

    with pytest.raises(fb.InputError, match="A_batch"):
        fb.floquet_batch(bad, T, n=4, rtol=1e-8)
