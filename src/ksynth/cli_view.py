"""The figure commands of ``ksynth``: ``view`` and ``demo``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path as FsPath

from .cli_common import _system, _writable


def _cmd_demo(args: argparse.Namespace) -> int:
    from .demo import draw_demo

    _writable(args.out, "--out")
    out = draw_demo(args.out)
    print(f"wrote {out}")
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
