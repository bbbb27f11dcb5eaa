"""Options shared by the sub-commands that analyse one flight condition of a case."""

from __future__ import annotations

import argparse


def add_flight_options(p: argparse.ArgumentParser) -> None:
    """``CASE``, ``--mu`` and ``--kappa`` (overrides of the case's flight condition)."""
    p.add_argument("case", metavar="CASE", help="case file (.toml) or the name of a bundled case")
    p.add_argument("--mu", type=float, default=None, help="advance ratio (default: the case's)")
    p.add_argument("--kappa", type=float, default=None,
                   help="moment arms, chords: x_ac = x_ea + 0.5 - kappa, x_cp_rev = x_ea + kappa "
                        "(default: the case's)")


def add_plot_options(p: argparse.ArgumentParser) -> None:
    """``--out DIR`` and ``--no-plot``."""
    p.add_argument("--out", default="floquet-blade-out", metavar="DIR",
                   help="output directory for the plot (default: %(default)s)")
    p.add_argument("--no-plot", action="store_true", help="do not write the plot")


def refuse_rigid(case, command: str) -> None:
    """A clear error for a command of the finite-element blade given a rigid-blade case."""
    if case.model.blade != "rigid":
        return
    from ..errors import CaseError

    where = ("floquet-blade coleman / map (the rotor on its hub)" if case.hub is not None
             else "floquet-blade floquet, trim or map (the rigid flap-lag blade)")
    raise CaseError("model.blade", "rigid", f"'{command}' analyses the finite-element blade; "
                    f"this rigid-blade case is analysed by {where}")


def save_plot(make_figure, out, filename: str, *, announce: bool = True):
    """Draw ``make_figure()`` off-screen (Agg), write it to ``out/filename`` (the folder is
    made if needed) at 120 dpi, close it and return the path (printed unless told not to)."""
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / filename
    fig = make_figure()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    if announce:
        print(f"wrote {path}")
    return path
