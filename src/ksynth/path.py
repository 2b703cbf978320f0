"""Paths: a start pose and a sequence of (control, duration) segments of one system.

:class:`Path` holds one path; :class:`PathBatch` holds many paths of one system as arrays
of control indices and durations, with a vectorized :meth:`PathBatch.end`.

Poses are ``(3,)`` arrays ``(x, y, θ)`` for planar systems and ``(4, 4)`` homogeneous
matrices for spatial ones (see :mod:`ksynth.geometry`). The length of a path is its total
time; with unit speed it is the distance travelled.

The pieces: :mod:`ksynth.path_words` (:func:`format_word`, :func:`parse_word`) and
:mod:`ksynth.path_poses` (a start and a rigid transform checked, the exact flow of a
segment); this module re-exports their names.

Examples
--------
>>> import numpy as np
>>> from ksynth import Path, systems
>>> car = systems.dubins(radius=1.0)
>>> p = Path(car, start=(0, 0, 0), segments=[("L", np.pi / 2), ("S", 1.0)])
>>> p.word, p.length
('LS', 2.5707963267948966)
>>> np.round(p.end(), 12)
array([1.        , 2.        , 1.57079633])
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from ._kernels import load
from .controls import Control, System
from .errors import DimensionMismatchError, DomainError, ShapeError, UnknownControlError
from .geometry import se2, se3
from .path_poses import _check_rigid, _check_start, _flow
from .path_words import _is_cusp as _is_cusp
from .path_words import format_word, parse_word

__all__ = ["Path", "PathBatch", "format_word", "parse_word"]

Array = NDArray[np.float64]


class Path:
    """A path of a system: a start pose and segments ``(control, duration >= 0)``.

    Parameters
    ----------
    system : System
    start : array_like, shape (3,) (planar) or (4, 4) (spatial)
    segments : sequence of (Control or str, float)
        Controls given by value or by name; durations finite and >= 0.
    meta : mapping, optional
        Free-form facts about how the path was found (solver, bounds); kept in
        :meth:`to_dict`.

    Raises
    ------
    UnknownControlError, NegativeDurationError, NonFiniteError, ShapeError, DimensionMismatchError
    """

    # _start/_durations are built on first use from _raw (start, durations) for paths made by
    # the solvers (``_trusted``): two read-only arrays cost more than a closed-form query.
    __slots__ = ("_certs", "_controls", "_durations", "_meta", "_raw", "_start", "_system")
    _start: Array
    _durations: Array
    _raw: tuple[ArrayLike, Sequence[float]] | None

    def __init__(
        self,
        system: System,
        start: ArrayLike,
        segments: Sequence[tuple[Control | str, float]] = (),
        *,
        meta: Mapping[str, Any] | None = None,
    ) -> None:
        if not isinstance(system, System):
            raise UnknownControlError(f"system must be a ksynth.System, got {system!r}")
        controls: list[Control] = []
        durs: list[float] = []
        for i, seg in enumerate(segments):
            try:
                c, t = seg
            except (TypeError, ValueError):
                raise ShapeError(
                    f"segments[{i}] must be a pair (control, duration), got {seg!r}"
                ) from None
            if isinstance(c, Control) and c.dim != system.dim:
                raise DimensionMismatchError(
                    f"segments[{i}]: control {c.name!r} is {c.dim}-D, system is {system.dim}-D"
                )
            controls.append(system[system.index(c)])
            d = _validate.durations(t, f"duration of segments[{i}]")
            if d.ndim:
                raise ShapeError(f"duration of segments[{i}] must be a number, got {t!r}")
            durs.append(float(d))
        self._system = system
        self._start = _check_start(system, start)
        self._start.flags.writeable = False
        self._controls = tuple(controls)
        self._durations = np.array(durs, dtype=np.float64)
        self._durations.flags.writeable = False
        self._raw = None
        self._meta = dict(meta or {})

    @classmethod
    def _trusted(
        cls,
        system: System,
        start: ArrayLike,
        controls: Sequence[Control],
        durations: Sequence[float],
        meta: Mapping[str, Any] | None = None,
    ) -> Path:
        """A path from parts the caller guarantees valid (internal, for the solvers).

        ``controls`` must be controls of ``system``, ``durations`` finite and >= 0 and
        ``start`` a valid pose. Skips the per-segment checks of :meth:`__init__`, which
        dominate the latency of a single closed-form query.
        """
        p = cls.__new__(cls)
        p._system = system
        p._raw = (start, durations)
        p._controls = tuple(controls)
        p._meta = dict(meta) if meta else {}
        return p

    def _arrays(self) -> None:
        """Build the read-only ``_start`` and ``_durations`` of a ``_trusted`` path."""
        assert self._raw is not None
        start, durations = self._raw
        st = np.array(start, dtype=np.float64)
        st.flags.writeable = False
        d = np.array(durations, dtype=np.float64)
        d.flags.writeable = False
        self._start, self._durations, self._raw = st, d, None

    @classmethod
    def from_word(
        cls, system: System, start: ArrayLike, word: str | Sequence[str], durations: ArrayLike
    ) -> Path:
        """A path from a word (see :func:`parse_word`) and its durations."""
        names = parse_word(system, word)
        d = _validate.durations(durations, "durations")
        if d.shape != (len(names),):
            raise ShapeError(f"durations must have shape ({len(names)},), got {d.shape}")
        return cls(system, start, list(zip(names, d.tolist(), strict=True)))

    # -- read-only attributes ---------------------------------------------------------
    @property
    def system(self) -> System:
        return self._system

    @property
    def start(self) -> Array:
        """The start pose, shape (3,) or (4, 4) (read-only)."""
        if self._raw is not None:
            self._arrays()
        return self._start

    @property
    def controls(self) -> tuple[Control, ...]:
        return self._controls

    @property
    def names(self) -> tuple[str, ...]:
        """Control names in execution order."""
        return tuple(c.name for c in self._controls)

    @property
    def durations(self) -> Array:
        """Segment durations, shape (n,) (read-only)."""
        if self._raw is not None:
            self._arrays()
        return self._durations

    @property
    def segments(self) -> tuple[tuple[Control, float], ...]:
        return tuple(zip(self._controls, self.durations.tolist(), strict=True))

    @property
    def meta(self) -> dict[str, Any]:
        """Facts about how the path was found (a copy)."""
        return dict(self._meta)

    @property
    def word(self) -> str:
        """The word (see :func:`format_word`)."""
        return format_word(self._system, self.names)

    @property
    def length(self) -> float:
        """Total duration (= length travelled at unit speed)."""
        return float(self.durations.sum())

    @property
    def dim(self) -> int:
        return self._system.dim

    def __len__(self) -> int:
        return len(self._controls)

    # -- kinematics -------------------------------------------------------------------
    def poses(self) -> Array:
        """Poses at the segment boundaries, shape (n + 1, 3) or (n + 1, 4, 4), exact."""
        out = [self.start]
        q = self.start
        for c, t in zip(self._controls, self.durations, strict=True):
            q = _flow(self.dim, q, c.vector, np.asarray(t))
            out.append(q)
        return np.stack(out)

    def end(self) -> Array:
        """The exact end pose (products of exact exponentials)."""
        return self.poses()[-1]

    def pose_at(self, t: ArrayLike) -> Array:
        """Poses at times ``t`` (clipped to ``[0, length]``), shape ``t.shape + pose shape``."""
        tt = np.clip(_validate.finite(t, "t"), 0.0, self.length)
        if not self._controls:
            return np.broadcast_to(self.start, (*tt.shape, *self.start.shape)).copy()
        cum = np.concatenate([[0.0], np.cumsum(self.durations)])
        seg = np.clip(np.searchsorted(cum, tt, side="right") - 1, 0, len(self._controls) - 1)
        q = self.poses()[seg]
        tw = np.array([c.twist for c in self._controls])[seg]
        return _flow(self.dim, q, tw, tt - cum[seg])

    def sample(self, n: int | None = None, step: float | None = None) -> Array:
        """Poses along the path, both ends included.

        Parameters
        ----------
        n : int, optional
            Number of poses evenly spaced in time (>= 2).
        step : float, optional
            Largest time between consecutive poses; segment boundaries are included.
            With neither given, 201 evenly spaced times plus the segment boundaries.

        Returns
        -------
        ndarray, shape (m, 3) or (m, 4, 4)
        """
        length = self.length
        cum = np.concatenate([[0.0], np.cumsum(self.durations)])
        if n is not None and step is not None:
            raise ShapeError("give n or step, not both")
        if n is not None:
            if int(n) != n or n < 2:
                raise DomainError(f"n must be an integer >= 2, got {n!r}")
            times = np.linspace(0.0, length, int(n))
        elif step is not None:
            h = float(_validate.positive(step, "step"))
            times = np.unique(np.concatenate([np.arange(0.0, length, h), cum]))
        else:
            times = np.unique(np.concatenate([np.linspace(0.0, length, 201), cum]))
        return self.pose_at(times)

    def moved(self, g: ArrayLike) -> Path:
        """The same segments from the start ``g ∘ start`` (left-invariance, references §1.1)."""
        if self.dim == 2:
            new = se2.compose(g, self.start)
        else:
            new = se3.compose(g, self.start)
        return Path(self._system, new, self.segments, meta=self._meta)

    def certificate(self, tol: float = 1e-9) -> Any:
        """The PMP certificate of this path: the alias of :func:`ksynth.pmp.certify`.

        ``path.certificate(tol)`` is ``ksynth.pmp.certify(path, tol)``, which is the
        implementation, with its default ``controls`` and ``min_duration``, cached on the
        path per ``tol``. For another control set or ``min_duration``, call
        :func:`ksynth.pmp.certify`.

        Parameters
        ----------
        tol : float
            As :func:`ksynth.pmp.certify`.

        Returns
        -------
        ksynth.pmp.Certificate
        """
        from .pmp import certify  # lazy: keeps ``import ksynth.path`` light

        cache: dict[float, Any] | None = getattr(self, "_certs", None)
        if cache is None:
            cache = {}
            self._certs = cache
        key = float(tol)
        if key not in cache:
            cache[key] = certify(self, key)
        return cache[key]

    # -- serialisation ----------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready dict; floats round-trip exactly through ``json``."""
        d: dict[str, Any] = {
            "system": self._system.to_dict(),
            "start": self.start.tolist(),
            "segments": [
                {"control": c.name, "duration": float(t)}
                for c, t in zip(self._controls, self.durations, strict=True)
            ],
            "word": self.word,
            "length": self.length,
        }
        if self._meta:
            d["meta"] = self._meta
        return d

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Path:
        """Inverse of :meth:`to_dict` (``word`` and ``length`` are derived, not read).

        Raises
        ------
        ShapeError
            If ``data`` or one of its segments lacks a key or has the wrong type.
        ControlError, UnknownControlError, NegativeDurationError, NonFiniteError
            For bad values (see :class:`Path`, :meth:`System.from_dict`).
        """
        if not isinstance(data, Mapping):
            raise ShapeError(f"a path must be a mapping (a JSON object), got {type(data).__name__}")
        missing = [k for k in ("system", "start", "segments") if k not in data]
        if missing:
            raise ShapeError(
                f"a path needs the keys 'system', 'start' and 'segments'; missing {missing}"
            )
        system = System.from_dict(data["system"])
        raw = data["segments"]
        if isinstance(raw, str | bytes | Mapping) or not isinstance(raw, Sequence):
            raise ShapeError(f"a path's 'segments' must be a list, got {raw!r}")
        segs = []
        for i, s in enumerate(raw):
            if not isinstance(s, Mapping) or not {"control", "duration"} <= set(s):
                raise ShapeError(
                    f"segments[{i}] must be a mapping with 'control' and 'duration', got {s!r}"
                )
            segs.append((s["control"], s["duration"]))
        meta = data.get("meta")
        if meta is not None and not isinstance(meta, Mapping):
            raise ShapeError(f"a path's 'meta' must be a mapping, got {meta!r}")
        return cls(system, data["start"], segs, meta=meta)

    def to_json(self, **kwargs: Any) -> str:
        """This path as JSON text (:meth:`to_dict`; keyword arguments go to :func:`json.dumps`)."""
        return json.dumps(self.to_dict(), **kwargs)

    @classmethod
    def from_json(cls, text: str) -> Path:
        """Inverse of :meth:`to_json`.

        Raises
        ------
        FileFormatError
            If ``text`` is empty or not valid JSON; otherwise as :meth:`from_dict`.
        """
        return cls.from_dict(_validate.parse_json(text, "<text>", "path JSON"))

    @classmethod
    def from_file(cls, path: str | os.PathLike[str]) -> Path:
        """Read a path written by :meth:`to_json` (the ``ksynth path --json`` output).

        Raises
        ------
        FileFormatError
            If the file is missing, a directory, not UTF-8 text, or not valid JSON;
            otherwise as :meth:`from_dict`.
        """
        text = _validate.read_text(path, "path file")
        return cls.from_dict(_validate.parse_json(text, path, "path file"))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Path):
            return NotImplemented
        return (
            self._system == other._system
            and np.array_equal(self.start, other.start)
            and self._controls == other._controls
            and np.array_equal(self.durations, other.durations)
        )

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        s = np.array2string(
            self.start if self.dim == 2 else self.start[:3, 3], precision=4, separator=", "
        )
        segs = ", ".join(f"{c.name} {t:.6g}" for c, t in self.segments)
        return (
            f"Path({self._system.name}, start={s}, word={self.word!r}, "
            f"length={self.length:.10g}, segments=[{segs}])"
        )


class PathBatch:
    """Many paths of one system, as arrays (no Python objects per path).

    Parameters
    ----------
    system : System
    start : array_like, shape (..., 3) (planar) or (..., 4, 4) (spatial)
        Broadcast against the leading shape of ``controls``.
    controls : array_like of int, shape (..., K)
        Indices into ``system.controls``; ``-1`` marks an unused slot (its duration must be 0).
    durations : array_like, shape (..., K)
        Durations >= 0.

    Examples
    --------
    >>> import numpy as np
    >>> from ksynth import PathBatch, systems
    >>> car = systems.dubins()
    >>> b = PathBatch(car, np.zeros(3), [[0, 1, 2], [2, -1, -1]], [[1.0, 2.0, 1.0], [np.pi, 0, 0]])
    >>> b.end().shape, b.length
    ((2, 3), array([4.        , 3.14159265]))
    """

    __slots__ = ("_controls", "_durations", "_start", "_system")

    def __init__(
        self, system: System, start: ArrayLike, controls: ArrayLike, durations: ArrayLike
    ) -> None:
        self._system = system
        tail = (3,) if system.dim == 2 else (4, 4)
        st = _validate.finite(start, "start", tail)
        idx = np.asarray(controls)
        if idx.dtype.kind not in "iu":
            raise ShapeError(f"controls must be an integer array, got dtype {idx.dtype}")
        dur = _validate.durations(durations, "durations")
        if idx.ndim < 1 or idx.shape != dur.shape:
            raise ShapeError(
                f"controls and durations must have the same shape (..., K), got "
                f"{idx.shape} and {dur.shape}"
            )
        m = len(system)
        if idx.size and (idx.min() < -1 or idx.max() >= m):
            raise UnknownControlError(
                f"control indices must be in [-1, {m}), got {idx.min()}..{idx.max()}"
            )
        if np.any(dur[idx < 0] != 0):
            raise DomainError("durations of unused slots (controls == -1) must be 0")
        lead = _validate.broadcast(("start", st, len(tail)), ("controls", idx, 1))
        if system.dim == 3:
            _check_rigid(st, "start")
        self._start = np.broadcast_to(st, (*lead, *tail))
        self._controls = np.broadcast_to(idx.astype(np.intp), (*lead, idx.shape[-1]))
        self._durations = np.broadcast_to(dur, (*lead, idx.shape[-1]))

    @classmethod
    def from_paths(cls, paths: Sequence[Path]) -> PathBatch:
        """Stack paths of one system (padded with unused slots)."""
        if not paths:
            raise ShapeError("paths must not be empty")
        system = paths[0].system
        k = max(len(p) for p in paths)
        idx = -np.ones((len(paths), k), dtype=np.intp)
        dur = np.zeros((len(paths), k))
        for i, p in enumerate(paths):
            if p.system != system:
                raise DimensionMismatchError(f"paths[{i}] belongs to another system")
            idx[i, : len(p)] = system.indices(p.names)
            dur[i, : len(p)] = p.durations
        return cls(system, np.stack([p.start for p in paths]), idx, dur)

    @property
    def system(self) -> System:
        return self._system

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(self._controls.shape[:-1])

    @property
    def start(self) -> Array:
        return self._start

    @property
    def controls(self) -> NDArray[np.intp]:
        return self._controls

    @property
    def durations(self) -> Array:
        return self._durations

    @property
    def length(self) -> Array:
        """Total durations, shape (...)."""
        return self._durations.sum(axis=-1)

    def __len__(self) -> int:
        return self.shape[0] if self.shape else 1

    def end(self) -> Array:
        """End poses, shape (..., 3) or (..., 4, 4).

        Planar batches run a compiled kernel (numba, parallel over paths); spatial batches one
        vectorized flow per segment slot.
        """
        if self._system.dim == 2:
            batch_end_se2 = load("geometry").batch_end_se2  # numba: compiled on first use

            k = self._controls.shape[-1]
            out = np.empty((*self.shape, 3))
            batch_end_se2(
                np.ascontiguousarray(self._start).reshape(-1, 3),
                np.ascontiguousarray(self._controls).reshape(-1, k),
                np.ascontiguousarray(self._durations).reshape(-1, k),
                self._system.twists,
                out.reshape(-1, 3),
            )
            return out
        twists = np.vstack([self._system.twists, np.zeros((1, 6))])
        q = np.array(self._start, dtype=np.float64)
        for j in range(self._controls.shape[-1]):
            q = _flow(self._system.dim, q, twists[self._controls[..., j]], self._durations[..., j])
        return q

    def pose_at(self, s: ArrayLike) -> Array:
        """Poses at times ``s`` along every path (exact flow), clipped to ``[0, length]``.

        Parameters
        ----------
        s : array_like, shape broadcastable with ``(...)``
            Time (= arc length at unit speed) from each path's start.

        Returns
        -------
        ndarray, shape (broadcast of ``(...)`` and ``s.shape``) + pose shape
            ``s = 0`` gives the start, ``s >= length`` the end (:meth:`end`).
        """
        sv = _validate.finite(s, "s")
        try:
            shape = np.broadcast_shapes(self.shape, sv.shape)
        except ValueError:
            raise ShapeError(
                f"s of shape {sv.shape} does not broadcast with the batch's shape {self.shape}"
            ) from None
        tail = self._start.shape[len(self.shape) :]
        k = self._controls.shape[-1]
        twists = np.vstack([self._system.twists, np.zeros((1, self._system.twists.shape[1]))])
        idx = np.broadcast_to(self._controls, (*shape, k))
        dur = np.broadcast_to(self._durations, (*shape, k))
        q = np.array(np.broadcast_to(self._start, (*shape, *tail)), dtype=np.float64)
        left = np.clip(np.broadcast_to(sv, shape), 0.0, None)
        for j in range(k):
            step = np.minimum(left, dur[..., j])
            q = _flow(self._system.dim, q, twists[idx[..., j]], step)
            left = left - step
        return q

    def path(self, i: int | tuple[int, ...]) -> Path:
        """The ``i``-th path as a :class:`Path` (unused slots dropped)."""
        idx = self._controls[i]
        dur = self._durations[i]
        if idx.ndim != 1:
            raise ShapeError(f"index {i!r} does not select a single path")
        segs = [
            (self._system.controls[int(c)], float(t))
            for c, t in zip(idx, dur, strict=True)
            if c >= 0
        ]
        return Path(self._system, self._start[i], segs)

    def word(self, i: int | tuple[int, ...]) -> str:
        return self.path(i).word

    def __repr__(self) -> str:
        return (
            f"PathBatch({self._system.name}, shape={self.shape}, slots={self._controls.shape[-1]})"
        )
