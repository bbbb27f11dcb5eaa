"""Speed and accuracy of the Floquet engine against scipy's adaptive integrator.

For n = 4, 20, 80 states this builds a cheap vectorized periodic system (a structural model
``q'' + C(t) q' + K(t) q = 0`` of n/2 modes between 0.8 and 5 per period, 2 % damping, with
periodic couplings in the first and second harmonics; random but seeded), and measures in
the same run:

* the baseline: the transition matrix over one period by ``scipy.integrate.solve_ivp``
  (DOP853, rtol 1e-12, atol 1e-14) on the n x n matrix equation ``Phi' = A Phi``;
* every method of ``fb.METHODS`` with its default settings (``steps=None``).

Reported per method: wall time (best of ``--repeat``), speed-up against the baseline
(baseline time / method time), the largest multiplier error relative to the multiplier's
own size (against the baseline's multipliers), the steps used and the result's status.

Run (numpy timings with the machine's BLAS defaults, one BLAS thread)::

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 \\
        python benchmarks/bench_floquet.py

Options: ``--sizes 4 20 80``, ``--repeat 3``, ``--methods magnus4 magnus6``. A method is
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


def baseline(A, n: int):
    """scipy solve_ivp (DOP853, rtol 1e-12) on Phi' = A Phi over one period."""

    def rhs(t, y):
        return (A(t)[0] @ y.reshape(n, n)).ravel()

    sol = solve_ivp(rhs, (0.0, PERIOD), np.eye(n).ravel(), method="DOP853", rtol=1e-12, atol=1e-14)
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.y[:, -1].reshape(n, n), int(sol.nfev)


def multiplier_error(got: np.ndarray, ref: np.ndarray) -> float:
    """Largest |lambda - lambda_ref| / |lambda_ref| after one-to-one matching."""
    la = np.log(ref.astype(complex))[:, None]
    lb = np.log(got.astype(complex))[None, :]
    cost = np.abs(np.exp(1j * la.imag) - np.exp(1j * lb.imag)) + np.abs(la.real - lb.real)
    r, c = linear_sum_assignment(cost)
    return float(np.max(np.abs(got[c] - ref[r]) / np.abs(ref[r])))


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
    p.add_argument("--repeat", type=int, default=3)
    p.add_argument("--methods", nargs="+", default=[k for k in fb.METHODS])
    args = p.parse_args(argv)

    print(f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}")
    print(f"BLAS: {blas_info()}")
    print(f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '<unset>')} "
          f"OPENBLAS_L2_SIZE={os.environ.get('OPENBLAS_L2_SIZE', '<unset>')}")
    print()
    header = f"{'n':>3} {'method':<9} {'steps':>6} {'time [s]':>9} {'speed-up':>9} {'mult. error':>12} {'status':>6}"
    print(header)
    print("-" * len(header))
    default = inspect.signature(fb.floquet).parameters["method"].default
    steps_seen: dict[str, int] = {}
    for n in args.sizes:
        A = make_system(n)
        tb, (Qb, nfev) = best_time(lambda: baseline(A, n), args.repeat)
        lam_b = np.linalg.eigvals(Qb)
        print(f"{n:>3} {'baseline':<9} {'-':>6} {tb:9.4f} {1.0:9.2f} {'(reference)':>12} {'':>6}"
              f"   DOP853 rtol 1e-12, {nfev} A(t) calls, rho = {np.max(np.abs(lam_b)):.6f}")
        sysn = fb.PeriodicSystem(A, PERIOD, vectorized=True)
        for method in args.methods:
            guess = steps_seen.get(method, 0) * n * n * 8
            if guess > MEMORY_LIMIT:
                print(f"{n:>3} {method:<9} skipped: at the steps of the smaller size its factors would "
                      f"take {guess / 1e9:.1f} GB")
                continue
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", fb.AccuracyWarning)
                t, res = best_time(lambda: fb.floquet(sysn, method=method), args.repeat)
            err = multiplier_error(res.multipliers, lam_b)
            steps_seen[method] = res.steps
            mark = "   <- default method" if method == default else ""
            print(f"{n:>3} {method:<9} {res.steps:>6} {t:9.4f} {tb / t:9.2f} {err:12.2e} {res.status:>6}{mark}")
        print()
    print("speed-up = baseline time / method time (> 1: faster than the baseline);")
    print("mult. error = max |lambda - lambda_baseline| / |lambda_baseline|, default settings (steps=None).")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
