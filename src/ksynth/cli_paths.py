"""The path commands of ``ksynth``: ``systems``, ``path``, ``certify`` and ``warmup``."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any

from .cli_common import _fmt, _system, _writable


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
