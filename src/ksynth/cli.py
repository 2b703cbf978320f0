"""The ``ksynth`` command line. Heavy imports (matplotlib, numba kernels) happen inside commands.

Commands: ``systems``, ``path``, ``certify``, ``synthesis``, ``atlas``, ``classify``, ``view``,
``demo``. A
``SYSTEM`` argument is a built-in name (see ``ksynth systems``) or a JSON/TOML file of
controls (:meth:`ksynth.System.from_file`).

The pieces: :mod:`ksynth.cli_common` (the ``SYSTEM`` argument, numbers, output paths,
progress), :mod:`ksynth.cli_paths` (``systems``, ``path``, ``certify``, ``warmup``),
:mod:`ksynth.cli_synthesis` (``synthesis``, ``classify``, ``walk``, ``atlas``) and
:mod:`ksynth.cli_view` (``view``, ``demo``); this module builds the parser, runs
:func:`main` and re-exports their names.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

from . import __version__
from .cli_common import _fmt as _fmt
from .cli_common import _progress_bar as _progress_bar
from .cli_common import _save_plot as _save_plot
from .cli_common import _system as _system
from .cli_common import _writable as _writable
from .cli_paths import _cmd_certify, _cmd_path, _cmd_systems, _cmd_warmup
from .cli_paths import _solve as _solve
from .cli_synthesis import _cmd_atlas, _cmd_classify, _cmd_synthesis, _cmd_walk
from .cli_synthesis import _spatial_slice as _spatial_slice
from .cli_view import _cmd_demo, _cmd_view
from .cli_view import _slice_count as _slice_count
from .cli_view import _view_thetas as _view_thetas

_SYSTEM_HELP = "built-in name (see `ksynth systems`) or a JSON/TOML file of controls"
_RADIUS_HELP = "turning radius, for dubins, reeds-shepp and airplane (default 1)"


def _sub(sub: Any, name: str, text: str, *examples: str) -> argparse.ArgumentParser:
    """A subcommand whose help ends with examples."""
    epilog = "examples:\n" + "\n".join(f"  {e}" for e in examples)
    parser: argparse.ArgumentParser = sub.add_parser(
        name,
        help=text,
        description=text[0].upper() + text[1:] + ".",
        epilog=epilog,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    return parser


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="ksynth",
        description="Time-optimal kinematic paths, their PMP certificates, and control synthesis.",
        epilog="Run `ksynth COMMAND --help` for the options and examples of a command.",
    )
    parser.add_argument("--version", action="version", version=f"ksynth {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = _sub(sub, "systems", "list the built-in systems and their controls",
             "ksynth systems", "ksynth systems --json > systems.json")  # fmt: skip
    p.add_argument("--json", action="store_true", help="print the systems as JSON")
    p.set_defaults(func=_cmd_systems)

    p = _sub(
        sub,
        "path",
        "the shortest path between two poses",
        "ksynth path dubins --start 0 0 0 --goal 1 1 0",
        "ksynth path airplane --start 0 0 0 0 0 0 --goal 2 1 0.5 0 0 0.3 --plot air.png",
        "ksynth path reeds-shepp --start 0 0 0 --goal -1 0.5 2 --radius 0.5 --plot path.png",
        "ksynth path --system body.toml --start 0 0 0 --goal 1 0 0 --json > path.json",
    )
    p.add_argument("name", metavar="SYSTEM", nargs="?", help=_SYSTEM_HELP)
    p.add_argument(
        "--system", dest="system_file", metavar="FILE", help="a JSON/TOML file of controls"
    )
    p.add_argument(
        "--start",
        required=True,
        nargs="+",
        type=float,
        metavar="Q",
        help="start pose: x y θ (planar; θ in rad) or x y z roll pitch yaw (spatial; "
        "intrinsic z-y'-x'', rad)",
    )
    p.add_argument(
        "--goal", required=True, nargs="+", type=float, metavar="Q", help="goal pose, as --start"
    )
    p.add_argument("--free-orientation", action="store_true",
                   help="spatial systems: reach the goal position with any orientation")  # fmt: skip
    p.add_argument("--radius", type=float, help=_RADIUS_HELP)
    p.add_argument(
        "--method",
        default="auto",
        choices=["auto", "analytic", "pmp"],
        help="closed form, PMP search, or the closed form where the system has one (default)",
    )
    p.add_argument("--json", action="store_true", help="print the Path as JSON (Path.from_dict)")
    p.add_argument("--plot", metavar="FILE", help="draw the path with its turning circles")
    p.add_argument("--html", metavar="FILE",
                   help="a spatial path: an interactive 3-D page (plotly, self-contained)")  # fmt: skip
    p.set_defaults(func=_cmd_path)

    p = _sub(sub, "certify", "check a path (JSON) against the PMP necessary conditions",
             "ksynth path dubins --start 0 0 0 --goal 1 1 0 --json > path.json",
             "ksynth certify path.json", "ksynth certify path.json --json")  # fmt: skip
    p.add_argument("file", metavar="PATH.json", help="a path written by `ksynth path --json`")
    p.add_argument("--tol", type=float, default=1e-9, help="tolerance (default %(default)s)")
    p.add_argument("--json", action="store_true", help="print the certificate as JSON")
    p.set_defaults(func=_cmd_certify)

    p = _sub(sub, "synthesis", "the control synthesis on a θ slice (goal at the origin)",
             "ksynth synthesis dubins --theta 0 --out map.png",
             "ksynth synthesis reeds-shepp --theta 1 --resolution 201 --data map.zarr",
             "ksynth synthesis airplane --plane xz --extent -2 2 -2 2 --resolution 5 --out air.png")  # fmt: skip
    p.add_argument("system", metavar="SYSTEM", help=_SYSTEM_HELP)
    p.add_argument("--theta", type=float, default=0.0, help="start heading of the slice (rad)")
    p.add_argument("--extent", nargs=4, type=float, default=[-4.0, 4.0, -4.0, 4.0],
                   metavar=("XMIN", "XMAX", "YMIN", "YMAX"),
                   help="the window of start positions (default -4 4 -4 4)")  # fmt: skip
    p.add_argument("--resolution", type=int, default=None, dest="resolution_given",
                   help="grid nodes per axis (default 401; 41 for a spatial system)")  # fmt: skip
    p.add_argument("--radius", type=float, help=_RADIUS_HELP)
    p.add_argument("--out", metavar="PNG", help="draw the map")
    p.add_argument("--data", metavar="FILE", help="write the map (.zarr directory or .nc file)")
    p.add_argument("--plane", default="xz", choices=["xz", "xy", "yz"],
                   help="spatial systems: the plane of start positions (default xz)")  # fmt: skip
    p.add_argument("--orientation", nargs=3, type=float, default=[0.0, 0.0, 0.0],
                   metavar=("ROLL", "PITCH", "YAW"),
                   help="spatial systems: the start orientation (default 0 0 0)")  # fmt: skip
    p.add_argument("--free-orientation", action="store_true",
                   help="spatial systems: reach the goal position with any orientation")  # fmt: skip
    p.add_argument("--verify", default="all", choices=["all", "boundary"],
                   help="spatial systems: full searches at every node (default) or only on "
                   "lattices and beside changes of word")  # fmt: skip
    p.set_defaults(func=_cmd_synthesis)

    p = _sub(sub, "atlas", "the synthesis over many θ slices, on dask, to a resumable zarr store",
             "ksynth atlas dubins --theta-count 64 --resolution 201 --out atlas.zarr",
             "ksynth atlas reeds-shepp --theta 0 0.5 1 --resolution 101 --out rs.zarr --workers 2",
             "ksynth atlas differential-drive --theta-count 8 --resolution 31 --out dd.zarr",
             "ksynth atlas dubins --theta-count 64 --out atlas.zarr --scheduler tcp://10.0.0.5:8786",
             "(run the same command again on the same --out to resume an interrupted run)")  # fmt: skip
    p.add_argument("system", metavar="SYSTEM", help=_SYSTEM_HELP)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--theta-count", type=int, metavar="N",
                   help="N slices with θ evenly spaced over (-π, π] (default 64)")  # fmt: skip
    g.add_argument("--theta", type=float, nargs="+", metavar="T",
                   help="start headings of the slices (rad)")  # fmt: skip
    p.add_argument("--extent", nargs=4, type=float, default=[-4.0, 4.0, -4.0, 4.0],
                   metavar=("XMIN", "XMAX", "YMIN", "YMAX"),
                   help="the window of start positions (default -4 4 -4 4)")  # fmt: skip
    p.add_argument("--resolution", type=int, default=201, help="grid nodes per axis (default 201)")
    p.add_argument("--radius", type=float, help=_RADIUS_HELP)
    p.add_argument("--chunks", nargs=3, type=int, metavar=("CT", "CY", "CX"),
                   help="nodes per chunk along θ, y, x (default: about 2^18 nodes for closed "
                        "forms, one slice by continuation)")  # fmt: skip
    p.add_argument("--out", required=True, metavar="STORE", help="the zarr store (a directory)")
    p.add_argument("--scheduler", metavar="ADDR",
                   help="an existing dask scheduler, tcp://HOST:PORT (default: a local cluster)")  # fmt: skip
    p.add_argument("--workers", type=int, metavar="N",
                   help="worker processes of the local cluster (default: the CPU count)")  # fmt: skip
    p.add_argument("--quiet", action="store_true", help="no progress on stderr")
    p.set_defaults(func=_cmd_atlas)

    p = _sub(sub, "classify", "inside which region, or on which curve, a start lies",
             "ksynth classify dubins 1 1 0", "ksynth classify dubins 3 -2.0738 0 --json",
             "ksynth classify airplane --start 3 0 1 0 0 0 --plane xz")  # fmt: skip
    p.add_argument("system", metavar="SYSTEM", help=_SYSTEM_HELP)
    # three positionals: a tuple metavar on an nargs=3 positional crashes --help on Python 3.11
    for coord, text in (("X", "start x"), ("Y", "start y"), ("TH", "start heading θ (rad)")):
        p.add_argument(coord.lower(), metavar=coord, type=float, nargs="?",
                       help=text + " (planar systems)")  # fmt: skip
    p.add_argument("--goal", nargs=3, type=float, default=None,
                   metavar=("X", "Y", "TH"), help="goal pose (default 0 0 0; planar systems)")  # fmt: skip
    p.add_argument("--start", nargs=6, type=float, default=None,
                   metavar=("X", "Y", "Z", "ROLL", "PITCH", "YAW"),
                   help="spatial systems: the start (ksynth.se3.pose; the goal is the identity)")  # fmt: skip
    p.add_argument("--plane", choices=("xz", "xy", "yz"), default="xz",
                   help="spatial systems: the plane of start positions (default xz)")  # fmt: skip
    p.add_argument("--radius", type=float, help=_RADIUS_HELP)
    p.add_argument("--json", action="store_true", help="print the classification as JSON")
    p.set_defaults(func=_cmd_classify)

    p = _sub(sub, "walk", "walk from a start along a direction to the first switching curve",
             "ksynth walk dubins -1.5 -4 0 --direction 0 1",
             "ksynth walk reeds-shepp 3 -3 0 --direction 0 1 --max-distance 2 --json",
             "ksynth walk differential-drive 1 -0.7 -2.2 --direction 0.5 0.2")  # fmt: skip
    p.add_argument("system", metavar="SYSTEM", help=_SYSTEM_HELP)
    for coord, text in (("X", "start x"), ("Y", "start y"), ("TH", "start heading θ (rad)")):
        p.add_argument(coord.lower(), metavar=coord, type=float, help=text)
    p.add_argument("--direction", nargs="+", type=float, required=True, metavar="D",
                   help="DX DY (θ fixed) or DX DY DTH: the ray start + s·direction")  # fmt: skip
    p.add_argument("--goal", nargs=3, type=float, default=[0.0, 0.0, 0.0],
                   metavar=("X", "Y", "TH"), help="goal pose (default 0 0 0)")  # fmt: skip
    p.add_argument("--max-distance", type=float, metavar="D",
                   help="largest s searched (default: a few turning radii past the goal)")  # fmt: skip
    p.add_argument("--radius", type=float, help=_RADIUS_HELP)
    p.add_argument("--json", action="store_true", help="print the boundary point as JSON")
    p.set_defaults(func=_cmd_walk)

    p = _sub(sub, "view", "write an interactive HTML viewer of synthesis slices (needs plotly)",
             "ksynth view dubins --out view.html",
             "ksynth view dubins --slices 8 --resolution 101 --out view.html",
             "ksynth view reeds-shepp --theta 0 0.5 1 --radius 0.5 --out rs.html",
             "ksynth synthesis dubins --theta 1 --data map.zarr && ksynth view map.zarr --out m.html")  # fmt: skip
    p.add_argument("source", metavar="SYSTEM|MAP", nargs="+",
                   help=_SYSTEM_HELP + "; or stored maps or atlases (.zarr/.nc from `ksynth synthesis --data` or `ksynth atlas --out`: every slice)")  # fmt: skip
    g = p.add_mutually_exclusive_group()
    g.add_argument("--theta", type=float, nargs="+", metavar="T",
                   help="start headings of the slices (rad; default 0)")  # fmt: skip
    g.add_argument("--slices", type=int, metavar="N",
                   help="N slices with θ evenly spaced over (-π, π]")  # fmt: skip
    p.add_argument("--extent", nargs=4, type=float, default=[-4.0, 4.0, -4.0, 4.0],
                   metavar=("XMIN", "XMAX", "YMIN", "YMAX"),
                   help="the window of start positions (default -4 4 -4 4)")  # fmt: skip
    p.add_argument("--resolution", type=int, help="grid nodes per axis (default 201)")
    p.add_argument("--radius", type=float, help=_RADIUS_HELP)
    p.add_argument("--title", help="page title (default: the system's name)")
    p.add_argument("--out", required=True, metavar="HTML", help="the page to write")
    p.set_defaults(func=_cmd_view)

    p = _sub(sub, "warmup", "compile every kernel now (the first use after an install compiles)",
             "ksynth warmup")  # fmt: skip
    p.set_defaults(func=_cmd_warmup)

    p = _sub(sub, "demo", "compute and draw the demo figure into a PNG",
             "ksynth demo", "ksynth demo --out figure.png")  # fmt: skip
    p.add_argument("--out", default="ksynth-demo.png", help="PNG file (default: %(default)s)")
    p.set_defaults(func=_cmd_demo)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return 2
    from .errors import KsynthError

    try:
        return int(args.func(args))
    except KsynthError as exc:
        print(f"ksynth: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # writing a figure or a data file
        where = f" {exc.filename!r}" if exc.filename else ""
        print(f"ksynth: error:{where} {exc.strerror or exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
