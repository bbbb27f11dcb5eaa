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
    "PeriodicSystem": "periodic",
    "floquet": "floquet",
    "floquet_batch": "floquet",
    "FloquetResult": "floquet",
    "METHODS": "floquet",
    "frozen": "frozen",
    "FrozenResult": "frozen",
    "simulate": "timedomain",
    "SimulationResult": "timedomain",
    "frozen_statespace": "interop",
    "monodromy_statespace": "interop",
    # model data and case files
    "Case": "blade",
    "Rotor": "blade",
    "BladeProperties": "blade",
    "Aero": "blade",
    "Flight": "blade",
    "ModelSettings": "blade",
    "load_case": "cases",
    "save_case": "cases",
    "case_from_dict": "cases",
    "case_to_dict": "cases",
    "bundled_cases": "cases",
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
    "aero_coefficients": "aero",
    "AeroCoefficients": "aero",
    "build_system": "model",
    "analyze": "model",
    "BladeFloquetResult": "model",
    "build_batch": "model",
    "BladeBatch": "model",
    "frozen_azimuth": "model",
    "FrozenAzimuth": "model",
    "frozen_quartic": "quartic",
    "FrozenQuartic": "quartic",
    "lock_number": "aero",
    # sweeps
    "stability_map": "sweep",
    "MapResult": "sweep",
    "eccentricity_check": "sweep",
    "EccentricityCheck": "sweep",
    "local_cluster": "sweep",
    # errors
    "FloquetBladeError": "errors",
    "InputError": "errors",
    "CaseError": "errors",
    "AccuracyWarning": "errors",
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
# floquet_blade.floquet`` does not rebind it).
from .floquet import floquet  # noqa: E402
from .frozen import frozen  # noqa: E402
