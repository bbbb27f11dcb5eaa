"""Stability maps: a case (or any periodic system) swept over a grid of parameters.

:func:`stability_map` evaluates the Floquet transition matrix [Q] at every point of a grid
of parameters (``mu``, ``kappa``, ``x_theta``, ``omega``, ... -- any case parameter, flat or
dotted) and returns a :class:`MapResult` holding, as arrays shaped like the grid, the
spectral radius ``max |lambda|``, the largest real part of the Floquet exponents, the
frequency and kind (bending / torsion) of the least-stable mode and the frozen-azimuth
verdict (``max over psi of max Re eig A(psi) < 0``) for comparison.

Points are evaluated in *batches*: the points of a batch that share the structure (same
rotor, blade and model tables; only ``[aero]`` and ``[flight]`` keys differ) are built with
one call of ``model.build_batch`` and integrated together by ``floquet_batch``, vectorized
across points. Batches go to an *executor*: in-process (default; one thread per usable
CPU, the compiled kernels release the GIL), local processes, a Dask
cluster (started locally or reached at an address) or any ``concurrent.futures.Executor``.
Finished batches are written to a checkpoint directory (``out=``) as they arrive; a rerun with
the same arguments loads them and computes only the rest. A point that fails is recorded with
its error message and the sweep goes on.

Time is the system's own: for a blade it is the azimuth ``psi``, so exponents and
frequencies are per rev (multiply by ``Omega`` for rad/s).

This module holds the sweep itself (:func:`stability_map`, the batching); the rest of the
package: :mod:`.grid` (axes, the sweep's description and key), :mod:`.batch` (one batch on
a worker), :mod:`.executors` (threads, processes, Dask), :mod:`.store` (checkpoints),
:mod:`.result` (:class:`MapResult`) and :mod:`.eccentricity`.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import math
import os
import sys
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import InputError
from .batch import _empty_record, _error_text, _group_key, _run_batch
from .executors import _executor_name, _make_executor
from .grid import (_FLOAT_FIELDS, _STR_FIELDS, MAP_RTOL, _axis_values, _scalar, _spec_inputs,
                   _Spec)
from .result import MapResult
from .store import _Store

# the names this module held before the maps package was split in rooms of one job (kept
# importable from here: ``from floquet_blade.maps.sweep import MapResult`` and the like)
from .eccentricity import EccentricityCheck, _critical_values, eccentricity_check  # noqa: E402,F401
from .executors import (DASK_WORKER_ENVIRON, _tune_allocator, local_cluster,  # noqa: E402,F401
                        usable_cpus)
from .grid import OPTION_NAMES, _case_from_dict, parse_grid  # noqa: E402,F401
from .result import _engine, _zero_crossings  # noqa: E402,F401
from .store import latest_inputs  # noqa: E402,F401

__all__ = [
    "stability_map",
    "MapResult",
    "parse_grid",
    "eccentricity_check",
    "EccentricityCheck",
    "OPTION_NAMES",
    "local_cluster",
]


def stability_map(target, executor=None, *, out: str | os.PathLike | None = None,
                  resume: bool = True, batch_size: int = 128, progress: bool | None = None,
                  method: str | None = None, steps: int | None = None, retries: int = 2,
                  frozen_samples: int = 36, workers: int | None = None,
                  rtol: float | None = None, floquet_options: Mapping[str, Any] | None = None,
                  max_pending: int | None = None, **axes: Any) -> "MapResult":
    """Floquet stability over a grid of parameters.

    Parameters
    ----------
    target : Case or callable
        A :class:`~floquet_blade.case.data.Case` (each point is ``case.with_(**point)``, built in
        batches by ``model.build_batch``), or a callable ``factory(**point) ->
        PeriodicSystem`` (any periodic system; the factory must be picklable for process or
        Dask executors).
    executor : None, str, Executor or dask Client
        ``None`` (or ``"threads"``): in this process, on ``workers`` threads (default: one
        per usable CPU for a case; for a factory target, which need not be thread-safe,
        one unless ``workers`` is given; ``workers=1`` or ``"serial"``: one batch after
        the other on the calling thread). The compiled kernels
        (:mod:`floquet_blade.engine.kernels`) and LAPACK release the GIL, so threads use the
        cores. ``"processes"``: a local
        :class:`~concurrent.futures.ProcessPoolExecutor` (``workers`` processes).
        ``"dask"``: a :class:`dask.distributed.LocalCluster` of ``workers`` processes,
        closed at the end. ``"tcp://host:port"``: a running Dask scheduler. Also any
        :class:`concurrent.futures.Executor` or :class:`dask.distributed.Client` (left open).
    out : path, optional
        Checkpoint directory: each finished batch is written there at once; a rerun with
        the same target, axes and options resumes from it. Keyed by a hash of those, so
        several sweeps can share one directory. A callable target is keyed by its module
        and qualified name.
    resume : bool
        Use the finished points found in ``out`` (default). ``False`` recomputes them.
    batch_size : int
        Points per batch (vectorized together). Memory is bounded by the batch size.
    progress : bool, optional
        Progress bar (tqdm); default: on when stderr is a terminal.
    method, steps : optional
        Passed to ``floquet_batch`` (integration method and step count; the step count is
        common to a batch). With ``steps=None`` it is refined until the multipliers meet
        ``rtol``.
    rtol : float, optional
        Relative accuracy of the multipliers when ``steps`` is None; default
        :data:`MAP_RTOL` = 1e-4 (``fb.floquet`` uses 1e-9); a point whose
        estimated error exceeds ``max(1e-6, 10 rtol)`` is flagged (status).
    floquet_options : dict, optional
        Further options of ``floquet_batch`` (``refine``, ``max_steps``, ...).
    retries : int
        Dask retries of a batch whose worker was lost.
    frozen_samples : int
        Azimuths per period of the frozen-azimuth check (plus both sides of every step
        edge, e.g. the reversed-flow boundaries); 0 skips it (``frozen_max_real`` NaN).
    workers : int, optional
        Threads in-process, or the worker count of ``"processes"`` and ``"dask"``
        (default: the usable CPU count).
    max_pending : int, optional
        Batches in flight at once (default: twice the worker count).
    **axes : array_like
        The sweep axes, in order: ``mu=np.linspace(0, 1.2, 61), kappa=[0.4, 0.5, 0.6]``.
        Any case parameter (flat ``x_theta`` or dotted ``"blade.x_theta"``), or any
        keyword of the factory. Numbers or strings (``formulation=["houbolt-brooks",
        "second-order"]``).

    Returns
    -------
    MapResult

    Examples
    --------
    The damped Mathieu equation ``x'' + 0.2 x' + (a - 2 q cos 2t) x = 0`` over ``a``:

    >>> import numpy as np
    >>> import floquet_blade as fb
    >>> def mathieu(a, q, c=0.2):
    ...     return fb.PeriodicSystem(
    ...         lambda t: np.array([[0.0, 1.0], [-(a - 2*q*np.cos(2*t)), -c]]), np.pi)
    >>> m = fb.stability_map(mathieu, a=[0.5, 1.0, 2.0], q=[0.3], progress=False)
    >>> m.shape
    (3, 1)
    >>> m.stable[:, 0].tolist()      # a = 1 lies in the first instability tongue
    [True, False, True]
    """
    from ..case.data import Case

    if not axes:
        raise InputError("axes", {}, "at least one sweep axis as a keyword array, "
                         "e.g. mu=np.linspace(0, 1.2, 61)")
    is_case = isinstance(target, Case)
    if not is_case and not callable(target):
        raise InputError("target", type(target).__name__,
                         "a Case or a callable factory(**params) -> PeriodicSystem")
    for k, v, lo in (("batch_size", batch_size, 1), ("frozen_samples", frozen_samples, 0),
                     ("retries", retries, 0), ("workers", workers, 1),
                     ("max_pending", max_pending, 1)):
        if v is None and k in ("workers", "max_pending"):
            continue
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
            raise InputError(k, v, f"an integer >= {lo}"
                             + (" (or None: the default)" if k in ("workers", "max_pending")
                                else ""))
    for k, v in (("resume", resume), ("progress", progress)):
        if not (isinstance(v, (bool, np.bool_)) or (v is None and k == "progress")):
            raise InputError(k, v, "True or False" + (" (or None: on at a terminal)"
                                                      if k == "progress" else ""))
    names, values = [], []
    seen: dict[tuple, str] = {}
    for name, vals in axes.items():
        arr = _axis_values(name, vals)
        if is_case:
            table, key = Case.owner(name)  # CaseError naming an unknown parameter
            canon = (table, key)
            if canon in seen or (canon in {("aero", "kappa"), ("aero", "x_ea")}
                                 and {("aero", "kappa"), ("aero", "x_ea")} & set(seen)):
                other = seen.get(canon, "kappa/x_ea")
                raise InputError(name, list(arr), f"the same parameter as axis {other!r}; "
                                 "give each parameter once")
            seen[canon] = name
            for v in arr:  # validate every value once (names the field and the value)
                target.with_(**{name: _scalar(v)})
        names.append(name)
        values.append(arr)
    if rtol is None and steps is None:
        rtol = MAP_RTOL
    if rtol is not None:
        try:
            rtol = float(rtol)
        except (TypeError, ValueError):
            raise InputError("rtol", rtol, "a number in (0, 1)") from None
        if not (math.isfinite(rtol) and 0 < rtol < 1):  # (fb.floquet's range)
            raise InputError("rtol", rtol, "a number in (0, 1)")
    fopts = dict(floquet_options or {})
    if "rtol" in fopts or "steps" in fopts or "method" in fopts:
        raise InputError("floquet_options", sorted(fopts), "other options than method, steps, "
                         "rtol (give those as stability_map arguments)")
    try:
        json.dumps(fopts)
    except TypeError:
        raise InputError("floquet_options", fopts, "plain values (numbers, strings, bools)") from None
    _check_engine_options(method, steps, fopts)
    spec = _Spec(target, tuple(names), tuple(values), method, steps, int(frozen_samples),
                 rtol, tuple(sorted(fopts.items())))
    shape = spec.shape
    total = int(np.prod(shape))
    nmax = _guess_n(spec)
    _check_memory(spec, total, nmax)
    if is_case:  # warn of implausible values once per map (not once per point)
        from ..case.plausibility import check, check_axis

        check(target, source=target.source, stacklevel=2)
        from ..structure.generalized import check_structure
        check_structure(target)  # frequencies: noise is an error, implausible ones warn once
        for name, arr in zip(names, values):
            check_axis(target, name, arr, stacklevel=2)
    inputs = _spec_inputs(spec)
    store = _Store(out, inputs) if out is not None else None
    try:
        grid = _empty_record(total, nmax)
        done = np.zeros(total, dtype=bool)
        if store is not None and resume:
            for rec in store.load():
                _merge(grid, done, rec)

        todo = _batches(spec, np.flatnonzero(~done), int(batch_size))
        if executor is None and workers is None and not spec.is_case:
            workers = 1  # a factory need not be thread-safe: threads only when asked for
        ex, pending_limit, close = _make_executor(executor, workers, int(retries))
    except BaseException:
        if store is not None:
            store.close()
        raise
    if max_pending is not None:
        pending_limit = int(max_pending)
    bar = _progress_bar(progress, total, int(done.sum()))
    pending: dict[cf.Future, np.ndarray] = {}
    t0 = time.perf_counter()
    stopped = True
    try:
        it = iter(todo)
        exhausted = False
        while True:
            while not exhausted and len(pending) < max(1, pending_limit):
                try:
                    idx = next(it)
                except StopIteration:
                    exhausted = True
                    break
                pending[ex.submit(_run_batch, spec, idx, nmax)] = idx
            if not pending:
                break
            finished, _ = cf.wait(list(pending), return_when=cf.FIRST_COMPLETED)
            for f in finished:
                idx = pending.pop(f)
                try:
                    rec = f.result()
                except Exception as exc:  # the whole batch was lost: record per point
                    rec = _empty_record(idx.size, nmax)
                    rec["index"] = idx
                    rec["error"][:] = f"batch failed: {_error_text(exc)}"
                    rec["status"][:] = "error"
                else:
                    if store is not None:
                        store.write(rec)
                _merge(grid, done, rec)
                if bar is not None:
                    bar.update(idx.size)
        stopped = False
    finally:
        for f in pending:
            f.cancel()
        if bar is not None:
            bar.close()
        try:
            close()  # waits for the batches already running
            if stopped and store is not None:  # Ctrl-C or the like: keep every finished batch
                _save_finished(store, pending)
        finally:
            if store is not None:
                store.close()
    elapsed = time.perf_counter() - t0

    from .. import __version__

    return MapResult._from_grid(spec, inputs, grid, __version__,
                                info={"elapsed_s": elapsed, "executor": _executor_name(executor),
                                      "batch_size": int(batch_size), "checkpoint_key":
                                      store.key if store is not None else ""})


def _check_engine_options(method, steps, fopts: Mapping[str, Any]) -> None:
    """Method, step count and options of ``floquet_batch``, checked before any point runs
    (a bad one would otherwise fail every point of the map, one after the other)."""
    from ..engine import floquet as engine

    fixed = sorted(k for k in engine.METHODS if k != "scipy")
    if method is not None and (not isinstance(method, str) or method not in fixed):
        raise InputError("method", method, f"a fixed-step method of floquet_batch: {fixed}")
    if steps is not None:
        engine._check_steps(steps)  # InputError naming steps and what is allowed
    kw = {"resolve": "least-stable", **fopts}
    if method is not None:
        kw["method"] = method
    try:  # the engine checks the option names and values on a 2-state system, 16 steps
        engine.floquet_batch(_DRY_RUN, 2 * math.pi, n=2, steps=16, **kw)
    except InputError as exc:
        raise InputError("floquet_options", dict(fopts),
                         f"options floquet_batch accepts ({exc})") from None
    except (TypeError, ValueError) as exc:
        raise InputError("floquet_options", dict(fopts),
                         f"options floquet_batch accepts ({type(exc).__name__}: {exc})") from None


def _DRY_RUN(t):
    """A damped oscillator ``x'' + 0.1 x' + x = 0`` sampled as ``(1, m, 2, 2)``."""
    a = np.zeros((1, np.size(t), 2, 2))
    a[..., 0, 1], a[..., 1, 0], a[..., 1, 1] = 1.0, -1.0, -0.1
    return a


#: bytes a point holds while a map runs and is returned (the grid record and the
#: MapResult arrays: 7 numbers, 3 strings, the multipliers), per multiplier and fixed
BYTES_PER_MULTIPLIER = 2 * 16
BYTES_PER_POINT = 2 * (7 * 8 + 3 * 8) + 64
#: seconds per point of a 10-state blade map on one core of the 2-core test machine
#: (2026-12-24, one thread): 1.46 ms in the 101 x 101 CH-34 benchmark with 3 + 2 modes
#: (14.9 s), 1.75 ms on a 31 x 31 grid; scaled by (states / 10)^3 (products of n x n
#: matrices: 7.5 ms measured at 16 states), and never below half of it (per-point work
#: that does not scale: 0.6-1.0 ms at 4 states, the command's default grid the larger, more
#: of its points in reversed flow). ``benchmarks/bench_map.py`` prints the estimate beside
#: the measured time.
SECONDS_PER_POINT = 1.75e-3
#: the other kinds of map (:func:`map_kind`): seconds a point on one core at the reference
#: state count, measured the same day on the bundled cases: the rotor on its hub with rigid
#: blades (Hammond, 12 states, 451 points: 0.17 ms), with elastic blades (20 states:
#: 3.7 ms), the isolated rigid flap-lag blade (trimmed at every point: 61-74 ms), the
#: elastic blade in flap, lag and torsion (its periodic equilibrium at every point, 8
#: states: 1.3 s on the command's default grid of ``ch34_lag``, 420 s of CPU for 325 points,
#: 222 s on 2 processes; high-mu and near-divergent points cost most),
#: the rotor in air resonance (blades trimmed and their loads assembled at every sample of
#: ``A``, each rotor sampled only while it refines its steps: 27 ms on the command's default
#: grid, 20 states: 13.7 s on one thread, 7.9 s on 2 processes)
SECONDS_PER_POINT_OF = {"blade": (SECONDS_PER_POINT, 10), "rotor": (0.17e-3, 12),
                        "elastic rotor": (3.7e-3, 20), "flap-lag": (70e-3, 6),
                        "elastic lag": (1.3, 8), "air resonance": (0.027, 20)}
#: start-up of a map (worker processes, compiled kernels loaded from their cache: 0.2-0.4 s
#: for 2 local processes)
SECONDS_TO_START = 0.3


def map_kind(spec: _Spec) -> str:
    """The kind of map ``spec`` is, a key of :data:`SECONDS_PER_POINT_OF`."""
    if spec.is_rotor:
        if getattr(spec.target.model, "air_resonance", False):
            return "air resonance"
        return "elastic rotor" if spec.target.model.blade == "elastic" else "rotor"
    if spec.is_flap_lag:
        return "flap-lag"
    if spec.is_case and spec.target.model.blade == "elastic" and spec.target.model.lag_modes:
        return "elastic lag"
    return "blade"


def estimate(total: int, nmax: int, workers: int = 1, kind: str = "blade") -> dict[str, float]:
    """Memory (bytes) and time (s, on ``workers`` cores) a map of ``total`` points needs.

    ``kind``: a key of :data:`SECONDS_PER_POINT_OF` (:func:`map_kind`). The time is an order
    of magnitude, not a promise: per-point cost depends on how many points have reversed
    flow or stiff dampers (more steps) and on how loaded the machine is."""
    per_point, n_ref = SECONDS_PER_POINT_OF[kind]
    bytes_ = total * (BYTES_PER_POINT + BYTES_PER_MULTIPLIER * max(nmax, 1))
    seconds = (SECONDS_TO_START + total * per_point * max(0.5, (nmax / n_ref) ** 3)
               / max(workers, 1))
    return {"bytes": float(bytes_), "seconds": float(seconds)}


def estimate_map(target, axes: dict, workers: int = 1) -> dict[str, float]:
    """:func:`estimate` of a map of ``target`` (a case) over ``axes`` (name -> values), with
    the state count and kind the map will have (what ``floquet-blade map`` prints)."""
    spec = _Spec(target, tuple(axes), tuple(np.asarray(v) for v in axes.values()), None,
                 None, 36)
    return estimate(int(np.prod(spec.shape)), _guess_n(spec), workers, map_kind(spec))


def _check_memory(spec: _Spec, total: int, nmax: int) -> None:
    from ..case.plausibility import _available_memory, _duration

    est = estimate(total, nmax, kind=map_kind(spec))
    if est["bytes"] < 2 ** 28:
        return
    avail = _available_memory()
    if avail is not None and est["bytes"] > 0.8 * avail:
        shape = " x ".join(f"{len(v)} {n}" for n, v in zip(spec.names, spec.values))
        raise InputError("axes", shape,
                         f"a grid that fits in memory: {total:g} points need about "
                         f"{est['bytes'] / 2 ** 30:.3g} GiB and this machine has "
                         f"{avail / 2 ** 30:.3g} GiB available (the map would take about "
                         f"{_duration(est['seconds'])} on one core); use fewer points, or "
                         f"split the grid into several maps")


def _save_finished(store: "_Store", pending: dict) -> None:
    """Write the batches among ``pending`` that finished (after a stop), ignoring the rest."""
    for f in pending:
        try:
            if f.done() and not f.cancelled() and f.exception(timeout=0) is None:
                store.write(f.result(timeout=0))
        except BaseException:  # noqa: BLE001 - saving is best effort while stopping
            continue



def _guess_n(spec: _Spec) -> int:
    if spec.is_flap_lag:
        from ..rotor.flap_lag_case import flap_lag_from_case

        return flap_lag_from_case(spec.target)[0].states
    if spec.is_rotor:
        from ..rotor.hub import build_rotor

        return build_rotor(spec.target).n
    if spec.is_case:
        m = spec.target.model
        return 2 * (m.bending_modes + m.torsion_modes + getattr(m, "lag_modes", 0))
    return 2


def _batches(spec: _Spec, flat: np.ndarray, size: int) -> list[np.ndarray]:
    """Chunks of ``flat`` indices; points sharing the structure are kept together."""
    if flat.size == 0:
        return []
    if not spec.is_case or spec.is_rotor:  # (a rotor's points all share one group)
        return [flat[i: i + size] for i in range(0, flat.size, size)]
    groups: dict[tuple, list[int]] = {}
    for i in flat:
        groups.setdefault(_group_key(spec, spec.point(i)), []).append(int(i))
    out = []
    for idx in groups.values():
        a = np.asarray(idx, dtype=np.int64)
        out.extend(a[i: i + size] for i in range(0, a.size, size))
    # small structural groups (x_theta sweeps) are packed together into one batch
    packed, cur = [], []
    for a in out:
        if cur and sum(len(c) for c in cur) + len(a) > size:
            packed.append(np.concatenate(cur))
            cur = []
        cur.append(a)
    if cur:
        packed.append(np.concatenate(cur))
    return packed


def _merge(grid, done, rec) -> None:
    idx = np.asarray(rec["index"], dtype=np.int64)
    for k in (*_FLOAT_FIELDS, *_STR_FIELDS, "n"):
        grid[k][idx] = rec[k]
    grid["steps"][idx] = rec["steps"] if "steps" in rec else 0
    m = rec["multipliers"]
    if m.shape[1] > grid["multipliers"].shape[1]:
        g = np.full((grid["multipliers"].shape[0], m.shape[1]), np.nan + 1j * np.nan)
        g[:, : grid["multipliers"].shape[1]] = grid["multipliers"]
        grid["multipliers"] = g
    grid["multipliers"][idx, :] = np.nan + 1j * np.nan
    grid["multipliers"][idx, : m.shape[1]] = m
    done[idx] = True


def _progress_bar(progress, total: int, initial: int):
    if progress is None:
        progress = bool(getattr(sys.stderr, "isatty", lambda: False)()) and total > 1
    if not progress:
        return None
    try:
        from tqdm.auto import tqdm
    except ImportError:  # pragma: no cover
        return None
    return tqdm(total=total, initial=initial, unit="pt", desc="stability map", leave=False)
