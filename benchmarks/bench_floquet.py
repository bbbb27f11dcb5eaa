"""Speed and accuracy of the Floquet engine against scipy's adaptive integrator.

For n = 4, 20, 80 states and two classes of cheap vectorized periodic systems (random but
seeded, period 2 pi):

``oscillatory``
    a structural model ``q'' + C(t) q' + K(t) q = 0`` of n/2 modes between 0.8 and 5 per
    period, 2 % damping, periodic couplings in harmonics 1-3 and a small circulatory part;
``damped``
    smooth and strongly damped: a dense ``A0 + A1 cos t + B1 sin t`` with the eigenvalues
    of ``A0`` spread evenly over [-4, -0.1] (multipliers down to about 1e-11),

this measures in the same run:

* the baseline: the transition matrix over one period by ``scipy.integrate.solve_ivp``
  (DOP853, rtol 1e-12, atol 1e-14) on the n x n matrix equation ``Phi' = A Phi``;
* every method of ``fb.METHODS`` with ``steps=None`` at ``--rtol`` (default: the engine's
  default 1e-9).

Accuracy is measured against a tight reference that is not the method itself: DOP853 at
rtol 1e-13 over 64 segments of the period, whose segment maps go through the engine's
periodic deflation (so that the small multipliers of the damped class are right relative
to their own size). Reported per method: the steps used; the best wall time of
``--repeat`` runs and the speed-up (baseline time / method time, each repeat timing both,
so the median and range of the per-repeat ratio are printed too); the relative
(Frobenius) error of [Q] beside the result's own ``error_estimate``; the largest
multiplier error relative to the spectral radius and relative to the multiplier's own
size; the result's status.

Run (numpy timings with the machine's BLAS defaults, one BLAS thread)::

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 \\
        python benchmarks/bench_floquet.py

Options: ``--sizes 4 20 80``, ``--classes oscillatory damped``, ``--repeat 3``,
``--rtol 1e-8``, ``--methods magnus4 magnus6``. A method is
skipped at a size where, at the step count it needed for the previous size, its stored
factors would exceed 1 GB (Hsu's 2nd-order method at n = 80).
"""

from __future__ import annotations

import argparse
import inspect
import os
import platform
import sys
import time
import warnings

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import linear_sum_assignment

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import floquet_blade as fb  # noqa: E402

PERIOD = 2 * np.pi
#: skip a method whose stored factors (steps x n x n x 8 bytes) would exceed this
MEMORY_LIMIT = 1e9
#: the goal (issue 10): the default method at least this much faster than the baseline ...
GOAL_RATIO = 3.0
#: ... at a relative error of [Q] of at most this (run with --rtol 1e-8)
GOAL_ERROR = 1e-8


def make_system(n: int, seed: int = 20261214):
    """A vectorized ``A(t)`` of ``n`` states (n even), period 2 pi, three harmonics."""
    if n % 2:
        raise SystemExit("n must be even (n/2 second-order modes)")
    m = n // 2
    rng = np.random.default_rng(seed + n)
    w = np.linspace(0.8, 5.0, m)
    K0 = np.diag(w**2)
    C0 = np.diag(2 * 0.02 * w)

    def sym(scale):
        X = rng.standard_normal((m, m))
        return scale * (X + X.T) / (2 * np.sqrt(m))

    K1c, K1s, K2s = sym(0.6), sym(0.4), sym(0.3)
    C1s, C3c = sym(0.05), sym(0.03)
    G = rng.standard_normal((m, m)) * 0.05 / np.sqrt(m)  # a non-symmetric (circulatory) part
    Z, I = np.zeros((m, m)), np.eye(m)

    def A(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        c1, s1, s2, c3 = (np.cos(t), np.sin(t), np.sin(2 * t), np.cos(3 * t))
        K = K0 + c1[:, None, None] * (K1c + G) + s1[:, None, None] * K1s + s2[:, None, None] * K2s
        C = C0 + s1[:, None, None] * C1s + c3[:, None, None] * C3c
        out = np.empty((t.size, n, n))
        out[:, :m, :m] = Z
        out[:, :m, m:] = I
        out[:, m:, :m] = -K
        out[:, m:, m:] = -C
        return out

    return A


def make_damped(n: int, seed: int = 20261215):
    """A vectorized ``A0 + A1 cos t + B1 sin t`` of ``n`` states: dense, smooth, strongly
    damped (eigenvalues of ``A0`` evenly over [-4, -0.1], a well-conditioned basis)."""
    rng = np.random.default_rng(seed + n)
    lam = np.linspace(-4.0, -0.1, n)
    Q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    S = Q @ (np.eye(n) + 0.3 * rng.standard_normal((n, n)) / np.sqrt(n))
    A0 = S @ np.diag(lam) @ np.linalg.inv(S)
    A1 = rng.standard_normal((n, n)) / np.sqrt(n)
    B1 = rng.standard_normal((n, n)) / np.sqrt(n)

    def A(t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        return A0 + np.cos(t)[:, None, None] * A1 + np.sin(t)[:, None, None] * B1

    return A


CLASSES = {"oscillatory": make_system, "damped": make_damped}


def reference(sysn):
    """DOP853 at rtol 1e-13 on 64 segments, multipliers by the engine's periodic deflation."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fb.AccuracyWarning)
        return fb.floquet(sysn, method="scipy", schur=True, chunks=64, rtol=1e-13, atol=1e-16)


def baseline(A, n: int):
    """scipy solve_ivp (DOP853, rtol 1e-12) on Phi' = A Phi over one period."""

    def rhs(t, y):
        return (A(t)[0] @ y.reshape(n, n)).ravel()

    sol = solve_ivp(rhs, (0.0, PERIOD), np.eye(n).ravel(), method="DOP853", rtol=1e-12, atol=1e-14)
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.y[:, -1].reshape(n, n), int(sol.nfev)


def multiplier_errors(got: np.ndarray, ref: np.ndarray) -> tuple[float, float]:
    """Largest |lambda - lambda_ref| relative to the spectral radius and to |lambda_ref|,
    after one-to-one matching."""
    if not np.all(np.isfinite(got)) or np.any(got == 0):
        return np.inf, np.inf
    la = np.log(ref.astype(complex))[:, None]
    lb = np.log(got.astype(complex))[None, :]
    cost = np.abs(np.exp(1j * la.imag) - np.exp(1j * lb.imag)) + np.abs(la.real - lb.real)
    r, c = linear_sum_assignment(cost)
    d = np.abs(got[c] - ref[r])
    return float(np.max(d) / np.max(np.abs(ref))), float(np.max(d / np.abs(ref[r])))


def timed_pair(base, fn, repeat: int, budget: float = 6.0):
    """Time ``base`` and ``fn`` alternately: best times, per-repeat ratios, last result."""
    tb, tm, ratios, out, spent = np.inf, np.inf, [], None, 0.0
    for _ in range(repeat):
        t = time.perf_counter()
        base()
        b = time.perf_counter() - t
        t = time.perf_counter()
        out = fn()
        m = time.perf_counter() - t
        tb, tm, spent = min(tb, b), min(tm, m), spent + b + m
        ratios.append(b / m)
        if spent > budget:
            break
    return tb, tm, np.array(ratios), out


def best_time(fn, repeat: int, budget: float = 3.0):
    """Best wall time of up to ``repeat`` runs (no more repeats once ``budget`` s are spent)."""
    best, out, spent = np.inf, None, 0.0
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        dt = time.perf_counter() - t
        best, spent = min(best, dt), spent + dt
        if spent > budget:
            break
    return best, out


def blas_info() -> str:
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return "threadpoolctl not installed"
    rows = []
    for lib in threadpool_info():
        if lib.get("user_api") == "blas":
            rows.append(
                f"{lib.get('internal_api')} {lib.get('version')} kernel={lib.get('architecture')} "
                f"threads={lib.get('num_threads')}"
            )
    return "; ".join(rows) or "no BLAS found by threadpoolctl"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[4, 20, 80])
    p.add_argument("--classes", nargs="+", default=list(CLASSES), choices=list(CLASSES))
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--rtol", type=float, default=None,
                   help="requested accuracy of every method (default: the engine's)")
    p.add_argument("--methods", nargs="+", default=[k for k in fb.METHODS])
    args = p.parse_args(argv)

    print(f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}")
    print(f"BLAS: {blas_info()}")
    print(f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '<unset>')} "
          f"OPENBLAS_L2_SIZE={os.environ.get('OPENBLAS_L2_SIZE', '<unset>')}")
    print(f"rtol = {args.rtol if args.rtol is not None else 'engine default'}")
    print()
    header = (f"{'class':<11} {'n':>3} {'method':<9} {'steps':>6} {'time [s]':>9} {'speed-up':>8} "
              f"{'(median, range)':>19} {'err [Q]':>8} {'estimate':>8} {'err/rho':>8} "
              f"{'err/own':>8} {'st':>2}")
    print(header)
    print("-" * len(header))
    default = inspect.signature(fb.floquet).parameters["method"].default
    opts = {} if args.rtol is None else {"rtol": args.rtol}
    goal_rows = []
    for cls in args.classes:
        steps_seen: dict[str, int] = {}
        for n in args.sizes:
            A = CLASSES[cls](n)
            sysn = fb.PeriodicSystem(A, PERIOD, vectorized=True)
            ref = reference(sysn)
            Qr, lam_r = ref.monodromy, ref.multipliers
            tb, (Qb, nfev) = best_time(lambda: baseline(A, n), args.repeat)
            eq = np.linalg.norm(Qb - Qr) / np.linalg.norm(Qr)
            e_rho, e_own = multiplier_errors(np.linalg.eigvals(Qb), lam_r)
            print(f"{cls:<11} {n:>3} {'baseline':<9} {'-':>6} {tb:9.4f} {1.0:8.2f} {'':>19} "
                  f"{eq:8.1e} {'':>8} {e_rho:8.1e} {e_own:8.1e} {'':>2}   DOP853 rtol 1e-12, "
                  f"{nfev} A(t) calls; rho = {ref.spectral_radius:.6f}, smallest |lambda| = "
                  f"{np.min(np.abs(lam_r)):.1e}")
            for method in args.methods:
                guess = steps_seen.get(method, 0) * n * n * 8
                if guess > MEMORY_LIMIT:
                    print(f"{cls:<11} {n:>3} {method:<9} skipped: at the steps of the smaller size "
                          f"its factors would take {guess / 1e9:.1f} GB")
                    continue
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", fb.AccuracyWarning)
                    tb_, t, ratios, res = timed_pair(
                        lambda: baseline(A, n), lambda: fb.floquet(sysn, method=method, **opts),
                        args.repeat)
                eq = np.linalg.norm(res.monodromy - Qr) / np.linalg.norm(Qr)
                e_rho, e_own = multiplier_errors(res.multipliers, lam_r)
                est = res.error_estimate
                steps_seen[method] = res.steps
                mark = "   <- default method" if method == default else ""
                if method == default:
                    goal_rows.append((cls, n, tb_ / t, np.median(ratios), ratios.min(),
                                      ratios.max(), eq, est, res.status))
                spread = f"({np.median(ratios):.2f}, {ratios.min():.2f}-{ratios.max():.2f})"
                print(f"{cls:<11} {n:>3} {method:<9} {res.steps:>6} {t:9.4f} {tb_ / t:8.2f} "
                      f"{spread:>19} {eq:8.1e} {est if est is not None else float('nan'):8.1e} "
                      f"{e_rho:8.1e} {e_own:8.1e} {res.status:>2}{mark}")
            print()
    if goal_rows:
        print(f"Goal: the default method ({default}) with its accuracy evidence at least "
              f"{GOAL_RATIO:g}x the baseline at an error of [Q] of at most {GOAL_ERROR:g}")
        print(f"{'class':<11} {'n':>3} {'ratio':>6} {'(median, range)':>19} {'err [Q]':>8} "
              f"{'estimate':>8} {'st':>2}  met")
        for cls, n, ratio, med, lo, hi, eq, est, st in goal_rows:
            met = ratio >= GOAL_RATIO and eq <= GOAL_ERROR and st == 0
            spread = f"({med:.2f}, {lo:.2f}-{hi:.2f})"
            print(f"{cls:<11} {n:>3} {ratio:6.2f} {spread:>19} {eq:8.1e} "
                  f"{est if est is not None else float('nan'):8.1e} {st:>2}  "
                  f"{'yes' if met else 'NO'}")
        print()
    print("speed-up = best baseline time / best method time (> 1: faster than the baseline); in")
    print("brackets the median and range of the ratio within each repeat (both timed back to back).")
    print("err [Q] = ||Q - Q_ref||_F / ||Q_ref||_F; estimate = the result's error_estimate;")
    print("err/rho, err/own = max |lambda - lambda_ref| over the spectral radius, over |lambda_ref|.")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
