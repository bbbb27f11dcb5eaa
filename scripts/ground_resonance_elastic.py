"""Figures and numbers of docs/ground-resonance.md, "Elastic blades on the hub".

    python scripts/ground_resonance_elastic.py   # writes docs/ground-resonance-elastic*.png

Hammond's rotor with elastic lag blades (cases/hammond1974_elastic.toml, two lag modes per
blade) beside the rigid-blade rotor (cases/hammond1974.toml): the unstable rotor-speed
ranges and the largest real part of Hammond's four damping cases, the same with a blade ten
times softer in the plane, and the Coleman diagram of the elastic rotor with blade 4's
damper inoperative.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import floquet_blade as fb  # noqa: E402
from floquet_blade.rotor.hub import lag_frequency  # noqa: E402
from floquet_blade.rotor.hub_elastic import elastic_lag_frequencies  # noqa: E402

DOCS = Path(__file__).resolve().parents[1] / "docs"

VARIANTS = {
    "no damping": dict(c_x=0.0, c_y=0.0, **{"lag_damper.c": 0.0}),
    "all dampers": {},
    "blade 4's damper inoperative": {"blades.4.lag_damper.c": 0.0},
    "lag dampers off, hub dampers on": {"lag_damper.c": 0.0},
}


def _ranges(d) -> str:
    return ", ".join(f"{a:.2f} .. {b:.2f}" for a, b in d.unstable_ranges()) or "none"


def main() -> None:
    rigid = fb.load_case("hammond1974")
    elastic = fb.load_case("hammond1974_elastic")
    soft = elastic.with_(**{"blade.EI_lag": 6.0e4})
    omega = np.linspace(4.0, 60.0, 113)
    for name, c in (("elastic", elastic), ("soft (EI_lag = 6e4)", soft)):
        nus = [lag_frequency(c.with_(omega=w)) for w in (10.0, 21.0, 40.0)]
        print(f"{name}: first lag frequency " + ", ".join(f"{x:.4f}" for x in nus)
              + " /rev at 10, 21, 40 rad/s; second "
              f"{elastic_lag_frequencies(c)[1]:.3f} /rev at 21 rad/s")
    print(f"rigid: nu_zeta = {lag_frequency(rigid):.4f} /rev")
    print("| case | rigid blades | elastic blades | elastic, EI_lag / 10 |")
    print("|---|---|---|---|")
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for i, (label, ch) in enumerate(VARIANTS.items()):
        row = []
        for j, (base, style) in enumerate(((rigid, ":"), (elastic, "-"), (soft, "--"))):
            d = fb.coleman(base.with_(**ch), omega)
            k = int(np.argmax(d.max_real))
            row.append(f"{_ranges(d)}; {d.max_real[k]:+.3f} at {omega[k]:.1f}")
            if label != "no damping":
                ax.plot(omega, d.max_real, style, color=f"C{i}",
                        label=f"{label} ({['rigid', 'elastic', 'EI_lag / 10'][j]})")
        print(f"| {label} | " + " | ".join(row) + " |")
    ax.axhline(0.0, color="k", lw=0.7)
    ax.set_xlabel("rotor speed Omega (rad/s)")
    ax.set_ylabel("largest real part (1/s)")
    ax.set_title("Hammond's rotor: rigid against elastic lag blades")
    ax.legend(fontsize="x-small", ncol=1)
    ax.set_ylim(-1.5, 1.5)
    fig.tight_layout()
    fig.savefig(DOCS / "ground-resonance-elastic.png", dpi=110)
    plt.close(fig)
    # a soft in-plane hingeless variant: cantilever root (no hinge angle: no lag damper),
    # structural damping as the blades' only lag damping
    hl = elastic.with_(**{"rotor.root": "cantilever", "blade.EI_lag": 1.5e5,
                          "lag_damper.c": 0.0})
    nus = [lag_frequency(hl.with_(omega=w)) for w in (15.0, 21.0, 30.0, 45.0)]
    print("hingeless, EI_lag = 1.5e5: first lag frequency " + ", ".join(f"{x:.3f}" for x in nus)
          + " /rev at 15, 21, 30, 45 rad/s")
    for label, ch in (("undamped", dict(c_x=0.0, c_y=0.0)), ("hub dampers only", {}),
                      ("hub dampers and 2 % structural damping", {"model.damping_ratio": 0.02}),
                      ("2 % structural damping, no hub dampers",
                       dict(c_x=0.0, c_y=0.0, **{"model.damping_ratio": 0.02}))):
        d = fb.coleman(hl.with_(**ch), omega)
        k = int(np.argmax(d.max_real))
        print(f"| hingeless, {label} | {_ranges(d)}; {d.max_real[k]:+.3f} at {omega[k]:.1f} |")
    d = fb.coleman(elastic.with_(**VARIANTS["blade 4's damper inoperative"]), omega[::2])
    fig = d.plot()
    fig.savefig(DOCS / "ground-resonance-elastic-coleman.png", dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()
