"""Drawing paths with matplotlib (the ``plot`` extra). matplotlib is imported on use only."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .errors import DimensionMismatchError
from .path import Path
from .style import control_colours

__all__ = ["draw_pose", "plot_path"]


def _axes(ax: Any) -> Any:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=(5, 5))
    return ax


def draw_pose(ax: Any, pose: ArrayLike, size: float = 0.3, **kwargs: Any) -> None:
    """Draw a planar pose as an arrow of length ``size`` along its heading."""
    x, y, th = (float(v) for v in np.asarray(pose, dtype=float))
    kw = {"color": "k", "width": 0.012 * size / 0.3, "length_includes_head": True,
          "head_width": 0.12 * size / 0.3 * 1.5}  # fmt: skip
    kw.update(kwargs)
    ax.arrow(x, y, size * np.cos(th), size * np.sin(th), **kw)


def plot_path(
    path: Path,
    ax: Any = None,
    *,
    circles: bool = False,
    label: str | None = None,
    pose_size: float | None = None,
    linewidth: float = 2.0,
) -> Any:
    """Draw a planar path, one colour per control, with its start and end poses.

    Colours come from :func:`ksynth.style.control_colours` (dark, distinct from the
    region and curve colours of a synthesis map); a segment in reverse gear (its body
    origin moving backwards, ``vx < 0``) is dashed. Each control used gets a legend entry.

    Parameters
    ----------
    path : Path
        A planar path.
    ax : matplotlib Axes, optional
        Drawn into a new figure when omitted.
    circles : bool
        Also draw the full turning circle of every rotation segment (dashed).
    label : str, optional
        Legend label; defaults to the word and length.
    pose_size : float, optional
        Arrow length of the start (green) and end (red) poses; default 6 % of the
        path's extent.

    Returns
    -------
    matplotlib Axes
    """
    if path.dim != 2:
        raise DimensionMismatchError("plot_path draws planar paths; path is 3-D")
    fresh = ax is None
    ax = _axes(ax)
    names = path.system.names
    colours = control_colours(len(names))
    poses = path.poses()
    labelled = {str(h.get_label()) for h in ax.get_lines()}
    for i, (c, t) in enumerate(path.segments):
        if t <= 0:
            continue
        seg = Path(path.system, poses[i], [(c, t)]).sample()
        colour = colours[names.index(c.name)]
        ls = "--" if c.twist[0] < 0 else "-"  # reverse gear dashed
        tag = f"control {c.name}"
        ax.plot(seg[:, 0], seg[:, 1], color=colour, lw=linewidth, ls=ls, solid_capstyle="round",
                label=tag if tag not in labelled else None)  # fmt: skip
        labelled.add(tag)
        body_centre = c.center
        if circles and body_centre is not None and c.speed > 0:
            centre = poses[i][:2] + _rot(poses[i][2]) @ body_centre
            radius = float(np.linalg.norm(body_centre))
            ang = np.linspace(0, 2 * np.pi, 181)
            ax.plot(centre[0] + radius * np.cos(ang), centre[1] + radius * np.sin(ang),
                    color=colour, lw=0.6, ls="--", alpha=0.6)  # fmt: skip
    if pose_size is None:
        pts = path.sample()[:, :2]
        pose_size = 0.06 * max(float(np.ptp(pts, axis=0).max()), 1e-3)
    draw_pose(ax, path.start, pose_size, color="tab:green")
    draw_pose(ax, path.end(), pose_size, color="tab:red")
    text = label if label is not None else f"{path.word}  ({path.length:.4g})"
    ax.plot([], [], color="k", lw=0, label=text)
    if fresh:
        ax.set_aspect("equal", adjustable="datalim")
    return ax


def plot_path_3d(path: Path, ax: Any = None, *, frames: int = 6, linewidth: float = 2.0) -> Any:
    """Draw a spatial path in 3-D: one colour per control, body frames along it.

    Parameters
    ----------
    path : Path
        A spatial path.
    ax : matplotlib 3-D Axes, optional
        Drawn into a new figure when omitted.
    frames : int
        Body frames (x red, y green, z blue) drawn at this many evenly spaced times, the
        start and end included.

    Returns
    -------
    matplotlib Axes (3-D)
    """
    import matplotlib.pyplot as plt

    if path.dim != 3:
        raise DimensionMismatchError("plot_path_3d draws spatial paths; use plot_path")
    if ax is None:
        ax = plt.figure(figsize=(6.4, 5.6)).add_subplot(projection="3d")
    names = path.system.names
    colours = control_colours(len(names))
    poses = path.poses()
    labelled: set[str] = set()
    for i, (c, t) in enumerate(path.segments):
        if t <= 0:
            continue
        seg = Path(path.system, poses[i], [(c, t)]).sample()[:, :3, 3]
        tag = f"control {c.name}"
        ax.plot(seg[:, 0], seg[:, 1], seg[:, 2], color=colours[names.index(c.name)],
                lw=linewidth, label=tag if tag not in labelled else None)  # fmt: skip
        labelled.add(tag)
    pts = path.sample()[:, :3, 3]
    size = 0.08 * max(float(np.ptp(pts, axis=0).max()), 1e-3)
    for q in path.sample(n=max(int(frames), 2)):
        for k, col in enumerate(("tab:red", "tab:green", "tab:blue")):
            a = q[:3, 3]
            b = a + size * q[:3, k]
            ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=col, lw=1.0)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    mid, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 1e-3)
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    return ax


def _rot(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])
