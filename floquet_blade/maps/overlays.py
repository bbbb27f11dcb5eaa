"""Published boundaries drawn over a stability map where their assumptions hold.

Deutsch's criterion (:func:`floquet_blade.rotor.coleman.deutsch_boundary`) over a map of a
rotor on its hub whose axes are the rotor speed ``omega`` and a damper coefficient
(``lag_damper.c``, ``c_x`` or ``c_y``). The physics stays in :mod:`floquet_blade.rotor`
(imported here only when a map asks for it)."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["deutsch_overlay"]


def deutsch_overlay(result, xn: str, yn: str, fixed: dict[str, Any]):
    """``(speed_axis, omega, coefficient, label)`` of Deutsch's curve on this map, or
    ``(None, None, None, why)`` when it does not apply (``why`` is ``None`` for maps that
    are not over a rotor speed and a damper).

    ``fixed`` holds the values of the map's other (fixed) axes at the drawn slice."""
    from ..rotor.coleman import _DEUTSCH_AXES, DEUTSCH_SOURCE, deutsch_boundary

    pair = {xn, yn}
    if "omega" not in pair or not pair & set(_DEUTSCH_AXES) or xn == yn:
        return None, None, None, None
    other = (pair - {"omega"}).pop()
    case = result.case() if result.inputs.get("case") else None
    if case is None or case.hub is None:
        return None, None, None, None
    if case.model.blade != "rigid":
        return None, None, None, ("Deutsch's criterion not drawn: its closed form is for "
                                  "rigid lag blades (m_b, S_b, I_b)")
    if getattr(case.model, "air_resonance", False):
        return None, None, None, ("Deutsch's criterion not drawn: it is ground resonance's "
                                  "(lag and hub only), not air resonance's")
    case = case.with_(**{k: v for k, v in fixed.items() if not isinstance(v, str)})
    omega = np.asarray(result.axes["omega"], dtype=float)
    try:
        coef = deutsch_boundary(case, omega, other)
    except Exception as exc:  # noqa: BLE001 - an anisotropic rotor or hub: say so
        return None, None, None, (f"Deutsch's criterion not drawn: it needs an isotropic "
                                  f"rotor and hub ({type(exc).__name__})")
    return "omega", omega, coef, f"Deutsch's criterion\n({DEUTSCH_SOURCE})"
