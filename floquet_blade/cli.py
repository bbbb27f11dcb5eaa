"""The ``floquet-blade`` command: a thin layer over the library.

Each sub-command lives in ``floquet_blade/commands/<name>.py`` and exposes
``register(subparsers)``, which adds its parser and sets ``func`` (called with the parsed
arguments, returns the exit code). Errors of the library's own kind (bad case file, bad
option) are printed as one line, without a traceback, and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

from .errors import FloquetBladeError

#: sub-command modules, in the order they are listed by ``--help``
COMMANDS = ("example", "modes", "eccentricity", "floquet", "frozen", "map")


def build_parser() -> argparse.ArgumentParser:
    from . import __version__

    parser = argparse.ArgumentParser(
        prog="floquet-blade",
        description="Floquet stability of helicopter rotor blades in forward flight.",
    )
    parser.add_argument("--version", action="version", version=f"floquet_blade {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f".commands.{name}", __package__)
        except ModuleNotFoundError as exc:  # a command not built yet
            if exc.name != f"{__package__}.commands.{name}":
                raise
            continue
        mod.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 1
    try:
        return int(args.func(args) or 0)
    except FloquetBladeError as exc:
        print(f"floquet-blade {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"floquet-blade {args.command}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into `head` and the like: not an error
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
