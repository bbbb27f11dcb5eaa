"""Plausibility of a case: values that are valid numbers but that no rotor blade has.

Validation (:mod:`.data`) rejects what cannot be computed at all (a negative mass, an
elastic axis off the chord). A value can be valid and still absurd -- most often a unit
mistake: ``rho = 1225`` (g/m^3 for kg/m^3), ``EI = 8.5e10`` (N mm^2), ``mu = 30`` (per
cent). This module measures a case against what rotors have, through nondimensional
groups that hold for a model rotor as for a heavy lifter:

========================  =========================================  ==================
group                     definition                                 plausible
========================  =========================================  ==================
Lock number               ``gamma = rho a c(0.75 R) R^4 / I_b``      1 to 30
tip Mach number           ``Omega R / 340.3 m/s``                    0.1 to 0.95
blade density             ``m / c^2`` (kg/m^3; solid section: ~600)  5 to 1000
flap stiffness            ``EI / (m Omega^2 L^4)``, ``L = R - e``    1e-5 to 300
torsion stiffness         ``GJ / (I_theta Omega^2 L^2)``             0.3 to 1e5
pitch inertia             ``I_theta / (m c^2)`` (gyration radius^2)  1e-3 to 0.5
flap spring               ``k_beta / (I_b Omega^2)``                 0 to 30
flap damper               ``c_beta / (I_b Omega)``                   0 to 10
pitch spring              ``k_theta L / GJ``                         1e-3 to 1e4
========================  =========================================  ==================

with per-key ranges for the rest (``rho`` 0.3 to 1.6 kg/m^3, ``lift_slope`` 2 to 7.5 /rad,
``mu`` 0 to 2.5, ``x_ac`` and ``x_cp_rev`` 0 to 1 chord, ``damping_ratio`` 0 to 0.5, ...).
``I_b = int_e^R m (r - e)^2 dr + m_tip L^2`` is the flap inertia about the hinge.

A value outside its plausible range gets a :class:`~floquet_blade.errors.PlausibilityWarning`
naming the key, the value, the plausible range and the likely unit mistake (a unit of
:data:`UNIT_MISTAKES` whose factor puts the value and every group inside the ranges). A value so far
outside (a group beyond ``1e12`` times its range, or not finite) that the result would be
meaningless -- the stiffness matrix then spans more than double precision resolves, and
``modes`` returns negative squared frequencies -- is a :class:`~floquet_blade.errors.CaseError`.
After the modes are computed, :func:`check_modes` adds what only they show: frequencies per
rev far outside what rotors have, a torsion frequency below the flap one.

Examples
--------
>>> from floquet_blade.case.files import load_case
>>> [f.key for f in findings(load_case("ch34"))]
[]
>>> case = load_case("uniform").with_(rho=1225.0)
>>> [(f.key, f.fatal) for f in findings(case)]
[('aero.rho', False)]
>>> print(findings(case)[0].hint)
g/m^3 instead of kg/m^3? (1225 / 1000 = 1.225 kg/m^3)
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass
from typing import Any, Iterable, Sequence

from ..errors import CaseError, PlausibilityWarning

__all__ = ["Finding", "findings", "check", "check_axis", "check_meaningful", "check_modes",
           "check_resources", "RANGES", "SPEED_OF_SOUND"]

#: speed of sound at sea level (m/s), for the tip Mach number
SPEED_OF_SOUND = 340.3
#: a group this many times beyond its plausible range gives a meaningless result: an error
FATAL_FACTOR = 1e12


@dataclass(frozen=True)
class Finding:
    """One implausible value: ``key`` (dotted), its ``value``, what ``quantity`` is out
    of ``plausible`` range, a ``hint`` at the likely mistake, and whether it is ``fatal``."""

    key: str
    value: Any
    quantity: str
    plausible: str
    hint: str = ""
    fatal: bool = False

    @property
    def message(self) -> str:
        text = f"{self.key} = {_show(self.value)}: {self.quantity}, outside the plausible " \
               f"range {self.plausible}"
        if self.hint:
            text += f"; likely {self.hint}"
        if self.fatal:
            text += "; the result would be meaningless (beyond what double precision resolves)"
        return text


from .plausible_ranges import (  # noqa: E402  (the tables, kept apart)
    _INERTIA_MISTAKES, _STIFFNESS_MISTAKES, _STIFFNESS_UNITS, RANGES, UNIT_MISTAKES, _Range)


def _show(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, tuple):
        return "[" + ", ".join(_show(x) for x in v) + "]"
    return repr(v)


def _values(p: Any) -> tuple[float, ...]:
    return tuple(float(x) for x in p) if isinstance(p, tuple) else (float(p),)


def _at(blade, name: str, r: float) -> float:
    """A spanwise property at ``r`` (linear between stations), without numpy."""
    v = getattr(blade, name)
    if not isinstance(v, tuple):
        return float(v)
    rs = blade.r
    if r <= rs[0]:
        return float(v[0])
    for (r0, v0), (r1, v1) in zip(zip(rs, v), zip(rs[1:], v[1:])):
        if r <= r1:
            return float(v0 + (v1 - v0) * (r - r0) / (r1 - r0))
    return float(v[-1])


def _mean(blade, name: str, e: float, R: float, points: int = 32) -> float:
    """Span-mean of a property over ``[e, R]`` (midpoint rule; exact for a constant)."""
    if not isinstance(getattr(blade, name), tuple):
        return float(getattr(blade, name))
    h = (R - e) / points
    return sum(_at(blade, name, e + (k + 0.5) * h) for k in range(points)) / points


def flap_inertia(case, points: int = 64) -> float:
    """``I_b = int_e^R m (r - e)^2 dr + m_tip (R - e)^2`` (midpoint rule), kg m^2.

    The quantity of :func:`floquet_blade.aero.strip.flap_inertia`, to the accuracy a
    plausibility check needs (relative error ``1 / (4 points^2)`` for a uniform blade).

    >>> from floquet_blade.case.files import load_case
    >>> round(flap_inertia(load_case("uniform")) / 1714, 2)    # TN D-4632: 1714 kg m^2
    1.0
    """
    return _flap_inertia(case.rotor, case.blade, points)


def _flap_inertia(ro, bl, points: int) -> float:
    e, R = ro.hinge_offset, ro.radius
    h = (R - e) / points
    s = 0.0
    for k in range(points):
        r = e + (k + 0.5) * h
        s += _at(bl, "mass", r) * (r - e) ** 2
    return s * h + ro.tip_mass * (R - e) ** 2


def _groups(case, points: int = 32) -> list[tuple]:
    """(key, value, quantity, group value, lo, hi, related keys, mistakes) per group."""
    ro, bl, ae = case.rotor, case.blade, case.aero
    return [(key, getattr(ro if key.startswith("rotor.") else bl, key.split(".")[1]),
             quantity, g, lo, hi, related, mistakes)
            for key, quantity, g, lo, hi, related, mistakes
            in _group_values(ro, bl, ae.rho, ae.lift_slope, points)]


@functools.lru_cache(maxsize=64)
def _group_values(ro, bl, rho: float, lift_slope: float, points: int) -> tuple:
    R, e, om = ro.radius, ro.hinge_offset, ro.omega
    L = R - e
    out = []

    def add(key, quantity, value, lo, hi, related=(), mistakes=()):
        try:
            g = float(value())
        except (OverflowError, ZeroDivisionError):
            g = math.inf
        if math.isnan(g):
            g = math.inf
        out.append((key, quantity, g, lo, hi, (key, *related), mistakes))

    def mean(name):
        return _mean(bl, name, e, R, points)

    def Ib():
        return _flap_inertia(ro, bl, points)

    add("blade.mass", "the Lock number rho a c R^4 / I_b = {g:.3g} (rotors: 3 to 15)",
        lambda: rho * lift_slope * _at(bl, "chord", 0.75 * R) * R ** 4 / Ib(), 1.0, 30.0,
        ("aero.rho", "aero.lift_slope", "blade.chord", "rotor.radius"))
    add("rotor.omega", "the tip Mach number Omega R / 340.3 m/s = {g:.3g}",
        lambda: om * R / SPEED_OF_SOUND, 0.1, 0.95, ("rotor.radius",),
        ((30 / math.pi, "rpm instead of rad/s"),))
    add("blade.mass", "the blade density m / c^2 = {g:.3g} kg/m^3 (a solid section: about "
        "600)", lambda: mean("mass") / mean("chord") ** 2, 5.0, 1000.0, ("blade.chord",),
        ((1e3, "g/m instead of kg/m"), (1 / 47.880, "slug/ft instead of kg/m")))
    add("blade.EI", "the flap stiffness EI / (m Omega^2 L^4) = {g:.3g}",
        lambda: min(_values(bl.EI)) / (mean("mass") * om ** 2 * L ** 4), 1e-5, 300.0,
        ("blade.mass", "rotor.omega", "rotor.radius"), _STIFFNESS_MISTAKES)
    add("blade.I_theta", "the pitch inertia I_theta / (m c^2) = {g:.3g} (the squared radius "
        "of gyration in chords)", lambda: mean("I_theta") / (mean("mass") * mean("chord") ** 2),
        1e-3, 0.5, ("blade.mass", "blade.chord"), _INERTIA_MISTAKES)
    add("blade.GJ", "the torsion stiffness GJ / (I_theta Omega^2 L^2) = {g:.3g}",
        lambda: min(_values(bl.GJ)) / (mean("I_theta") * om ** 2 * L ** 2), 0.3, 1e5,
        ("blade.I_theta", "rotor.omega", "rotor.radius"), _STIFFNESS_MISTAKES)
    add("blade.chord", "the chord-to-radius ratio c / R = {g:.3g}", lambda: mean("chord") / R,
        0.01, 0.35, ("rotor.radius",), ((1e3, "mm instead of m"), (100.0, "cm instead of m")))
    add("rotor.hinge_offset", "the hinge offset e / R = {g:.3g}", lambda: e / R, 0.0, 0.35,
        ("rotor.radius",))
    add("blade.root_cutout", "the root cut-out r_0 / R = {g:.3g}", lambda: bl.root_cutout / R,
        0.0, 0.6, ("rotor.radius",))
    add("rotor.flap_spring", "the flap spring k_beta / (I_b Omega^2) = {g:.3g} (its share of "
        "the squared flap frequency per rev; a clamped root is root = \"cantilever\")",
        lambda: ro.flap_spring / (Ib() * om ** 2), 0.0, 30.0)
    add("rotor.flap_damper", "the flap damper c_beta / (I_b Omega) = {g:.3g}",
        lambda: ro.flap_damper / (Ib() * om), 0.0, 10.0)
    if ro.pitch_spring is not None:
        add("rotor.pitch_spring", "the pitch spring against the blade's torsion stiffness "
            "k_theta L / GJ = {g:.3g} (a clamped root is pitch_spring left out)",
            lambda: ro.pitch_spring * L / min(_values(bl.GJ)), 1e-3, 1e4, ("blade.GJ",))
    add("rotor.tip_mass", "the tip mass against the blade's m_tip / (m L) = {g:.3g}",
        lambda: ro.tip_mass / (mean("mass") * L), 0.0, 3.0)
    add("blade.x_theta", "the centre-of-mass offset |x_theta| / c = {g:.3g}",
        lambda: max(abs(_at(bl, "x_theta", r)) / _at(bl, "chord", r)
                    for r in (bl.r or (e, R))), 0.0, 0.5, ("blade.chord",))
    return tuple(out)


def _hint(value: Any, lo: float, hi: float, unit: str, mistakes, slack: float = 1.0) -> str:
    try:
        v = max(_values(value), key=abs)
    except (TypeError, ValueError):
        return ""
    for factor, text in mistakes:
        w = v / factor
        if lo <= w <= slack * hi and w != v:
            u = "" if unit.startswith("(") else f" {unit}"
            return f"{text}? ({_show(v)} / {factor:.6g} = {_show(w)}{u})"
    return ""


def _range_text(lo: float, hi: float, unit: str = "") -> str:
    return f"{lo:g} to {hi:g}" + (f" {unit}" if unit and not unit.startswith("(") else "")


def findings(case, points: int = 32, blades: bool = True) -> list[Finding]:
    """Every implausible value of ``case`` (see the module docstring); ``[]`` if none.

    Parameters
    ----------
    case : Case
    points : int
        Quadrature points of the span integrals (the mean properties and ``I_b``).
    blades : bool
        Also the values of each blade's ``[blades.K]`` structural changes (named
        ``blades.K.<key>``; ``mass_scale`` 0.5 to 2).

    Returns
    -------
    list of Finding
        The keys checked on their own, then the nondimensional groups (a group is left
        out when one of its keys is out of its own range already, unless it is fatal).
    """
    out: list[Finding] = []
    for key, rng in RANGES.items():
        *path, name = key.split(".")
        obj = case
        for part in path:
            obj = getattr(obj, part, None)
        value = getattr(obj, name, None)
        if value is None:  # (e.g. x_ac set by kappa, a rigid blade's radius, no damper)
            continue
        if key == "rotor.omega" and value == 0:  # a non-rotating structural case
            continue
        for v in _values(value):
            if rng.lo <= v <= rng.hi:
                continue
            fatal = not math.isfinite(v) or v > rng.hi * FATAL_FACTOR or (
                rng.lo > 0 and v < rng.lo / FATAL_FACTOR)
            quantity = f"{name} {rng.unit}" if rng.unit.startswith("(") else \
                f"{name} in {rng.unit}"
            hint = _unit_hint(case, key, (key,), points) if not fatal else ""
            out.append(Finding(key, value, quantity, _range_text(rng.lo, rng.hi, rng.unit),
                               hint or _hint(v, rng.lo, rng.hi, rng.unit, rng.mistakes,
                                             rng.slack), fatal=fatal))
            break
    if blades and case.blades:
        out += _blade_findings(case, points)
    if not _elastic(case):  # a rigid blade (m_b, S_b, I_b) or a structural case: no groups
        return out
    flagged = {f.key for f in out}
    named = set(flagged)
    for key, value, quantity, g, lo, hi, related, mistakes in _groups(case, points):
        if lo <= g <= hi:
            continue
        fatal = not math.isfinite(g) or g > hi * FATAL_FACTOR or (lo > 0 and g < lo / FATAL_FACTOR)
        if not fatal and set(related) & named:
            continue  # a key of the group is out of its own range: that finding says it
        named.add(key)
        unit = _unit(key)
        hint = _unit_hint(case, key, related, points) if not fatal else ""
        for factor, text in mistakes if not hint else ():  # the group scales like the key
            if lo <= g / factor <= hi:
                hint = f"{text}? (the group would be {g / factor:.3g})"
                break
        out.append(Finding(key, value, quantity.format(g=g), _range_text(lo, hi),
                           hint or (f"a unit mistake in {key} ({unit})" if unit else ""),
                           fatal=fatal))
    return out


#: plausible ``[blades.K] mass_scale``: a mistuned blade differs by per cent, not factors
MASS_SCALE_RANGE = (0.5, 2.0)


def _blade_findings(case, points: int) -> list[Finding]:
    """Findings of the ``[blades.K]`` structural changes: each ``mass_scale``, and what a
    blade's own keys give its tables (the findings of its case that name those keys, as
    ``blades.K.<key>``)."""
    import re
    from dataclasses import replace

    from .rotor_tables import MASS_SCALE, blade_case

    out = []
    lo, hi = MASS_SCALE_RANGE
    for o in case.blades:
        k, keys = o.index, o.structure_changes()
        s = o.get(MASS_SCALE)
        if s is not None and not lo <= s <= hi:
            out.append(Finding(f"blades.{k}.{MASS_SCALE}", s,
                               "mass_scale (the factor on the blade's masses)",
                               _range_text(lo, hi), _hint(s, lo, hi, "(factor)",
                                                          ((100.0, "per cent, not a factor"),))))
        own = [x for x in keys if x != MASS_SCALE]
        if not own or getattr(case.model, "blade", "elastic") == "rigid":
            continue
        for f in findings(blade_case(case, k), points, blades=False):
            table, _, name = f.key.partition(".")
            if table in ("blade", "rotor") and re.sub(r"\[\d+\]$", "", name) in own:
                out.append(replace(f, key=f"blades.{k}.{name}"))
    return out


def _unit_hint(case, finding_key: str, keys, points: int) -> str:
    """The unit mistake (:data:`UNIT_MISTAKES`) in one of ``keys`` whose correction puts
    every group and that key in their plausible ranges -- nearest the ranges' centres
    (geometric) if several do -- as a hint; ``""`` if none does."""
    import dataclasses

    best = None
    for key in keys:
        if key not in UNIT_MISTAKES:
            continue
        table, name = key.split(".")
        value = getattr(getattr(case, table), name, None)
        if value is None or isinstance(value, (str, bool)):
            continue
        for factor, wrong, right in UNIT_MISTAKES[key]:
            new = tuple(float(x) * factor for x in value) if isinstance(value, tuple) \
                else float(value) * factor
            rng = RANGES.get(key)
            if rng is not None and not all(rng.lo <= v <= rng.hi for v in _values(new)):
                continue
            if not _elastic(case):  # a structural case (no [aero]): no groups to check
                groups = ()
            else:
                ro, bl, rho, a = case.rotor, case.blade, case.aero.rho, case.aero.lift_slope
                try:
                    if table == "aero":
                        rho = new
                    else:
                        bl = dataclasses.replace(bl, **{name: new})
                    groups = _group_values(ro, bl, rho, a, points)
                except Exception:  # noqa: BLE001 - a correction the data refuses: not this one
                    continue
            if not all(lo <= g <= hi for _, _, g, lo, hi, _, _ in groups):
                continue
            score = sum(abs(math.log(g / math.sqrt(lo * hi)))
                        for _, _, g, lo, hi, _, _ in groups if lo > 0 and g > 0)
            if best is None or score < best[0]:
                v = max(_values(value), key=abs)
                p = math.log10(factor)
                how = f"/ {10 ** -round(p):g}" if p < 0 and p == round(p) else f"x {factor:.6g}"
                who = "" if key == finding_key else f"{key} in "
                best = (score, f"{who}{wrong} instead of {right}? ({_show(v)} {how} = "
                               f"{_show(v * factor)} {right})")
    return best[1] if best else ""


def _elastic(case) -> bool:
    """Whether ``case`` is a rotating elastic blade with aerodynamics (what the checks
    measure; a purely structural or non-rotating case is not checked)."""
    bl = case.blade
    return case.aero is not None and case.rotor.omega > 0 and all(
        getattr(bl, k, None) is not None for k in ("mass", "EI", "GJ", "I_theta", "chord"))


def _unit(key: str) -> str:
    from .files import UNITS

    return UNITS.get(key, "")


def check(case, *, source: str | None = None, stacklevel: int = 2) -> list[Finding]:
    """Warn of each implausible value of ``case``; raise for a meaningless one.

    ``stacklevel`` 1 points the warnings at the caller of ``check``, 2 at its caller...

    Raises
    ------
    CaseError
        For the first fatal finding (naming its key).

    Warns
    -----
    PlausibilityWarning
        For each other finding.
    """
    found = findings(case)
    for f in found:
        if f.fatal:
            raise CaseError(f.key, f.value, f"{f.message.split(': ', 1)[1]}", source=source)
    for f in found:
        warnings.warn(PlausibilityWarning(f.key, f.value, f.plausible, f.hint,
                                          f"{source}: {f.message}" if source else f.message),
                      stacklevel=stacklevel + 1)
    return found


def check_axis(case, name: str, values, *, stacklevel: int = 2) -> list[float]:
    """Warn once if values of a sweep axis ``name`` are implausible for ``case``.

    Each value is set alone (``case.with_(name=value)``) and the findings that name the
    axis's own key are kept; one :class:`PlausibilityWarning` lists how many values, which
    ones and the plausible range. Returns the implausible values.

    >>> import warnings
    >>> from floquet_blade.case.files import load_case
    >>> with warnings.catch_warnings(record=True) as w:
    ...     warnings.simplefilter("always")
    ...     check_axis(load_case("uniform"), "mu", [0.3, 10.0, 30.0])
    [10.0, 30.0]
    >>> print(str(w[0].message).split(": ", 1)[1])
    2 of 3 values of the axis mu are implausible (10, 30); the last: flight.mu = 30: mu (advance ratio V / (Omega R)), outside the plausible range 0 to 2.5; likely per cent instead of a ratio? (30 / 100 = 0.3)
    """
    try:
        table, key = case.owner(name)
    except CaseError:
        return []
    if table is None:
        return []
    dotted = f"{table}.{key}"
    bad, last = [], None
    for v in values:
        try:
            v = v.item() if hasattr(v, "item") else v
            if isinstance(v, str):
                continue
            found = [f for f in findings(case.with_(**{name: v})) if f.key == dotted]
        except (CaseError, TypeError, ValueError):
            continue
        if found:
            bad.append(v)
            last = found[0]
    if last is not None:
        shown = ", ".join(_show(float(x)) for x in bad[:5]) + (", ..." if len(bad) > 5 else "")
        msg = (f"{len(bad)} of {len(values)} values of the axis {name} are implausible "
               f"({shown}); the last: {last.message}")
        if case.source:
            msg = f"{case.source}: {msg}"
        warnings.warn(PlausibilityWarning(dotted, bad, last.plausible, last.hint, msg),
                      stacklevel=stacklevel + 1)
    return bad


def check_meaningful(case) -> None:
    """Raise :class:`CaseError` for a value that makes every result meaningless (cheap:
    run on every :class:`~floquet_blade.case.data.Case` built)."""
    # the fatal bounds have a factor 1e12 to spare; each changed blade's case is checked
    # when it is made (rotor_tables.check_overrides)
    for f in findings(case, points=4, blades=False):
        if f.fatal:
            raise CaseError(f.key, f.value, f.message.split(": ", 1)[1], source=case.source)


#: per-rev ranges of the natural frequencies that rotors have
FLAP_PER_REV = (0.9, 4.0)       # first bending (flap): articulated ~1.02, hingeless ~1.1
TORSION_PER_REV = (1.5, 40.0)   # first torsion: 3 to 10 per rev in service
MAX_PER_REV = 200.0             # any retained mode


def check_modes(case, omega_squared_all, omega_squared, kinds, omega: float, *,
                scales: Sequence[float] | None = None, stacklevel: int = 2) -> None:
    """Checks only the natural modes show (:func:`floquet_blade.modes` calls it).

    ``omega_squared_all``: every eigenvalue of the finite-element model (rad^2/s^2);
    ``omega_squared``, ``kinds``: those of the retained modes; ``omega``: the rotor speed
    they were computed at; ``scales``: per retained mode, the largest eigenvalue magnitude
    of the problem that gave it (default: of ``omega_squared_all``; the uncoupled basis of
    :func:`floquet_blade.generalized` solves bending and torsion apart).

    Raises :class:`CaseError` for a non-finite eigenvalue or, on a rotating blade (which has
    no zero frequency), a retained one the eigensolution cannot resolve (smaller in
    magnitude than the round-off of the largest, ``1e3 eps max |omega^2|``: its sign and
    value are noise; this is what a flap spring of 1e30 or a GJ of 1e300 gives). Warns (:class:`PlausibilityWarning`), at the case's own rotor speed, for
    a first flap or torsion frequency outside what rotors have, a torsion frequency below the
    flap one, or a retained mode beyond :data:`MAX_PER_REV`.
    """
    lam_all = [float(x) for x in omega_squared_all]
    lam = [float(x) for x in omega_squared]
    kinds = [str(k) for k in kinds]
    stiff = ("blade.EI", "blade.GJ", "rotor.flap_spring", "rotor.pitch_spring")
    if not all(math.isfinite(x) for x in lam_all):
        raise CaseError("case", "non-finite natural frequencies",
                        f"finite mass and stiffness matrices (a value overflows: check "
                        f"{', '.join(stiff)})", source=case.source)
    top_all = max((abs(x) for x in lam_all), default=0.0)
    scales = [top_all] * len(lam) if scales is None else [float(s) for s in scales]
    for x, k, scale in zip(lam, kinds, scales):
        noise = 1e3 * 2.2e-16 * scale
        # (a rotating blade has no zero flap or torsion frequency; a non-rotating hinged
        # one has, exactly, and so has the rigid lag mode of a blade hinged on the axis)
        if abs(x) <= noise and omega > 0 and k in ("bending", "torsion"):
            raise CaseError("case", f"a {k} mode with omega^2 = {x:.3g} rad^2/s^2",
                            f"stiffnesses the eigensolution resolves: the largest eigenvalue "
                            f"{scale:.3g} puts the round-off at {noise:.3g}, "
                            f"so this mode's frequency (and its sign) is noise; check "
                            f"{', '.join(stiff)} for a value many orders too large",
                            source=case.source)
    if not omega > 0 or omega != case.rotor.omega:
        return
    freqs = [math.copysign(math.sqrt(abs(x)), x) / omega for x in lam]
    bend = [f for f, k in zip(freqs, kinds) if k == "bending"]
    tors = [f for f, k in zip(freqs, kinds) if k == "torsion"]
    found = []
    if bend and not FLAP_PER_REV[0] <= bend[0] <= FLAP_PER_REV[1]:
        key = ("rotor.flap_spring" if case.rotor.root == "hinged" and case.rotor.flap_spring > 0
               and bend[0] > FLAP_PER_REV[1] else "blade.EI")
        found.append((key, f"the first flap frequency {bend[0]:.3g}/rev", FLAP_PER_REV,
                      "a unit mistake in the stiffness (N m^2, N m/rad) or the mass (kg/m)"))
    if tors and not TORSION_PER_REV[0] <= tors[0] <= TORSION_PER_REV[1]:
        found.append(("blade.GJ", f"the first torsion frequency {tors[0]:.3g}/rev",
                      TORSION_PER_REV, "a unit mistake in blade.GJ (N m^2) or blade.I_theta "
                      "(kg m)"))
    elif tors and bend and tors[0] < bend[0]:
        found.append(("blade.GJ", f"the first torsion frequency {tors[0]:.3g}/rev below the "
                      f"first flap frequency {bend[0]:.3g}/rev", (bend[0], TORSION_PER_REV[1]),
                      "a unit mistake in blade.GJ (N m^2) or blade.I_theta (kg m)"))
    top = max(freqs, default=0.0)
    if top > MAX_PER_REV:
        k = kinds[freqs.index(top)]
        found.append(({"bending": "blade.EI", "lag": "blade.EI_lag"}.get(k, "blade.GJ"),
                      f"a retained {k} mode at {top:.3g}/rev", (0.0, MAX_PER_REV),
                      "more modes than a rotor analysis needs, or a stiffness unit mistake"))
    for key, quantity, (lo, hi), hint in found:
        table, name = key.split(".")
        value = getattr(getattr(case, table), name)
        plausible = f"{lo:.3g} to {hi:.3g}/rev"
        msg = (f"{key} = {_show(value)}: {quantity}, outside the plausible range {plausible}; "
               f"likely {hint}")
        if case.source:
            msg = f"{case.source}: {msg}"
        warnings.warn(PlausibilityWarning(key, value, plausible, hint, msg),
                      stacklevel=stacklevel + 1)


def _available_memory() -> float | None:
    """Bytes of memory available to this process (psutil or /proc/meminfo), or None."""
    try:
        import psutil

        return float(psutil.virtual_memory().available)
    except Exception:  # noqa: BLE001 - psutil absent or failing: ask the kernel
        pass
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return None


#: dense matrices of the size of the FE model held at once while solving for the modes
#: (M, C, K, the eigenvectors, LAPACK's work copies)
FE_MATRICES = 8
#: seconds per (dof^3) of a dense symmetric eigensolution, a generous bound for one core
EIG_SECONDS_PER_DOF3 = 2e-9


def check_resources(case, *, memory: float | None = None) -> dict[str, Any]:
    """Memory and time of the finite-element modes, estimated before the work.

    Returns ``{"dofs", "bytes", "seconds"}``. Raises :class:`CaseError` naming
    ``model.elements`` when the dense matrices need more memory than the machine has
    available (``memory`` bytes; default: what psutil or ``/proc/meminfo`` reports), and
    naming ``model.bending_modes`` / ``model.torsion_modes`` when more modes are asked than
    the mesh has degrees of freedom of that kind.

    >>> from floquet_blade.case.files import load_case
    >>> est = check_resources(load_case("ch34"))
    >>> est["dofs"], est["bytes"] < 1e6       # 2 x 21 - 1 flap, 21 torsion (pitch spring)
    (62, True)
    """
    ne = int(case.model.elements)
    bending = 2 * (ne + 1) - (1 if case.rotor.root == "hinged" else 2)
    torsion = (ne + 1) - (0 if case.rotor.pitch_spring is not None else 1)
    lag = bending if getattr(case.blade, "EI_lag", None) is not None else 0  # in-plane
    dofs = bending + torsion + lag
    need = FE_MATRICES * 8.0 * dofs ** 2
    seconds = EIG_SECONDS_PER_DOF3 * dofs ** 3
    if memory is None and need < 2 ** 26:  # small: no need to ask the machine
        avail = None
    else:
        avail = _available_memory() if memory is None else float(memory)
    if avail is not None and need > avail:
        raise CaseError("model.elements", ne,
                        f"the finite-element model has {dofs} degrees of freedom; its dense "
                        f"matrices need about {need / 2 ** 30:.3g} GiB and this machine has "
                        f"{avail / 2 ** 30:.3g} GiB available (and the eigensolution would "
                        f"take about {_duration(seconds)}); 20 to 60 elements resolve the "
                        f"modes a rotor analysis keeps", source=case.source)
    for key, asked, have in (("model.bending_modes", case.model.bending_modes, bending),
                             ("model.torsion_modes", case.model.torsion_modes, torsion),
                             ("model.lag_modes", getattr(case.model, "lag_modes", 0), lag)):
        if key == "model.lag_modes" and not lag:
            continue
        if asked > have // 2:
            raise CaseError(key, asked,
                            f"{case.model.elements} elements resolve at most {have // 2} "
                            f"{key.split('.')[1].split('_')[0]} modes ({have} degrees of "
                            f"freedom of that kind; the upper half of a finite-element "
                            f"spectrum is not converged); give more elements or fewer modes",
                            source=case.source)
    return {"dofs": dofs, "bytes": need, "seconds": seconds}


def _duration(s: float) -> str:
    for unit, size in (("days", 86400.0), ("hours", 3600.0), ("minutes", 60.0)):
        if s >= size:
            return f"{s / size:.3g} {unit}"
    return f"{s:.3g} s"


def summary(items: Iterable[Finding]) -> str:
    """One line per finding (for reports)."""
    return "\n".join(f.message for f in items)
