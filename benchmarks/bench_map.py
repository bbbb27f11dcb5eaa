"""Benchmark: a (mu, kappa) stability map of the CH-34 blade, 3 bending + 2 torsion modes.

Measures, in the same run:

1. the map in-process on one thread (``workers=1``; batched: one ``build_batch`` +
   ``floquet_batch`` per mu row), and with the library default (in-process, one thread
   per usable CPU);
2. the baseline: a per-point loop of ``fb.floquet(fb.build_system(case, mu, kappa),
   method="scipy")`` (``scipy.integrate.solve_ivp``, DOP853, the engine's reference
   tolerances), timed on a sample of points spread over the grid and extrapolated to the
   grid; the sample's spectral radii are compared with the map's;
3. the same map on local processes of this machine, and on a Dask ``LocalCluster`` of
   1, 2, ... worker processes (one thread each), after a warm-up so that workers have
   imported the library.

Prints the times and the ratios: batched speed-up over the per-point scipy loop, and the
Dask speed-up per worker count. Time numpy with ``OPENBLAS_CORETYPE`` and
``OPENBLAS_L2_SIZE`` unset, in this command only::

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OMP_NUM_THREADS=1 python benchmarks/bench_map.py

Options: ``--n 101`` grid points per axis, ``--sample 3`` scipy points, ``--workers 1,2``
(``0`` skips Dask), ``--case`` (default ``cases/ch34.toml``, else the bundled uniform blade),
``--method``, ``--steps N`` (fixed steps; default the library's automatic steps at the
map tolerance), ``--no-refine`` (drop the step-halving check), ``--schur off`` (eig of the
product [Q]; ``auto`` is the library default), ``--fast`` (= ``--steps 64 --no-refine
--schur off``: the spectral radius only, without per-point accuracy evidence). Without
options the map runs with the library's default settings.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings
from pathlib import Path

import numpy as np

import floquet_blade as fb
from floquet_blade.errors import AccuracyWarning
from floquet_blade.engine import kernels
from floquet_blade.engine.floquet import floquet
from floquet_blade.rotor.blade_system import build_system
from floquet_blade.maps.executors import usable_cpus

HERE = Path(__file__).resolve().parent
DEFAULT_CASE = HERE.parent / "cases" / "ch34.toml"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", default=None, help="case file (default cases/ch34.toml)")
    ap.add_argument("--n", type=int, default=101, help="points per axis (default 101)")
    ap.add_argument("--mu", default="0:1.2", help="mu range start:stop (default 0:1.2)")
    ap.add_argument("--kappa", default="0.3:0.7", help="kappa range (default 0.3:0.7)")
    ap.add_argument("--sample", type=int, default=3, help="points of the scipy loop")
    ap.add_argument("--workers", default="1,2", help="Dask worker counts, comma-separated; 0: none")
    ap.add_argument("--method", default=None, help="integration method (default: the library's)")
    ap.add_argument("--steps", type=int, default=None,
                    help="fixed steps per rev (default: the library's automatic, refined steps)")
    ap.add_argument("--no-refine", action="store_true", help="drop the step-halving check")
    ap.add_argument("--batch-size", type=int, default=128)
    ap.add_argument("--schur", default="auto", choices=("off", "auto"),
                    help="small multipliers by periodic deflation when they spread (auto, the "
                         "library default) or eig of the product [Q] (off)")
    ap.add_argument("--fast", action="store_true",
                    help="shorthand for --steps 64 --no-refine --schur off (spectral radius only)")
    args = ap.parse_args(argv)

    warnings.simplefilter("ignore", AccuracyWarning)
    path = Path(args.case) if args.case else (DEFAULT_CASE if DEFAULT_CASE.exists() else None)
    case = fb.load_case(path if path else "uniform").with_(bending_modes=3, torsion_modes=2)
    m0, m1 = (float(x) for x in args.mu.split(":"))
    k0, k1 = (float(x) for x in args.kappa.split(":"))
    mu = np.linspace(m0, m1, args.n)
    kappa = np.linspace(k0, k1, args.n)
    if args.fast:
        args.steps, args.no_refine, args.schur = args.steps or 64, True, "off"
    fopts = {}
    if args.no_refine:
        fopts["refine"] = False
    if args.schur == "off":
        fopts["schur"] = False
    opts = dict(batch_size=args.batch_size, progress=False, floquet_options=fopts)
    if args.method:
        opts["method"] = args.method
    if args.steps:
        opts["steps"] = args.steps
    print(f"case {case.name} ({path or 'bundled uniform: cases/ch34.toml not found'}), "
          f"{case.model.bending_modes} bending + {case.model.torsion_modes} torsion modes, "
          f"{case.model.elements} elements; grid {args.n} x {args.n} = {args.n ** 2} points; "
          f"method {args.method or 'default'}, steps {args.steps or 'automatic'}, "
          f"refine={not args.no_refine}, schur={args.schur}; "
          f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}, "
          f"{os.cpu_count()} CPUs")

    fb.generalized(case)  # the structure is shared by every point (cached)
    # warm-up (imports, caches, the compiled kernels loaded from numba's cache)
    fb.stability_map(case, mu=mu[:2], kappa=kappa[:2], **opts)
    print(f"compiled kernels: {'on' if kernels.enabled() else 'off'} "
          f"(numba {'installed' if kernels.available() else 'not installed'}; "
          f"{kernels.ENV}=0 switches them off)")

    t = time.perf_counter()
    m = fb.stability_map(case, mu=mu, kappa=kappa, workers=1, **opts)
    t_map = time.perf_counter() - t
    per_pt = t_map / m.spectral_radius.size
    print(f"\nin-process map, 1 thread:   {t_map:8.2f} s  ({1e3 * per_pt:.2f} ms/point; "
          f"{int(m.stable.sum())} stable, {int(m.failed.sum())} failed, "
          f"{int((m.status == 'inaccurate').sum())} flagged inaccurate)")
    from floquet_blade.maps.sweep import estimate

    guess = estimate(m.spectral_radius.size, 2 * (case.model.bending_modes
                                                  + case.model.torsion_modes))["seconds"]
    print(f"  (the map command's estimate on one core: {guess:.2f} s, measured "
          f"{t_map / guess:.2f} of it)")

    # baseline: per-point scipy solve_ivp loop on a sample spread over the grid
    rng = np.random.default_rng(0)
    idx = [(int(i), int(j)) for i, j in zip(rng.integers(0, args.n, args.sample),
                                              rng.integers(0, args.n, args.sample))]
    times, devs = [], []
    for i, j in idx:
        t = time.perf_counter()
        r = floquet(build_system(case, mu=mu[i], kappa=kappa[j]), method="scipy")
        times.append(time.perf_counter() - t)
        devs.append(abs(m.spectral_radius[i, j] / r.spectral_radius - 1))
        print(f"  scipy point mu={mu[i]:.3f} kappa={kappa[j]:.3f}: {times[-1]:6.2f} s, "
              f"|lambda| {r.spectral_radius:.6g} (map {m.spectral_radius[i, j]:.6g})")
    t_loop = float(np.mean(times)) * m.spectral_radius.size
    print(f"per-point scipy loop (extrapolated from {len(idx)} points): {t_loop:8.1f} s")
    print(f"largest relative difference of the spectral radius, map vs scipy: {max(devs):.2e}")

    rows = [("in-process, 1 thread (`workers=1`)", t_map, t_loop / t_map)]
    nthr = usable_cpus()
    t_thr = None
    if nthr > 1:
        t = time.perf_counter()
        mt = fb.stability_map(case, mu=mu, kappa=kappa, **opts)  # the library default
        t_thr = time.perf_counter() - t
        same = np.array_equal(mt.spectral_radius, m.spectral_radius, equal_nan=True)
        print(f"in-process, {nthr} threads (the default): {t_thr:8.2f} s  (same map: {same})")
        rows.append((f"in-process, {nthr} threads (the library default)", t_thr,
                     t_loop / t_thr))
        # local processes
        fb.stability_map(case, executor="processes", workers=nthr, mu=mu[:nthr],
                         kappa=kappa[:2], **opts)  # (pool start-up is part of the timing)
        t = time.perf_counter()
        mp = fb.stability_map(case, executor="processes", workers=nthr, mu=mu, kappa=kappa,
                              **opts)
        t_proc = time.perf_counter() - t
        same = np.array_equal(mp.spectral_radius, m.spectral_radius, equal_nan=True)
        print(f"{nthr} local processes: {t_proc:8.2f} s  (same map: {same})")
        rows.append((f"{nthr} local processes", t_proc, t_loop / t_proc))
    workers = [int(w) for w in args.workers.split(",") if int(w) > 0]
    dask_times = {}
    if workers:
        from dask.distributed import Client

        from floquet_blade.maps.executors import local_cluster

        for w in workers:
            with local_cluster(w) as cluster, Client(cluster) as client:
                fb.stability_map(case, executor=client, mu=mu[:w], kappa=kappa[:2], **opts)
                t = time.perf_counter()
                md = fb.stability_map(case, executor=client, mu=mu, kappa=kappa, **opts)
                dask_times[w] = time.perf_counter() - t
            same = np.array_equal(md.spectral_radius, m.spectral_radius, equal_nan=True)
            print(f"Dask {w} worker(s): {dask_times[w]:8.2f} s  (same map as in-process: {same})")
            rows.append((f"Dask, {w} worker(s)", dask_times[w], t_loop / dask_times[w]))

    print("\n| run | time (s) | speed-up over per-point scipy loop |")
    print("|---|---|---|")
    for name, tt, ratio in rows:
        print(f"| {name} | {tt:.2f} | {ratio:.0f}x |")
    if dask_times:
        base = dask_times[min(dask_times)]
        for w, tt in sorted(dask_times.items()):
            if w == min(dask_times):
                continue
            print(f"Dask speed-up {min(dask_times)} -> {w} workers: {base / tt:.2f}x "
                  f"(ideal {w / min(dask_times):.0f}x)")
    inproc = t_thr if t_thr is not None else t_map
    print(f"ratio batched (1 thread) / per-point scipy loop: {t_loop / t_map:.0f}x (goal >= 50x); "
          f"in-process with the library defaults {inproc:.1f} s (goal < 20 s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
