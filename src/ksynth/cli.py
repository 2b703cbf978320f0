"""The ``ksynth`` command line. Heavy imports (matplotlib, numba kernels) happen inside commands."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from . import __version__


def _cmd_systems(args: argparse.Namespace) -> int:
    from .systems import BUILTIN

    if args.json:
        print(json.dumps({k: f().to_dict() for k, f in BUILTIN.items()}, indent=2))
        return 0
    for key, factory in BUILTIN.items():
        system = factory()
        print(f"{key}  ({system.dim}-D, {len(system)} controls): {system.name}")
        for c in system:
            tw = ", ".join(f"{v:g}" for v in c.twist)
            print(f"    {c.name:<6} twist ({tw:<24}) {c.describe()}")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import draw_demo

    out = draw_demo(args.out)
    print(f"wrote {out}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ksynth",
        description="Time-optimal kinematic paths, their PMP certificates, and control synthesis.",
    )
    parser.add_argument("--version", action="version", version=f"ksynth {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("systems", help="list the built-in systems and their controls")
    p.add_argument("--json", action="store_true", help="print the systems as JSON")
    p.set_defaults(func=_cmd_systems)

    p = sub.add_parser("demo", help="compute and draw the demo figure into a PNG")
    p.add_argument("--out", default="ksynth-demo.png", help="PNG file (default: %(default)s)")
    p.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    from .errors import KsynthError

    try:
        return int(args.func(args))
    except KsynthError as exc:
        print(f"ksynth: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
