"""``engine/heap.py``: glibc's allocator thresholds are fixed once per process by
``fb.floquet`` unless switched off or set by the user; no result depends on it."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="glibc only")

SCRIPT = """
import numpy as np
import floquet_blade as fb
from floquet_blade.engine import heap
A = lambda t: np.array([[0.0, 1.0], [-(1.0 + 0.3 * np.cos(t)), -0.1]])
res = fb.floquet(A, 2 * np.pi)
print(heap._DONE, repr(res.multipliers.tolist()))
"""


def _run(**env):
    clean = {k: v for k, v in os.environ.items()
             if not k.startswith("MALLOC_") and k != "FLOQUET_BLADE_HEAP"}
    clean["PYTHONPATH"] = str(ROOT) + os.pathsep + clean.get("PYTHONPATH", "")
    out = subprocess.run([sys.executable, "-c", SCRIPT], env={**clean, **env},
                         capture_output=True, text=True, check=True, timeout=300)
    done, mults = out.stdout.strip().split(" ", 1)
    return done, mults


def test_thresholds_set_once_unless_switched_off_or_set_by_the_user():
    import ctypes.util

    if ctypes.util.find_library("c") is None:
        pytest.skip("no C library found")
    done, tuned = _run()
    assert done == "True"
    off, plain = _run(FLOQUET_BLADE_HEAP="0")
    assert off == "False"
    user, _ = _run(MALLOC_TOP_PAD_="1048576")
    assert user == "False"
    assert tuned == plain                     # the allocator changes no number
