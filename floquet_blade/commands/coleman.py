"""``floquet-blade coleman``: the Coleman diagram of a rotor on its hub (ground resonance).

Examples of use::

    floquet-blade coleman cases/hammond1974.toml --omega 5:60:111
    floquet-blade coleman hammond1974 --omega 5:60:56 --set blades.4.lag_damper.c=0

Prints the least-damped mode and the largest real part at each rotor speed and the
unstable rotor-speed ranges; writes ``<name>-coleman.png`` (fixed-frame frequencies and
decay rates versus rotor speed) and ``<name>-coleman.csv`` into ``--out``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ._common import add_plot_options, save_plot


def register(subparsers) -> argparse.ArgumentParser:
    p = subparsers.add_parser(
        "coleman", help="Coleman diagram of a rotor on its hub (ground resonance)",
        description="Fixed-frame modes (multiblade coordinates; Floquet when the rotor is "
                    "not isotropic) of CASE at each rotor speed, and the unstable ranges.")
    p.add_argument("case", metavar="CASE", help="case file (.toml) or the name of a bundled case")
    p.add_argument("--omega", default=None, metavar="SPEC",
                   help="rotor speeds (rad/s): start:stop:count or a list (default: 0.25 to "
                        "3 times the case's rotor.omega, 56 speeds)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="change a case parameter first, e.g. blades.4.lag_damper.c=0")
    add_plot_options(p)
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    from ..case.files import load_case
    from ..errors import InputError
    from ..maps.sweep import parse_grid
    from ..rotor.coleman import coleman

    case = load_case(args.case)
    changes = {}
    for item in args.set:
        if "=" not in item:
            raise InputError("--set", item, "KEY=VALUE, e.g. blades.4.lag_damper.c=0")
        k, v = item.split("=", 1)
        try:
            changes[k.strip()] = float(v)
        except ValueError:
            changes[k.strip()] = v.strip()
    if changes:
        case = case.with_(**changes)
    if args.omega is None:  # the map command's default rotor speeds (relative to the case)
        from .map import rotor_default_grid

        args.omega = rotor_default_grid(case)["omega"]
    omega = parse_grid(args.omega, "--omega")
    diagram = coleman(case, omega)
    print(diagram.table())
    if not args.no_plot:
        out = Path(args.out)
        path = save_plot(diagram.plot, out, f"{case.name}-coleman.png", announce=False)
        rows = ["omega_rad_s,mode,frequency_rad_s,re_s_per_s,damping_ratio,hub_share"]
        for w, r in zip(diagram.omega, diagram.results):
            for m in r.modes:
                rows.append(f"{w:.8g},{m.name},{m.frequency:.8g},{m.decay:.8g},"
                            f"{m.damping_ratio:.6g},{m.hub:.4f}")
        csv = out / f"{case.name}-coleman.csv"
        csv.write_text("\n".join(rows) + "\n")
        print(f"wrote {path}\nwrote {csv}")
    return 0
