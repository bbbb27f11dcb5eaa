"""Case parameters by name: which table owns a key, modified copies, values.

The flat (``"mu"``), dotted (``"aero.kappa"``), nested (``"lag_damper.c"`` =
``"rotor.lag_damper.c"``) and per-blade (``"blades.4.lag_damper.c"``, ``"blades.3.EI_lag"``,
``"blades.3.mass_scale"``) names of
:meth:`Case.with_ <floquet_blade.case.data.Case.with_>` and :meth:`Case.get`.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from ..errors import CaseError
from .rotor_tables import BladeOverride, blade_tables, override_kind

__all__ = ["owner", "with_changes", "get_value"]


def _tables():
    from .data import _NESTED, _TABLES

    return _TABLES, _NESTED


def owner(key: str) -> tuple[str | None, str]:
    """Table that owns a (flat or dotted) parameter name: ``"x_theta" -> ("blade", "x_theta")``."""
    _TABLES, _NESTED = _tables()
    if "." in key:
        table, name = key.split(".", 1)
        if table == "blades":          # blades.K.key: a per-blade change
            k, _, rest = name.partition(".")
            if not k.isdigit() or int(k) < 1 or not rest:
                raise CaseError(key, None, "blades.K.<key> with K a blade number, e.g. "
                                "'blades.4.lag_damper.c', 'blades.3.EI_lag', "
                                "'blades.3.mass_scale'")
            override_kind(int(k), rest)
            return table, name
        nested = {n: t for t, n in _NESTED}
        parts = key.split(".")
        if parts[0] in nested:          # lag_damper.c is rotor.lag_damper.c
            parts = [nested[parts[0]]] + parts
        table, name = parts[0], ".".join(parts[1:])
        if len(parts) == 3 and (table, parts[1]) in _NESTED:
            if parts[2] not in {f.name for f in dataclasses.fields(_NESTED[(table, parts[1])])}:
                raise CaseError(key, None, f"unknown key {parts[2]!r} in [{table}.{parts[1]}]")
            return table, name
        if table not in _TABLES:
            raise CaseError(key, None, f"unknown table {table!r}; tables: {sorted(_TABLES)}")
        if name not in {f.name for f in dataclasses.fields(_TABLES[table])}:
            raise CaseError(key, None, f"unknown key {name!r} in [{table}]")
        return table, name
    if key in ("name", "calibrated", "notes", "source"):
        return None, key
    if key in ("x_ea", "kappa"):        # flat x_ea is the scalar in [aero]; the
        return "aero", key              # spanwise one is the dotted "blade.x_ea"
    hits = [t for t, cls in _TABLES.items() if key in {f.name for f in dataclasses.fields(cls)}]
    if not hits:
        raise CaseError(key, None, "not a case parameter; use a key of [rotor], [blade], "
                        "[aero], [flight], [model] or [hub] (e.g. 'mu', 'kappa', "
                        "'x_theta', 'lag_damper.c', 'blades.4.lag_damper.c')")
    return hits[0], key


def with_changes(self, changes: dict[str, Any]):
    """A copy with parameters changed; flat (``mu``) or dotted (``"aero.kappa"``) names.

    ``kappa`` and the elastic axis are independent (``kappa`` sets the moment arms about the
    EA, see :class:`~floquet_blade.case.aerodata.Aero`): setting one keeps the other. Flat
    ``x_ea`` is ``aero.x_ea``; setting a spanwise ``"blade.x_ea"`` clears ``aero.x_ea``. A
    case whose elastic axis is ``blade.x_ea`` refuses a scalar ``x_ea``: change
    ``"blade.x_ea"`` (a table or a scalar) instead, or set it to ``None`` alongside.
    """
    _TABLES, _NESTED = _tables()
    per_table: dict[str | None, dict[str, Any]] = {}
    for key, value in changes.items():
        try:
            table, name = owner(key)
        except CaseError as e:              # say the value given with the unknown key
            if e.value is not None or value is None:
                raise
            raise CaseError(e.field, value, e.allowed) from None
        per_table.setdefault(table, {})[name] = value
    top = per_table.pop(None, {})
    blades = self.blades
    for name, value in per_table.pop("blades", {}).items():
        k, _, rest = name.partition(".")
        o = next((o for o in blades if o.index == int(k)), None)
        o = BladeOverride(int(k), ((rest, value),)) if o is None else o.with_(rest, value)
        blades = tuple(x for x in blades if x.index != int(k)) + (o,)
    if blades is not self.blades:
        top["blades"] = blades
    aero_ch = per_table.get("aero", {})
    blade_ch = per_table.get("blade", {})
    if aero_ch.get("x_ea") is not None and self.blade is not None \
            and self.blade.x_ea is not None and "x_ea" not in blade_ch:
        raise CaseError("aero.x_ea", aero_ch["x_ea"],
                        f"this case has a spanwise elastic axis blade.x_ea = "
                        f"{[float(v) for v in np.atleast_1d(self.blade.x_ea)]}; change "
                        f"'blade.x_ea' instead (a table over blade.r or a scalar), or give "
                        f"blade.x_ea = None together with x_ea")
    if blade_ch.get("x_ea") is not None and "x_ea" not in aero_ch and self.aero is not None:
        per_table.setdefault("aero", {})["x_ea"] = None
    new = {}
    for table, ch in per_table.items():
        nested = {}
        for name in [n for n in ch if "." in n]:
            head, sub = name.split(".", 1)
            nested.setdefault(head, {})[sub] = ch.pop(name)
        obj = getattr(self, table)
        for head, sub in nested.items():
            inner = getattr(obj, head) if obj is not None else None
            cls = _NESTED[(table, head)]
            ch[head] = cls(**sub) if inner is None else dataclasses.replace(inner, **sub)
        if obj is None:
            try:
                new[table] = _TABLES[table](**ch)
            except TypeError:
                need = [f.name for f in dataclasses.fields(_TABLES[table])
                        if f.default is dataclasses.MISSING and f.name not in ch]
                raise CaseError(f"{table}.{need[0]}", None,
                                f"missing: this case has no [{table}] table; changing "
                                f"{', '.join(sorted(ch))} needs one "
                                f"(give {', '.join(need)} too)") from None
        else:
            new[table] = dataclasses.replace(obj, **ch)
    return dataclasses.replace(self, **new, **top)


def get_value(self, key: str) -> Any:
    """Value of a (flat or dotted) parameter; ``kappa``, ``x_ea``, ``x_ac`` and ``x_cp_rev``
    always answer (the values in effect)."""
    if key in ("kappa", "aero.kappa"):
        return self.kappa
    if key in ("x_ea", "aero.x_ea"):
        return self.x_ea
    if key in ("x_ac", "aero.x_ac"):
        return self.x_ac
    if key in ("x_cp_rev", "aero.x_cp_rev"):
        return self.x_cp_rev
    table, name = owner(key)
    if table == "blades":
        k, _, rest = name.partition(".")
        kind = override_kind(int(k), rest)
        if kind == "damper":
            d = self.blade_damper(int(k))
            return None if d is None else getattr(d, rest.split(".", 1)[1])
        if int(k) > self.rotor.blades:
            raise CaseError(key, None, f"no blade {k}: this rotor has rotor.blades = "
                            f"{self.rotor.blades}")
        if kind == "scale":
            o = self.override(int(k))
            return 1.0 if o is None else o.get(rest, 1.0)
        if kind == "rigid":
            return self.rigid_blade(int(k))[("m_b", "S_b", "I_b").index(rest)]
        # the value in effect on blade k (after its mass_scale)
        rotor, blade = blade_tables(self, int(k))
        return getattr(blade if kind == "blade" else rotor, rest)
    obj = self if table is None else getattr(self, table)
    for part in name.split("."):
        obj = None if obj is None else getattr(obj, part)
    return obj
