"""Calibrate the CH-34 blade case (``cases/ch34.toml``) and compare it with CR-2379.

The CH-34 (H-34, S-58) rotor-level data are published (NASA TN D-4632, in
``docs/reference-data.md``): R = 8.534 m, e = 0.3048 m, c = 0.4167 m, 4 blades,
flap inertia about the hinge 1714 kg m^2 and mass moment 313 kg m, which a uniform
m = 9.23 kg/m fits; CR-2379 uses Omega = 23.1 rad/s. The spanwise stiffnesses, the
torsional inertia distribution and the root springs are not published (CR-2379 Table 1 is
unreadable in our copy). They are fitted here, openly, to CR-2379's published results:

- first bending and first torsion frequencies (Table 2: 25.2 and 173.6 rad/s; weight 5),
  bending modes 2-4 (weight 1), torsion mode 2 (weight 0.5: the report's torsion set is
  that of a coarse mesh, see docs/structure.md);
- the Houbolt-Brooks critical eccentricities, 2 modes 0.089 m, 2 + 2 modes 0.057 m, FE
  model 0.050-0.061 m (aimed at the middle, 0.0555 m; weight 2 each, in log terms);
- a smoothness penalty on log I_theta.

Free parameters (all bounded to physical ranges): I_theta at 6 equally spaced stations,
a uniform GJ, EI at root / mid-span / tip (linear in between), the flap-hinge spring and
the pitch-link spring. The mass stays the published uniform 9.23 kg/m.

Usage::

    python scripts/calibrate_ch34.py            # fit, print the comparison tables
    python scripts/calibrate_ch34.py --write    # ... and write cases/ch34.toml
    python scripts/calibrate_ch34.py --check    # no fit: compare the existing cases/ch34.toml

Runs in about half a minute on one core.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from floquet_blade.case.data import Aero, BladeProperties, Case, Flight, ModelSettings, Rotor  # noqa: E402
from floquet_blade.structure import (coupled_frequencies_vs_x_theta, critical_eccentricity,  # noqa: E402
                                     modes)

# --- published data (NASA TN D-4632; CR-2379) -------------------------------------------
R, E, CHORD, MASS, OMEGA, BLADES = 8.534, 0.3048, 0.4167, 9.23, 23.1, 4
ROOT_CUTOUT = 1.366

# --- CR-2379 results ----------------------------------------------------------------------
TABLE2_BENDING = np.array([25.2, 72.4, 136.2, 210.8])
TABLE2_TORSION = np.array([173.6, 532.1, 934.9, 1350.0])
TABLE3 = np.array([  # x_theta (m), omega_B^2, omega_T^2 (rad^2/s^2), Houbolt-Brooks, 2 modes
    [0.0, 635.0, 30137], [0.020, 632.8, 31959], [0.041, 626.2, 38499], [0.050, 622.4, 47284],
    [0.060, 616.3, 59349], [0.069, 611.0, 83710], [0.077, 604.9, 146223], [0.083, 600.5, 289632],
    [0.104, 581.9, -71923], [0.124, 559.6, -31572], [0.145, 539.0, -18779], [0.187, 473.7, -9520]])
X_CRIT = {"2 modes (Eq. 18)": 0.089, "2 + 2 modes (Eq. 19)": 0.057, "FE model (Eq. 21)": (0.050, 0.061)}

I_STATIONS = np.linspace(E, R, 6)
EI_STATIONS = np.array([E, 0.5 * (E + R), R])
STATIONS = np.unique(np.concatenate([I_STATIONS, EI_STATIONS]))
ELEMENTS = 20


def build(p, elements: int = ELEMENTS) -> Case:
    """The case for log-parameters ``p = [log I_theta (6), log GJ, log EI (3), log k_beta, log k_theta]``."""
    I = np.exp(p[:6])
    GJ, EI, kb, kt = np.exp(p[6]), np.exp(p[7:10]), np.exp(p[10]), np.exp(p[11])
    return Case(
        name="ch34",
        rotor=Rotor(radius=R, hinge_offset=E, omega=OMEGA, root="hinged", flap_spring=float(kb),
                    pitch_spring=float(kt), blades=BLADES),
        blade=BladeProperties(mass=MASS, EI=tuple(np.interp(STATIONS, EI_STATIONS, EI)), GJ=float(GJ),
                              I_theta=tuple(np.interp(STATIONS, I_STATIONS, I)), chord=CHORD,
                              x_theta=0.0, r=tuple(STATIONS), root_cutout=ROOT_CUTOUT),
        aero=Aero(rho=1.225, lift_slope=5.73, kappa=0.5),
        flight=Flight(mu=0.22),
        model=ModelSettings(elements=elements, bending_modes=1, torsion_modes=1),
        calibrated=True,
    )


def measures(case: Case) -> dict:
    res = modes(case, 4, 4)
    kinds = np.array(res.kinds)
    return {
        "bending": res.frequencies[kinds == "bending"],
        "torsion": res.frequencies[kinds == "torsion"],
        "x2": critical_eccentricity(case, 1, 1),
        "x4": critical_eccentricity(case, 2, 2),
        "xfe": critical_eccentricity(case, None, None),
    }


def residuals(p) -> np.ndarray:
    m = measures(build(p))
    return np.concatenate([
        np.log(m["bending"] / TABLE2_BENDING) * [5, 1, 1, 1],
        np.log(m["torsion"][:2] / TABLE2_TORSION[:2]) * [5, 0.5],
        2 * np.log([m["x2"] / 0.089, m["x4"] / 0.057, m["xfe"] / 0.0555]),
        0.3 * np.diff(p[:6], 2),
    ])


def fit() -> np.ndarray:
    p0 = np.log([0.06] * 6 + [5e4] + [8.5e4] * 3 + [1e5, 1e5])
    lo = np.log([0.01] * 6 + [2e4] + [3e4] * 3 + [1e3, 3e3])
    hi = np.log([0.5] * 6 + [4e5] + [6e5] * 3 + [2e6, 3e6])
    sol = least_squares(residuals, p0, bounds=(lo, hi), diff_step=1e-4, max_nfev=600)
    return sol.x


def rounded(p, digits: int = 3) -> np.ndarray:
    """Round the physical values to ``digits`` significant figures (what the file stores)."""
    v = np.exp(p)
    return np.log([float(f"{x:.{digits}g}") for x in v])


def _fmt_tuple(vals) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in vals) + "]"


def toml_text(case: Case) -> str:
    b, ro = case.blade, case.rotor
    return f'''# CH-34 (H-34, S-58) main rotor blade -- CALIBRATED, not measured. SI units.
# Written by scripts/calibrate_ch34.py (rerun it to reproduce); see docs/structure.md.
name = "ch34"
units = "SI"
calibrated = true
notes = """
CALIBRATED CH-34 blade. Published (NASA TN D-4632): R = 28 ft, e = 1 ft, c = 16.4 in,
4 blades, root cutout 4.48 ft, flap inertia about the hinge 1714 kg m^2 and mass moment
313 kg m (uniform m = 9.23 kg/m fits both); Omega = 23.1 rad/s (CR-2379).
Not published (CR-2379 Table 1 unreadable): EI(r), GJ, I_theta(r), the flap-hinge spring
and the pitch-link spring. They are fitted by scripts/calibrate_ch34.py to CR-2379
Table 2 (first bending 25.2, first torsion 173.6 rad/s) and to the Houbolt-Brooks
critical eccentricities (0.089 m with 2 modes, 0.057 m with 2 + 2 modes, 0.050-0.061 m
for the FE model). The flap spring stands in for the root stiffness CR-2379's model must
have had (a blade hinged at 1 ft alone cannot reach 25.2 rad/s); it is a calibration
device, not a part of the articulated CH-34 hub. x_theta = 0 and kappa = 0.5 are the
JA operating point (mu = 0.22); change them per study.
"""

[rotor]
radius = {ro.radius}            # m
hinge_offset = {ro.hinge_offset}      # m, flap hinge
omega = {ro.omega}              # rad/s
root = "hinged"
flap_spring = {ro.flap_spring:.6g}      # N m/rad, calibrated
flap_damper = 0.0        # N m s/rad
pitch_spring = {ro.pitch_spring:.6g}     # N m/rad, calibrated (pitch link stiffness x arm^2)
blades = {ro.blades}

[blade]
r = {_fmt_tuple(b.r)}   # m, stations
mass = {b.mass}              # kg/m, uniform (fits TN D-4632 I_b and mass moment)
EI = {_fmt_tuple(b.EI)}   # N m^2, calibrated
GJ = {b.GJ:.6g}               # N m^2, calibrated
I_theta = {_fmt_tuple(b.I_theta)}   # kg m, calibrated
chord = {b.chord}           # m
x_theta = 0.0             # m, centre of mass ahead of the elastic axis
root_cutout = {b.root_cutout}      # m

[aero]
rho = 1.225             # kg/m^3
lift_slope = 5.73       # 1/rad
kappa = 0.5             # chords: forward AC on the EA (x_ea = 0.25, the default), reversed CP at 0.75

[flight]
mu = 0.22

[model]
formulation = "houbolt-brooks"
elements = {case.model.elements}
bending_modes = {case.model.bending_modes}
torsion_modes = {case.model.torsion_modes}
basis = "uncoupled"
damping_ratio = 0.0
'''


def report(case: Case) -> str:
    """Markdown tables: Table 2, the critical eccentricities and Table 3, side by side."""
    m = measures(case)
    out = ["Table 2, uncoupled frequencies (rad/s), Omega = 23.1 rad/s:", "",
           "| mode | bending CR-2379 | bending here | diff | torsion CR-2379 | torsion here | diff |",
           "|---|---|---|---|---|---|---|"]
    for i in range(4):
        b, t = m["bending"][i], m["torsion"][i]
        out.append(f"| {i + 1} | {TABLE2_BENDING[i]:.1f} | {b:.1f} | {100 * (b / TABLE2_BENDING[i] - 1):+.1f} % "
                   f"| {TABLE2_TORSION[i]:.1f} | {t:.1f} | {100 * (t / TABLE2_TORSION[i] - 1):+.1f} % |")
    out += ["", "Houbolt-Brooks critical eccentricity (m):", "",
            "| model | CR-2379 | here | diff |", "|---|---|---|---|"]
    for (label, ref), val in zip(X_CRIT.items(), (m["x2"], m["x4"], m["xfe"])):
        if isinstance(ref, tuple):
            inside = "inside" if ref[0] <= val <= ref[1] else "OUTSIDE"
            out.append(f"| {label} | {ref[0]:.3f} to {ref[1]:.3f} | {val:.4f} | {inside} |")
        else:
            out.append(f"| {label} | {ref:.3f} | {val:.4f} | {100 * (val / ref - 1):+.1f} % |")
    x = TABLE3[:, 0]
    hb = coupled_frequencies_vs_x_theta(case, x, "houbolt-brooks").omega_squared
    so = coupled_frequencies_vs_x_theta(case, x, "second-order").omega_squared
    out += ["", f"Table 3, 2-mode coupled omega^2 (rad^2/s^2) versus uniform x_theta; here "
            f"x_crit(2 modes) = {m['x2']:.4f} m:", "",
            "| x_theta (m) | B CR-2379 (HB) | B here HB | B here 2nd order | T CR-2379 (HB) | T here HB | T here 2nd order |",
            "|---|---|---|---|---|---|---|"]
    for i, (xv, b, t) in enumerate(TABLE3):
        out.append(f"| {xv:.3f} | {b:.1f} | {hb[i, 0]:.1f} | {so[i, 0]:.1f} | {t:.0f} | {hb[i, 1]:.0f} | {so[i, 1]:.0f} |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="write cases/ch34.toml")
    ap.add_argument("--check", action="store_true", help="compare the existing cases/ch34.toml, no fit")
    args = ap.parse_args(argv)
    path = ROOT / "cases" / "ch34.toml"
    if args.check:
        from floquet_blade.case.files import load_case

        case = load_case(path)
    else:
        p = rounded(fit())
        case = build(p)
        v = np.exp(p)
        print(f"I_theta at {np.round(I_STATIONS, 4).tolist()} m: {v[:6].tolist()} kg m")
        print(f"GJ = {v[6]:g} N m^2; EI at {np.round(EI_STATIONS, 4).tolist()} m: {v[7:10].tolist()} N m^2")
        print(f"flap spring = {v[10]:g} N m/rad; pitch spring = {v[11]:g} N m/rad\n")
        if args.write:
            path.write_text(toml_text(case))
            print(f"wrote {path}\n")
    print(report(case))
    return 0


if __name__ == "__main__":
    sys.exit(main())
