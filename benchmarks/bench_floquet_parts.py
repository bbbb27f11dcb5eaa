"""Where the time of one default ``fb.floquet`` call goes, against the 3x goal's budget.

For the classes and sizes of ``bench_floquet.py`` (same systems), this runs the default
call (``method="magnus6"``, automatic steps, ``--rtol``, default 1e-8) and then times
each of its parts alone on the call's own data, in the same run as the baseline (DOP853,
rtol 1e-12, the matrix equation):

``probe + guess``
    sampling ``A`` at the first guess's instants, the balancing and the first step count;
``factors``
    the Magnus-6 step factors of the result's ``N`` steps, and of the other runs the call
    made (the Richardson comparison run and any refinement: the rest of ``nfev``);
``products``
    the ordered products of the factors of those runs;
``spectrum``
    the multipliers and eigenvectors (``eig`` of [Q], and the periodic deflation of the
    factor groups where the multipliers spread);
``exponents``
    the imaginary parts of the exponents (the dominant-harmonic rule along the modes);
``rest``
    the call's time less the parts (the Liouville trace, the result, Python between them).

Then a **floor** of the call that no implementation of this method can go below, from
operation counts and this machine's own timings in the same run:

* the ``n x n`` matrix products a Magnus-6 step needs at least -- 6 for its 3 commutators
  (Blanes, Casas & Ros 2000), 4 for the cheapest exponential the engine allows (Taylor
  degree 8 by Paterson-Stockmeyer, no squaring), 1 for the ordered product -- for every
  step of every run, plus 1 a step of the result for the modes' trajectories; each at the
  measured time of one product of ``n x n`` (:func:`gemm_time`, batched where that is
  cheaper). Generous: at ``rtol 1e-8`` the 80-state damped class's exponentials need
  degree 12 (5 products), and a trajectory step multiplies real factors by complex modes;
* one ``numpy.linalg.eigvals`` of [Q] (the multipliers need at least that; the call also
  needs the eigenvectors);
* sampling ``A`` (the user's function) at the instants the call used (the cheaper of one
  call for all of them and calls of the engine's block size).

If the floor exceeds the budget (baseline / 3), the goal cannot be met by this method at
this size on this machine, however the rest is written.

Run (one BLAS thread, as ``bench_floquet.py``)::

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 \\
        python benchmarks/bench_floquet_parts.py

Options: ``--sizes 20 80``, ``--classes oscillatory damped``, ``--repeat 5``, ``--rtol 1e-8``.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

import floquet_blade as fb  # noqa: E402
from bench_floquet import CLASSES, GOAL_RATIO, PERIOD, baseline, best_time  # noqa: E402
from floquet_blade.engine import exponents, methods, spectra, steps  # noqa: E402

#: products of n x n a Magnus-6 step needs at least (3 commutators, the cheapest
#: exponential of the engine, the ordered product)
FLOOR_STEP_PRODUCTS = 6 + 4 + 1


def gemm_time(n: int, repeat: int = 200, stack: int = 64) -> float:
    """Time of one ``n x n`` float64 matrix product: the best of ``repeat`` runs of one
    ``numpy.matmul`` and of a batched one over ``stack`` pairs (per product), whichever
    is less (for small ``n`` the call itself costs more than the arithmetic, which the
    batched call and the compiled kernels avoid)."""
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((stack, n, n)), rng.standard_normal((stack, n, n))
    c = np.empty_like(a)
    best = np.inf
    for x, y, z, k in ((a[0], b[0], c[0], 1), (a, b, c, stack)):
        np.matmul(x, y, out=z)
        for _ in range(repeat):
            t = time.perf_counter()
            np.matmul(x, y, out=z)
            best = min(best, (time.perf_counter() - t) / k)
    return best


def parts(sysn, rtol: float, repeat: int) -> dict:
    """The default call's time and its parts, each the best of ``repeat`` runs alone."""
    opts = {"rtol": rtol}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", fb.AccuracyWarning)
        total, res = best_time(lambda: fb.floquet(sysn, **opts), repeat)
    T, sampler = sysn.period, sysn.sample
    meth = fb.METHODS[res.method]
    harmonics = getattr(sysn, "harmonics", None)
    tp = steps.probe_times_auto(T, 0.0, harmonics)
    N = res.steps
    others = (res.nfev - tp.size) // 3 - N          # steps of the comparison / refinement runs

    def guess():
        probe = sampler(tp)
        scale = methods._balance(probe)
        return probe, scale, steps._initial_steps(probe, T, meth, rtol, scale, harmonics)

    t_guess, (probe, scale, _N1) = best_time(guess, repeat)
    block = methods._block_steps(1, sysn.n)

    def factors(m):
        return methods.monodromy_factors(sampler, T, m, res.method, (0.0,), 0.0, scale, block,
                                         steps.EXPM_SHARE * rtol / m)

    t_fac, (F, grid, _k) = best_time(lambda: factors(N), repeat)
    t_fac_o, (Fo, _g, _k) = best_time(lambda: factors(others), repeat) if others > 0 else \
        (0.0, (None, None, 0))
    t_prod, Q = best_time(lambda: methods._ordered_product(F), repeat)
    t_prod_o = best_time(lambda: methods._ordered_product(Fo), repeat)[0] if others > 0 else 0.0
    trace = res.trace_integral
    t_spec, (lam, V, _used) = best_time(
        lambda: spectra._spectrum(F, Q, "auto", fb.engine.floquet.DEFAULT_CHUNKS, trace), repeat)
    with np.errstate(divide="ignore"):
        s0 = np.log(lam.astype(complex)) / T
    t_exp = best_time(lambda: exponents._resolve(F, grid, V, s0, T), repeat)[0]
    t_eig = best_time(lambda: np.linalg.eigvals(Q), repeat)[0]
    nodes = np.concatenate([tp, methods._nodes(grid, methods._GL3),
                            methods._nodes(np.linspace(0.0, T, others + 1), methods._GL3)
                            if others > 0 else np.empty(0)])
    # the cheaper of one call and calls of the engine's block size (3 nodes a step)
    chunked = np.array_split(nodes, max(1, nodes.size // (3 * block)))
    t_sample = min(best_time(lambda: sampler(nodes), repeat)[0],
                   best_time(lambda: [sampler(c) for c in chunked], repeat)[0])
    measured = {"probe + guess": t_guess, "factors": t_fac, "factors, other runs": t_fac_o,
                "products": t_prod + t_prod_o, "spectrum": t_spec, "exponents": t_exp}
    measured["rest"] = total - sum(measured.values())
    return {"total": total, "result": res, "N": N, "others": others, "parts": measured,
            "eig": t_eig, "sample": t_sample, "samples": nodes.size, "Q": Q, "multipliers": lam}


def floor(out: dict, n: int) -> tuple[int, float]:
    """The floor of a call from :func:`parts`: ``(products, seconds)`` (see the module)."""
    N, other = out["N"], out["others"]
    products = FLOOR_STEP_PRODUCTS * (N + other) + N
    return products, products * gemm_time(n) + out["eig"] + out["sample"]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", type=int, nargs="+", default=[20, 80])
    p.add_argument("--classes", nargs="+", default=list(CLASSES), choices=list(CLASSES))
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--rtol", type=float, default=1e-8)
    args = p.parse_args(argv)
    print(f"rtol = {args.rtol:g}; times in ms, each the best of {args.repeat} runs; "
          f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', '<unset>')}")
    for cls in args.classes:
        for n in args.sizes:
            A = CLASSES[cls](n)
            sysn = fb.PeriodicSystem(A, PERIOD, vectorized=True)
            tb = best_time(lambda: baseline(A, n), args.repeat)[0]
            out = parts(sysn, args.rtol, args.repeat)
            budget = tb / GOAL_RATIO
            N, other = out["N"], out["others"]
            products, least = floor(out, n)
            tg = (least - out["eig"] - out["sample"]) / products
            print()
            print(f"{cls} n = {n}: baseline {tb * 1e3:.2f}, budget (baseline / "
                  f"{GOAL_RATIO:g}) {budget * 1e3:.2f}; the call {out['total'] * 1e3:.2f} "
                  f"({tb / out['total']:.2f}x), N = {N} steps + {other} in the other runs")
            for name, t in out["parts"].items():
                print(f"  {name:<20} {t * 1e3:8.2f}")
            print(f"  floor: {products} products x {tg * 1e6:.2f} us = {products * tg * 1e3:.2f}"
                  f", eigvals {out['eig'] * 1e3:.2f}, sampling A at {out['samples']} instants "
                  f"{out['sample'] * 1e3:.2f}: {least * 1e3:.2f} "
                  f"({tb / least:.2f}x the baseline at best)")
            verdict = ("the floor exceeds the budget: 3x is out of this method's reach here"
                       if least > budget else "the floor is within the budget")
            print(f"  -> {verdict}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
