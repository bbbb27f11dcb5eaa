"""Figures and numbers of docs/ground-resonance.md, "Air resonance": the bundled
soft-inplane model rotor on a body free in roll and pitch (cases/air_resonance.toml).

    python scripts/air_resonance_figures.py      # writes docs/air-resonance*.png (~1 min)

Prints the regressive lag mode's decay rate versus rotor speed in hover (collective 0 and
0.1 rad), with the body held (the isolated blade) and in forward flight (mu = 0.2), and
the unstable rotor-speed ranges.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import floquet_blade as fb  # noqa: E402

DOCS = Path(__file__).resolve().parents[1] / "docs"


def held(case, scale=1e7):
    """The body held: its inertias, springs and dampers times ``scale``."""
    h = case.hub
    return case.with_(**{f"hub.{k}": getattr(h, k) * scale for k in
                         ("m_x", "m_y", "k_x", "k_y", "c_x", "c_y", "I_roll", "I_pitch",
                          "k_roll", "k_pitch")})


def regressive_lag(case, omega):
    out = []
    for w in omega:
        r = fb.multiblade(case, omega=float(w))
        m = [m for m in r.modes if m.name == "regressive lag"]
        out.append((m[0].decay, m[0].frequency, m[0].shares.get("roll", 0.0))
                   if m else (np.nan, np.nan, np.nan))
    return np.array(out)


def main() -> None:
    base = fb.load_case("air_resonance")
    omega = np.linspace(40.0, 100.0, 61)
    d = fb.coleman(base, omega)
    fig = d.plot()
    fig.axes[0].set_ylim(0.0, 220.0)           # the stiff gimbal translations (~746 rad/s) off
    fig.axes[1].set_ylim(-8.0, 1.0)            # the heavily damped flap modes off
    fig.savefig(DOCS / "air-resonance-coleman.png", dpi=110)
    plt.close(fig)
    print("hover, theta_0 = 0: unstable " + (", ".join(f"{a:.2f} .. {b:.2f}" for a, b in
                                                     d.unstable_ranges()) or "nowhere"))
    cases = {
        "hover, theta_0 = 0": base,
        "hover, theta_0 = 0.1 rad": base.with_(theta_0=0.1),
        "body held (isolated blade), theta_0 = 0": held(base),
        "forward flight mu = 0.2, theta_0 = 0.1 rad": base.with_(mu=0.2, theta_0=0.1),
    }
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for i, (label, case) in enumerate(cases.items()):
        om = omega if "forward" not in label else omega[::3]
        r = regressive_lag(case, om)
        j = int(np.nanargmax(r[:, 0]))
        unst = om[r[:, 0] > 0]
        print(f"{label}: regressive lag least damped {r[j, 0]:+.4f} 1/s at {om[j]:.1f} rad/s "
              f"(frequency {r[j, 1]:.2f} rad/s, roll share {r[j, 2]:.2f}); Re s > 0 at "
              + (f"{unst.min():.1f} .. {unst.max():.1f} rad/s" if unst.size else "no speed"))
        ax.plot(om, r[:, 0], ".-" if "forward" in label else "-", color=f"C{i}", label=label)
    roll = [m.frequency for m in fb.multiblade(base).modes if m.name == "roll"][0]
    ax.axhline(0.0, color="k", lw=0.7)
    ax.set_xlabel("rotor speed Omega (rad/s)")
    ax.set_ylabel("regressive lag Re s (1/s)")
    ax.set_title("air resonance: regressive lag damping (cases/air_resonance.toml)")
    ax.legend(fontsize="small")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(DOCS / "air-resonance.png", dpi=110)
    print(f"body roll mode at the nominal 75.4 rad/s: {roll:.2f} rad/s")


if __name__ == "__main__":
    main()
