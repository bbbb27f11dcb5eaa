"""Case tables of a whole rotor: lag dampers, the hub (fuselage), per-blade overrides.

``[rotor.lag_damper]`` (:class:`LagDamper`), ``[hub]`` (:class:`Hub`) and
``[blades.K]`` (:class:`BladeOverride`, ``K = 1 .. rotor.blades``) of a case file; see
``docs/case-file.md`` and ``docs/ground-resonance.md``. Validated on construction: every
error is a :class:`~floquet_blade.errors.CaseError` naming the dotted key.

Names: ``zeta`` lag angle (positive in the direction of rotation), ``c`` viscous lag damper
(N m s/rad), ``k`` lag damper's parallel spring (N m/rad), ``k_inf`` the elastomer's
long-term stiffness, ``m_x, m_y`` the hub's in-plane modal masses (kg, the blades' mass is
added by the model), ``k_x, k_y`` (N/m), ``c_x, c_y`` (N s/m).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any, Literal

import numpy as np

from ..errors import CaseError

__all__ = ["LagDamper", "Hub", "BladeOverride", "DAMPER_MODELS", "LOSS_FACTOR_MAX",
           "OVERRIDE_BLADE_KEYS", "OVERRIDE_ROTOR_KEYS", "override_kind", "check_overrides",
           "blade_damper", "blade_tables", "blade_case", "rigid_properties",
           "check_blade_model"]

#: the lag damper models (``rotor.lag_damper.model``)
DAMPER_MODELS = ("none", "viscous", "hydraulic", "elastomeric")
#: largest loss factor ``eta = K''/K'`` accepted for measured elastomer data (elastomers
#: lie between about 0.05 and 1.5; a larger value is almost certainly per cent)
LOSS_FACTOR_MAX = 5.0


def _num(key: str, v: Any, *, positive=False, nonnegative=False) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        raise CaseError(key, v, "a real number is required") from None
    if not math.isfinite(x):
        raise CaseError(key, v, "a finite number is required")
    if positive and not x > 0:
        raise CaseError(key, v, "must be > 0")
    if nonnegative and not x >= 0:
        raise CaseError(key, v, "must be >= 0 (a damper or spring cannot be negative)")
    return x


def _nums(key: str, v: Any, *, positive=False, nonnegative=False) -> tuple[float, ...] | None:
    if v is None:
        return None
    arr = (v,) if np.ndim(v) == 0 else tuple(np.asarray(v, dtype=object).ravel())
    if len(arr) == 0:
        raise CaseError(key, list(arr), "at least one value")
    return tuple(_num(f"{key}[{i}]" if len(arr) > 1 else key, x, positive=positive,
                      nonnegative=nonnegative) for i, x in enumerate(arr))


@dataclass(frozen=True)
class LagDamper:
    """A lag damper: moment about the lag hinge (``docs/ground-resonance.md``).

    ``viscous`` / ``hydraulic``: ``M_d = c zetadot + k zeta``. ``elastomeric``: a generalized
    Maxwell (Zener) chain ``M_d = k_inf zeta + sum_j k_j (zeta - a_j)``,
    ``c_j a_j' = k_j (zeta - a_j)``, given by its branches (``k``, ``c`` arrays) or by
    measured storage ``K'`` and loss ``K''`` stiffness (or ``loss_factor = K''/K'``) at
    ``frequencies`` (rad/s), fitted with ``branches`` branches (``fb.damper(case).fit``).

    Parameters
    ----------
    model : {"none", "viscous", "hydraulic", "elastomeric"}
    c : float or tuple
        Viscous coefficient (N m s/rad); the branches' dampers ``c_j`` for an elastomer.
    k : float or tuple
        Parallel spring (N m/rad); the branches' springs ``k_j`` for an elastomer.
    k_inf : float
        Elastomer's long-term (static) stiffness (N m/rad).
    frequencies, storage, loss, loss_factor : tuple, optional
        Measured elastomer data: ``K'(w)``, ``K''(w)`` (N m/rad) or ``eta(w)``.
    branches : int, optional
        Chain branches fitted to measured data (default: one per frequency, at most 3).
    arm : float, optional
        Damper arm (m): ``c``, ``k``, ``k_inf``, ``storage``, ``loss`` are then the force law
        at the arm (N s/m, N/m), and the moment is force times arm squared.

    Examples
    --------
    >>> LagDamper(model="hydraulic", c=4067.5, k=1.0e4).k
    10000.0
    """

    model: Literal["none", "viscous", "hydraulic", "elastomeric"] = "viscous"
    c: float | tuple[float, ...] = 0.0
    k: float | tuple[float, ...] = 0.0
    k_inf: float = 0.0
    frequencies: tuple[float, ...] | None = None
    storage: tuple[float, ...] | None = None
    loss: tuple[float, ...] | None = None
    loss_factor: tuple[float, ...] | None = None
    branches: int | None = None
    arm: float | None = None

    def __post_init__(self):
        p = "rotor.lag_damper"
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        if self.model not in DAMPER_MODELS:
            raise CaseError(f"{p}.model", self.model, f"one of {', '.join(map(repr, DAMPER_MODELS))}")
        elastomer = self.model == "elastomeric"
        for name in ("c", "k"):
            v = getattr(self, name)
            if np.ndim(v) == 0:
                set_(name, _num(f"{p}.{name}", v, nonnegative=True))
            else:
                if not elastomer:
                    raise CaseError(f"{p}.{name}", list(v), f"one number for a {self.model} "
                                    "damper (arrays are the branches of an elastomeric chain)")
                set_(name, _nums(f"{p}.{name}", v, nonnegative=True))
        set_("k_inf", _num(f"{p}.k_inf", self.k_inf, nonnegative=True))
        if self.arm is not None:
            set_("arm", _num(f"{p}.arm", self.arm, positive=True))
        data = ("frequencies", "storage", "loss", "loss_factor")
        for name in data:
            set_(name, _nums(f"{p}.{name}", getattr(self, name),
                             positive=name in ("frequencies", "storage", "loss_factor"),
                             nonnegative=name == "loss"))
        measured = any(getattr(self, n) is not None for n in data)
        if self.branches is not None and (isinstance(self.branches, bool) or
                                          not isinstance(self.branches, (int, np.integer))
                                          or self.branches < 1):
            raise CaseError(f"{p}.branches", self.branches, "an integer >= 1")
        if not elastomer:
            for name in data + ("branches",):
                if getattr(self, name) is not None:
                    raise CaseError(f"{p}.{name}", getattr(self, name),
                                    "measured data belong to model = 'elastomeric'")
            if self.k_inf != 0.0:
                raise CaseError(f"{p}.k_inf", self.k_inf,
                                "belongs to model = 'elastomeric' (the spring of a "
                                "hydraulic damper is k)")
            if self.model == "none" and (self.c != 0.0 or self.k != 0.0):
                raise CaseError(f"{p}.model", "none", f"gives c = {self.c}, k = {self.k}: "
                                "use 'viscous' or 'hydraulic'")
            return
        # elastomeric: branches, or measured data
        ck = [np.ndim(self.c) > 0, np.ndim(self.k) > 0]
        if measured:
            if any(ck) or (self.c != 0.0 or self.k != 0.0):
                raise CaseError(f"{p}.frequencies", self.frequencies,
                                "give either the chain's branches (k, c) or measured data "
                                "(frequencies, storage, loss or loss_factor), not both")
            if self.frequencies is None or self.storage is None:
                raise CaseError(f"{p}.storage" if self.frequencies else f"{p}.frequencies",
                                None, "measured data need frequencies (rad/s) and storage "
                                "(K', N m/rad) with loss (K'') or loss_factor")
            if (self.loss is None) == (self.loss_factor is None):
                raise CaseError(f"{p}.loss", self.loss,
                                "give exactly one of loss (K'') and loss_factor (K''/K')")
            n = len(self.frequencies)
            for name in ("storage", "loss", "loss_factor"):
                v = getattr(self, name)
                if v is not None and len(v) != n:
                    raise CaseError(f"{p}.{name}", list(v),
                                    f"one value per frequency ({n} frequencies)")
            if len(set(self.frequencies)) != n:
                raise CaseError(f"{p}.frequencies", list(self.frequencies),
                                "distinct frequencies")
            if self.loss_factor is not None:
                for i, eta in enumerate(self.loss_factor):
                    if eta > LOSS_FACTOR_MAX:
                        raise CaseError(f"{p}.loss_factor" + (f"[{i}]" if n > 1 else ""), eta,
                                        f"a loss factor K''/K' in (0, {LOSS_FACTOR_MAX:g}] "
                                        "(elastomers: about 0.05 to 1.5; not per cent)")
            return
        if not all(ck):
            if ck[0] or ck[1]:
                raise CaseError(f"{p}.c" if not ck[0] else f"{p}.k",
                                self.c if not ck[0] else self.k,
                                "the branches need arrays k and c of the same length")
            if self.c != 0.0:
                raise CaseError(f"{p}.c", self.c, "an elastomer's branches are arrays "
                                "k = [k_1, ...], c = [c_1, ...] (a single branch: [k_1], [c_1])")
            if self.k != 0.0:
                raise CaseError(f"{p}.k", self.k, "an elastomer's static stiffness is k_inf; "
                                "branches are arrays k = [...], c = [...]")
            return
        if len(self.c) != len(self.k):
            raise CaseError(f"{p}.c", list(self.c),
                            f"one damper per branch spring ({len(self.k)} springs k)")

    @property
    def measured(self) -> bool:
        """True when the elastomer is given by measured data (to be fitted)."""
        return self.frequencies is not None


@dataclass(frozen=True)
class Hub:
    """The hub on its support (ground resonance): in-plane modal masses, springs, dampers.

    Parameters
    ----------
    m_x, m_y : float
        Modal masses (kg) of the fuselage in the longitudinal ``x`` (``psi = 0``, aft) and
        lateral ``y`` directions, > 0; the model adds the blades' mass ``Nb m_b``.
    k_x, k_y : float
        Springs (N/m), >= 0.
    c_x, c_y : float
        Dampers (N s/m), >= 0.
    height : float
        Height (m) of the hub above the fuselage's roll and pitch centre.
    I_roll, I_pitch : float, optional
        Fuselage roll and pitch inertias (kg m^2) about that centre: each adds a degree of
        freedom, roll ``phi`` moving the hub by ``height phi`` along ``y``, pitch
        ``theta`` by ``height theta`` along ``x``.
    k_roll, c_roll, k_pitch, c_pitch : float
        Their springs (N m/rad) and dampers (N m s/rad).
    """

    m_x: float
    m_y: float
    k_x: float = 0.0
    k_y: float = 0.0
    c_x: float = 0.0
    c_y: float = 0.0
    height: float = 0.0
    I_roll: float | None = None
    k_roll: float = 0.0
    c_roll: float = 0.0
    I_pitch: float | None = None
    k_pitch: float = 0.0
    c_pitch: float = 0.0

    def __post_init__(self):
        for name in ("m_x", "m_y"):
            v = getattr(self, name)
            if v is None:
                raise CaseError(f"hub.{name}", None, "missing: the hub needs its modal mass (kg)")
            object.__setattr__(self, name, _num(f"hub.{name}", v, positive=True))
        for name in ("k_x", "k_y", "c_x", "c_y", "height", "k_roll", "c_roll", "k_pitch",
                     "c_pitch"):
            object.__setattr__(self, name, _num(f"hub.{name}", getattr(self, name),
                                                nonnegative=True))
        for axis in ("roll", "pitch"):
            inertia = getattr(self, f"I_{axis}")
            if inertia is not None:
                object.__setattr__(self, f"I_{axis}", _num(f"hub.I_{axis}", inertia,
                                                           positive=True))
                continue
            for name in (f"k_{axis}", f"c_{axis}"):
                if getattr(self, name) != 0.0:
                    raise CaseError(f"hub.{name}", getattr(self, name),
                                    f"a {axis} spring or damper needs the {axis} inertia "
                                    f"hub.I_{axis} (kg m^2)")

    @property
    def rotations(self) -> tuple[str, ...]:
        """The fuselage rotations modelled: ``()``, ``("roll",)``, ``("pitch",)`` or both."""
        return tuple(a for a in ("roll", "pitch") if getattr(self, f"I_{a}") is not None)

    @property
    def isotropic(self) -> bool:
        return self.m_x == self.m_y and self.k_x == self.k_y and self.c_x == self.c_y


#: keys a ``[blades.K]`` table may change on a rigid blade (with ``mass_scale`` and
#: ``lag_damper.<key>``): its mass properties about the lag hinge
OVERRIDE_BLADE_KEYS = ("m_b", "S_b", "I_b")
#: ``[rotor]`` keys of one blade that ``[blades.K]`` may change on an elastic blade (its tip
#: mass and its lag hinge); with them any key of ``[blade]``
OVERRIDE_ROTOR_KEYS = ("tip_mass", "lag_spring", "lag_hinge_offset")
#: the factor on every mass of one blade (``[blades.K] mass_scale = 1.05``: 5 % heavier)
MASS_SCALE = "mass_scale"
#: the masses ``mass_scale`` multiplies: ``[blade]`` keys, then ``[rotor]`` keys
SCALED_BLADE_KEYS = ("mass", "I_theta", "I_flap", "point_mass", "m_b", "S_b", "I_b")
SCALED_ROTOR_KEYS = ("tip_mass", "tip_inertia")


def _blade_fields() -> tuple[str, ...]:
    from dataclasses import fields

    from .data import BladeProperties

    return tuple(f.name for f in fields(BladeProperties))


def override_kind(index: int, key: str, value: Any = None) -> str:
    """What a ``[blades.K]`` key changes: ``"damper"`` (``lag_damper.<key>``), ``"rigid"``
    (``m_b``, ``S_b``, ``I_b``), ``"scale"`` (``mass_scale``), ``"blade"`` (a ``[blade]``
    key) or ``"rotor"`` (:data:`OVERRIDE_ROTOR_KEYS`); a :class:`CaseError` naming
    ``blades.K.key`` for any other.

    Examples
    --------
    >>> override_kind(3, "EI_lag"), override_kind(3, "lag_damper.c"), override_kind(2, "tip_mass")
    ('blade', 'damper', 'rotor')
    """
    from dataclasses import fields

    where = f"blades.{index}.{key}"
    head, _, rest = key.partition(".")
    if head == "lag_damper":
        damper_keys = {f.name for f in fields(LagDamper)}
        if rest not in damper_keys:
            raise CaseError(where, value, f"a key of [rotor.lag_damper]: "
                            f"{', '.join(sorted(damper_keys))}")
        return "damper"
    if key in OVERRIDE_BLADE_KEYS:
        return "rigid"
    if key == MASS_SCALE:
        return "scale"
    blade_keys = _blade_fields()
    if key in blade_keys:
        return "blade"
    if key in OVERRIDE_ROTOR_KEYS:
        return "rotor"
    from .data import Rotor

    allowed = ("a per-blade key: lag_damper.<key>, mass_scale, a key of [blade] (elastic "
               f"blades; rigid ones take {', '.join(OVERRIDE_BLADE_KEYS)}) or one of "
               f"{', '.join(OVERRIDE_ROTOR_KEYS)}")
    if key in {f.name for f in fields(Rotor)}:
        raise CaseError(where, value, f"[rotor] {key} is not changed per blade (the rotor's "
                        "geometry and speed are every blade's; the flap and pitch root keys "
                        "do not enter the in-plane rotor); " + allowed)
    import difflib

    best = difflib.get_close_matches(key, blade_keys + OVERRIDE_ROTOR_KEYS + OVERRIDE_BLADE_KEYS
                                     + (MASS_SCALE, "lag_damper.c"), n=1)
    hint = f"; did you mean blades.{index}.{best[0]}?" if best else ""
    raise CaseError(where, value, allowed + hint)


def _plain_value(value: Any) -> Any:
    """A table given as a list or array is kept as a tuple (cases are hashable)."""
    if isinstance(value, (list, tuple, np.ndarray)):
        return tuple(np.asarray(value, dtype=object).ravel().tolist())
    return value


@dataclass(frozen=True)
class BladeOverride:
    """Changes for blade ``index`` (1 .. Nb): ``[blades.K]`` of a case file.

    ``changes`` is a tuple of ``(key, value)``: ``"lag_damper.<key>"`` (any key of
    :class:`LagDamper`, merged onto ``rotor.lag_damper``), ``"mass_scale"`` (every mass of
    the blade times this factor), a rigid blade's ``m_b``, ``S_b``, ``I_b``, and, for an
    elastic blade, any key of ``[blade]`` (``EI_lag``, ``mass``, ...) and the ``[rotor]``
    keys ``tip_mass``, ``lag_spring``, ``lag_hinge_offset`` (:func:`blade_tables`).
    Key names and numbers are checked here; tables against the case (:func:`check_overrides`).

    Examples
    --------
    >>> BladeOverride(4, (("lag_damper.c", 0.0),)).get("lag_damper.c")
    0.0
    >>> BladeOverride(3, (("EI_lag", 7.0e5), ("mass_scale", 1.05))).get("mass_scale")
    1.05
    """

    index: int
    changes: tuple[tuple[str, Any], ...] = ()

    def __post_init__(self):
        if isinstance(self.index, bool) or not isinstance(self.index, (int, np.integer)) \
                or self.index < 1:
            raise CaseError(f"blades.{self.index}", self.index, "a blade number 1 .. rotor.blades")
        out = []
        for key, value in self.changes:
            where = f"blades.{self.index}.{key}"
            kind = override_kind(self.index, key, value)
            if kind in ("rigid", "scale"):
                value = _num(where, value, positive=True)
            elif kind in ("blade", "rotor"):
                value = _plain_value(value)
            out.append((key, value))
        object.__setattr__(self, "changes", tuple(out))

    def get(self, key: str, default: Any = None) -> Any:
        for k, v in self.changes:
            if k == key:
                return v
        return default

    def damper_changes(self) -> dict[str, Any]:
        return {k.split(".", 1)[1]: v for k, v in self.changes if k.startswith("lag_damper.")}

    def structure_changes(self) -> tuple[str, ...]:
        """The keys that change the blade's structure (``[blade]``, ``[rotor]`` keys and
        ``mass_scale``), in order."""
        return tuple(k for k, _ in self.changes
                     if override_kind(self.index, k) in ("blade", "rotor", "scale"))

    def with_(self, key: str, value: Any) -> "BladeOverride":
        ch = [(k, v) for k, v in self.changes if k != key] + [(key, value)]
        return BladeOverride(self.index, tuple(ch))


# -- a case's blades (the methods of Case call these) ------------------------------------
def check_overrides(self) -> tuple:
    """The case's ``[blades.K]`` overrides, sorted and checked against ``rotor.blades``, the
    blade model (a rigid blade takes its mass properties, an elastic one its ``[blade]``
    and tip and hinge keys) and, for each structural change, the blade it makes."""
    nb = self.rotor.blades
    seen = set()
    blades = self.blades
    if isinstance(blades, Mapping):
        blades = tuple(BladeOverride(int(k), tuple(v.items()) if isinstance(v, Mapping)
                                     else tuple(v)) for k, v in blades.items())
    blades = tuple(sorted(blades, key=lambda o: o.index))
    rigid = getattr(self.model, "blade", "elastic") == "rigid"
    for o in blades:
        if not isinstance(o, BladeOverride):
            raise CaseError("blades", o, "per-blade overrides [blades.K]")
        if o.index > nb or o.index in seen:
            raise CaseError(f"blades.{o.index}", dict(o.changes),
                            f"no blade {o.index}: this rotor has rotor.blades = {nb} "
                            f"(blades 1 .. {nb})" if o.index > nb else "given twice")
        seen.add(o.index)
        blade_damper(self, o.index, blades)  # validates the merged damper
        structural = o.structure_changes()
        if rigid:
            bad = [k for k in structural if k != MASS_SCALE]
            if bad:
                raise CaseError(f"blades.{o.index}.{bad[0]}", o.get(bad[0]),
                                "a rigid blade (model.blade = 'rigid') changes per blade "
                                f"{', '.join(OVERRIDE_BLADE_KEYS)}, mass_scale and "
                                "lag_damper.<key>; [blade] keys and "
                                f"{', '.join(OVERRIDE_ROTOR_KEYS)} apply per blade to elastic "
                                "blades")
        elif structural:
            _check_blade_structure(self, o)
    return blades


def blade_tables(self, k: int, override: "BladeOverride | None" = None):
    """Blade ``k``'s ``(Rotor, BladeProperties)``: the case's ``[rotor]`` and ``[blade]``
    tables with the blade's ``[blades.k]`` keys, then every mass times its ``mass_scale``
    (``mass``, ``I_theta``, ``I_flap``, ``point_mass``, ``m_b, S_b, I_b``, ``tip_mass``,
    ``tip_inertia``). The tables themselves when the blade has no structural change.

    Examples
    --------
    >>> import floquet_blade as fb
    >>> case = fb.load_case("hammond1974_elastic").with_(**{"blades.3.mass_scale": 1.05})
    >>> rotor, blade = blade_tables(case, 3)
    >>> [round(m, 4) for m in blade.mass], blade_tables(case, 1)[1] is case.blade
    ([7.1802, 24.1486, 14.5077], True)
    """
    o = self.override(k) if override is None else override
    ro, bl = self.rotor, self.blade
    if o is None or not o.structure_changes():
        return ro, bl
    bch = {key: v for key, v in o.changes if override_kind(k, key) == "blade"}
    rch = {key: v for key, v in o.changes if override_kind(k, key) == "rotor"}
    ro = replace(ro, **rch) if rch else ro
    bl = replace(bl, **bch) if bch else bl
    s = o.get(MASS_SCALE)
    if s is not None:
        def times(obj, names):
            return {n: (float(v) * s if np.ndim(v) == 0 else tuple(float(x) * s for x in v))
                    for n in names if (v := getattr(obj, n)) is not None}

        ro = replace(ro, **times(ro, SCALED_ROTOR_KEYS))
        bl = replace(bl, **times(bl, SCALED_BLADE_KEYS))
    return ro, bl


def blade_case(self, k: int):
    """Blade ``k`` alone as a case: its tables (:func:`blade_tables`), its lag damper as
    ``rotor.lag_damper`` and no ``[blades.K]`` overrides; ``fb.modes(blade_case(case, 3))``
    gives blade 3's isolated frequencies.

    Examples
    --------
    >>> import floquet_blade as fb
    >>> case = fb.load_case("hammond1974_elastic").with_(**{"blades.2.EI_lag": 7.0e5,
    ...                                                      "blades.2.lag_damper.c": 0.0})
    >>> one = blade_case(case, 2)
    >>> one.blade.EI_lag, one.rotor.lag_damper.c, one.blades
    (700000.0, 0.0, ())
    """
    from dataclasses import replace as rep

    if not 1 <= k <= self.rotor.blades:
        raise CaseError("blade", k, f"a blade number 1 .. {self.rotor.blades}")
    ro, bl = blade_tables(self, k)
    ro = rep(ro, lag_damper=blade_damper(self, k))
    return rep(self, rotor=ro, blade=bl, blades=())


def _check_blade_structure(self, o: "BladeOverride") -> None:
    """Blade ``o.index`` with its structural changes is a valid blade: else a
    :class:`CaseError` naming ``blades.K.<key>``."""
    import re
    from dataclasses import replace as rep

    k = o.index
    keys = o.structure_changes()
    scale = o.get(MASS_SCALE) is not None
    try:
        ro, bl = blade_tables(self, k, o)
        rep(self, rotor=ro, blade=bl, blades=())
    except CaseError as e:
        table, _, name = e.field.partition(".")
        bare = re.sub(r"\[\d+\]$", "", name)
        scaled = SCALED_BLADE_KEYS if table == "blade" else SCALED_ROTOR_KEYS
        if table in ("blade", "rotor") and bare in keys:
            raise CaseError(f"blades.{k}.{name}", e.value, e.allowed) from None
        if table in ("blade", "rotor") and scale and bare in scaled and bare not in keys:
            raise CaseError(f"blades.{k}.{MASS_SCALE}", o.get(MASS_SCALE),
                            f"makes blade {k}'s {e.field} = {e.value!r}: {e.allowed}") from None
        try:                                   # the case's own tables at fault?
            rep(self, blades=())
        except CaseError:
            raise e from None
        raise CaseError(f"blades.{k}.{keys[0]}", o.get(keys[0]),
                        f"makes blade {k}'s {e.field} = {e.value!r}: {e.allowed}") from None


def blade_damper(self, k: int, blades=None) -> LagDamper | None:
    """Blade ``k``'s lag damper: ``rotor.lag_damper`` with ``[blades.k.lag_damper]``."""
    base = self.rotor.lag_damper
    o = next((o for o in (self.blades if blades is None else blades) if o.index == k), None)
    ch = o.damper_changes() if o is not None else {}
    if not ch:
        return base
    try:
        return replace(base, **ch) if base is not None else LagDamper(**ch)
    except CaseError as e:
        raise CaseError(e.field.replace("rotor.lag_damper", f"blades.{k}.lag_damper"),
                        e.value, e.allowed) from None


def rigid_properties(self, k: int | None = None) -> tuple[float, float, float]:
    """``(m_b, S_b, I_b)`` of a rigid blade about its lag hinge (blade ``k`` with its
    ``[blades.k]`` changes: its own ``m_b, S_b, I_b``, then times its ``mass_scale``);
    integrated from the ``mass`` table when not given.

    The lag hinge is ``rotor.lag_hinge_offset`` when the case has one, else
    ``rotor.hinge_offset``; ``S_b = int m (r - e) dr``, ``I_b = int m (r - e)^2 dr``.
    """
    b = self.blade
    vals = [b.m_b, b.S_b, b.I_b]
    if any(v is None for v in vals):
        if b.mass is None or self.rotor.radius is None:
            name = ("m_b", "S_b", "I_b")[[v is None for v in vals].index(True)]
            raise CaseError(f"blade.{name}", None,
                            "missing: a rigid blade gives m_b (kg), S_b (kg m) and I_b "
                            "(kg m^2) about its lag hinge, or a mass table with "
                            "rotor.radius to integrate them from")
        e = self.rotor.e_lag
        x, w = np.polynomial.legendre.leggauss(8)
        edges = [e] + [r for r in (b.r or ()) if e < r < self.rotor.radius] + \
            [self.rotor.radius]
        m0 = m1 = m2 = 0.0
        for a, c in zip(edges[:-1], edges[1:]):
            r = 0.5 * (a + c) + 0.5 * (c - a) * x
            m = b.at("mass", r) * w * 0.5 * (c - a)
            m0, m1, m2 = m0 + m.sum(), m1 + (m * (r - e)).sum(), m2 + (m * (r - e) ** 2).sum()
        vals = [v if v is not None else d for v, d in zip(vals, (m0, m1, m2))]
    o = self.override(k) if k is not None else None
    if o is not None:
        vals = [o.get(n, v) for n, v in zip(("m_b", "S_b", "I_b"), vals)]
        s = o.get(MASS_SCALE)
        if s is not None:                      # all three are linear in the mass
            vals = [v * s for v in vals]
    return tuple(float(v) for v in vals)


def check_blade_model(self, elastic_keys) -> str:
    """``model.blade``, after checking that the case gives what that blade needs: a rigid
    blade its mass properties, an elastic one ``elastic_keys``."""
    if self.model.blade == "rigid":
        rigid_properties(self)  # names the missing mass properties
        return "rigid"
    for key in elastic_keys:
        t, n = key.split(".")
        if getattr(getattr(self, t), n) is None:
            raise CaseError(key, None, f"missing: an elastic blade (model.blade = "
                            f"'elastic') must give {key} (or set model.blade = 'rigid')")
    # an elastic blade without [aero] is a structural case: the aerodynamic analyses refuse
    # it (case/structural.py: no_aero), modes and fan plots run
    return "elastic"
