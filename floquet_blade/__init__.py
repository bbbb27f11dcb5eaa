"""floquet_blade: is a helicopter rotor blade stable in forward flight, and why.

A blade's finite-element flap-torsion model is reduced to generalized coordinates,
combined with periodic quasi-steady aerodynamics into ``x' = A(psi) x`` and integrated
over one revolution; the eigenvalues of the transition matrix [Q] (Floquet multipliers)
decide stability. See ``docs/`` for the theory and the names used (``mu``, ``kappa``,
``x_theta``, ``psi``).

The public names are imported lazily, so ``import floquet_blade`` stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# public name -> module that defines it
_EXPORTS: dict[str, str] = {
    # the Floquet engine (knows nothing of blades)
    "PeriodicSystem": "engine.periodic",
    "floquet": "engine.floquet",
    "floquet_batch": "engine.floquet",
    "FloquetResult": "engine.floquet",
    "METHODS": "engine.floquet",
    "frozen": "engine.frozen",
    "FrozenResult": "engine.frozen",
    "simulate": "engine.timedomain",
    "SimulationResult": "engine.timedomain",
    "frozen_statespace": "engine.interop",
    "monodromy_statespace": "engine.interop",
    # model data and case files
    "Case": "case.data",
    "Rotor": "case.data",
    "BladeProperties": "case.data",
    "Aero": "case.data",
    "Flight": "case.data",
    "ModelSettings": "case.data",
    "load_case": "case.files",
    "save_case": "case.files",
    "case_from_dict": "case.files",
    "case_to_dict": "case.files",
    "bundled_cases": "case.files",
    "LagDamper": "case.data",
    "Hub": "case.data",
    "BladeOverride": "case.data",
    # structure
    "modes": "structure",
    "ModesResult": "structure",
    "generalized": "structure",
    "GeneralizedStructure": "structure",
    "critical_eccentricity": "structure",
    "coupled_frequencies_vs_x_theta": "structure",
    "sensitivity": "structure",
    "SensitivityResult": "structure",
    "fan_plot": "structure",
    "FanResult": "structure",
    "CoupledFrequencies": "structure",
    # aerodynamics and the blade's periodic system
    "aero_coefficients": "aero.coefficients",
    "AeroCoefficients": "aero.coefficients",
    "build_system": "rotor.system",
    "analyze": "rotor.analysis",
    "BladeFloquetResult": "rotor.analysis",
    "build_batch": "rotor.batch",
    "BladeBatch": "rotor.batch",
    "frozen_azimuth": "rotor.frozen",
    "FrozenAzimuth": "rotor.frozen",
    "frozen_quartic": "rotor.quartic",
    "FrozenQuartic": "rotor.quartic",
    "lock_number": "aero.inputs",
    # the rotor on its hub: dampers, multiblade coordinates, ground resonance
    "damper": "rotor.dampers",
    "Damper": "rotor.dampers",
    "build_rotor": "rotor.hub",
    "RotorSystem": "rotor.hub",
    "AirResonanceSystem": "rotor.air_resonance",
    "elastic_blades": "rotor.hub_elastic",
    "ElasticBlade": "rotor.hub_elastic",
    "multiblade": "rotor.coleman",
    "MultibladeResult": "rotor.coleman",
    "coleman": "rotor.coleman",
    "ColemanDiagram": "rotor.coleman",
    "coleman_boundaries": "rotor.coleman",
    "deutsch_criterion": "rotor.coleman",
    "deutsch_boundary": "rotor.coleman",
    "mbc_matrix": "rotor.multiblade",
    "to_multiblade": "rotor.multiblade",
    "from_multiblade": "rotor.multiblade",
    # rigid flap-lag blade: section loads, inflow, equilibrium and trim
    "section_loads": "aero.loads",
    "momentum_inflow": "aero.inflow",
    "FlapLagBlade": "rotor.flap_lag",
    "FlapLagFlight": "rotor.flap_lag",
    "flap_lag_from_case": "rotor.flap_lag_case",
    "equilibrium": "rotor.equilibrium",
    "EquilibriumResult": "rotor.equilibrium",
    "EquilibriumError": "rotor.equilibrium",
    "flap_lag_system": "rotor.equilibrium",
    "FlapLagFloquetResult": "rotor.flap_lag_analysis",
    # the elastic blade in flap, lag and torsion: its equilibrium
    "elastic_lag_equilibrium": "rotor.elastic_lag",
    "ElasticLagEquilibrium": "rotor.elastic_lag",
    # sweeps
    "stability_map": "maps.sweep",
    "MapResult": "maps.result",
    "eccentricity_check": "maps.eccentricity",
    "EccentricityCheck": "maps.eccentricity",
    "local_cluster": "maps.executors",
    # errors
    "FloquetBladeError": "errors",
    "InputError": "errors",
    "CaseError": "errors",
    "AccuracyWarning": "errors",
    "PlausibilityWarning": "errors",
}

__all__ = sorted(_EXPORTS) + ["__version__"]


def __getattr__(name: str) -> Any:
    try:
        module = _EXPORTS[name]
    except KeyError:
        raise AttributeError(f"module 'floquet_blade' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__


# Modules whose name is also the name of the function they export: import them now so that
# the package attribute is the function, not the submodule (a later ``import
# floquet_blade.engine.floquet`` does not rebind it).
from .engine.floquet import floquet  # noqa: E402
from .engine.frozen import frozen  # noqa: E402
