"""Numbers of docs/ground-resonance.md, "Mistuned elastic blades".

    python scripts/ground_resonance_mistuned.py     # about 2 minutes on 2 cores

Hammond's rotor with elastic lag blades (cases/hammond1974_elastic.toml) tuned and with one
blade mistuned: blade 4 five per cent heavier (``blades.4.mass_scale = 1.05``: every mass of
the blade), and blade 4 twenty per cent stiffer in the plane (``blades.4.EI_lag = 7.2e5``),
for Hammond's four damping cases: the unstable rotor-speed ranges and the least-damped
mode's real part (1/s), on 113 rotor speeds 4 .. 60 rad/s (Floquet at every speed for the
mistuned rotors). Also the isolated blades' lag frequencies at 21 rad/s.
"""

from __future__ import annotations

import numpy as np

import floquet_blade as fb
from floquet_blade.rotor.hub_elastic import elastic_lag_frequencies

VARIANTS = {
    "no damping": dict(c_x=0.0, c_y=0.0, **{"lag_damper.c": 0.0}),
    "all dampers": {},
    "blade 4's damper inoperative": {"blades.4.lag_damper.c": 0.0},
    "blade 2's damper inoperative": {"blades.2.lag_damper.c": 0.0},
    "lag dampers off, hub dampers on": {"lag_damper.c": 0.0},
}
MISTUNING = {
    "tuned": {},
    "blade 4 5 % heavier": {"blades.4.mass_scale": 1.05},
    "blade 4 20 % stiffer": {"blades.4.EI_lag": 7.2e5},
}


def _ranges(d) -> str:
    return ", ".join(f"{a:.2f} .. {b:.2f}" for a, b in d.unstable_ranges()) or "none"


def main() -> None:
    base = fb.load_case("hammond1974_elastic")
    for name, ch in MISTUNING.items():
        c = base.with_(**ch)
        nu = [elastic_lag_frequencies(c, k) for k in (1, 4)]
        print(f"{name}: blade 1 lag frequencies {nu[0][0]:.4f}, {nu[0][1]:.4f} /rev; "
              f"blade 4 {nu[1][0]:.4f}, {nu[1][1]:.4f} /rev at 21 rad/s")
    omega = np.linspace(4.0, 60.0, 113)
    print("| case | " + " | ".join(MISTUNING) + " |")
    print("|---|" + "---|" * len(MISTUNING))
    for label, ch in VARIANTS.items():
        row = []
        for mis in MISTUNING.values():
            d = fb.coleman(base.with_(**ch, **mis), omega)
            k = int(np.argmax(d.max_real))
            row.append(f"{_ranges(d)}; {d.max_real[k]:+.3f} at {omega[k]:.1f}")
        print(f"| {label} | " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
