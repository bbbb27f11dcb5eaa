"""``floquet-blade map``: a stability map of a case over a grid of parameters.

Examples of use (see ``docs/maps.md``)::

    floquet-blade map cases/ch34.toml                                # default grid
    floquet-blade map cases/ch34.toml --mu 0:1.2:61 --kappa 0.3:0.7:41 --out maps/
    floquet-blade map uniform --x_theta 0:0.1:21 --axis formulation=houbolt-brooks,second-order
    floquet-blade map cases/ch34.toml --dask                         # local Dask cluster
    floquet-blade map cases/ch34.toml --dask tcp://10.0.0.5:8786     # running scheduler
    floquet-blade map --resume --out maps/                           # finish the last sweep

Writes ``<name>-map.nc`` (netCDF, :meth:`MapResult.load`), ``<name>-map.png`` and
``<name>-map.csv`` into ``--out``; finished batches are checkpointed in
``<out>/checkpoints`` as they arrive, and a rerun of the same sweep resumes from them.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..maps.grid import MAP_RTOL

#: the grid used when no axis is given: coarse enough for well under a minute on 2 cores
DEFAULT_GRID = {"mu": "0:1.2:25", "kappa": "0.4:0.7:13"}
#: the default grid of a rotor on its hub (ground resonance), relative to the case: the
#: rotor speed from a quarter to three times rotor.omega, the lag dampers' c from 0 to
#: twice the case's (no damper axis when the case has no viscous or hydraulic damper);
#: for Hammond's rotor (21 rad/s, c = 4067.5) about 5:63:56 and 0:8135:9
ROTOR_DEFAULT_GRID = {"omega": (0.25, 3.0, 56), "lag_damper.c": (0.0, 2.0, 9)}
ROTOR_DEFAULT_TEXT = ("omega {0[0]:g} to {0[1]:g} times rotor.omega ({0[2]} values), "
                      "lag_damper.c {1[0]:g} to {1[1]:g} times the case's ({1[2]} values)"
                      ).format(*ROTOR_DEFAULT_GRID.values())


def _viscous_damper(case) -> bool:
    """Whether the case's lag damper has a ``c`` to sweep (viscous or hydraulic)."""
    d = case.rotor.lag_damper
    return d is not None and d.model in ("viscous", "hydraulic")


def rotor_default_grid(case) -> dict[str, str]:
    """The default grid SPECs of a rotor case (:data:`ROTOR_DEFAULT_GRID`)."""
    om = case.rotor.omega
    if not (om is not None and om > 0):
        raise InputError("rotor.omega", om, "> 0 for the default rotor speeds (0.25 to 3 "
                         "times it), or give the speeds: --omega SPEC")
    a, b, n = ROTOR_DEFAULT_GRID["omega"]
    grid_ = {"omega": f"{a * om:.6g}:{b * om:.6g}:{n}"}
    c = case.rotor.lag_damper.c if _viscous_damper(case) else 0.0
    if c and c > 0:
        a, b, n = ROTOR_DEFAULT_GRID["lag_damper.c"]
        grid_["lag_damper.c"] = f"{a * c:.6g}:{b * c:.6g}:{n}"
    return grid_
#: the default grid of an isolated rigid flap-lag blade: advance ratio x lag damper
FLAP_LAG_DEFAULT_GRID = {"mu": "0:0.4:5", "rotor.lag_damper.c": "1000:5000:3"}
#: axes with an option of their own (any other case parameter: --axis NAME=SPEC)
NAMED_AXES = ("mu", "kappa", "x_theta", "omega", "lift_slope", "pitch_spring")

_STRING_AXES = {"formulation", "basis", "root"}


class _AxisAction(argparse.Action):
    """Collects sweep axes in the order given on the command line."""

    def __call__(self, parser, namespace, values, option_string=None):
        axes = list(getattr(namespace, "axes", None) or [])
        if self.dest == "axis":
            if "=" not in values:  # reported by run(), as an InputError naming --axis
                axes.append((None, values, "--axis"))
            else:
                name, spec = values.split("=", 1)
                axes.append((name.strip(), spec, "--axis " + name.strip()))
        else:
            axes.append((self.dest, values, option_string))
        namespace.axes = axes


def register(subparsers) -> argparse.ArgumentParser:
    """Add the ``map`` sub-command to the ``floquet-blade`` parser."""
    p = subparsers.add_parser(
        "map", help="stability map over a grid of parameters (mu, kappa, x_theta, ...)",
        description="Floquet stability of CASE at every point of a grid. A grid SPEC is "
                    "start:stop:count (count values, ends included), a comma-separated "
                    "list, or one value. With no axis the default grid is "
                    + ", ".join(f"--{k} {v}" for k, v in DEFAULT_GRID.items())
                    + " (kappa sets the aerodynamic centres about the elastic axis: "
                      "x_ac = x_ea + 0.5 - kappa, x_cp_rev = x_ea + kappa; for a rotor on its "
                      "hub, [model] blade = 'rigid' with a [hub]: "
                    + ROTOR_DEFAULT_TEXT
                    + "; for an isolated rigid flap-lag blade: "
                    + ", ".join(f"{k} {v}" for k, v in FLAP_LAG_DEFAULT_GRID.items()) + ").",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("case", nargs="?", metavar="CASE",
                   help="case file (.toml) or the name of a bundled case")
    for name in NAMED_AXES:
        flags = [f"--{name}"] + ([f"--{name.replace('_', '-')}"] if "_" in name else [])
        p.add_argument(*flags, dest=name, action=_AxisAction, metavar="SPEC",
                       help=f"sweep {name}")
    p.add_argument("--axis", dest="axis", action=_AxisAction, metavar="NAME=SPEC",
                   help="sweep any case parameter, flat or dotted (blade.GJ=8e4:1.2e5:5; "
                        "string values for formulation/basis/root: a,b)")
    ex = p.add_mutually_exclusive_group()
    ex.add_argument("--dask", nargs="?", const="dask", metavar="ADDRESS", default=None,
                    help="run on Dask: a local cluster, or the scheduler at ADDRESS "
                         "(start one with `dask scheduler` and `dask worker ADDRESS`)")
    ex.add_argument("--processes", type=int, metavar="N", default=None,
                    help="run on N local processes (the default: one per CPU)")
    ex.add_argument("--threads", type=int, metavar="N", default=None,
                    help="run in this process on N threads (1: serial, one batch after the "
                         "other)")
    p.add_argument("--workers", type=int, metavar="N", default=None,
                   help="workers of the local Dask cluster (default: CPU count)")
    p.add_argument("--out", default="floquet-blade-out", metavar="DIR",
                   help="output directory (default: %(default)s)")
    p.add_argument("--resume", action="store_true",
                   help="finish the sweep last started in --out (CASE and grid may be omitted)")
    p.add_argument("--restart", action="store_true",
                   help="ignore finished points in the checkpoint and recompute them")
    p.add_argument("--batch-size", type=int, default=128, metavar="N",
                   help="points per batch (memory is bounded by it; default %(default)s)")
    p.add_argument("--steps", type=int, default=None, metavar="N",
                   help="integration steps per revolution (default: refined to tolerance)")
    p.add_argument("--method", default=None,
                   help="Floquet integration method (default: the library's, magnus6)")
    p.add_argument("--rtol", type=float, default=None, metavar="TOL",
                   help="accuracy of the multipliers when --steps is not given "
                        f"(default {MAP_RTOL:g})")
    p.add_argument("--quantity", default="spectral_radius",
                   choices=("spectral_radius", "max_real_exponent"), help="colour of the PNG")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    # grid specs may start with a minus sign (--x_theta -0.02:0.02:5): read them as values,
    # not as options (argparse by default only takes plain numbers such as -0.02 for values)
    p._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?([:,].*)?$")
    p.set_defaults(func=run, axes=None)
    return p


def _parse_axis(name: str, spec: str, option: str):
    from ..maps.grid import parse_grid

    if name.split(".")[-1] in _STRING_AXES:
        values = [v.strip() for v in spec.split(",")]
        if not all(values):
            raise InputError(option, spec, "a comma-separated list of names")
        return values
    return parse_grid(spec, option)


def _eccentricity_map(result):
    """The map without its single-valued axes if it runs over ``x_theta`` and both
    formulations (drawn then as the Houbolt-Brooks check), else None."""
    import dataclasses

    keep = [n for n, v in result.axes.items() if len(v) > 1]
    if set(keep) != {"x_theta", "formulation"}:
        return None
    if {str(f) for f in result.axes["formulation"]} != {"houbolt-brooks", "second-order"}:
        return None
    shape = tuple(len(result.axes[n]) for n in keep)
    arrays = {k: getattr(result, k).reshape(shape) for k in (
        "spectral_radius", "max_real_exponent", "frequency", "kind", "torsion_share",
        "frozen_max_real", "status", "error")}
    mult = result.multipliers.reshape(shape + result.multipliers.shape[-1:])
    steps = result.steps.reshape(shape) if result.steps is not None else None
    return dataclasses.replace(result, axes={n: result.axes[n] for n in keep},
                               multipliers=mult, steps=steps, **arrays)


def run(args: argparse.Namespace) -> int:
    from ..maps import store as map_store

    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError("--out", str(out), "a directory (this is a file)")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError("--out", str(out), f"a writable directory ({exc})") from None
    # one map command at a time in an output directory: the files and the checkpoints
    with map_store.DirectoryLock(out, "--out"):
        map_store.remove_stale(out)  # what a killed write left (.partial)
        return _run(args, out)


def _run(args: argparse.Namespace, out: Path) -> int:
    from ..maps import eccentricity, executors, grid, result as map_result, store as map_store, sweep
    from ..case.files import load_case

    store = out / "checkpoints"
    options = {"method": args.method, "steps": args.steps, "rtol": args.rtol}
    if args.resume and args.case is None:
        if args.axes:
            raise InputError("--resume", "grid options without CASE",
                             "either CASE with its grid, or --resume alone to finish the "
                             "sweep last started in --out")
        inputs = map_store.latest_inputs(store)
        if "case" not in inputs:
            raise InputError("--resume", str(store), "a checkpoint of a case sweep")
        case = grid._case_from_dict(inputs["case"])
        axes = {k: np.asarray(v) for k, v in inputs["axes"]}
        saved = inputs.get("options", {})
        options = {"method": saved.get("method"), "steps": saved.get("steps"),
                   "rtol": saved.get("rtol"), "frozen_samples": saved.get("frozen_samples"),
                   "floquet_options": saved.get("floquet_options") or None}
    else:
        if args.case is None:
            raise InputError("CASE", None, "a case file or bundled case name (or --resume "
                             "to finish the last sweep in --out)")
        case = load_case(args.case)
        # the default grid (on a case with a spanwise blade.x_ea kappa sets the arms about
        # x_ea(r), so it is swept too)
        default = [(k, v, f"--{k}") for k, v in DEFAULT_GRID.items()]
        if case.hub is not None:  # a rotor on its hub (rigid or elastic blades)
            default = [(k, v, f"--{k}") for k, v in rotor_default_grid(case).items()]
        elif case.model.blade == "rigid":  # the isolated rigid flap-lag blade
            grid_ = dict(FLAP_LAG_DEFAULT_GRID)
            if not _viscous_damper(case):
                grid_.pop("rotor.lag_damper.c")
            default = [(k, v, f"--{k}") for k, v in grid_.items()]
        given = args.axes or default
        axes = {}
        for name, spec, option in given:
            if not name:
                raise InputError(option, spec, "NAME=SPEC, e.g. --axis blade.GJ=8e4:1.2e5:5")
            if name in axes:
                raise InputError(option, spec, f"{name} is already an axis; give each axis once")
            type(case).owner(name)  # an unknown parameter is refused before any work
            axes[name] = _parse_axis(name, spec, option)
    for k, v in (("--batch-size", args.batch_size), ("--processes", args.processes),
                 ("--threads", args.threads),
                 ("--workers", args.workers), ("--steps", args.steps)):
        if v is not None and v < 1:
            raise InputError(k, v, "a positive integer")
    executor, workers = None, args.workers
    if args.dask is not None:
        executor = args.dask
    elif args.processes is not None:
        executor, workers = "processes", args.processes
    elif args.threads is not None:  # in this process (--threads 1: one batch after the other)
        executor, workers = None, args.threads
    else:  # every core, on local processes: 7-8 % faster than the library's in-process
        # threads on 2 cores (16.0 s against 17.3 s for the 101 x 101 CH-34 map, docs/maps.md)
        ncpu = executors.usable_cpus()
        executor, workers = ("processes", ncpu) if ncpu > 1 else (None, 1)
    stem = out / f"{case.name}-map"
    for suffix in (".nc", ".csv", ".png"):  # before the work, not after it
        if stem.with_suffix(suffix).is_dir():
            raise InputError("--out", str(out), f"a folder where {stem.name}{suffix} can be "
                             f"written: {stem.with_suffix(suffix)} is a directory")
    shape = " x ".join(f"{len(v)} {k}" for k, v in axes.items())
    where = executor or (f"this process, {workers or executors.usable_cpus()} thread(s)")
    total = int(np.prod([len(v) for v in axes.values()]))
    from ..case.plausibility import _duration

    est = sweep.estimate_map(case, axes, workers or executors.usable_cpus())
    print(f"floquet-blade map: {case.name}: {shape} = {total} points on {where} (estimate: "
          f"{_duration(est['seconds'])}, {est['bytes'] / 2 ** 20:.3g} MiB)", file=sys.stderr)
    t0 = time.perf_counter()
    result = sweep.stability_map(
        case, executor=executor, out=store, resume=not args.restart, batch_size=args.batch_size,
        progress=False if args.no_progress else None, workers=workers,
        **{k: v for k, v in options.items() if v is not None}, **axes)
    elapsed = time.perf_counter() - t0
    if stem.with_suffix(".nc").exists():  # say so: the files of an earlier sweep go
        try:
            earlier = map_result.MapResult.load(stem.with_suffix(".nc"))
            if earlier.inputs != result.inputs:
                print(f"floquet-blade map: replacing {stem.name}.nc/.csv/.png of an earlier "
                      f"sweep ({' x '.join(earlier.dims)}) in {out}; its checkpoints stay "
                      f"(use another --out to keep both)", file=sys.stderr)
        except Exception:  # noqa: BLE001 - an unreadable file is simply replaced
            pass
    nc = result.save(stem.with_suffix(".nc"))
    csv = stem.with_suffix(".csv")
    result.to_csv(csv)
    png = stem.with_suffix(".png")
    select = {k: v[0] for k, v in result.axes.items() if len(v) == 1} if len(result.axes) > 2 else None
    try:
        ecc = _eccentricity_map(result)
        if ecc is not None:  # x_theta x both formulations: with the critical values drawn
            fig = eccentricity.EccentricityCheck(ecc, eccentricity._critical_values(case)).plot()
            fixed = {k: v[0] for k, v in result.axes.items() if k not in ecc.axes}
            if fixed:
                ax = fig.axes[0]
                ax.set_title(ax.get_title() + "  (" + ", ".join(
                    f"{k} = {v:g}" if isinstance(v, (float, np.floating)) else f"{k} = {v}"
                    for k, v in fixed.items()) + ")")
        else:
            fig = result.plot(args.quantity, select=select)
    except InputError as exc:  # more than two axes: no single picture
        print(f"floquet-blade map: no PNG ({exc})", file=sys.stderr)
    else:
        map_store.atomic_write(png, lambda tmp: fig.savefig(tmp, dpi=120, bbox_inches="tight",
                                                            format="png"), field="--out")
        import matplotlib.pyplot as plt

        plt.close(fig)
    n = result.spectral_radius.size
    frozen = (f"{int(result.frozen_stable.sum())} frozen-azimuth stable, "
              if np.any(np.isfinite(result.frozen_max_real)) else "")
    inexact = int(np.sum((np.asarray(result.status) == "inaccurate") & ~result.failed))
    inexact_text = (f", {inexact} inaccurate (the CSV's error column says why)" if inexact
                    else "")
    print(f"{case.name}: {int(result.stable.sum())} of {n} points stable, "
          f"{frozen}{int(result.failed.sum())} failed{inexact_text} ({elapsed:.1f} s)")
    print(f"wrote {nc}, {csv}" + (f", {png}" if png.exists() else ""))
    return 0
