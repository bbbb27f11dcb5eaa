"""Multipliers of the ordered product of step factors, accurate relative to their own size.

``eig`` of the multiplied-out monodromy matrix gives every multiplier an absolute error of
about ``eps * rho``: fine for the large ones, useless for a heavily damped mode beside a
neutral one. When the magnitudes spread (``schur="auto"``: the smallest below
``SPREAD * rho``) the multipliers come from the factors instead:

* *two-sided*: the large ones from ``eig(Q)``, the small ones as reciprocals of the large
  eigenvalues of ``Q^-1``, formed from the inverted factor groups;
* *periodic deflation* when a multiplier lies between the two ends: the dominant
  invariant subspace is carried through the factor groups with one QR step each, and the
  trailing blocks are treated in turn.

``schur="slycot"`` uses SLICOT's periodic Schur routines instead (for comparison).
Every product's result is the same in any batch.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg
from scipy.optimize import linear_sum_assignment

from .methods import _chunk_products, _ordered_product

__all__ = ["SPREAD"]

def slycot_available() -> bool:
    """Whether the optional dependency ``slycot`` (``schur="slycot"``) can be imported."""
    try:
        import slycot  # noqa: F401
    except ImportError:
        return False
    return True


def _periodic_schur_eigvals(chunks: np.ndarray) -> np.ndarray:
    """Eigenvalues of ``C[p-1] @ ... @ C[0]`` without forming it (SLICOT periodic Schur).

    ``slycot.mb03vd`` reduces the factors to periodic Hessenberg-triangular form and
    ``mb03wd`` (``job="S"``) to periodic real Schur form ``T_1 ... T_p``. The eigenvalues
    are then read from the form itself, not from ``mb03wd``'s own ``W``: a 1 x 1 block
    gives ``prod_j T_j[i, i]`` (summed in logarithms: no overflow or underflow), a 2 x 2
    block the eigenvalues of the product of its ``p`` blocks by periodic deflation.
    ``W`` multiplies the blocks out and so returns round-off for the small multipliers
    (``docs/engine.md``). For long real graded products (32 factors and more in the tests)
    ``mb03wd``'s Schur form itself is wrong; the default path does not use this one.
    """
    import slycot

    p, n = chunks.shape[0], chunks.shape[-1]
    # slycot wants A_1 * A_2 * ... * A_p with A[:, :, j-1] = A_j: A_1 is the last factor
    A = np.asfortranarray(np.transpose(chunks[::-1], (1, 2, 0)).astype(float))
    HQ, _tau = slycot.mb03vd(n, 1, n, A)
    H = np.asfortranarray(HQ.copy())
    for j in range(p):  # clear the reflectors stored below the Hessenberg/triangular parts
        H[:, :, j] = np.triu(H[:, :, j], -1 if j == 0 else 0)
    Z = np.zeros_like(H, order="F")
    T, _Z, _W = slycot.mb03wd("S", "N", n, 1, n, 1, n, H, Z)
    sub = np.diag(T[:, :, 0], -1)
    out = np.empty(n, dtype=complex)
    i = 0
    while i < n:
        if i + 1 < n and sub[i] != 0.0:  # a 2 x 2 block: its product T_1 ... T_p
            blocks = np.ascontiguousarray(np.transpose(T[i:i + 2, i:i + 2, ::-1], (2, 0, 1)))
            out[i:i + 2] = _deflated_eigvals(blocks)
            i += 2
        else:
            d = T[i, i, :]
            with np.errstate(divide="ignore", over="ignore"):
                out[i] = np.prod(np.sign(d)) * np.exp(np.sum(np.log(np.abs(d))))
            i += 1
    return out


#: multipliers smaller than this fraction of the spectral radius are computed by periodic
#: deflation of the step factors (eig of the product would give them an absolute error of
#: about eps * rho, too much relative to themselves)
SPREAD = 1e-4


def _pow2(k: int) -> int:
    """The smallest power of two >= ``k`` (group counts: points of a batch share them)."""
    return 1 << max(0, int(k) - 1).bit_length()


def _groups_for(log_spread: float) -> int:
    """Factor groups that keep each group's own spread near 1e4, for multipliers spreading
    over ``exp(log_spread)``; a power of two, so that products of a batch share it."""
    return _pow2(int(math.ceil(log_spread / math.log(1e4))) + 1)


def _eigvals_stack(M: np.ndarray) -> np.ndarray:
    """``eigvals`` of a stack ``(B, n, n)``; NaN rows where ``M`` is not finite or LAPACK fails."""
    out = np.full(M.shape[:-1], np.nan + 0j)
    ok = np.all(np.isfinite(M), axis=(-2, -1))
    if ok.any():
        try:
            out[ok] = np.linalg.eigvals(M[ok])
        except np.linalg.LinAlgError:
            for i in np.nonzero(ok)[0]:
                try:
                    out[i] = np.linalg.eigvals(M[i])
                except np.linalg.LinAlgError:
                    pass
    return out


def _deflated_eigvals(F: np.ndarray, threshold: float = SPREAD, depth: int = 0) -> np.ndarray:
    """Eigenvalues of ``F[N-1] @ ... @ F[0]`` accurate relative to their own size.

    The single-product form of :func:`_deflated_eigvals_batch` (``F`` of shape
    ``(N, n, n)``).
    """
    return _deflated_eigvals_batch(F[None], threshold, depth)[0]


def _deflated_eigvals_batch(F: np.ndarray, threshold: float = SPREAD,
                            depth: int = 0, lam: np.ndarray | None = None,
                            inverses: np.ndarray | None = None) -> np.ndarray:
    """Eigenvalues of each product ``F[b, N-1] @ ... @ F[b, 0]``, accurate relative to their
    own size; ``F`` has shape ``(B, N, n, n)``, the result ``(B, n)``.

    Periodic deflation: the dominant multipliers (``|lambda| >= threshold * rho``) and their
    invariant subspace are well determined by the product; the subspace is carried through
    the factors with orthogonal bases ``Z_j`` (a QR step per factor), which makes every
    ``Z_j' F_j Z_{j-1}`` block upper triangular. The remaining multipliers are those of the
    product of the trailing blocks, formed factor by factor without ever multiplying the
    small part by the large one; the same treatment is applied to them in turn.

    Batched: products that need the same treatment (the same number of factor groups and
    of dominant multipliers) go through each step together; the groups are powers of two
    chosen per product, so every product's result is the same in any batch. ``lam``: the
    eigenvalues of each product when the caller has them (``eig`` of the same product);
    ``inverses``: ``inv(F)`` when the caller has it (each matrix inverted on its own, as
    here: the same result).
    """
    B, _N, n = F.shape[0], F.shape[-3], F.shape[-1]
    if lam is None:  # (the caller may know eig of the product already)
        lam = _eigvals_stack(_ordered_product(F))
    out = lam.copy()
    if n <= 1 or depth > n:
        return out
    mags = np.abs(lam)
    rho = mags.max(axis=-1)
    with np.errstate(invalid="ignore"):
        todo = np.isfinite(rho) & (rho > 0) & (mags.min(axis=-1) < threshold * rho)
    idx = np.nonzero(todo)[0]
    if idx.size == 0:
        return out
    both, smallest = _two_sided_eigvals_batch(
        F[idx], lam[idx], inverses=None if inverses is None else inverses[idx])
    rest = []
    for b, vals, sm in zip(idx, both, smallest):
        if vals is not None:
            out[b] = vals
        else:
            rest.append((b, sm))
    # the rest by periodic deflation, bucketed by (factor groups, dominant count)
    buckets: dict[tuple[int, int], list] = {}
    for b, sm in rest:
        Fb = F[b]
        if np.isfinite(sm) and sm > 0 and Fb.shape[0] > 2:
            # as few factor groups as keep each group's own spread near 1e4: the sweep below
            # costs a QR step per group (the Liouville bound used to form them is loose)
            need = _groups_for(math.log(rho[b]) - math.log(sm))  # (the ratio can overflow)
            if need < Fb.shape[0]:
                Fb = _chunk_products(Fb, max(2, need))
        # LAPACK's sorted Schur form (gees + trsen) returns a wrong leading block for a
        # matrix near the overflow threshold (norm 3e155: eigenvalues 1.5e138 instead of
        # 3.5e155), so the product is scaled to norm ~1 by a power of two (exactly)
        P = _ordered_product(Fb)
        big_entry = float(np.max(np.abs(P)))
        scale = 2.0 ** math.floor(math.log2(big_entry)) if 0 < big_entry < np.inf else 1.0
        thr = threshold * rho[b] / scale
        try:
            T, Z0, k = scipy.linalg.schur(P / scale, output="real",
                                          sort=lambda re, im: np.hypot(re, im) >= thr)
        except (ValueError, np.linalg.LinAlgError):
            continue  # keep eig's values; the Liouville check reports the inaccuracy
        if k == 0 or k == n:
            continue
        big = scipy.linalg.eigvals(T[:k, :k]) * scale
        buckets.setdefault((Fb.shape[0], k), []).append((b, Fb, Z0, big))
    for (_G, k), items in buckets.items():
        bs = np.array([it[0] for it in items])
        Fk = np.stack([it[1] for it in items])                    # (m, G, n, n)
        Z0 = np.stack([it[2] for it in items])                    # (m, n, n)
        Z = Z0
        small = []
        for j in range(Fk.shape[1]):
            Fj = Fk[:, j]
            Zn, _r = np.linalg.qr(Fj @ Z[..., :k], mode="complete")
            # keep the complement's orientation close to the previous one (well-scaled blocks)
            G = np.swapaxes(Zn, -1, -2) @ Fj @ Z
            small.append(G[..., k:, k:])
            Z = Zn
        close = (np.swapaxes(Z0, -1, -2) @ Z)[..., k:, k:]
        trailing = np.stack(small + [close], axis=1)              # (m, G + 1, n-k, n-k)
        tail = _deflated_eigvals_batch(trailing, threshold, depth + 1)
        for i, b in enumerate(bs):
            vals = np.concatenate([items[i][3], tail[i]])
            if np.all(np.isfinite(vals)):
                out[b] = vals
    return out


def _two_sided_eigvals_batch(C: np.ndarray, lam: np.ndarray, reach: float = 1e-7,
                             inverses: np.ndarray | None = None):
    """Multipliers from both ends, for a stack of factor groups ``C (B, G, n, n)``: the
    large ones from ``eig(Q)`` (``lam (B, n)``), the small ones as the reciprocals of the
    large eigenvalues of ``Q^-1 = C[0]^-1 ... C[G-1]^-1``.

    The factor groups (products of consecutive steps, each spanning a moderate spread) are
    inverted one by one, so ``Q^-1`` is formed as accurately as ``Q``. ``eig(Q)`` is good
    relative to the multipliers down to ``reach * rho``, the inverse side up to
    ``lambda_min / reach``. Returns two lists of length ``B``: the values, or None when some
    multiplier lies in neither range (then use periodic deflation), and the smallest
    multiplier's size from the inverse side (accurate in either case; NaN when it could not
    be formed). ``inverses``: ``inv(C)`` when the caller has it.
    """
    B = C.shape[0]
    vals: list = [None] * B
    smallest = [math.nan] * B
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        try:
            if inverses is not None:
                Cinv = inverses
            else:
                Cinv = np.linalg.inv(C)
            inverted = np.ones(B, dtype=bool)
        except np.linalg.LinAlgError:
            Cinv = np.full_like(C, np.nan)
            inverted = np.zeros(B, dtype=bool)
            for b in range(B):
                try:
                    Cinv[b] = np.linalg.inv(C[b])
                    inverted[b] = True
                except np.linalg.LinAlgError:
                    pass
        Qinv = _ordered_product(Cinv[:, ::-1])
        small_all = 1.0 / _eigvals_stack(Qinv)
    for b in range(B):
        if inverted[b]:
            vals[b], smallest[b] = _pick_two_sided(lam[b], small_all[b], reach)
    return vals, smallest


def _pick_two_sided(lam: np.ndarray, small: np.ndarray, reach: float):
    """The large multipliers from ``eig(Q)``, the small ones from ``1 / eig(Q^-1)``."""
    n = lam.size
    if not np.all(np.isfinite(small)):
        return None, math.nan
    rho = np.max(np.abs(lam))
    big = lam[np.abs(lam) >= reach * rho]
    small = small[np.argsort(np.abs(small))]
    smallest = float(np.abs(small[0])) if small.size else math.nan
    small = small[: n - big.size]
    if small.size and np.abs(small[-1]) > np.abs(small[0]) / reach:
        return None, smallest  # a multiplier in the gap between the two ends
    return np.concatenate([big, small]), smallest


def _match(reference: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Permutation ``p`` with ``values[p]`` closest to ``reference`` (log distance)."""
    if reference.size <= 1:
        return np.arange(values.size)
    la = np.log(np.where(reference == 0, 1e-300, reference).astype(complex))[:, None]
    lb = np.log(np.where(values == 0, 1e-300, values).astype(complex))[None, :]
    cost = np.abs(np.exp(1j * la.imag) - np.exp(1j * lb.imag)) + np.abs(la.real - lb.real)
    _r, c = linear_sum_assignment(cost)
    return c


def _magnitude_key(mult: np.ndarray) -> np.ndarray:
    """``|mult|`` rounded to 12 decimals (conjugates tie), left as is above 1e290 (where
    rounding would overflow and there is nothing to round)."""
    mags = np.abs(mult)
    with np.errstate(over="ignore", invalid="ignore"):
        return np.where(mags < 1e290, np.round(np.where(mags < 1e290, mags, 0.0), 12), mags)


def _sort_order(mult: np.ndarray) -> np.ndarray:
    # largest magnitude first, then positive imaginary part first, stable for conjugates
    return np.lexsort((-mult.imag, -_magnitude_key(mult)))


@np.errstate(over="ignore", invalid="ignore")
def _deflation_chunks(n: int, lam: np.ndarray, trace_int: float, chunks: int, N: int) -> int:
    """Factor groups for periodic deflation: enough that no group spans more than 4 orders.

    ``sum_k ln(rho / |lambda_k|) = n ln rho - int tr A`` (Liouville) bounds the log-spread of
    the multipliers from above, also when ``eig`` has returned round-off for the small ones.
    """
    rho = float(np.max(np.abs(lam))) if lam.size else 1.0
    if not (np.isfinite(trace_int) and rho > 0):
        return min(chunks, N)
    log_spread = max(0.0, n * math.log(rho) - trace_int)
    need = _groups_for(log_spread)
    return int(max(2, min(need, chunks, N)))


#: factor groups tried first for the multipliers of a product whose magnitudes spread
START_GROUPS = 8
#: a group count is kept when every group's 1-norm condition number is at most this (so
#: that each group and its inverse are formed to about 1e4 eps); otherwise it is doubled,
#: up to the count the Liouville bound of :func:`_deflation_chunks` asks for
GROUP_COND = 1e4


@np.errstate(over="ignore", invalid="ignore", divide="ignore")
def _conditioned_groups(F: np.ndarray, ps: np.ndarray, gmax: int):
    """Factor groups for the products ``F[ps]``: from ``START_GROUPS`` (doubling) the first
    count whose groups are all conditioned below ``GROUP_COND``, at most ``gmax``.

    The Liouville bound on the spread (:func:`_deflation_chunks`) sums the log-spread of
    every multiplier, which for many strongly damped modes asks for a group per step
    (67 groups for the 80-state damped benchmark, whose multipliers span 11 orders: 8
    groups of condition below 1e3 do, 14 -> 5 ms). Each product's count depends on its
    own factors only. Yields ``(groups, indices, group products, their inverses or None)``
    (the inverses the condition numbers took, for the two-sided multipliers).
    """
    g = min(gmax, START_GROUPS)
    while ps.size:
        C = _chunk_products(F[ps], g)                           # (m, g, n, n)
        if g >= gmax:
            yield g, ps, C, None
            return
        ok = np.zeros(ps.size, dtype=bool)
        Cinv = np.empty_like(C)
        norm = np.abs(C).sum(axis=-2).max(axis=-1)              # (m, g)
        for i in range(ps.size):
            try:
                Cinv[i] = np.linalg.inv(C[i])
            except np.linalg.LinAlgError:
                continue
            cond = norm[i] * np.abs(Cinv[i]).sum(axis=-2).max(axis=-1)
            ok[i] = bool(np.all(np.isfinite(cond)) and np.max(cond) <= GROUP_COND)
        if ok.any():
            yield g, ps[ok], C[ok], Cinv[ok]
        ps = ps[~ok]
        g = min(2 * g, gmax)


def _spectrum(F, Q, schur, chunks, trace_int=math.nan):
    """Multipliers (sorted) and eigenvectors of Q, using periodic Schur when asked or needed."""
    lam, V, used = _spectra(F[None], Q[None], schur, chunks, np.array([trace_int], float))
    return lam[0], V[0], bool(used[0])


def _spectra(F, Q, schur, chunks, trace_int):
    """:func:`_spectrum` for a batch: ``F (P, N, n, n)``, ``Q (P, n, n)``, ``trace_int (P,)``.

    Returns ``lam (P, n)``, ``V (P, n, n)`` (columns in the order of ``lam``) and ``used
    (P,)``. The products whose multipliers spread (or all, with ``schur=True``) are treated
    together, grouped by the number of factor groups each needs; every product's result is
    the same in any batch.
    """
    P, n = Q.shape[0], Q.shape[-1]
    lam = np.full((P, n), np.inf + 0j)
    V = np.broadcast_to(np.eye(n, dtype=complex), (P, n, n)).copy()
    used = np.zeros(P, dtype=bool)
    finite = np.all(np.isfinite(Q), axis=(-2, -1))  # overflow: reported through status
    if finite.any():
        ok = np.nonzero(finite)[0]
        try:
            lam[ok], V[ok] = np.linalg.eig(Q[ok])
        except np.linalg.LinAlgError:  # one that does not converge: the others still do
            for p in ok:
                try:
                    lam[p], V[p] = np.linalg.eig(Q[p])
                except np.linalg.LinAlgError:
                    finite[p] = False
    want = np.zeros(P, dtype=bool)
    if schur is True:
        want = finite.copy()
    elif schur == "auto" and n > 1:
        mags = np.abs(lam)
        rho = mags.max(axis=-1)
        with np.errstate(invalid="ignore", divide="ignore"):
            want = finite & (rho > 0) & (mags.min(axis=-1) < SPREAD * rho)
    if schur == "slycot":
        for p in np.nonzero(finite)[0]:
            W = _periodic_schur_eigvals(_chunk_products(F[p], chunks))
            lam[p], V[p], used[p] = W, V[p][:, _match(W, lam[p])], True
    elif want.any():
        limits: dict[int, list[int]] = {}
        for p in np.nonzero(want)[0]:
            g = _deflation_chunks(n, lam[p], float(trace_int[p]), chunks, F.shape[-3])
            limits.setdefault(g, []).append(int(p))
        buckets: dict[int, list] = {}
        for gmax, ps in limits.items():
            for g, sel, C, Cinv in _conditioned_groups(F, np.array(ps), gmax):
                buckets.setdefault(g, []).append((sel, C, Cinv))
        for g, parts in buckets.items():
            ps = np.concatenate([part[0] for part in parts])
            C = np.concatenate([part[1] for part in parts])
            # the inverses the condition numbers took (the same matrices, inverted alone)
            inverses = (None if any(part[2] is None for part in parts) else
                        np.concatenate([part[2] for part in parts]))
            try:
                W = _deflated_eigvals_batch(C, lam=lam[ps], inverses=inverses)
            except (ValueError, np.linalg.LinAlgError):  # overflow inside: keep eig's values
                W = lam[ps]  # the Liouville check then reports the inaccuracy
            for i, p in enumerate(ps):
                w = W[i] if np.all(np.isfinite(W[i])) else lam[p]
                lam[p], V[p], used[p] = w, V[p][:, _match(w, lam[p])], True
    # largest magnitude first, then positive imaginary part first (each row on its own)
    order = np.lexsort((-lam.imag, -_magnitude_key(lam)), axis=-1)
    lam = np.take_along_axis(lam, order, axis=-1)
    V = np.take_along_axis(V, order[:, None, :], axis=-1)
    return lam, V, used

