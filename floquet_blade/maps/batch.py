"""Evaluation of one batch of map points (runs on a worker).

``_run_batch(spec, indices, nmax)`` groups the points of a batch that share the structure,
builds each group's periodic system (``model.build_batch`` for a case, the factory for a
generic target), integrates it with ``floquet_batch`` and records per point the spectral
radius, the least-stable exponent and its mode kind, and the frozen-azimuth verdict. A
point that fails is recorded with its error and the others go on.
"""

from __future__ import annotations

import functools
import math
import re
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import AccuracyWarning
from .executors import _tune_allocator
from .grid import _FLOAT_FIELDS, _SHARED_TABLES, _STR_FIELDS, MAP_RTOL, _Spec

def _empty_record(P: int, nmax: int) -> dict[str, np.ndarray]:
    rec: dict[str, np.ndarray] = {k: np.full(P, np.nan) for k in _FLOAT_FIELDS}
    for k in _STR_FIELDS:
        rec[k] = np.full(P, "", dtype=object)
    rec["n"] = np.zeros(P, dtype=np.int64)
    rec["steps"] = np.zeros(P, dtype=np.int64)  # integration steps per period (0: none)
    rec["multipliers"] = np.full((P, max(nmax, 1)), np.nan + 1j * np.nan)
    return rec


def _error_text(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}"


@functools.lru_cache(maxsize=256)
def _shared(name: str) -> bool:
    """Whether case parameter ``name`` belongs to the tables one ``build_batch`` shares."""
    from ..case.data import Case

    table, _ = Case.owner(name)
    return table in _SHARED_TABLES or table is None


def _group_key(spec: _Spec, point: Mapping[str, Any]) -> tuple:
    """Points with equal keys share structure and ``mu``: one ``build_batch`` builds them."""
    if not spec.is_case or spec.is_rotor:  # a rotor on its hub: every point in one batch
        return ()
    if spec.is_flap_lag or spec.needs_trim:  # each point its own equilibrium (and structure)
        return tuple(sorted((k, str(v)) for k, v in point.items()))
    return tuple((name, point[name]) for name in spec.names if _shared(name))


def _split(spec: _Spec, point: Mapping[str, Any]) -> tuple[dict, dict]:
    """(shared, per-point) parts of a point of a case sweep: structure and mu, the rest."""
    s, a = {}, {}
    for k, v in point.items():
        (s if _shared(k) else a)[k] = v
    return s, a


class _System:
    """What one evaluation group needs: ``A_batch``, ``n``, ``period``, ``edges``, ``kinds``."""

    def __init__(self, A_batch, n, period, edges=(), kinds=None, subset=None, weights=None,
                 size=None, harmonics=None):
        self.A_batch, self.n, self.period = A_batch, int(n), float(period)
        self.harmonics = harmonics  # the model's bound on A's harmonics (None: unknown)
        self.edges = tuple(edges or ())
        self.kinds = tuple(kinds) if kinds is not None else None
        self._subset = subset
        self.weights = weights  # (M_s, K_s, Omega) of the structure, for the mode kind
        self.size = size  # members, when known

    def subset(self, members: Sequence[int]) -> "_System":
        """The system of the members ``members`` alone (same samples as in the group)."""
        members = list(members)
        if self.size is not None and members == list(range(self.size)):
            return self
        if self._subset is not None:
            return self._subset(members)

        def A_some(t):
            return np.asarray(self.A_batch(t))[members]
        return _System(A_some, self.n, self.period, self.edges, self.kinds,
                       weights=self.weights, size=len(members), harmonics=self.harmonics)

    def single(self, i: int) -> "_System":
        """The system of member ``i`` alone (to isolate a failing point)."""
        return self.subset([i])


def _case_group(case, points: list[dict], spec: _Spec) -> _System:
    """Blade system of points sharing the structure (``model.build_batch``); for a rotor
    on its hub the rotors of every point (``rotor.hub.build_rotor_batch``)."""
    from ..rotor import blade_system as model

    if spec.is_flap_lag:  # the isolated rigid flap-lag blade: trim, then perturbation
        from ..rotor.flap_lag_analysis import flap_lag_case_system

        if len(points) != 1:
            raise ValueError("one point per flap-lag group")  # _group_key keeps them apart
        sysp = flap_lag_case_system(case.with_(**points[0]))

        def A_one(t, sysp=sysp):
            return np.asarray(sysp.sample(np.atleast_1d(np.asarray(t, dtype=float))))[None]
        return _System(A_one, sysp.n, sysp.period, tuple(sysp.edges), kinds=FLAP_LAG_KINDS)
    if spec.is_rotor:
        from ..rotor.hub import build_rotor_batch

        rb = build_rotor_batch(case, points)
        return _System(rb.A_batch, rb.n, rb.period, rb.edges, size=len(points),
                       subset=lambda ms: _case_group(case, [points[i] for i in ms], spec),
                       harmonics=getattr(rb, "harmonics", None))

    if spec.needs_trim:  # an elastic lag blade on C_T: trimmed point, its own structure
        from ..rotor.elastic_lag_trim import trimmed_case

        if len(points) != 1:
            raise ValueError("one point per trimmed group")  # _group_key keeps them apart
        base, aero_points = trimmed_case(case.with_(**points[0])), [{}]
    else:
        struct, _ = _split(spec, points[0]) if points else ({}, {})
        base = case.with_(**struct) if struct else case
        aero_points = [_split(spec, p)[1] for p in points]
    kw = {"steps": spec.steps} if spec.steps is not None else {}
    bb = model.build_batch(base, aero_points, **kw)
    if isinstance(bb, tuple):  # (A_batch, n, edges) form of the contract
        A_batch, n, edges = bb[:3]
        period, kinds = 2 * math.pi, None
    else:
        A_batch, n, edges = bb.A_batch, bb.n, getattr(bb, "edges", ())
        period, kinds = getattr(bb, "period", 2 * math.pi), getattr(bb, "kinds", None)
    weights = None
    if all(hasattr(A_batch, k) for k in ("Ms", "Ks", "omega")):
        weights = (A_batch.Ms, A_batch.Ks, A_batch.omega)

    def subset(members):
        return _case_group(case, [points[i] for i in members], spec)

    return _System(A_batch, n, period, edges, kinds, subset=subset, weights=weights,
                   size=len(points))


def _generic_groups(spec: _Spec, points: list[dict], rec, local: list[int]):
    """Call the factory at each point; group the systems by (n, period, edges)."""
    groups: dict[tuple, list[tuple[int, Any]]] = {}
    for j, p in zip(local, points):
        try:
            sysj = spec.target(**p)
            from ..engine.periodic import as_system

            sysj = as_system(sysj)
        except Exception as exc:  # a failing point is recorded, the rest go on
            rec["error"][j] = _error_text(exc)
            rec["status"][j] = "error"
            continue
        groups.setdefault((sysj.n, sysj.period, tuple(sysj.edges)), []).append((j, sysj))
    out = []
    for (n, period, edges), members in groups.items():
        systems = [s for _, s in members]

        def A_batch(t, systems=systems, select=None):
            t = np.atleast_1d(np.asarray(t, dtype=float))
            some = systems if select is None else [systems[i] for i in select]
            return np.stack([s.sample(t) for s in some])

        def subset(ms, systems=systems, n=n, period=period, edges=edges):
            some = [systems[i] for i in ms]
            return _System(lambda t: A_batch(t, some), n, period, edges, size=len(ms))

        out.append(([j for j, _ in members], _System(A_batch, n, period, edges, subset=subset,
                                                     size=len(systems))))
    return out



#: the mode kinds of the rigid flap-lag blade (state ``[beta, zeta, beta', zeta', a ..]``)
FLAP_LAG_KINDS = ("flap", "lag", "damper")


def _flap_lag_kind(v: np.ndarray) -> str:
    """``flap``, ``lag`` or ``damper``: the largest of ``|beta|^2``, ``|zeta|^2`` and the
    damper states' ``|a|^2`` in a mode of the rigid flap-lag blade (as
    ``FlapLagFloquetResult.mode_kind``)."""
    e = np.abs(np.asarray(v)) ** 2
    return FLAP_LAG_KINDS[int(np.argmax([e[0], e[1], e[4:].sum()]))]


def _kind_shares(v: np.ndarray, kinds: tuple[str, ...], weights) -> np.ndarray:
    """Torsion shares of state vectors ``v (P, 2n) = [q, dq/dpsi]`` (as
    ``model.mode_kind_shares``; without the structure's weights, by ``|q|^2``)."""
    if weights is not None:
        from ..rotor.blade_system import mode_kind_shares

        Ms, Ks, omega = weights
        return np.asarray(mode_kind_shares(v, kinds, Ms, Ks, omega))[..., 1]
    e = np.abs(v[..., : len(kinds)]) ** 2
    tors = np.array([kd == "torsion" for kd in kinds])
    tot = e.sum(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(tot > 0, e[..., tors].sum(axis=-1) / np.where(tot > 0, tot, 1.0),
                        np.nan)


def _lag_kinds(v: np.ndarray, kinds: tuple[str, ...], weights) -> list[str] | None:
    """``bending``/``torsion``/``lag`` by the largest strain-energy share for a blade with
    lag coordinates (None otherwise: the torsion share decides)."""
    if weights is None or "lag" not in kinds:
        return None
    from ..rotor.blade_system import mode_kind_shares
    from ..rotor.system import KINDS

    Ms, Ks, omega = weights
    sh = np.asarray(mode_kind_shares(v, kinds, Ms, Ks, omega))
    return [KINDS[int(i)] for i in np.argmax(sh, axis=-1)]


def _mode_vector(res, k: int, mult: np.ndarray) -> np.ndarray:
    """The least-stable mode's state vector (``k`` its index in ``res.multipliers``)."""
    ms = getattr(res, "mode_mean_square", None)
    if ms is not None:  # averaged over the revolution, as fb.analyze does
        return np.sqrt(np.asarray(ms)[k])
    V = getattr(res, "eigenvectors", None)
    if V is not None:  # columns in the order of res.multipliers
        return np.asarray(V)[:, k]
    w, V = np.linalg.eig(np.asarray(res.monodromy))
    return V[:, int(np.argmin(np.abs(w - mult[k])))]


def _fill_arrays(rec, pairs) -> list | None:
    """The array part of :func:`_fill_all` for results of one state count, vectorized
    across them (each row as the per-point path gives it: ``max`` and ``argmax`` act row by
    row); ``None`` when the results do not stack (the per-point path records them)."""
    try:
        mult = np.stack([np.asarray(r.multipliers, dtype=complex).ravel() for _, r in pairs])
        expo = np.stack([np.asarray(r.exponents, dtype=complex).ravel() for _, r in pairs])
    except Exception:  # noqa: BLE001 - mixed shapes or odd results: one by one
        return None
    if mult.shape != expo.shape or mult.shape[1] == 0:
        return None
    js = np.fromiter((j for j, _ in pairs), dtype=np.int64, count=len(pairs))
    P, n = mult.shape
    ks = np.argmax(expo.real, axis=-1)
    top = expo[np.arange(P), ks]
    rec["n"][js] = n
    rec["steps"][js] = [int(getattr(r, "steps", 0) or 0) for _, r in pairs]
    rec["multipliers"][js, :n] = mult
    rec["spectral_radius"][js] = np.max(np.abs(mult), axis=-1)
    rec["max_real_exponent"][js] = top.real
    rec["frequency"][js] = np.abs(top.imag)
    for (j, res) in pairs:
        status = getattr(res, "status", 0)
        ok = status in (0, "ok")
        rec["status"][j] = "ok" if ok else "inaccurate"
        msg = getattr(res, "message", "") or ""
        if not ok and msg:
            rec["error"][j] = str(msg)
    return [(res, int(k), m) for (_, res), k, m in zip(pairs, ks, mult)]


def _fill_all(rec, pairs, kinds, nmax: int, weights=None) -> None:
    """Record the results ``pairs = [(j, res), ...]`` of a batch; the mode kinds of all of
    them in one vectorized call."""
    vecs = []
    done = _fill_arrays(rec, pairs) if pairs else None
    if done is not None:
        if kinds is None:  # no mode kinds to find (a rotor on its hub)
            return
        for (j, _), (res, k, mult) in zip(pairs, done):
            try:
                vecs.append((j, _mode_vector(res, k, mult)))
            except Exception as exc:  # noqa: BLE001 - the multipliers are still valid
                rec["kind"][j] = ""
                rec["error"][j] = f"mode kind not determined: {_error_text(exc)}"
        pairs = []
    for j, res in pairs:
        try:
            mult = np.asarray(res.multipliers, dtype=complex).ravel()
            expo = np.asarray(res.exponents, dtype=complex).ravel()
            rec["n"][j] = mult.size
            rec["steps"][j] = int(getattr(res, "steps", 0) or 0)
            rec["multipliers"][j, : mult.size] = mult
            rec["spectral_radius"][j] = float(res.spectral_radius)
            k = int(np.argmax(expo.real))
            rec["max_real_exponent"][j] = float(expo[k].real)
            rec["frequency"][j] = float(abs(expo[k].imag))
            status = getattr(res, "status", 0)
            rec["status"][j] = "ok" if status in (0, "ok") else "inaccurate"
            msg = getattr(res, "message", "") or ""
            if rec["status"][j] != "ok" and msg:
                rec["error"][j] = str(msg)
        except Exception as exc:
            rec["error"][j] = _error_text(exc)
            rec["status"][j] = "error"
            continue
        if kinds is not None:
            try:
                vecs.append((j, _mode_vector(res, k, mult)))
            except Exception as exc:  # noqa: BLE001 - the multipliers are still valid
                rec["kind"][j] = ""
                rec["error"][j] = f"mode kind not determined: {_error_text(exc)}"
    if not vecs:
        return
    if kinds == FLAP_LAG_KINDS:  # no torsion: torsion_share stays NaN
        for j, v in vecs:
            rec["kind"][j] = _flap_lag_kind(v)
        return
    try:
        js = [j for j, _ in vecs]
        shares = _kind_shares(np.stack([v for _, v in vecs]), kinds, weights)
    except Exception:  # noqa: BLE001 - one odd vector: classify them one by one
        for j, v in vecs:
            try:
                share = float(_kind_shares(v[None], kinds, weights)[0])
                rec["torsion_share"][j] = share
                rec["kind"][j] = "torsion" if share > 0.5 else "bending"
            except Exception as exc:  # noqa: BLE001
                rec["kind"][j] = ""
                rec["error"][j] = f"mode kind not determined: {_error_text(exc)}"
        return
    lag = _lag_kinds(np.stack([v for _, v in vecs]), kinds, weights)
    for k, (j, share) in enumerate(zip(js, shares)):
        rec["torsion_share"][j] = float(share)
        rec["kind"][j] = "torsion" if share > 0.5 else "bending"
        if lag is not None:
            rec["kind"][j] = lag[k]


def _frozen(rec, js: list[int], system: _System, nf: int) -> None:
    if nf == 0:  # frozen-azimuth comparison not asked for
        return
    t = system.period * np.arange(nf) / nf
    if system.edges:
        e = np.asarray(system.edges)
        t = np.sort(np.concatenate([t, e * (1 - 1e-9), e * (1 + 1e-9)]))
    try:
        A = np.asarray(system.A_batch(t))
        lam = np.linalg.eigvals(A)
        m = lam.real.max(axis=(1, 2))
        for j, v in zip(js, m):
            rec["frozen_max_real"][j] = float(v)
    except Exception:  # noqa: BLE001 - frozen verdict is a comparison, per point below
        for i, j in enumerate(js):
            try:
                lam = np.linalg.eigvals(np.asarray(system.single(i).A_batch(t))[0])
                rec["frozen_max_real"][j] = float(lam.real.max())
            except Exception:  # noqa: BLE001
                pass


def _integrate(rec, js: list[int], system: _System, spec: _Spec, nmax: int) -> None:
    kw = spec.floquet_kwargs()
    try:
        pairs = list(zip(js, _floquet_points(system, kw)))
    except Exception:  # noqa: BLE001 - isolate the failing point(s), one at a time
        pairs = []
        for i, j in enumerate(js):
            try:
                pairs.append((j, _floquet_points(system.single(i), kw)[0]))
            except Exception as exc:
                rec["error"][j] = _error_text(exc)
                rec["status"][j] = "error"
    _fill_all(rec, pairs, system.kinds, nmax, system.weights)


def _floquet_points(system: _System, kw: Mapping[str, Any]) -> list:
    """``floquet_batch`` results of every member of ``system``.

    With ``steps=None`` the engine chooses each member's step count from that member alone
    (its own first guess, comparison and refinements; counts rounded so that members share
    them), so a point's result is the same, bit for bit, in any batch.
    """
    from ..engine.floquet import floquet_batch

    return floquet_batch(system.A_batch, system.period, n=system.n,
                         edges=system.edges or None, harmonics=system.harmonics, **kw)


def _case_work(spec: _Spec, points: list[dict], rec, local: list[int]) -> list:
    """The evaluation groups of a case sweep's points: ``[(indices, _System), ...]``; a
    group that fails to build is retried a point at a time, a point that fails is recorded."""
    groups: dict[tuple, list[int]] = {}
    if spec.is_rotor:  # a rotor on its hub: every point in one batch
        groups[()] = local
    for j, p in enumerate(points if not groups else ()):
        groups.setdefault(_group_key(spec, p), []).append(j)
    work = []
    for js in groups.values():
        try:
            work.append((js, _case_group(spec.target, [points[j] for j in js], spec)))
        except Exception as exc:  # noqa: BLE001 - retry one point at a time
            if len(js) == 1:
                rec["error"][js[0]] = _error_text(exc)
                rec["status"][js[0]] = "error"
                continue
            for j in js:
                try:
                    work.append(([j], _case_group(spec.target, [points[j]], spec)))
                except Exception as exc1:  # noqa: BLE001
                    rec["error"][j] = _error_text(exc1)
                    rec["status"][j] = "error"
    return work


def _equilibrium_accuracy(rec, js: list[int], system: _System, spec: _Spec) -> None:
    """An elastic lag blade's points whose periodic equilibrium (the collocation's two-level
    difference) is less accurate than the map's ``rtol``: status ``inaccurate`` and the
    reason in ``error`` (the Floquet result's own checks may add to it)."""
    lag = getattr(system.A_batch, "lag", None)
    if not lag or len(lag) != len(js):
        return
    from ..rotor.elastic_lag import equilibrium_note

    rtol = spec.rtol if spec.rtol is not None else MAP_RTOL
    for j, terms in zip(js, lag):
        eq = terms.equilibrium
        if not eq.interpolation_error > rtol or rec["status"][j] == "error":
            continue
        note = equilibrium_note(eq)
        rec["error"][j] = note + (f"; {rec['error'][j]}" if rec["error"][j] else "")
        rec["status"][j] = "inaccurate"


def _run_batch(spec: _Spec, indices: np.ndarray, nmax: int) -> dict[str, np.ndarray]:
    """Evaluate the points ``indices`` (flat grid indices) of a sweep; picklable."""
    _tune_allocator()
    indices = np.asarray(indices, dtype=np.int64)
    P = indices.size
    rec = _empty_record(P, nmax)
    rec["index"] = indices
    points = spec.points(indices)
    local = list(range(P))
    if spec.is_case:
        # an elastic lag blade's equilibrium that converged short of its tolerance warns in
        # fb.analyze; a map records it per point against its own rtol
        # (_equilibrium_accuracy) instead of printing a warning a point
        from ..rotor.elastic_lag import EQUILIBRIUM_NOTE

        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=f".*{re.escape(EQUILIBRIUM_NOTE)}",
                                    category=AccuracyWarning)
            work = _case_work(spec, points, rec, local)
    else:
        work = _generic_groups(spec, points, rec, local)
    for js, system in work:
        if system.n > rec["multipliers"].shape[1]:
            grow = np.full((P, system.n), np.nan + 1j * np.nan)
            grow[:, : rec["multipliers"].shape[1]] = rec["multipliers"]
            rec["multipliers"] = grow
        _integrate(rec, js, system, spec, nmax)
        _equilibrium_accuracy(rec, js, system, spec)
        # a rotor on its hub mixes rotating and fixed coordinates: its frozen-azimuth
        # roots mean nothing, so none are computed (frozen_max_real stays NaN)
        _frozen(rec, js, system, 0 if spec.is_rotor else spec.frozen_samples)
    return rec

