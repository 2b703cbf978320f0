"""The synthesis commands of ``ksynth``: ``synthesis``, ``classify``, ``walk`` and ``atlas``."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from .cli_common import _fmt, _progress_bar, _save_plot, _system, _writable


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
        _save_plot(m, args.out)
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
        _save_plot(s, args.out)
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
