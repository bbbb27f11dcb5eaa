"""Forward-flight ``A(psi)`` of the elastic blade in flap, lag and torsion: the tabulated
shapes (``LagAero.shapes_at`` / ``inner_at``) against evaluating them per call (the
baseline), measured in the same run.

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE OMP_NUM_THREADS=1 python benchmarks/bench_lag.py

Case: ``cases/ch34_lag.toml`` at ``mu = 0.3`` (momentum inflow, hydraulic lag damper).
Baseline: the same :class:`~floquet_blade.aero.lag.LagAero` with the shapes ``h, dh, th,
g, dg`` and the load tilt's inner integrals ``int_e^r g_i' g_j' ds`` interpolated at every
quadrature node on every call and the spanwise integrals as a three-operand ``einsum``
(the implementation before the tables). Reported, alternating baseline and new in each
repeat, best of ``--repeat``: ``LagTerms.at(psi)`` per azimuth for one azimuth a call and
64 a call, and a whole ``fb.analyze(case)`` (equilibrium by harmonic balance, [Q],
frozen roots); the largest difference of the lag terms and of the multipliers.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time

import numpy as np

import floquet_blade as fb
import floquet_blade.rotor.elastic_lag as el
from floquet_blade.aero.lag import LagAero, _inner_lag, _inner_table


class Baseline(LagAero):
    """``LagAero`` evaluating every shape at every node on every call."""

    def shapes_at(self, r):
        r = np.asarray(r, dtype=float)
        h, dh, th = (np.asarray(x, float) for x in self.structure.shapes(r.ravel()))
        g, dg = (np.asarray(x, float) for x in self.structure.lag_shapes(r.ravel()))
        shape = (self.n,) + r.shape
        return {k: v.reshape(shape) for k, v in
                zip(("h", "dh", "th", "g", "dg"), (h, dh, th, g, dg))}

    def inner_at(self, r):
        r = np.asarray(r, dtype=float)
        if self._full is None:
            self._full = _inner_table(self.structure)
        return _inner_lag(self.structure, r.ravel(), self._full).reshape(
            (self.n, self.n) + r.shape)

    @staticmethod
    def _integ(left, weight, right):
        return np.einsum("imk,mk,jmk->mij", left, weight, right)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeat", type=int, default=7)
    p.add_argument("--mu", type=float, default=0.3)
    a = p.parse_args(argv)
    case = fb.load_case("ch34_lag").with_(**{"flight.mu": a.mu})
    structure = fb.generalized(case)
    new = el.lag_terms(case, structure)
    old = dataclasses.replace(new, aero=Baseline(case, structure))
    rng = np.random.default_rng(1)
    print(f"ch34_lag, mu = {a.mu:g}, n = {new.aero.n}; load average "
          f"{os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    diff = 0.0
    for m in (1, 64):
        t_old, t_new = [], []
        for _ in range(a.repeat * 5):
            psi = np.sort(rng.uniform(0.0, 2.0 * np.pi, m))
            for terms, ts in ((old, t_old), (new, t_new)):
                t = time.perf_counter()
                C, K = terms.at(psi)
                ts.append(time.perf_counter() - t)
                if terms is old:
                    ref = (C, K)
            for x, y in zip((C, K), ref):
                diff = max(diff, float(np.max(np.abs(x - y)) / np.max(np.abs(y))))
        bo, bn = min(t_old) / m, min(t_new) / m
        print(f"LagTerms.at, {m:2d} azimuths a call: baseline {1e3 * bo:.3f} ms/azimuth, "
              f"tables {1e3 * bn:.3f} ms/azimuth ({bo / bn:.1f}x)")
    print(f"largest relative difference of C, K: {diff:.1e}")

    t_old, t_new, mult = [], [], {}
    for _ in range(a.repeat):
        for name, cls, ts in (("baseline", Baseline, t_old), ("tables", LagAero, t_new)):
            el.LagAero = cls                         # the equilibrium's and the terms'
            try:
                t = time.perf_counter()
                res = fb.analyze(case)
                ts.append(time.perf_counter() - t)
            finally:
                el.LagAero = LagAero
            mult[name] = np.sort_complex(res.multipliers)
    d = float(np.max(np.abs(mult["baseline"] - mult["tables"])))
    print(f"fb.analyze(ch34_lag, mu = {a.mu:g}): baseline {min(t_old):.3f} s, tables "
          f"{min(t_new):.3f} s ({min(t_old) / min(t_new):.2f}x); multipliers differ by "
          f"{d:.1e}")
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
