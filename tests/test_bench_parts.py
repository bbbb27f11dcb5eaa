"""``benchmarks/bench_floquet_parts.py`` times the parts of a default ``fb.floquet`` call
alone and derives a floor from operation counts. Its numbers mean something only if the
parts it times are the call's own work: the same step counts, the same factors and [Q],
the same multipliers. Those are checked here (exact identities of the accounting, and
[Q] and the multipliers to round-off); the timings themselves are not tested."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import floquet_blade as fb
from floquet_blade.engine import steps

ROOT = Path(__file__).resolve().parents[1]


def _parts_module():
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        spec = importlib.util.spec_from_file_location(
            "bench_floquet_parts", ROOT / "benchmarks" / "bench_floquet_parts.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return mod


@pytest.mark.parametrize("cls, n", [("damped", 4), ("oscillatory", 20)])
def test_parts_are_the_calls_own_work(cls, n):
    bench = _parts_module()
    sysn = fb.PeriodicSystem(bench.CLASSES[cls](n), bench.PERIOD, vectorized=True)
    out = bench.parts(sysn, 1e-8, 1)
    res = out["result"]
    assert res.status == 0 and out["N"] == res.steps
    # every sample of A the call took is a probe sample or a Gauss node of a run (3 a
    # step): the runs other than the result's are the rest of nfev, at least the
    # Richardson comparison run of N / 2, N / 3 or N / 4 steps
    probe = steps.probe_size(None)
    assert res.nfev == probe + 3 * (out["N"] + out["others"])
    assert out["others"] >= int(steps._coarse(res.steps))
    # the floor counts 11 products a step of every run and one a step for the trajectories
    products, least = bench.floor(out, n)
    assert products == 11 * (out["N"] + out["others"]) + out["N"]
    assert least > out["eig"] + out["sample"]
    # the factors and spectrum the benchmark times are the call's: its [Q] and multipliers
    # (the same functions on the same inputs; round-off allowed for the order of work)
    Q = out["Q"]
    assert np.allclose(Q, res.monodromy, rtol=0, atol=1e-13 * np.abs(res.monodromy).max())
    # (the result orders a conjugate pair by its resolved frequency: compared as sets)
    assert np.allclose(np.sort_complex(out["multipliers"]), np.sort_complex(res.multipliers),
                       rtol=1e-12, atol=0)
