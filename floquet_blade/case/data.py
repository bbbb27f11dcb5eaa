"""Model data of a rotor blade case: frozen dataclasses, validated on construction.

A :class:`Case` is what a TOML case file describes (see ``docs/case-file.md``): the rotor
(:class:`Rotor`), the blade's spanwise properties (:class:`BladeProperties`), the
aerodynamics (:class:`Aero`, defined in :mod:`.aerodata`), the flight condition
(:class:`Flight`) and the discretisation (:class:`ModelSettings`). All values are SI.
Every dataclass validates itself and raises :class:`~floquet_blade.errors.CaseError`
naming the dotted key.

``case.with_(x_theta=0.05, mu=0.3)`` returns a modified (and re-validated) copy; a flat
name is routed to the table that owns it, a dotted name (``"blade.x_theta"``) is explicit.

Names (explained once, used everywhere):

``mu``       advance ratio, forward speed / (Omega R).
``kappa``    JA's offset parameter, in chords: ``kappa c`` is the distance from the elastic
             axis (EA) to the reversed-flow centre of pressure. It sets the moment arms and
             leaves the EA where it is: ``x_ac = x_ea + 0.5 - kappa`` (forward-flow
             aerodynamic centre), ``x_cp_rev = x_ea + kappa``. ``kappa = 0.5`` puts the
             forward-flow AC on the EA; ``kappa > 0.5`` puts it ahead of the EA.
``x_ea``     EA position, fraction of chord from the leading edge; 0.25 unless the case
             gives it (``aero.x_ea`` or the spanwise ``blade.x_ea``).
``x_theta``  distance of the section centre of mass ahead of the EA, metres.
``psi``      azimuth, ``Omega t``; ``psi = 0`` over the tail.

Size: one schema. The case-file format is derived from these dataclasses' fields and type
hints (:mod:`floquet_blade.case.files` reads them), so the tables stay together; the
validators of the structural extras are in :mod:`floquet_blade.case.structural`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from ..errors import CaseError
from .aerodata import DEFAULT_X_EA, GEOMETRIC_X_AC, GEOMETRIC_X_CP_REV, Aero
from .checks import _finite, _profile
from .rotor_tables import BladeOverride, Hub, LagDamper
from .structural import case_extras, no_aero, rotor_extras, structural_extras

__all__ = [
    "Rotor",
    "BladeProperties",
    "Aero",
    "Flight",
    "ModelSettings",
    "Case",
    "LagDamper",
    "Hub",
    "BladeOverride",
    "ELASTIC_KEYS",
    "PROPERTY_NAMES",
    "OPTIONAL_PROPERTY_NAMES",
    "STRUCTURE_PROPERTY_NAMES",
    "EA_SOURCES",
    "DEFAULT_X_EA",
    "GEOMETRIC_X_AC",
    "GEOMETRIC_X_CP_REV",
]

Scalar = float
Profile = float | tuple[float, ...]

#: Spanwise blade properties that may be a scalar (uniform) or a table over ``r``.
PROPERTY_NAMES = ("mass", "EI", "GJ", "I_theta", "x_theta", "chord")

#: Keys an elastic blade (``model.blade = "elastic"``, the default) must give; a rigid
#: blade (``"rigid"``) needs none of them (its mass properties are ``m_b, S_b, I_b``).
ELASTIC_KEYS = ("rotor.radius", "blade.mass", "blade.EI", "blade.GJ", "blade.I_theta",
                "blade.chord")

#: Spanwise properties that may also be absent (``None``): the elastic axis ``x_ea``, which
#: a case may give in ``[aero]`` instead (or not at all: the quarter chord).
OPTIONAL_PROPERTY_NAMES = ("x_ea",)

#: Structural section properties beyond the flap-torsion ones: the in-plane stiffness
#: (absent: no in-plane bending), the built-in twist and the flapwise mass inertia.
STRUCTURE_PROPERTY_NAMES = ("EI_lag", "twist", "I_flap", "EI_GJ")

#: Where the elastic-axis position comes from: a case gives at most one of these keys
#: (neither: the quarter chord, ``x_ea = 0.25``). ``aero.kappa`` sets the moment arms and
#: may be combined with either.
EA_SOURCES = ("aero.x_ea", "blade.x_ea")


@dataclass(frozen=True)
class Rotor:
    """Rotor-level data.

    Parameters
    ----------
    radius : float
        Rotor radius ``R`` (m), tip of the blade (required unless the blade is rigid).
    hinge_offset : float
        Flap hinge (or cantilever root) radius ``e`` (m), ``0 <= e < R``; a rigid blade's
        lag hinge too unless ``lag_hinge_offset`` is given.
    omega : float
        Rotor speed ``Omega`` (rad/s), >= 0; 0 is a non-rotating blade (structure only:
        the aeroelastic analyses need a rotating one).
    root : {"hinged", "cantilever"}
        Flapwise root condition at ``r = e``.
    flap_spring : float
        Flap hinge spring ``k_beta`` (N m/rad), hinged root only.
    flap_damper : float
        Flap hinge viscous damper (N m s/rad), hinged root only.
    pitch_spring : float or None
        Torsional root spring ``k_theta`` (N m/rad); ``None`` clamps the torsion at the root.
    tip_mass : float
        Concentrated mass at the tip (kg), adds to the centrifugal tension.
    blades : int
        Number of blades ``Nb``: informational for one isolated blade; the rotor on its hub
        (``fb.build_rotor``) has ``Nb >= 2``.
    lag_damper : LagDamper, optional
        The blades' lag damper ``[rotor.lag_damper]`` (per-blade changes: ``[blades.K]``).
    lag_hinge_offset : float or None
        Lag hinge radius ``e_l`` (m), ``hinge_offset <= e_l < radius``; default ``None``:
        at the flap hinge. Between the flap and a more outboard lag hinge the blade is
        rigid in the plane of rotation. A cantilever root clamps the lag at ``e``.
    lag_spring : float
        Lag hinge spring ``k_zeta`` (N m/rad), hinged root only.
    tip_inertia : float
        Mass moment of inertia of the tip mass about the elastic axis (kg m^2), a body in
        the chord plane: it adds to the torsional inertia of the tip section and, with its
        propeller moment ``Omega^2 tip_inertia theta(R)^2`` (times ``cos 2 phi`` at a
        pitch), to the torsional stiffness.
    """

    radius: float | None = None
    hinge_offset: float = 0.0
    omega: float | None = None
    root: Literal["hinged", "cantilever"] = "hinged"
    flap_spring: float = 0.0
    flap_damper: float = 0.0
    pitch_spring: float | None = None
    tip_mass: float = 0.0
    blades: int = 1
    lag_damper: LagDamper | None = None
    lag_hinge_offset: float | None = None
    lag_spring: float = 0.0
    tip_inertia: float = 0.0

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        if self.radius is not None:
            set_("radius", _finite("rotor.radius", self.radius, positive=True))
        set_("hinge_offset", _finite("rotor.hinge_offset", self.hinge_offset, nonnegative=True))
        if self.radius is not None and self.hinge_offset >= self.radius:
            raise CaseError("rotor.hinge_offset", self.hinge_offset,
                            f"must be < rotor.radius = {self.radius}")
        if self.omega is None:
            raise CaseError("rotor.omega", None, "missing: the rotor speed (rad/s)")
        set_("omega", _finite("rotor.omega", self.omega, nonnegative=True))
        if self.root not in ("hinged", "cantilever"):
            raise CaseError("rotor.root", self.root, "one of 'hinged', 'cantilever'")
        set_("flap_spring", _finite("rotor.flap_spring", self.flap_spring, nonnegative=True))
        set_("flap_damper", _finite("rotor.flap_damper", self.flap_damper, nonnegative=True))
        if self.pitch_spring is not None:
            set_("pitch_spring", _finite("rotor.pitch_spring", self.pitch_spring, positive=True))
        set_("tip_mass", _finite("rotor.tip_mass", self.tip_mass, nonnegative=True))
        if isinstance(self.blades, bool) or not isinstance(self.blades, (int, np.integer)) \
                or self.blades < 1:
            raise CaseError("rotor.blades", self.blades, "a positive integer")
        if isinstance(self.lag_damper, dict):
            set_("lag_damper", LagDamper(**self.lag_damper))
        if self.lag_damper is not None and not isinstance(self.lag_damper, LagDamper):
            raise CaseError("rotor.lag_damper", self.lag_damper, "a [rotor.lag_damper] table")
        rotor_extras(self, set_, _finite)

    @property
    def e_lag(self) -> float:
        """Lag hinge (or in-plane root) radius ``e_l`` (m): ``lag_hinge_offset``, else the
        flap hinge ``hinge_offset``."""
        return self.hinge_offset if self.lag_hinge_offset is None else self.lag_hinge_offset


@dataclass(frozen=True)
class BladeProperties:
    """Spanwise section properties, each a scalar (uniform) or a table over ``r``.

    Parameters
    ----------
    mass : float or tuple
        Mass per unit span ``m`` (kg/m).
    EI : float or tuple
        Flapwise bending stiffness (N m^2).
    GJ : float or tuple
        Torsional stiffness (N m^2).
    I_theta : float or tuple
        Sectional polar mass moment of inertia per unit span (kg m) about the section's
        centre of mass: the inertia about the elastic axis is ``I_theta + m x_theta^2``,
        whose second term the Houbolt-Brooks equations drop (``docs/model.md`` section 2;
        this is what makes their mass matrix singular at ``m x_theta^2 = I_theta``).
    chord : float or tuple
        Chord ``c`` (m).
    x_theta : float or tuple
        Centre of mass ahead of the elastic axis (m); default 0.
    r : tuple or None
        Stations (m from the rotation axis), strictly increasing and covering
        ``[rotor.hinge_offset, rotor.radius]``; required when any property is a table.
    root_cutout : float
        Radius (m) inboard of which there is no aerodynamic lift; default 0.
    x_ea : float, tuple or None
        Elastic-axis position, fraction of chord from the leading edge, each value in
        ``[0, 1]``, as a scalar or a table over ``r`` (linear between stations). Default
        ``None``: the elastic axis is ``aero.x_ea``, or the quarter chord when that is not
        given either; a case gives at most one of ``aero.x_ea`` and ``blade.x_ea``. It may
        be combined with ``aero.kappa`` (the centres then follow the EA along the span).
    m_b, S_b, I_b : float, optional
        A rigid blade's (``model.blade = "rigid"``) mass (kg), first moment (kg m) and
        inertia (kg m^2) about its lag hinge; when absent they are integrated from the
        ``mass`` table (:meth:`Case.rigid_blade`).

    ``mass``, ``EI``, ``GJ``, ``I_theta`` and ``chord`` are required for an elastic blade.
    EI_lag : float, tuple or None
        In-plane (edgewise, lead-lag) bending stiffness about the section's principal axis
        (N m^2). Default ``None``: no in-plane bending model (``model.lag_modes`` must be 0).
    twist : float or tuple
        Built-in twist (rad, nose up positive) of the section's principal axes; with the
        collective it is the pitch ``theta_0 + twist(r)`` that rotates ``EI`` and
        ``EI_lag`` (``docs/structure.md``). Default 0.
    I_flap : float or tuple
        Flapwise mass moment of inertia of the section about its chord line through the
        centre of mass (kg m), ``0 <= I_flap <= I_theta``; the edgewise one is
        ``I_edge = I_theta - I_flap``. The propeller moment is
        ``Omega^2 (I_edge - I_flap) theta^2``. Default 0 (a thin section).
    EI_GJ : float or tuple
        Bending-torsion coupling stiffness ``K`` (N m^2) of a composite section (its fibre
        orientation): strain energy ``1/2 [EI w''^2 + 2 K w'' theta' + GJ theta'^2]``, with
        ``K^2 < EI GJ`` at every station. Default 0.
    point_mass_r, point_mass : tuple or None
        Concentrated masses on the elastic axis along the span: their radii (m, on the
        blade, ``hinge_offset <= r <= radius``) and masses (kg, > 0), one of each per mass;
        they add to the flap and lag mass and to the centrifugal tension inboard of them.
    """

    mass: Profile | None = None
    EI: Profile | None = None
    GJ: Profile | None = None
    I_theta: Profile | None = None
    chord: Profile | None = None
    x_theta: Profile = 0.0
    r: tuple[float, ...] | None = None
    root_cutout: float = 0.0
    x_ea: Profile | None = None
    m_b: float | None = None
    S_b: float | None = None
    I_b: float | None = None
    EI_lag: Profile | None = None
    twist: Profile = 0.0
    I_flap: Profile = 0.0
    point_mass_r: tuple[float, ...] | None = None
    point_mass: tuple[float, ...] | None = None
    EI_GJ: Profile = 0.0

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        n = None
        if self.r is not None:
            if np.ndim(self.r) != 1 or len(self.r) < 2:
                raise CaseError("blade.r", self.r, "a list of at least two stations (m)")
            r = tuple(_finite(f"blade.r[{i}]", v, nonnegative=True) for i, v in enumerate(self.r))
            if any(b <= a for a, b in zip(r, r[1:])):
                raise CaseError("blade.r", list(r), "stations must be strictly increasing")
            set_("r", r)
            n = len(r)
        for name in PROPERTY_NAMES:
            positive = name != "x_theta"
            if getattr(self, name) is not None:
                set_(name, _profile(f"blade.{name}", getattr(self, name), n, positive=positive))
        for name in ("m_b", "S_b", "I_b"):
            if getattr(self, name) is not None:
                set_(name, _finite(f"blade.{name}", getattr(self, name), positive=True))
        set_("root_cutout", _finite("blade.root_cutout", self.root_cutout, nonnegative=True))
        if self.x_ea is not None:
            x = _profile("blade.x_ea", self.x_ea, n)
            for i, v in enumerate(np.atleast_1d(x)):
                if not 0.0 <= v <= 1.0:
                    key = "blade.x_ea" if np.ndim(x) == 0 else f"blade.x_ea[{i}]"
                    raise CaseError(key, float(v), "the elastic axis must lie on the chord: a "
                                            "fraction of chord from the leading edge in [0, 1]")
            set_("x_ea", x)
        structural_extras(self, n, set_, _finite, _profile)

    @property
    def uniform(self) -> bool:
        """True when every property is a scalar."""
        return all(np.ndim(getattr(self, k)) == 0 for k in PROPERTY_NAMES)

    def at(self, name: str, r) -> np.ndarray:
        """Property ``name`` at radii ``r`` (linear interpolation between stations).

        Examples
        --------
        >>> p = BladeProperties(mass=(10.0, 8.0), EI=1e5, GJ=1e4, I_theta=0.1, chord=0.4,
        ...                     r=(0.0, 2.0))
        >>> float(p.at("mass", 1.0))
        9.0
        """
        names = PROPERTY_NAMES + OPTIONAL_PROPERTY_NAMES + STRUCTURE_PROPERTY_NAMES
        if name not in names:
            raise CaseError("property", name, f"one of {names}")
        v = getattr(self, name)
        if v is None:
            raise CaseError(f"blade.{name}", None,
                            f"not given for this blade (Case.{name}_at gives the case's value)")
        r = np.asarray(r, dtype=float)
        if np.ndim(v) == 0:
            return np.full_like(r, v)
        return np.interp(r, self.r, v)


@dataclass(frozen=True)
class Flight:
    """Flight condition.

    Parameters
    ----------
    mu : float
        Advance ratio, >= 0.
    theta_0, theta_1c, theta_1s : float
        Collective and cyclic pitch (rad): ``theta_0 + theta_1c cos psi + theta_1s sin psi``;
        default 0. They enter the trim and the flap-lag equilibrium (``docs/lag.md``); the
        flap-torsion perturbation model does not depend on them.
    inflow : float or None
        Uniform inflow ratio ``lambda``, positive down through the disc.
    C_T : float or None
        Thrust coefficient ``T / (rho pi R^2 (Omega R)^2)`` to trim to (collective and
        uniform momentum inflow), >= 0. Give at most one of ``inflow`` and ``C_T``; with
        neither, the flap-lag equilibrium uses the momentum inflow of its own thrust.
    """

    mu: float = 0.0
    theta_0: float = 0.0
    theta_1c: float = 0.0
    theta_1s: float = 0.0
    inflow: float | None = None
    C_T: float | None = None

    def __post_init__(self):
        object.__setattr__(self, "mu", _finite("flight.mu", self.mu))
        if self.mu < 0:
            raise CaseError("flight.mu", self.mu, "the advance ratio must be >= 0")
        for k in ("theta_0", "theta_1c", "theta_1s"):
            v = _finite(f"flight.{k}", getattr(self, k))
            if abs(v) >= math.pi / 2:
                raise CaseError(f"flight.{k}", v, "a pitch angle in radians, |theta| < pi/2 "
                                f"(a value this large looks like degrees: {v:g} deg = "
                                f"{math.radians(v):.4g} rad)")
            object.__setattr__(self, k, v)
        if self.inflow is not None:
            object.__setattr__(self, "inflow", _finite("flight.inflow", self.inflow))
        if self.C_T is not None:
            object.__setattr__(self, "C_T", _finite("flight.C_T", self.C_T, nonnegative=True))
        if self.inflow is not None and self.C_T is not None:
            raise CaseError("flight.C_T", self.C_T,
                            f"give at most one of flight.inflow (uniform lambda) and flight.C_T "
                            f"(trimmed thrust); this case gives both (inflow = {self.inflow!r})")


@dataclass(frozen=True)
class ModelSettings:
    """Discretisation and formulation.

    Parameters
    ----------
    formulation : {"houbolt-brooks", "second-order"}
        ``houbolt-brooks`` drops the terms of second order in ``x_theta`` (``eps = 0``),
        ``second-order`` keeps them (``eps = 1``), ``docs/model.md`` section 2.
    elements : int
        Number of finite elements, >= 1.
    bending_modes, torsion_modes : int
        Generalized coordinates of each kind, >= 0, not both 0.
    basis : {"uncoupled", "coupled"}
        Modes used as generalized coordinates (``docs/model.md`` section 3).
    damping_ratio : float
        Modal viscous damping ratio ``zeta`` of every structural mode, >= 0.
    gauss_points : int
        Gauss points per element for the structural and aerodynamic integrals.
    blade : {"elastic", "rigid"}
        ``elastic``: the FE blade; ``rigid``: a hinged rigid blade given by ``blade.m_b``,
        ``S_b``, ``I_b`` (the rotor on its hub, ``fb.build_rotor``).
    lag_modes : int
        In-plane (lead-lag) generalized coordinates, >= 0; default 0 (flap-torsion only).
        More than 0 needs ``blade.EI_lag``.
    torsion_elements : {"linear", "quadratic"}
        Twist interpolation in an element: linear (the papers', CR-2379 App. C; the
        default) or quadratic (a mid-element bubble dof: error ``O(h^4)`` on the
        frequencies instead of ``O(h^2)``).
    air_resonance : bool
        With ``blade = "rigid"`` and a ``[hub]``: the blades flap and lag with their
        aerodynamics about the trimmed equilibrium, on a hub with the fuselage's roll and
        pitch (``fb.build_rotor``, ``docs/ground-resonance.md``, "Air resonance"); default
        False (the lag-only mechanical rotor of ground resonance).
    """

    formulation: Literal["houbolt-brooks", "second-order"] = "houbolt-brooks"
    elements: int = 20
    bending_modes: int = 2
    torsion_modes: int = 1
    basis: Literal["uncoupled", "coupled"] = "uncoupled"
    damping_ratio: float = 0.0
    gauss_points: int = 4
    blade: Literal["elastic", "rigid"] = "elastic"
    lag_modes: int = 0
    torsion_elements: Literal["linear", "quadratic"] = "linear"
    air_resonance: bool = False

    def __post_init__(self):
        if not isinstance(self.air_resonance, (bool, np.bool_)):
            raise CaseError("model.air_resonance", self.air_resonance, "true or false")
        if self.formulation not in ("houbolt-brooks", "second-order"):
            raise CaseError("model.formulation", self.formulation,
                            "one of 'houbolt-brooks', 'second-order'")
        if self.torsion_elements not in ("linear", "quadratic"):
            raise CaseError("model.torsion_elements", self.torsion_elements,
                            "one of 'linear', 'quadratic'")
        if self.basis not in ("uncoupled", "coupled"):
            raise CaseError("model.basis", self.basis, "one of 'uncoupled', 'coupled'")
        if self.blade not in ("elastic", "rigid"):
            raise CaseError("model.blade", self.blade, "one of 'elastic', 'rigid'")
        for k, lo in (("elements", 1), ("bending_modes", 0), ("torsion_modes", 0), ("gauss_points", 1),
                      ("lag_modes", 0)):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < lo:
                raise CaseError(f"model.{k}", v, f"an integer >= {lo}")
        if self.bending_modes == 0 and self.torsion_modes == 0 and self.lag_modes == 0:
            raise CaseError("model.bending_modes", 0,
                            "bending_modes, torsion_modes and lag_modes cannot all be 0")
        object.__setattr__(self, "damping_ratio",
                           _finite("model.damping_ratio", self.damping_ratio, nonnegative=True))


_TABLES = {"rotor": Rotor, "blade": BladeProperties, "aero": Aero, "flight": Flight,
           "model": ModelSettings, "hub": Hub}
#: tables inside tables: (table, key) -> dataclass
_NESTED = {("rotor", "lag_damper"): LagDamper}
#: tables a case may leave out (None)
_OPTIONAL_TABLES = ("aero", "hub")


@dataclass(frozen=True)
class Case:
    """A complete case: what a TOML case file holds (``docs/case-file.md``).

    Examples
    --------
    >>> case = Case(
    ...     name="uniform",
    ...     rotor=Rotor(radius=8.0, hinge_offset=0.3, omega=23.0),
    ...     blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
    ...     aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5),
    ... )
    >>> case.with_(mu=0.3, x_theta=0.02).flight.mu
    0.3
    >>> case.with_(**{"blade.x_theta": 0.02}).blade.x_theta
    0.02
    """

    name: str
    rotor: Rotor
    blade: BladeProperties
    aero: Aero | None = None
    flight: Flight = field(default_factory=Flight)
    model: ModelSettings = field(default_factory=ModelSettings)
    calibrated: bool = False
    notes: str = ""
    hub: Hub | None = None
    blades: tuple[BladeOverride, ...] = ()
    source: str | None = field(default=None, compare=False)

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name:
            raise CaseError("name", self.name, "a non-empty string")
        for k, cls in _TABLES.items():
            if k in _OPTIONAL_TABLES and getattr(self, k) is None:
                continue
            if not isinstance(getattr(self, k), cls):
                raise CaseError(k, getattr(self, k), f"a {cls.__name__}")
        from .rotor_tables import check_blade_model

        self._check_blades()
        if self.model.air_resonance and (self.hub is None or self.model.blade != "rigid"):
            raise CaseError("model.air_resonance", True,
                            "air resonance is the rotor of rigid flap-lag blades on its hub: "
                            "it needs model.blade = 'rigid' and a [hub] table (found "
                            f"model.blade = {self.model.blade!r}"
                            f"{'' if self.hub is not None else ', no [hub]'})")
        from .plausibility import check_meaningful  # values that make any result noise

        if check_blade_model(self, ELASTIC_KEYS) == "rigid":
            check_meaningful(self)
            return
        b, ro = self.blade, self.rotor
        if b.r is not None:
            tol = 1e-9 * ro.radius
            if b.r[0] > ro.hinge_offset + tol or b.r[-1] < ro.radius - tol:
                raise CaseError("blade.r", list(b.r),
                                f"stations must cover the blade from rotor.hinge_offset = "
                                f"{ro.hinge_offset} to rotor.radius = {ro.radius} (first "
                                f"station {b.r[0]}, last {b.r[-1]})")
        case_extras(self)
        if b.root_cutout >= ro.radius:
            raise CaseError("blade.root_cutout", b.root_cutout,
                            f"must be < rotor.radius = {ro.radius}")
        if self.aero is None:               # a structural case: no elastic-axis position
            check_meaningful(self)
            return
        if self.aero.x_ea is not None and b.x_ea is not None:
            raise CaseError("aero.x_ea", self.aero.x_ea,
                            f"give at most one of aero.x_ea (a scalar) and blade.x_ea "
                            f"(spanwise, over blade.r); this case gives both (blade.x_ea = "
                            f"{[float(v) for v in np.atleast_1d(b.x_ea)]})")
        if b.x_ea is not None and getattr(self.aero, "_centres_dropped", False):
            raise CaseError("aero.x_ac", None,
                            "not with aero.kappa and a spanwise blade.x_ea: kappa sets the "
                            "centres about x_ea(r) (x_ac = x_ea + 0.5 - kappa, x_cp_rev = "
                            "x_ea + kappa); give kappa, or x_ac / x_cp_rev without kappa")
        if self.aero.kappa is not None:
            x = np.atleast_1d(self.blade.x_ea if b.x_ea is not None else self.x_ea)
            lo = float(np.max(np.maximum(-x, x - 0.5)))
            hi = float(np.min(np.minimum(1.0 - x, x + 0.5)))
            if not lo <= self.aero.kappa <= hi:
                allowed = (f"allowed kappa in [{lo:g}, {hi:g}]" if lo <= hi else
                           "no kappa does with an elastic axis aft of 0.75 chord: give "
                           "x_ac / x_cp_rev without kappa")
                raise CaseError("aero.kappa", self.aero.kappa,
                                f"puts a centre off the chord: x_ac = x_ea + 0.5 - kappa and "
                                f"x_cp_rev = x_ea + kappa must lie in [0, 1] (x_ea = "
                                f"{self._ea_words()}); {allowed}")
        check_meaningful(self)

    def _ea_words(self) -> str:
        if self.blade.x_ea is not None:
            return f"blade.x_ea = {[float(v) for v in np.atleast_1d(self.blade.x_ea)]}"
        if self.aero.x_ea is not None:
            return f"{self.aero.x_ea:g} from aero.x_ea"
        return f"{DEFAULT_X_EA:g}, the default"

    def _check_blades(self) -> None:
        from .rotor_tables import check_overrides

        object.__setattr__(self, "blades", check_overrides(self))

    # -- the rotor's blades ---------------------------------------------------------------
    def override(self, k: int) -> BladeOverride | None:
        """The ``[blades.k]`` changes of blade ``k`` (1 .. Nb), or None."""
        return next((o for o in self.blades if o.index == k), None)

    def blade_damper(self, k: int) -> LagDamper | None:
        """Blade ``k``'s lag damper: ``rotor.lag_damper`` with ``[blades.k.lag_damper]``."""
        from .rotor_tables import blade_damper

        return blade_damper(self, k)

    def rigid_blade(self, k: int | None = None) -> tuple[float, float, float]:
        """``(m_b, S_b, I_b)`` of a rigid blade about its lag hinge (blade ``k`` with its
        ``[blades.k]`` changes), integrated from the ``mass`` table when not given
        (:func:`~floquet_blade.case.rotor_tables.rigid_properties`)."""
        from .rotor_tables import rigid_properties

        return rigid_properties(self, k)

    # -- derived quantities ------------------------------------------------------------
    @property
    def spanwise_ea(self) -> bool:
        """True when the elastic axis is given by the blade (``blade.x_ea``)."""
        return self.blade.x_ea is not None

    @property
    def x_ea(self) -> float:
        """Elastic axis (fraction of chord from the LE): ``aero.x_ea``, else 0.25.

        With a spanwise ``blade.x_ea`` this is its value at ``0.75 R``, one number for
        tables and titles; the aerodynamics uses :meth:`x_ea_at` along the span.
        """
        if self.blade.x_ea is not None:
            return float(self.blade.at("x_ea", 0.75 * self.rotor.radius))
        aero = no_aero(self)
        return DEFAULT_X_EA if aero.x_ea is None else aero.x_ea

    @property
    def x_ac(self) -> float:
        """Forward-flow aerodynamic centre (chord fraction from the LE; at ``0.75 R`` for a
        spanwise ``blade.x_ea``): ``x_ea + 0.5 - kappa`` with ``kappa``, else 0.25 (or
        ``aero.x_ac``)."""
        alpha, fwd, _ = no_aero(self).arms()
        return alpha * self.x_ea + fwd

    @property
    def x_cp_rev(self) -> float:
        """Reversed-flow centre of pressure (chord fraction from the LE; at ``0.75 R`` for a
        spanwise ``blade.x_ea``): ``x_ea + kappa`` with ``kappa``, else 0.75 (or
        ``aero.x_cp_rev``)."""
        alpha, _, rev = no_aero(self).arms()
        return alpha * self.x_ea + rev

    @property
    def kappa(self) -> float:
        """``kappa`` in chords: ``aero.kappa``, else the reversed-flow arm ``x_cp_rev - x_ea``
        (JA's definition; at ``0.75 R`` for a spanwise ``blade.x_ea``)."""
        if no_aero(self).kappa is not None:
            return self.aero.kappa
        return self.x_cp_rev - self.x_ea

    def x_ea_at(self, r) -> np.ndarray:
        """Elastic axis (chord fraction from the LE) at radii ``r`` (m): ``blade.x_ea``,
        ``aero.x_ea`` or the quarter chord.

        Examples
        --------
        >>> case = Case(name="c", rotor=Rotor(radius=8.0, hinge_offset=0.0, omega=23.0),
        ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4,
        ...                                   r=(0.0, 8.0), x_ea=(0.2, 0.3)),
        ...             aero=Aero(rho=1.225, lift_slope=5.73))
        >>> case.x_ea_at([0.0, 4.0]).tolist(), round(case.x_ea, 12)   # x_ea(0.75 R) = 0.275
        ([0.2, 0.25], 0.275)
        """
        r = np.asarray(r, dtype=float)
        if self.blade.x_ea is None:
            return np.full_like(r, self.x_ea)
        return self.blade.at("x_ea", r)

    def ea_text(self) -> str:
        """The elastic axis and the centres in words, for tables and titles.

        ``"kappa = 0.4 (x_ea = 0.25, x_ac = 0.35, x_cp_rev = 0.65)"``; without ``kappa``
        ``"x_ea = 0.3 (x_ac = 0.25, x_cp_rev = 0.75)"``; for a spanwise ``blade.x_ea`` the
        values at ``0.75 R``, marked so.
        """
        where, fmt = ("(0.75R)", ".4g") if self.spanwise_ea else ("", "g")
        centres = (f"x_ea{where} = {self.x_ea:{fmt}}, x_ac{where} = {self.x_ac:{fmt}}, "
                   f"x_cp_rev{where} = {self.x_cp_rev:{fmt}}")
        tail = ", spanwise blade.x_ea" if self.spanwise_ea else ""
        if self.aero.kappa is not None:
            return f"kappa = {self.kappa:g} ({centres}{tail})"
        head, rest = centres.split(", ", 1)
        return f"{head} ({rest}{tail})"

    @property
    def mu(self) -> float:
        return self.flight.mu

    # -- modified copies ------------------------------------------------------------------
    @staticmethod
    def owner(key: str) -> tuple[str | None, str]:
        """Table that owns a (flat or dotted) parameter name: ``"x_theta" -> ("blade", "x_theta")``,
        ``"lag_damper.c" -> ("rotor", "lag_damper.c")``."""
        from .keys import owner

        return owner(key)

    def with_(self, **changes: Any) -> "Case":
        """A copy with parameters changed; flat (``mu``) or dotted (``"aero.kappa"``) names.

        ``kappa`` and the elastic axis are independent (``kappa`` sets the moment arms about
        the EA, see :class:`Aero`): setting one keeps the other. Flat ``x_ea`` is
        ``aero.x_ea``; setting a spanwise ``"blade.x_ea"`` clears ``aero.x_ea``. A case whose
        elastic axis is ``blade.x_ea`` refuses a scalar ``x_ea``: change ``"blade.x_ea"`` (a
        table or a scalar) instead, or set it to ``None`` alongside. Nested and per-blade
        names: ``"lag_damper.c"``, ``"blades.4.lag_damper.c"``.

        Examples
        --------
        >>> case = Case(name="c", rotor=Rotor(radius=8.0, hinge_offset=0.3, omega=23.0),
        ...             blade=BladeProperties(mass=9.0, EI=1e5, GJ=5e4, I_theta=0.2, chord=0.4),
        ...             aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5))
        >>> c = case.with_(x_ea=0.3, kappa=0.4)
        >>> round(c.x_ac, 12), round(c.x_cp_rev, 12)
        (0.4, 0.7)
        """
        from .keys import with_changes

        return with_changes(self, changes)

    def get(self, key: str) -> Any:
        """Value of a (flat or dotted) parameter; ``kappa``, ``x_ea``, ``x_ac`` and
        ``x_cp_rev`` always answer (the values in effect)."""
        from .keys import get_value

        return get_value(self, key)
