"""The ``ksynth`` command line. Heavy imports (matplotlib, numba kernels) happen inside commands.

Commands: ``systems``, ``path``, ``certify``, ``synthesis``, ``atlas``, ``classify``, ``view``,
``demo``. A
``SYSTEM`` argument is a built-in name (see ``ksynth systems``) or a JSON/TOML file of
controls (:meth:`ksynth.System.from_file`).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path as FsPath
from typing import Any

from . import __version__


def _system(name: str, radius: float | None = None) -> Any:
    """A built-in system (with ``radius`` where it has one) or a system file."""
    from . import systems
    from .controls import System
    from .errors import UnknownControlError

    key = name.replace("_", "-").lower()
    if key in systems.BUILTIN:
        factory = systems.BUILTIN[key]
        if radius is not None:
            if key not in ("dubins", "reeds-shepp", "airplane"):
                raise UnknownControlError(f"--radius does not apply to system {name!r}")
            return factory(radius)  # type: ignore[call-arg]
        return factory()
    if FsPath(name).exists() or FsPath(name).suffix.lower() in (".json", ".toml"):
        return System.from_file(name)  # a clear FileFormatError for a missing or bad file
    raise UnknownControlError(
        f"SYSTEM must be one of {', '.join(systems.BUILTIN)} or a JSON/TOML file, got {name!r}"
    )


def _fmt(v: float) -> str:
    return f"{v:.10g}"


def _writable(path: str | None, option: str, *, store: bool = False) -> None:
    """Check, before any work, that the output ``path`` of ``option`` can be written."""
    from ._validate import writable_path

    if path is not None:
        writable_path(path, option, store=store)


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


def _solve(
    system: Any, start: Sequence[float], goal: Sequence[float], method: str, free: bool = False
) -> Any:
    """The shortest path: a closed form when the system has one, the PMP search otherwise.

    Spatial systems take ``X Y Z ROLL PITCH YAW`` poses (intrinsic z-y'-x'')."""
    from .errors import ShapeError
    from .solve import shortest_path

    want = 3 if system.dim == 2 else 6
    for name, q in (("--start", start), ("--goal", goal)):
        if len(q) != want:
            what = "X Y TH" if want == 3 else "X Y Z ROLL PITCH YAW"
            raise ShapeError(f"{name} of a {system.dim}-D system takes {want} numbers ({what})")
    if system.dim == 3:
        from .geometry import se3

        return shortest_path(system, se3.pose(*start), se3.pose(*goal), method=method,
                             free_orientation=free)  # fmt: skip
    return shortest_path(system, start, goal, method=method, free_orientation=free)


def _cmd_path(args: argparse.Namespace) -> int:
    from .errors import UnknownControlError

    if (args.name is None) == (args.system_file is None):
        raise UnknownControlError("give a SYSTEM name or --system FILE (one of the two)")
    _writable(args.plot, "--plot")
    _writable(args.html, "--html")
    system = _system(args.name or args.system_file, args.radius)
    if args.html and system.dim != 3:
        from .errors import DimensionMismatchError

        raise DimensionMismatchError(
            "--html draws spatial paths in 3-D; use --plot for planar ones"
        )
    path = _solve(system, args.start, args.goal, args.method, args.free_orientation)
    if args.json:
        print(path.to_json(indent=2))
    else:
        print(f"system:   {system.name}")
        print(f"word:     {path.word}")
        segs = ", ".join(f"{c.name} {_fmt(t)}" for c, t in path.segments)
        print(f"segments: {segs}   (control, duration)")
        print(f"length:   {_fmt(path.length)}")
        end = path.end()
        if path.dim == 3:
            from .geometry import se3

            end = se3.as_xyzrpy(end)
        print(f"end:      ({', '.join(_fmt(v) for v in end)})")
        for k, v in path.meta.items():
            if isinstance(v, str | int | float):
                print(f"{k + ':':<9} {v}")
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        from .plot import plot_path, plot_path_3d

        if path.dim == 3:
            ax = plot_path_3d(path)
        else:
            ax = plot_path(path, circles=True)
            ax.grid(alpha=0.3)
        ax.legend(loc="best")
        ax.set_title(f"{system.name}: {path.word}, length {path.length:.6g}")
        ax.figure.savefig(args.plot, dpi=110, bbox_inches="tight")
        print(f"wrote {args.plot}", file=sys.stderr)
    if args.html:
        from .view import path_to_html

        print(f"wrote {path_to_html(path, args.html)}", file=sys.stderr)
    return 0


def _cmd_certify(args: argparse.Namespace) -> int:
    import numpy as np

    from .path import Path
    from .pmp import certify

    path = Path.from_file(args.file)
    cert = certify(path, tol=args.tol)
    if args.json:
        out = {
            "ok": bool(cert.ok),
            "reason": cert.reason,
            "k": np.asarray(cert.k).tolist(),
            "c": np.asarray(cert.c).tolist(),
            "H": float(cert.H),
            "normal": bool(cert.normal),
            "unique": bool(cert.unique),
            "margin": float(cert.margin),
            "residuals": np.asarray(cert.residuals).tolist(),
            "chattering": bool(cert.chattering),
            "tol": cert.tol,
        }
        print(json.dumps(out, indent=2))
    else:
        print(
            f"verdict:   {'certified' if cert.ok else 'REJECTED'}  ({path.word}, length {_fmt(path.length)})"
        )
        print(f"reason:    {cert.reason}")
        print(f"k:         ({', '.join(_fmt(v) for v in np.atleast_1d(cert.k))})")
        print(f"c:         {np.array2string(np.asarray(cert.c), precision=10)}")
        print(
            f"H:         {cert.H:g} ({'normal' if cert.normal else 'abnormal'}), unique: {cert.unique}"
        )
        print(f"margin:    {cert.margin:.3e}")
        print(f"residual:  {float(np.abs(cert.residuals).max(initial=0.0)):.3e}")
    return 0 if cert.ok else 1


def _progress_bar() -> Any:
    def report(fraction: float, message: str) -> None:
        n = int(30 * fraction)
        print(
            f"\r[{'#' * n}{'.' * (30 - n)}] {fraction:4.0%} {message:<20}", end="", file=sys.stderr
        )
        if fraction >= 1:
            print(file=sys.stderr)

    return report


def _cmd_synthesis(args: argparse.Namespace) -> int:
    import time

    from .synthesis import synthesis

    _writable(args.out, "--out")
    _writable(args.data, "--data", store=str(args.data).endswith(".zarr"))
    system = _system(args.system, args.radius)
    t0 = time.perf_counter()
    if system.dim == 3:
        return _spatial_slice(system, args, t0)
    args.resolution = 401 if args.resolution_given is None else args.resolution_given
    progress = _progress_bar() if args.resolution >= 401 and sys.stderr.isatty() else None
    m = synthesis(
        system, args.theta, extent=args.extent, resolution=args.resolution, progress=progress
    )
    dt = time.perf_counter() - t0
    print(m)
    print(f"computed in {dt:.2f} s")
    for r in sorted(m.regions, key=lambda r: -r.area):
        print(f"  region {r.name:<28} area {r.area:.4f}")
    for kind in ("cut", "jump", "degenerate"):
        n = [c for c in m.curves if c.kind == kind]
        print(f"  {kind:<10} curves: {len(n)} ({sum(len(c.points) for c in n)} points)")
    if args.out:
        import matplotlib

        matplotlib.use("Agg")
        ax = m.plot()
        ax.figure.savefig(args.out, dpi=110, bbox_inches="tight")
        print(f"wrote {args.out}")
    if args.data:
        if str(args.data).endswith(".zarr"):
            m.to_zarr(args.data)
        else:
            m.to_netcdf(args.data)
        print(f"wrote {args.data}")
    return 0


def _spatial_slice(system: Any, args: argparse.Namespace, t0: float) -> int:
    """``ksynth synthesis`` of a spatial system: a plane of start positions."""
    import time

    from .errors import DomainError
    from .synthesis import STATUS
    from .synthesis.spatial import spatial_synthesis

    res = 41 if args.resolution_given is None else args.resolution_given
    s = spatial_synthesis(system, plane=args.plane, extent=args.extent, resolution=res,
                          orientation=args.orientation, free_orientation=args.free_orientation,
                          verify=args.verify)  # fmt: skip
    print(f"{system.name}: starts on the {s.plane} plane, {len(s.x)} x {len(s.y)} nodes, "
          f"{s.searches} full searches, computed in {time.perf_counter() - t0:.2f} s")  # fmt: skip
    for name in STATUS:
        k = int((s.status == STATUS.index(name)).sum())
        if k:
            print(f"  {name:<13} {k} nodes")
    for w, mask in sorted(s.labels().items(), key=lambda kv: -int(kv[1].sum())):
        print(f"  word {w or '(empty)':<28} {int(mask.sum())} nodes")
    if args.out:
        import matplotlib

        matplotlib.use("Agg")
        ax = s.plot()
        ax.figure.savefig(args.out, dpi=110, bbox_inches="tight")
        print(f"wrote {args.out}")
    if args.data:
        try:
            from .synthesis.spatial_io import write
        except ImportError as exc:  # xarray missing
            raise DomainError(f"{exc}; install the data extra: pip install 'ksynth[data]'") from exc
        print(f"wrote {write(s, args.data)}")
    return 0


def _cmd_classify(args: argparse.Namespace) -> int:
    import numpy as np

    from .errors import DimensionMismatchError, DomainError
    from .synthesis import classify

    system = _system(args.system, args.radius)
    planar_start = (args.x, args.y, args.th)
    if system.dim == 3:
        if args.start is None or any(v is not None for v in planar_start):
            raise DimensionMismatchError(
                f"{args.system} is a spatial system: give the start as --start X Y Z ROLL "
                "PITCH YAW (no X Y TH positionals)"
            )
        if args.goal is not None:
            raise DomainError("--goal is planar (X Y TH); a spatial query's goal is the identity")
        from .geometry import se3

        r = classify(system, se3.pose(*args.start), plane=args.plane)
    else:
        if args.start is not None or any(v is None for v in planar_start):
            raise DimensionMismatchError(
                f"{args.system} is a planar system: give the start as X Y TH (no --start)"
            )
        goal = [0.0, 0.0, 0.0] if args.goal is None else args.goal
        r = classify(system, planar_start, goal=goal)
    if args.json:
        out = {
            "where": r.where,
            "label": sorted(r.label),
            "kind": r.kind,
            "tangent": None if r.tangent is None else r.tangent.tolist(),
            "sides": [
                {
                    "label": sorted(s.label),
                    "word": s.word,
                    "length": s.length,
                    "k": np.nan_to_num(s.k).tolist(),
                    "c": np.nan_to_num(s.c).tolist(),
                    "value_gradient": np.nan_to_num(s.value_gradient).tolist(),
                }
                for s in r.sides
            ],
            "lengths": {w: (v if np.isfinite(v) else None) for w, v in r.lengths.items()},
        }
        print(json.dumps(out, indent=2))
        return 0
    label = " = ".join(sorted(r.label))
    if r.where == "region":
        print(f"inside the region of {label}")
    else:
        assert r.tangent is not None or r.kind != "cut"
        tangent = (
            ""
            if r.tangent is None
            else f", tangent ({', '.join(_fmt(float(v)) for v in r.tangent)})"
        )
        print(
            f"on a {r.kind} curve between {' | '.join(' = '.join(sorted(s.label)) for s in r.sides)}{tangent}"
        )
    for s in r.sides:
        c = np.asarray(s.c, dtype=float)
        ctext = _fmt(float(c)) if c.ndim == 0 else f"({', '.join(_fmt(float(v)) for v in c)})"
        print(f"  side {' = '.join(sorted(s.label))}: length {_fmt(s.length)}, k "
              f"({', '.join(_fmt(float(v)) for v in s.k)}), c {ctext}, "
              f"∇T ({', '.join(_fmt(v) for v in s.value_gradient)})")  # fmt: skip
    finite = sorted((v, w) for w, v in r.lengths.items() if np.isfinite(v))
    print("  word lengths: " + ", ".join(f"{w} {_fmt(v)}" for v, w in finite))
    return 0


def _cmd_walk(args: argparse.Namespace) -> int:
    from .synthesis.nearby import boundary_along

    system = _system(args.system, args.radius)
    b = boundary_along(system, (args.x, args.y, args.th), args.direction, goal=args.goal,
                       max_distance=args.max_distance)  # fmt: skip
    if args.json:
        out: dict[str, Any] = {"found": b.found, "max_distance": b.max_distance}
        if b.found:
            assert b.point is not None and b.sides is not None and b.lengths is not None
            assert b.multipliers is not None
            out.update({
                "s": b.s, "point": b.point.tolist(), "kind": b.kind,
                "sides": [sorted(side) for side in b.sides], "words": list(b.words or ()),
                "tangent": None if b.tangent is None else b.tangent.tolist(),
                "lengths": list(b.lengths),
                "multipliers": [[float(v) if v == v else None for v in m] for m in b.multipliers],
            })  # fmt: skip
        print(json.dumps(out, indent=2))
        return 0
    if not b.found:
        print(f"no change of the optimal word within s <= {_fmt(b.max_distance)}")
        return 0
    assert b.point is not None and b.sides is not None and b.lengths is not None
    a, c = (" = ".join(sorted(side)) for side in b.sides)
    print(f"{b.kind} curve at s = {_fmt(b.s)}: ({', '.join(_fmt(v) for v in b.point)})")
    print(f"  sides: {a} | {c}")
    print(f"  lengths: {_fmt(b.lengths[0])} | {_fmt(b.lengths[1])}")
    if b.tangent is not None:
        print(f"  tangent: ({_fmt(b.tangent[0])}, {_fmt(b.tangent[1])})")
    return 0


def _cmd_warmup(args: argparse.Namespace) -> int:
    """Compile (or load from numba's cache) every kernel with one small call each."""
    import time

    import numpy as np

    from . import dubins, pmp, reeds_shepp, systems
    from .path import PathBatch
    from .solve import shortest_path
    from .synthesis import synthesis

    dd = systems.differential_drive()
    air = systems.airplane()
    air_goal = PathBatch(air, np.eye(4), [[1, 3]], [[0.5, 0.4]]).end()[0]  # L 0.5, U 0.4
    steps = [
        ("closed forms (Dubins)", lambda: dubins.shortest(np.zeros((2, 3)), (1, 2, 3))),
        ("closed forms (Reeds-Shepp)", lambda: reeds_shepp.shortest(np.zeros((2, 3)), (1, 2, 3))),
        ("single queries", lambda: [(m.distance((0, 0, 0), (1, 2, 3)),
                                     m.shortest_path((0, 0, 0), (1, 2, 3)))
                                    for m in (dubins, reeds_shepp)]),
        ("path batches", lambda: PathBatch(dd, np.zeros(3), [[0, 1]], [[1.0, 2.0]]).end()),
        ("PMP certificate", lambda: pmp.certify(dubins.shortest_path((0, 0, 0), (1, 2, 3)))),
        ("generic search", lambda: shortest_path(dd, (0, 1, 0), (0, 0, 0))),
        ("spatial search", lambda: shortest_path(air, np.eye(4), air_goal, max_segments=2)),
        ("synthesis (closed form)", lambda: synthesis(systems.dubins(), 0.5, resolution=11)),
        ("synthesis (Reeds-Shepp)", lambda: synthesis(systems.reeds_shepp(), 0.5, resolution=7)),
        ("synthesis (continuation)", lambda: synthesis(dd, 0.5, resolution=5)),
    ]  # fmt: skip
    total = time.perf_counter()
    for name, step in steps:
        t = time.perf_counter()
        step()
        print(f"  {name:<28} {time.perf_counter() - t:7.2f} s")
    print(f"ready in {time.perf_counter() - total:.1f} s (numba's cache now holds the kernels)")
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import draw_demo

    _writable(args.out, "--out")
    out = draw_demo(args.out)
    print(f"wrote {out}")
    return 0


def _cmd_atlas(args: argparse.Namespace) -> int:
    import math
    import time

    from .errors import DomainError

    _writable(args.out, "--out", store=True)
    if args.theta_count is not None and args.theta_count < 1:
        raise DomainError(f"--theta-count must be >= 1, got {args.theta_count}")
    if args.workers is not None and args.workers < 1:
        raise DomainError(f"--workers must be >= 1, got {args.workers}")
    if args.workers is not None and args.scheduler:
        raise DomainError("--workers starts a local cluster; it does not apply with --scheduler")
    system = _system(args.system, args.radius)
    if args.theta:
        thetas = list(args.theta)
    else:
        n = args.theta_count or 64
        thetas = [-math.pi + 2 * math.pi * (k + 1) / n for k in range(n)] if n > 1 else [0.0]
    from .synthesis.atlas import AtlasInterruptedError, atlas

    t0 = time.perf_counter()
    try:
        ds = atlas(
            system,
            thetas,
            extent=args.extent,
            resolution=args.resolution,
            chunks=tuple(args.chunks) if args.chunks else None,
            client=args.scheduler,
            store=args.out,
            progress=not args.quiet,
            workers=args.workers,
        )
    except (AtlasInterruptedError, KeyboardInterrupt) as exc:
        why = "interrupted" if isinstance(exc, KeyboardInterrupt) else str(exc)
        print(f"\nksynth: {why}; the chunks stored in {args.out} are kept: run the same "
              "command again to resume", file=sys.stderr)  # fmt: skip
        return 130 if isinstance(exc, KeyboardInterrupt) else 1
    sizes = " × ".join(f"{d} {ds.sizes[d]}" for d in ("theta", "y", "x"))
    print(f"atlas of {system.name}: {sizes}, {ds.sizes['word']} words ({ds.attrs['method']})")
    print(f"wrote {args.out} in {time.perf_counter() - t0:.2f} s")
    return 0


def _view_thetas(args: argparse.Namespace) -> list[float]:
    """The slice headings of ``ksynth view``: ``--theta`` as given, or ``--slices N`` spread."""
    import math

    from .errors import DomainError

    if args.slices is not None:
        if args.slices < 1:
            raise DomainError(f"--slices must be >= 1, got {args.slices}")
        n = args.slices
        return [-math.pi + 2 * math.pi * (k + 1) / n for k in range(n)] if n > 1 else [0.0]
    return list(args.theta) if args.theta else [0.0]


def _slice_count(store: str) -> int:
    """Slices (θ values) of a stored map or atlas: 1 for a single map."""
    import xarray as xr

    p = FsPath(store)
    if p.is_dir():
        ds = xr.open_zarr(p, consolidated=(p / ".zmetadata").exists())
    else:
        ds = xr.open_dataset(p)
    with ds:
        return int(ds.sizes.get("theta", 1))


def _cmd_view(args: argparse.Namespace) -> int:
    from .errors import DomainError

    _writable(args.out, "--out")
    try:
        from . import view
    except ImportError as exc:  # plotly missing
        raise DomainError(f"{exc}; install the view extra: pip install 'ksynth[view]'") from exc
    stored = [s for s in args.source if s.endswith((".zarr", ".nc")) or FsPath(s).is_dir()]
    if stored and len(stored) != len(args.source):
        raise DomainError("give one SYSTEM or one or more stored maps (.zarr/.nc), not both")
    if not stored and len(args.source) != 1:
        raise DomainError(f"give one SYSTEM, got {len(args.source)}: {args.source}")
    if stored:
        given = [o for o, v in (("--theta", args.theta), ("--slices", args.slices),
                                ("--resolution", args.resolution), ("--radius", args.radius)) if v]  # fmt: skip
        if given:
            raise DomainError(f"{', '.join(given)} do not apply to stored maps")
        from .errors import FileFormatError
        from .synthesis.io import read

        maps = []
        for s in stored:
            if not FsPath(s).exists():
                raise FileFormatError(f"stored map {s!r} does not exist")
            try:
                for k in range(_slice_count(s)):  # an atlas store: every slice
                    maps.append(read(s, theta_index=k))
            except (ValueError, KeyError, OSError) as exc:
                raise FileFormatError(f"{s!r} is not a ksynth synthesis map: {exc}") from exc
    else:
        from .synthesis import synthesis

        system = _system(args.source[0], args.radius)
        res = args.resolution or 201
        maps = []
        for th in _view_thetas(args):
            maps.append(synthesis(system, th, extent=args.extent, resolution=res))
            print(f"slice θ = {th:.6g}: {maps[-1]}", file=sys.stderr)
    out = view.to_html(maps, args.out, title=args.title)
    print(f"wrote {out} ({len(maps)} slice{'s' * (len(maps) > 1)})")
    return 0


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
