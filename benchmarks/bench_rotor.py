"""Benchmark: a (rotor speed, lag-damper) ground-resonance map of Hammond's rotor with one
damper inoperative, Floquet theory at every point.

Measures, in the same run:

1. the map ``fb.stability_map(case, omega=..., **{"lag_damper.c": ...})`` of
   ``cases/hammond1974.toml`` with ``[blades.4.lag_damper] c = 0`` (the rotor is not
   isotropic: no multiblade shortcut, a [Q] per point), library defaults (in-process,
   one thread per usable CPU, automatic steps refined to the map tolerance);
2. the baseline: a per-point loop of ``fb.floquet(fb.build_rotor(point), method="scipy")``
   (``scipy.integrate.solve_ivp``, DOP853, the engine's reference tolerances
   rtol = 1e-12, atol = 1e-14) on the same systems, timed on a sample of points spread
   over the grid and scaled to the grid; the sample's spectral radii are compared with
   the map's. A looser baseline (rtol = 1e-8) is timed on the same sample too.

Goal (ground-resonance issue): 101 x 101 in under 20 s on a 2-core machine and at least
100 times faster than the per-point ``solve_ivp`` loop. Time numpy with
``OPENBLAS_CORETYPE`` and ``OPENBLAS_L2_SIZE`` unset, in this command only::

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OMP_NUM_THREADS=1 python benchmarks/bench_rotor.py

The map runs twice: with the library defaults, and with ``steps=16`` given (the count the
automatic choice settles on here; the step-doubling check still runs, so every point keeps
its error estimate and status) -- which skips the per-batch first guess of the steps
(sampling ``A`` and its harmonic content).

Then (or alone, with ``--single-only``) the single rotor [Q] of the issue's other goal:
``fb.floquet(system, rtol=...)`` against ``fb.floquet(system, method="scipy", rtol=...,
atol=rtol/100)`` (DOP853), each at the loosest tolerance of 1e-8, 1e-9, 1e-10, 1e-11 whose
multipliers are within 1e-8 (relative to the spectral radius) of DOP853 at rtol 1e-12, on
the rotors of rigid (n = 12) and elastic blades with 2, 3 and 4 lag modes each (n = 20,
28, 36; ``cases/hammond1974_elastic.toml``, blade 4's damper inoperative, 26 rad/s), best
of ``--repeat`` runs each. Goal: at least 3x.

Options: ``--n 101`` points per axis, ``--sample 12`` scipy points, ``--workers N``,
``--steps 16``, ``--single-only``, ``--repeat 5``.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

import numpy as np

import floquet_blade as fb
from floquet_blade.engine import kernels
from floquet_blade.errors import AccuracyWarning
from floquet_blade.maps.executors import usable_cpus
from floquet_blade.maps.sweep import MAP_RTOL


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=101, help="points per axis (default 101)")
    ap.add_argument("--sample", type=int, default=12, help="points of the scipy loop")
    ap.add_argument("--workers", type=int, default=None, help="threads (default: per CPU)")
    ap.add_argument("--steps", type=int, default=16,
                    help="fixed steps of the second run (default 16, what the automatic "
                         "choice settles on for this rotor at the map tolerance)")
    ap.add_argument("--single-only", action="store_true",
                    help="only the single-[Q] comparison (rigid and elastic blades)")
    ap.add_argument("--repeat", type=int, default=5, help="runs of each single [Q] (best)")
    args = ap.parse_args(argv)
    if not args.single_only:
        _map(args)
    _single(args)
    return 0


def _best(f, repeat: int) -> tuple[float, object]:
    best, out = np.inf, None
    for _ in range(repeat):
        t = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t)
    return best, out


def _single(args) -> None:
    """One rotor's [Q] at an accuracy of 1e-8: the engine against DOP853."""
    from scipy.optimize import linear_sum_assignment

    off = {"blades.4.lag_damper.c": 0.0, "omega": 26.0}
    rotors = [("rigid blades", fb.load_case("hammond1974").with_(**off))]
    el = fb.load_case("hammond1974_elastic").with_(**off)
    rotors += [(f"elastic, {k} lag modes", el.with_(**{"model.lag_modes": k})) for k in (2, 3, 4)]
    print("single rotor [Q], blade 4's damper inoperative, 26 rad/s, best of "
          f"{args.repeat}; error = max |mu - mu_ref| / rho over the multipliers, mu_ref from "
          "DOP853 at rtol 1e-12; each side at the loosest tolerance whose error is <= 1e-8")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AccuracyWarning)
        fb.floquet(fb.build_rotor(rotors[0][1]))          # warm-up (compiled kernels)
        for label, case in rotors:
            sys = fb.build_rotor(case)
            ref = fb.floquet(sys, method="scipy", rtol=1e-12, atol=1e-14)

            def err(r):
                c = np.abs(r.multipliers[:, None] - ref.multipliers[None, :])
                i, j = linear_sum_assignment(c)
                return float(c[i, j].max() / ref.spectral_radius)

            def loosest(run):
                for tol in (1e-8, 1e-9, 1e-10, 1e-11):
                    r = run(tol)
                    if err(r) <= 1e-8:
                        return tol
                return 1e-12

            te = loosest(lambda tol: fb.floquet(sys, rtol=tol))
            ts = loosest(lambda tol: fb.floquet(sys, method="scipy", rtol=tol, atol=tol * 1e-2))
            t_e, r_e = _best(lambda: fb.floquet(sys, rtol=te), args.repeat)
            t_s, r_s = _best(lambda: fb.floquet(sys, method="scipy", rtol=ts, atol=ts * 1e-2),
                             args.repeat)
            t_8, r_8 = (t_s, r_s) if ts == 1e-8 else _best(
                lambda: fb.floquet(sys, method="scipy", rtol=1e-8, atol=1e-10), args.repeat)
            print(f"  {label:<22} n = {sys.n:2d}: engine (rtol {te:.0e}) {1e3 * t_e:7.1f} ms, "
                  f"error {err(r_e):.1e} (estimate {r_e.error_estimate:.1e}); DOP853 (rtol "
                  f"{ts:.0e}) {1e3 * t_s:7.1f} ms, error {err(r_s):.1e}: {t_s / t_e:.1f}x "
                  f"(goal >= 3x: {'met' if t_s / t_e >= 3 else 'NOT met'}); DOP853 at rtol "
                  f"1e-8 whatever its error: {1e3 * t_8:.1f} ms, error {err(r_8):.1e}, "
                  f"{t_8 / t_e:.1f}x")


def _map(args) -> None:
    case = fb.load_case("hammond1974").with_(**{"blades.4.lag_damper.c": 0.0})
    omega = np.linspace(5.0, 60.0, args.n)
    damper = np.linspace(0.0, 8000.0, args.n)
    print(f"Hammond (1974) rotor, blade 4's damper inoperative: {args.n} x {args.n} map of "
          f"omega {omega[0]:g}..{omega[-1]:g} rad/s x lag_damper.c {damper[0]:g}..{damper[-1]:g}"
          f" N m s/rad; n = {fb.build_rotor(case).n} states")
    print(f"usable CPUs {usable_cpus()}, compiled kernels {'on' if kernels.enabled() else 'off'}")
    # warm-up: imports and the compiled kernels (numba's cache)
    fb.stability_map(case, omega=omega[:3], **{"lag_damper.c": damper[:3]}, progress=False)

    runs = {}
    for label, kw in (("library defaults (automatic steps)", {}),
                      (f"steps = {args.steps} per rev, step-doubling check kept", {"steps": args.steps, "rtol": MAP_RTOL})):
        t0, c0 = time.perf_counter(), time.process_time()
        mk = fb.stability_map(case, omega=omega, **{"lag_damper.c": damper}, progress=False,
                              workers=args.workers, **kw)
        runs[label] = (time.perf_counter() - t0, mk, time.process_time() - c0)
        t, mk, cpu = runs[label]
        bad = int(np.sum(mk.status != "ok"))
        print(f"map, {label}: {t:.2f} s wall, {cpu:.2f} s CPU "
              f"({1e3 * t / mk.spectral_radius.size:.3f} ms/point), "
              f"{bad} points not 'ok', {int(np.sum(~mk.stable))} unstable")
    t_map, m, _ = runs["library defaults (automatic steps)"]

    rng = np.random.default_rng(1)
    idx = rng.choice(m.spectral_radius.size, size=args.sample, replace=False)
    times, loose, err, cpus = [], [], [], []
    for flat in idx:
        i, j = np.unravel_index(flat, m.shape)
        sys = fb.build_rotor(case.with_(omega=float(omega[i]), **{"lag_damper.c": float(damper[j])}))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", AccuracyWarning)
            t, c = time.perf_counter(), time.process_time()
            ref = fb.floquet(sys, method="scipy")
            times.append(time.perf_counter() - t)
            cpus.append(time.process_time() - c)
            t = time.perf_counter()
            fb.floquet(sys, method="scipy", rtol=1e-8, atol=1e-10)
            loose.append(time.perf_counter() - t)
        err.append(abs(ref.spectral_radius - m.spectral_radius[i, j]) / ref.spectral_radius)
    per, per_loose = float(np.mean(times)), float(np.mean(loose))
    total = per * m.spectral_radius.size
    total_loose = per_loose * m.spectral_radius.size
    print(f"scipy loop (DOP853, rtol 1e-12): {1e3 * per:.1f} ms/point on {args.sample} points"
          f" -> {total:.0f} s for the grid")
    print(f"scipy loop (DOP853, rtol 1e-8):  {1e3 * per_loose:.1f} ms/point -> "
          f"{total_loose:.0f} s for the grid")
    print(f"spectral radius, map vs scipy on the sample: max relative difference "
          f"{max(err):.2e} (the map's tolerance is rtol = 1e-4)")
    cpu_total = float(np.mean(cpus)) * m.spectral_radius.size
    print(f"load average at the end {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs; CPU "
          f"time of the scipy loop {cpu_total:.0f} s for the grid")
    for label, (t, mk, cpu) in runs.items():
        print(f"{label}: CPU-time ratio {cpu_total / cpu:.0f}x (load-independent; the map's "
              f"CPU time spread over {usable_cpus()} cores would take {cpu / usable_cpus():.1f} s)")
    for label, (t, mk, _) in runs.items():
        diff = np.max(np.abs(mk.spectral_radius - m.spectral_radius) / m.spectral_radius)
        ok = t < 20.0 and total / t >= 100
        print(f"{label}: {total / t:.0f}x over the scipy loop at 1e-12, {total_loose / t:.0f}x"
              f" at 1e-8; spectral radius within {diff:.1e} of the default map's; goal "
              f"(< 20 s and >= 100x): {'met' if ok else 'NOT met'}")


if __name__ == "__main__":
    raise SystemExit(main())
