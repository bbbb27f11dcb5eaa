"""``floquet-blade trim``: equilibrium and trim of a case's blade as a rigid flap-lag blade.

Examples of use::

    floquet-blade trim uniform --nu-zeta 0.3 --C_T 0.005
    floquet-blade trim cases/ch34.toml --mu 0.3 --C_T 0.006 --zero-flapping --out plots/

Prints the controls ``theta_0, theta_1c, theta_1s``, the inflow ``lambda``, the flap and
lag harmonics, the thrust and the convergence record (iterations, residuals); writes
``<name>-trim-mu<mu>.png`` (flap and lag over the azimuth) into ``--out``.

The blade's rigid flap-lag data come from ``[blade] m_b, S_b, I_b`` for a rigid-blade case
(``[model] blade = "rigid"``, e.g. ``cases/articulated.toml``, with its lag damper), else
from its mass distribution: Lock number ``gamma = rho a c R^4 / I_b``, flap frequency
``nu_beta^2 = 1 + e S_b / I_b + k_beta / (I_b Omega^2)`` (hinged root), lag frequency from
``--nu-zeta`` or, without it, ``nu_zeta^2 = e S_b / I_b`` (coincident hinges, no lag
spring); see ``floquet_blade.rotor.flap_lag_case``.

An elastic case with lag modes (``[model] lag_modes >= 1``) is trimmed as the elastic blade
in flap, lag and torsion (``fb.elastic_lag_equilibrium``: collective and momentum inflow
for ``C_T``, the structure rebuilt at each collective); it prints the trimmed collective,
the inflow, the steady coordinates and the trim record, and plots the tip's flap, lag and
twist over the azimuth. ``--zero-flapping``, ``--nu-zeta`` and ``--coupling`` belong to the
rigid blade and are refused there; ``--floquet`` analyses the trimmed operating point.
"""

from __future__ import annotations

import argparse

from ..errors import InputError
from ._common import add_plot_options, save_plot


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``trim`` sub-command to the ``floquet-blade`` parser."""
    p = subparsers.add_parser(
        "trim", help="equilibrium and trim of the blade in flap and lag",
        description="Equilibrium of the case's blade as a rigid flap-lag blade (hover: "
                    "constant, Newton; forward flight: periodic, harmonic balance), with a "
                    "thrust trim on C_T (collective and uniform momentum inflow) and "
                    "optionally zero first-harmonic flapping (cyclic).")
    p.add_argument("case", metavar="CASE", help="case file (.toml) or the name of a bundled case")
    p.add_argument("--mu", type=float, default=None, help="advance ratio (default: the case's)")
    p.add_argument("--C_T", "--ct", dest="C_T", type=float, default=None,
                   help="thrust coefficient to trim to (default: the case's flight.C_T)")
    p.add_argument("--inflow", type=float, default=None,
                   help="uniform inflow ratio lambda (default: the case's flight.inflow)")
    p.add_argument("--theta-0", dest="theta_0", type=float, default=None,
                   help="collective (rad): the first guess with C_T, the pitch without")
    p.add_argument("--zero-flapping", action="store_true",
                   help="trim the cyclic to zero first-harmonic flapping (wind-tunnel trim)")
    p.add_argument("--nu-zeta", dest="nu_zeta", type=float, default=None,
                   help="lag frequency per rev (default: from the hinge offset and lag spring)")
    p.add_argument("--coupling", type=float, default=0.0,
                   help="Ormiston-Hodges elastic coupling R in [0, 1] (default 0)")
    p.add_argument("--c-d0", dest="c_d0", type=float, default=None,
                   help="profile drag coefficient (default: the case's aero.c_d0)")
    p.add_argument("--floquet", action="store_true",
                   help="also print the Floquet exponents of the perturbation about it")
    add_plot_options(p)
    p.set_defaults(func=run)
    return p


def run(args: argparse.Namespace) -> int:
    from ..case.files import load_case
    from ..rotor.equilibrium import equilibrium

    case = load_case(args.case)
    changes = {}
    if args.mu is not None:
        changes["mu"] = args.mu
    if args.theta_0 is not None:
        changes["theta_0"] = args.theta_0
    if args.c_d0 is not None:
        changes["c_d0"] = args.c_d0
    if args.C_T is not None and args.inflow is not None:
        raise InputError("--C_T", args.C_T, f"give at most one of --C_T and --inflow "
                         f"(--inflow = {args.inflow!r})")
    if args.C_T is not None:
        changes.update(C_T=args.C_T, inflow=None)
    if args.inflow is not None:
        changes.update(inflow=args.inflow, C_T=None)
    if changes:
        case = case.with_(**changes)
    if case.model.blade != "rigid" and case.model.lag_modes >= 1:
        return _run_elastic(case, args)
    eq = equilibrium(case, zero_flapping=args.zero_flapping, nu_zeta=args.nu_zeta,
                     coupling=args.coupling)
    b = eq.blade
    print(f"rigid flap-lag blade of {case.name}: gamma = {b.gamma:.4g}, nu_beta = "
          f"{b.nu_beta:.4f}, nu_zeta = {b.nu_zeta:.4f}, R = {b.coupling:g}, sigma = "
          f"{b.solidity:.4g}, a = {b.lift_slope:g}, c_d0 = {b.c_d0:g}")
    print(eq.summary())
    if args.floquet:
        res = eq.floquet(warn=False)
        print(res.summary())
    if not args.no_plot:
        save_plot(eq.plot, args.out, f"{case.name}-trim-mu{eq.flight.mu:g}.png")
    return 0


def _run_elastic(case, args: argparse.Namespace) -> int:
    """The elastic blade with lag modes: ``fb.elastic_lag_equilibrium`` (module notes)."""
    from ..rotor.elastic_lag import elastic_lag_equilibrium

    for flag, value, bad in (("--zero-flapping", args.zero_flapping, args.zero_flapping),
                             ("--nu-zeta", args.nu_zeta, args.nu_zeta is not None),
                             ("--coupling", args.coupling, args.coupling != 0.0)):
        if bad:
            raise InputError(flag, value, "not available for the elastic blade with lag modes "
                             f"(model.lag_modes = {case.model.lag_modes}): its trim is on "
                             "C_T with the collective; the lag frequency and coupling come "
                             "from its structure")
    eq = elastic_lag_equilibrium(case)
    print(eq.table())
    if args.floquet:
        from ..rotor.analysis import analyze

        print(analyze(eq.operating_case).table())
    if not args.no_plot:
        save_plot(eq.plot, args.out, f"{case.name}-trim-mu{case.mu:g}.png")
    return 0
