"""Keep the freed memory of a Floquet run's temporaries for the next run (glibc only).

An 80-state run allocates and frees tens of MB of array temporaries (the step samples,
commutators, Taylor blocks and factors: 3-10 MB each). With glibc's default dynamic
thresholds the freed top of the heap is given back to the system after each run and the
next run faults every page in again: about 9000 page faults (36 MB) per call of
``fb.floquet`` on the 80-state damped benchmark system, 40 % of its time (43 -> 30 ms;
14000 faults, 52 -> 31 ms on the oscillatory one; ``docs/engine.md``). :func:`keep_heap`
fixes the thresholds with ``mallopt`` (arrays below ``MMAP_THRESHOLD`` from the heap, up
to ``TRIM_THRESHOLD`` of free heap kept), once per process, which costs about 15 MB of
resident memory and no page faults. It changes no number.

It is a process-wide setting: ``FLOQUET_BLADE_HEAP=0`` leaves the allocator alone, and so
does a process started with glibc's own ``MALLOC_TRIM_THRESHOLD_``,
``MALLOC_MMAP_THRESHOLD_`` or ``MALLOC_TOP_PAD_`` (the user's choice; map workers tune
those themselves).
"""

from __future__ import annotations

import os

#: environment variable: ``0`` leaves glibc's allocator settings alone
ENV = "FLOQUET_BLADE_HEAP"
#: allocations below this come from the heap (glibc's dynamic threshold stops at 32 MB)
MMAP_THRESHOLD = 32 << 20
#: free memory at the top of the heap kept up to this
TRIM_THRESHOLD = 128 << 20
_GLIBC_ENV = ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TOP_PAD_")

_DONE: bool | None = None


def keep_heap() -> bool:
    """Set glibc's mmap and trim thresholds once per process (see the module notes).

    Returns whether they are set (False: not glibc, switched off, or left to the user)."""
    global _DONE
    if _DONE is not None:
        return _DONE
    _DONE = False
    if os.environ.get(ENV, "1").strip() == "0" or any(k in os.environ for k in _GLIBC_ENV):
        return False
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
        M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
        ok = libc.mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD) == 1
        ok = libc.mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD) == 1 and ok
    except (OSError, AttributeError):  # not glibc
        return False
    _DONE = bool(ok)
    return _DONE
