"""Sweep axes and the description of a sweep.

:func:`parse_grid` reads a command-line axis (``start:stop:count``, a list, one number);
``_Spec`` is what is sent to the workers (target, axes, options); ``_spec_inputs`` the
plain-JSON form of it that the checkpoint key (``_key``) and :class:`MapResult` keep.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError

__all__ = ["parse_grid", "OPTION_NAMES", "MAP_RTOL"]

#: keyword arguments of :func:`stability_map` that are options, not sweep axes
OPTION_NAMES = ("executor", "out", "resume", "batch_size", "progress", "method", "steps",
                "retries", "frozen_samples", "workers", "max_pending", "rtol", "floquet_options")

#: relative accuracy of the multipliers asked of ``floquet_batch`` when ``steps`` is not given
#: (``fb.floquet`` defaults to 1e-9; a map's verdicts need far less)
MAP_RTOL = 1e-4

#: values one axis may have (``parse_grid``); the whole grid is bounded by memory
MAX_AXIS_POINTS = 100_000

#: how a map chooses each point's step count when ``steps`` is None (part of the key):
#: floquet_batch's per-system counts (before 0.2 a batch shared one, so a point's digits
#: depended on its neighbours; such checkpoints are not resumed)
STEPS_RULE = "per point: floquet_batch's own first guess and refinements for each system"

_STRUCTURAL_TABLES = ("rotor", "blade", "model")  # a change here rebuilds the structure
_SHARED_TABLES = _STRUCTURAL_TABLES + ("flight",)  # one build_batch shares these (and mu)
_FLOAT_FIELDS = ("spectral_radius", "max_real_exponent", "frequency", "torsion_share",
                 "frozen_max_real")
_STR_FIELDS = ("kind", "status", "error")


# =========================================================================================
# grid specifications
# =========================================================================================
def parse_grid(spec: str, option: str = "grid") -> np.ndarray:
    """Values of one sweep axis from a command-line specification.

    Parameters
    ----------
    spec : str
        ``"start:stop:count"`` (``count`` evenly spaced values, both ends included, as
        ``numpy.linspace``), a comma-separated list ``"0.1,0.2,0.4"`` or one number.
    option : str
        Name of the option the spec came from, used in error messages (``"--mu"``).

    Returns
    -------
    numpy.ndarray
        The values (float).

    Raises
    ------
    InputError
        When the spec is malformed; the error names ``option``.

    Examples
    --------
    >>> parse_grid("0:1.2:4", "--mu")
    array([0. , 0.4, 0.8, 1.2])
    >>> parse_grid("0.3,0.5", "--kappa")
    array([0.3, 0.5])
    >>> parse_grid("0:1:x", "--mu")
    Traceback (most recent call last):
    ...
    floquet_blade.errors.InputError: --mu = '0:1:x' is invalid: start:stop:count with a whole count >= 1 (e.g. 0:1.2:61), a comma-separated list of numbers, or one number
    >>> parse_grid("0:1:1e9", "--mu")
    Traceback (most recent call last):
    ...
    floquet_blade.errors.InputError: --mu = '0:1:1e9' is invalid: at most 100000 values per axis (this asks for 1e+09; a map of that size would not fit in memory nor finish)
    """
    allowed = ("start:stop:count with a whole count >= 1 (e.g. 0:1.2:61), "
               "a comma-separated list of numbers, or one number")
    if not isinstance(spec, str) or not spec.strip():
        raise InputError(option, spec, allowed)
    s = spec.strip()
    too_many = 0
    try:
        if ":" in s:
            parts = s.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop = float(parts[0]), float(parts[1])
            count_f = float(parts[2])
            if not count_f.is_integer() or count_f < 1:
                raise ValueError
            count = int(count_f)
            if count == 1 and start != stop or not (math.isfinite(start) and math.isfinite(stop)):
                raise ValueError
            if count > MAX_AXIS_POINTS:
                too_many = count
                raise ValueError
            values = np.linspace(start, stop, count)
        else:
            values = np.array([float(p) for p in s.split(",")], dtype=float)
    except ValueError:
        if too_many:
            raise InputError(option, spec, f"at most {MAX_AXIS_POINTS} values per axis (this "
                             f"asks for {too_many:g}; a map of that size would not fit in "
                             f"memory nor finish)") from None
        raise InputError(option, spec, allowed) from None
    if values.size == 0 or not np.all(np.isfinite(values)):
        raise InputError(option, spec, allowed)
    return values


def _axis_values(name: str, values: Any) -> np.ndarray:
    """Validated 1-D array of an axis: numbers (float/int/bool) or strings."""
    allowed = "a non-empty 1-D sequence of finite numbers or of strings (e.g. np.linspace(0, 1, 11))"
    if isinstance(values, str):
        values = [values]
    try:
        arr = np.asarray(values)
    except Exception:
        raise InputError(name, values, allowed) from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.ndim != 1 or arr.size == 0:
        raise InputError(name, values, allowed)
    if arr.dtype.kind in "US":
        return arr.astype(str)
    if arr.dtype.kind == "b":
        return arr
    if arr.dtype.kind in "iu":
        return arr.astype(np.int64)
    if arr.dtype.kind != "f":
        try:
            arr = arr.astype(float)
        except (TypeError, ValueError):
            raise InputError(name, values, allowed) from None
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)):
        raise InputError(name, values, allowed)
    return arr


def _scalar(v: Any) -> Any:
    return v.item() if isinstance(v, np.generic) else v


# =========================================================================================
# the description of a sweep (what is sent to the workers)
# =========================================================================================
@dataclass(frozen=True)
class _Spec:
    target: Any                      # a Case, or a callable factory(**params) -> PeriodicSystem
    names: tuple[str, ...]
    values: tuple[np.ndarray, ...]
    method: str | None
    steps: int | None
    frozen_samples: int
    rtol: float | None = None
    floquet_options: tuple[tuple[str, Any], ...] = ()

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.values)

    @property
    def is_rotor(self) -> bool:
        """A case of the rotor on its hub (``fb.build_rotor``): rigid or elastic blades and
        a hub."""
        return self.is_case and self.target.hub is not None

    @property
    def is_flap_lag(self) -> bool:
        """An isolated rigid-blade case (no hub): the rigid flap-lag blade about its trimmed
        equilibrium (``docs/lag.md``)."""
        return self.is_case and self.target.hub is None and \
            self.target.model.blade == "rigid"

    @property
    def needs_trim(self) -> bool:
        """An elastic blade with lag modes trimmed to a thrust (``flight.C_T`` in the case or
        on an axis): each point is trimmed and built on its own structure (the collective
        enters the structure; ``rotor/elastic_lag_trim.py``)."""
        if not self.is_case or self.target.hub is not None:
            return False
        m = self.target.model
        return m.blade == "elastic" and m.lag_modes >= 1 and (
            self.target.flight.C_T is not None or "flight.C_T" in self.names
            or "C_T" in self.names)

    @property
    def is_case(self) -> bool:
        from ..case.data import Case

        return isinstance(self.target, Case)

    def point(self, flat: int) -> dict[str, Any]:
        idx = np.unravel_index(int(flat), self.shape)
        return {n: _scalar(v[i]) for n, v, i in zip(self.names, self.values, idx)}

    def points(self, flat: np.ndarray) -> list[dict[str, Any]]:
        """``[self.point(i) for i in flat]``, the index arithmetic vectorized (the same
        plain Python values: ``tolist`` converts as ``item`` does)."""
        flat = np.asarray(flat, dtype=np.int64).ravel()
        if flat.size == 0:
            return []
        idx = np.unravel_index(flat, self.shape)
        cols = [np.asarray(v)[i].tolist() for v, i in zip(self.values, idx)]
        names = self.names
        return [dict(zip(names, row)) for row in zip(*cols)]

    def floquet_kwargs(self) -> dict[str, Any]:
        kw: dict[str, Any] = {}
        if self.method is not None:
            kw["method"] = self.method
        if self.rtol is not None:
            kw["rtol"] = self.rtol
        # a map keeps the least-stable mode's frequency only: resolve just that mode
        kw["resolve"] = "least-stable"
        kw.update(dict(self.floquet_options))
        if self.steps is not None:
            kw["steps"] = self.steps
        return kw


def _callable_id(f: Callable) -> str:
    obj = f if hasattr(f, "__qualname__") else type(f)
    return f"{getattr(obj, '__module__', '?')}:{getattr(obj, '__qualname__', repr(obj))}"


def _case_to_dict(case) -> dict[str, Any]:
    d = dataclasses.asdict(case)
    d.pop("source", None)
    return json.loads(json.dumps(d))  # tuples -> lists, plain types only


def _case_from_dict(d: Mapping[str, Any]):
    """Rebuild a :class:`~floquet_blade.case.data.Case` from :func:`_case_to_dict`."""
    from ..case import data as blade

    def tup(x):
        return tuple(x) if isinstance(x, list) else x

    tables = {"rotor": blade.Rotor, "blade": blade.BladeProperties, "aero": blade.Aero,
              "flight": blade.Flight, "model": blade.ModelSettings, "hub": blade.Hub}
    kw = {k: v for k, v in d.items() if k not in tables}
    for k, cls in tables.items():
        if d.get(k) is not None:
            kw[k] = cls(**{a: tup(b) for a, b in d[k].items()})
    if kw.get("blades"):
        kw["blades"] = tuple(blade.BladeOverride(o["index"], tuple(tuple(c) for c in o["changes"]))
                             for o in kw["blades"])
    return blade.Case(**kw)


def _spec_inputs(spec: _Spec) -> dict[str, Any]:
    """Plain-JSON description of a sweep: what the checkpoint key and MapResult keep."""
    if spec.is_case:
        target = {"case": _case_to_dict(spec.target)}
    else:
        target = {"callable": _callable_id(spec.target)}
    return {
        **target,
        # a list of [name, values]: the order of the axes is the layout of the grid
        "axes": [[n, [_scalar(x) for x in v]] for n, v in zip(spec.names, spec.values)],
        # "steps_rule": how a point's step count is chosen when steps is None; a checkpoint
        # of a rule whose results depended on the batch (before 0.2) is not resumed
        "options": {"method": spec.method, "steps": spec.steps, "rtol": spec.rtol,
                    "steps_rule": STEPS_RULE if spec.steps is None else "given",
                    "frozen_samples": spec.frozen_samples,
                    "floquet_options": {k: v for k, v in spec.floquet_options}},
    }


def _key(inputs: Mapping[str, Any]) -> str:
    text = json.dumps(inputs, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:20]


