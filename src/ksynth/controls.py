"""Controls (constant body-frame motions) and systems (named sets of them).

A :class:`Control` is a named constant body twist. In 2-D the twist is
``(vx, vy, omega)``; in 3-D it is ``(vx, vy, vz, wx, wy, wz)`` (linear part first). Every
control is either a *rotation* about a body-fixed centre (2-D) or a body-fixed axis through
a body-fixed point (3-D), or a *translation*. Screw motions (3-D twists with ``v·ω ≠ 0``)
are outside the seed paper's class and are rejected.

A :class:`System` is an immutable, ordered, named set of controls of one dimension.

Examples
--------
>>> from ksynth import Control, System
>>> L = Control.rotation(center=(0, 1), omega=1, name="L")
>>> L.twist
(1.0, 0.0, 1.0)
>>> S = Control.translation(velocity=(1, 0), name="S")
>>> car = System([L, S], name="left-only car")
>>> car.names
('L', 'S')
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path as _FsPath
from typing import Any, Generic, TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _validate
from .errors import (
    ControlError,
    DimensionMismatchError,
    DuplicateControlError,
    EmptyControlSetError,
    FileFormatError,
    ShapeError,
    UnknownControlError,
)
from .geometry.twists import spatial_twists

__all__ = ["Control", "System"]

# Relative size of v·ω below which a 3-D twist counts as a pure rotation.
_SCREW_TOL = 1e-12


def _fmt(v: float) -> str:
    return f"{v:g}"


def _check_name(name: Any) -> str:
    if not isinstance(name, str) or not name or any(ch.isspace() for ch in name) or "|" in name:
        raise ControlError(f"name must be a non-empty string without spaces or '|', got {name!r}")
    return name


@dataclass(frozen=True)
class Control:
    """A named constant body twist.

    Parameters
    ----------
    name : str
        Label used in words (``"L"``, ``"S"``, ``"R+"``...). No spaces, no ``|``.
    twist : sequence of float, length 3 or 6
        2-D ``(vx, vy, omega)`` or 3-D ``(vx, vy, vz, wx, wy, wz)`` in the body frame;
        the linear part is the velocity of the body origin.

    Raises
    ------
    ShapeError
        If the twist does not have 3 or 6 entries.
    NonFiniteError
        If an entry is NaN or inf.
    ControlError
        For a zero twist, a 3-D screw motion, or a bad name.
    """

    name: str
    twist: tuple[float, ...]

    def __post_init__(self) -> None:
        _check_name(self.name)
        t = _validate.finite(self.twist, f"twist of control {self.name!r}")
        if t.ndim != 1 or t.shape[0] not in (3, 6):
            raise ShapeError(
                f"twist of control {self.name!r} must have 3 (2-D) or 6 (3-D) entries, "
                f"got shape {t.shape}"
            )
        if not np.any(t):
            raise ControlError(f"control {self.name!r} has a zero twist: it does not move")
        if t.shape[0] == 6:
            v, w = t[:3], t[3:]
            nv, nw = float(np.linalg.norm(v)), float(np.linalg.norm(w))
            if nv > 0 and nw > 0 and abs(float(v @ w)) > _SCREW_TOL * nv * nw:
                raise ControlError(
                    f"control {self.name!r} is a screw motion (v·ω = {float(v @ w):g} ≠ 0); "
                    "only rotations about an axis and translations are supported"
                )
        object.__setattr__(self, "twist", tuple(float(x) for x in t))

    # -- constructors -----------------------------------------------------------------
    @classmethod
    def rotation(
        cls,
        center: ArrayLike,
        omega: ArrayLike,
        name: str | None = None,
    ) -> Control:
        """A rotation about a body-fixed centre (2-D) or axis (3-D).

        Parameters
        ----------
        center : array_like, shape (2,) or (3,)
            The rotation centre in body coordinates (in 3-D, any point of the axis).
        omega : float (2-D) or array_like, shape (3,) (3-D)
            The rotation rate (rad per unit time, CCW positive) or the body angular
            velocity vector.
        name : str, optional
            Defaults to a description of the rotation.

        Notes
        -----
        The body-origin velocity is ``v = ω × (0 - r)`` (references §1.2, §6.1).

        Examples
        --------
        >>> Control.rotation(center=(0, -1), omega=-1, name="R").twist
        (1.0, 0.0, -1.0)
        >>> Control.rotation(center=(0, 1, 0), omega=(0, 0, 1), name="yaw").twist
        (1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        """
        r = _validate.finite(center, "center")
        w = _validate.finite(omega, "omega")
        if r.shape == (2,) and w.shape == ():
            if w == 0:
                raise ControlError("omega of a rotation must be non-zero, got 0.0")
            v = (float(w) * r[1], -float(w) * r[0])
            twist: tuple[float, ...] = (v[0] + 0.0, v[1] + 0.0, float(w))
            label = f"rot({_fmt(r[0])},{_fmt(r[1])};{float(w):+g})"
        elif r.shape == (3,) and w.shape == (3,):
            if not np.any(w):
                raise ControlError("omega of a rotation must be a non-zero vector, got 0")
            v3 = np.cross(r, w)
            twist = (*(float(x) + 0.0 for x in v3), *(float(x) for x in w))
            label = "rot(" + ",".join(map(_fmt, r)) + ";" + ",".join(map(_fmt, w)) + ")"
        else:
            raise ShapeError(
                "rotation needs center shape (2,) with scalar omega (2-D), or center (3,) "
                f"with omega (3,) (3-D); got center {r.shape}, omega {w.shape}"
            )
        return cls(name if name is not None else label, twist)

    @classmethod
    def translation(cls, velocity: ArrayLike, name: str | None = None) -> Control:
        """A translation with a constant body-frame velocity, shape (2,) or (3,).

        Examples
        --------
        >>> Control.translation(velocity=(1, 0), name="S").twist
        (1.0, 0.0, 0.0)
        """
        v = _validate.finite(velocity, "velocity")
        if v.shape not in ((2,), (3,)):
            raise ShapeError(f"velocity must have shape (2,) or (3,), got {v.shape}")
        if not np.any(v):
            raise ControlError("velocity of a translation must be non-zero")
        twist = (*(float(x) for x in v), *([0.0] if v.shape == (2,) else [0.0] * 3))
        label = "tr(" + ",".join(map(_fmt, v)) + ")"
        return cls(name if name is not None else label, twist)

    # -- properties -------------------------------------------------------------------
    @property
    def dim(self) -> int:
        """2 for a planar control, 3 for a spatial one."""
        return 2 if len(self.twist) == 3 else 3

    @property
    def vector(self) -> NDArray[np.float64]:
        """The twist as a float array, shape (3,) or (6,)."""
        return np.array(self.twist)

    @property
    def velocity(self) -> NDArray[np.float64]:
        """Body-frame velocity of the body origin, shape (2,) or (3,)."""
        return np.array(self.twist[:2] if self.dim == 2 else self.twist[:3])

    @property
    def omega(self) -> Any:
        """Rotation rate (2-D, a float) or body angular velocity (3-D, shape (3,))."""
        return self.twist[2] if self.dim == 2 else np.array(self.twist[3:])

    @property
    def rate(self) -> float:
        """``|ω|``: the magnitude of the rotation rate (0 for a translation)."""
        return abs(self.twist[2]) if self.dim == 2 else float(np.linalg.norm(self.twist[3:]))

    @property
    def speed(self) -> float:
        """``|v|``: the speed of the body origin."""
        return float(np.linalg.norm(self.velocity))

    @property
    def is_rotation(self) -> bool:
        """True for a rotation, False for a translation."""
        return self.rate > 0

    @property
    def is_translation(self) -> bool:
        return not self.is_rotation

    @property
    def center(self) -> NDArray[np.float64] | None:
        """Body-frame rotation centre, or None for a translation.

        2-D: ``(-vy/ω, vx/ω)``. 3-D: the point of the axis nearest the body origin,
        ``ω × v / |ω|²`` (references §1.2, §6.1).
        """
        if not self.is_rotation:
            return None
        if self.dim == 2:
            vx, vy, rate = self.twist
            return np.array([-vy / rate, vx / rate]) + 0.0
        v, w = np.array(self.twist[:3]), np.array(self.twist[3:])
        return np.cross(w, v) / float(w @ w) + 0.0

    @property
    def axis(self) -> NDArray[np.float64] | None:
        """Unit rotation axis in the body frame (3-D: ``ω/|ω|``; 2-D: ``±e_z`` as shape (3,))."""
        if not self.is_rotation:
            return None
        if self.dim == 2:
            return np.array([0.0, 0.0, math.copysign(1.0, self.twist[2])])
        w = np.array(self.twist[3:])
        return w / np.linalg.norm(w)

    def reversed(self, name: str | None = None) -> Control:
        """The same motion run backwards (twist negated)."""
        return Control(name if name is not None else self.name + "~", tuple(-x for x in self.twist))

    def describe(self) -> str:
        """One line for people: kind, centre or velocity, rate."""
        if self.is_rotation:
            c = self.center
            assert c is not None
            cs = "(" + ", ".join(_fmt(x) for x in c) + ")"
            if self.dim == 2:
                return f"rotation about body point {cs}, ω = {_fmt(self.twist[2])}"
            w = "(" + ", ".join(_fmt(x) for x in self.twist[3:]) + ")"
            return f"rotation about the axis through {cs}, ω = {w}"
        v = "(" + ", ".join(_fmt(x) for x in self.velocity) + ")"
        return f"translation, v = {v}"

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "twist": list(self.twist)}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Control:
        """Read ``{"name", "twist"}``, ``{"name", "center", "omega"}`` or ``{"name", "velocity"}``.

        Raises
        ------
        ControlError
            If ``data`` is not a mapping or has none of those key sets; the errors of
            :class:`Control` for bad values.
        """
        if not isinstance(data, Mapping):
            raise ControlError(f"a control must be a mapping, got {data!r}")
        name = data.get("name")
        if "twist" in data:
            return cls(name, _numbers(data["twist"], f"twist of control {name!r}"))  # type: ignore[arg-type]
        if "center" in data and "omega" in data:
            return cls.rotation(data["center"], data["omega"], name=name)
        if "velocity" in data:
            return cls.translation(data["velocity"], name=name)
        raise ControlError(
            f"control {name!r} needs 'twist', or 'center' and 'omega', or 'velocity'; "
            f"got keys {sorted(map(str, data))}"
        )


def _numbers(x: Any, name: str) -> tuple[float, ...]:
    """A sequence of numbers from a parsed file (not a string, not a mapping)."""
    if isinstance(x, str | bytes | Mapping) or not isinstance(x, Iterable):
        raise ShapeError(f"{name} must be a list of numbers, got {x!r}")
    return tuple(x)


@dataclass(frozen=True)
class System:
    """An immutable, ordered, named set of controls of one dimension.

    Parameters
    ----------
    controls : iterable of Control
        At least one; names and twists must be distinct; all 2-D or all 3-D.
    name : str
        A label for people (the solvers look at the controls, never at the name).
    dim : int, optional
        2 or 3; checked against the controls when given.

    Raises
    ------
    EmptyControlSetError, DuplicateControlError, DimensionMismatchError
    """

    controls: tuple[Control, ...]
    name: str = "custom"
    dim: int = field(default=0)

    def __post_init__(self) -> None:
        ctrls = tuple(self.controls) if isinstance(self.controls, Iterable) else ()
        if not ctrls:
            raise EmptyControlSetError("controls must hold at least one control, got none")
        for c in ctrls:
            if not isinstance(c, Control):
                raise ControlError(f"controls must be Control objects, got {c!r}")
        dims = {c.dim for c in ctrls}
        want = self.dim or (3 if 3 in dims else 2)
        if want not in (2, 3):
            raise DimensionMismatchError(f"dim must be 2 or 3, got {self.dim!r}")
        for c in ctrls:
            if c.dim != want:
                raise DimensionMismatchError(
                    f"control {c.name!r} is {c.dim}-D but the system is {want}-D"
                )
        seen: dict[str, Control] = {}
        twists: dict[tuple[float, ...], str] = {}
        for c in ctrls:
            if c.name in seen:
                raise DuplicateControlError(f"two controls are named {c.name!r}")
            if c.twist in twists:
                raise DuplicateControlError(
                    f"controls {twists[c.twist]!r} and {c.name!r} have the same twist {c.twist}"
                )
            seen[c.name] = c
            twists[c.twist] = c.name
        object.__setattr__(self, "controls", ctrls)
        object.__setattr__(self, "dim", want)

    # -- access -----------------------------------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Control names, in order."""
        return tuple(c.name for c in self.controls)

    def chattering_translations(self) -> NDArray[np.float64]:
        """The translations that chattering between two rotations gives and the set lacks.

        The slice ``ω = 0`` of the convex hull of the twists is the polygon of relaxed pure
        translations (Filippov relaxation; references §2.6); its vertices that are not
        translations of the set (and move) are averages of two rotations of opposite sense,
        the averaged controls of chattering (the Dubins ``L`` and ``R`` average to ``S``).
        Returns them as body velocities ``(vx, vy)``, shape (k, 2); k = 0 for most sets.
        """
        return self._chattering.copy()

    @property
    def twists(self) -> NDArray[np.float64]:
        """All twists, shape (m, 3) in 2-D or (m, 6) in 3-D (a new array on each call)."""
        return self._twists.copy()

    # Caches (a System is immutable): ``cached_property`` stores into the instance's
    # ``__dict__``, which a frozen dataclass allows; neither is a field, so equality, hash
    # and ``repr`` are unchanged. Both are read-only; the public accessors return copies.
    @cached_property
    def _twists(self) -> NDArray[np.float64]:
        """All twists, read-only (computed once)."""
        a = np.array([c.twist for c in self.controls])
        a.flags.writeable = False
        return a

    @cached_property
    def _chattering(self) -> NDArray[np.float64]:
        """:meth:`chattering_translations`, read-only (computed once)."""
        a = _chattering_translations(self.twists)
        a.flags.writeable = False
        return a

    def __len__(self) -> int:
        return len(self.controls)

    def __iter__(self) -> Iterator[Control]:
        return iter(self.controls)

    def __contains__(self, item: object) -> bool:
        return item in self.names or item in self.controls

    def index(self, control: str | Control) -> int:
        """Position of a control (given by name or value) in :attr:`controls`."""
        key = control.name if isinstance(control, Control) else control
        try:
            i = self.names.index(key)
        except ValueError:
            raise UnknownControlError(
                f"control {key!r} is not in system {self.name!r} (controls: {', '.join(self.names)})"
            ) from None
        if isinstance(control, Control) and self.controls[i] != control:
            raise UnknownControlError(
                f"control {control.name!r} differs from the system's control of that name"
            )
        return i

    def __getitem__(self, key: str | int) -> Control:
        if isinstance(key, int | np.integer):
            return self.controls[int(key)]
        return self.controls[self.index(key)]

    def indices(self, names: Sequence[str | Control]) -> NDArray[np.intp]:
        """Positions of a sequence of controls, shape (len(names),)."""
        return np.array([self.index(n) for n in names], dtype=np.intp)

    # -- the maximum principle ------------------------------------------------------
    def hamiltonian(self, mu: ArrayLike, pose: ArrayLike) -> NDArray[np.float64]:
        """The Hamiltonian ``H_u = μ · ξ_u(q)`` of every control at the given poses.

        ``ξ_u(q)`` is the spatial twist of control ``u`` at pose ``q`` (the velocity of
        the material point at the world origin, then ``ω``), so a multiplier ``μ`` that
        is constant along a path (the system is left-invariant) gives each control a
        value; the maximum principle runs a control of the largest (``docs/references.md``
        §2.2, §6.2). Same as :func:`ksynth.pmp.hamiltonian`.

        Parameters
        ----------
        mu : array_like, shape (..., 3) (2-D) or (..., 6) (3-D)
            2-D ``(k1, k2, c)``; 3-D ``(k, J)`` (``docs/notation.md``).
        pose : array_like, shape (..., 3) (2-D) or (..., 4, 4) (3-D)
            Broadcasts with the leading shape of ``mu``.

        Returns
        -------
        ndarray, shape (..., m)
            One value per control, in :attr:`controls` order.

        Raises
        ------
        ShapeError
            Wrong trailing shapes, or leading shapes that do not broadcast.
        NonFiniteError
            NaN or inf in ``mu`` or ``pose``.

        Examples
        --------
        >>> import numpy as np
        >>> from ksynth import systems
        >>> car = systems.dubins()
        >>> mu = (-np.sqrt(0.5), -np.sqrt(0.5), 1 + np.sqrt(0.5))  # LSL from (1, 1, 0)
        >>> car.hamiltonian(mu, (0, 0, 0)).round(6)                # L, S, R at the goal
        array([ 1.      , -0.707107, -2.414214])
        >>> car.hamiltonian(mu, [(0, 0, 0), (1, 1, 0)]).shape      # a stack of poses
        (2, 3)
        """
        d = 3 if self.dim == 2 else 6
        m = _validate.finite(mu, "mu", (d,))
        q = _validate.finite(pose, "pose", (3,) if self.dim == 2 else (4, 4))
        _validate.broadcast(("mu", m, 1), ("pose", q, 1 if self.dim == 2 else 2))
        xi = spatial_twists(self._twists, q)
        return np.einsum("...mj,...j->...m", xi, m)

    def optimal_control(self, mu: ArrayLike, pose: ArrayLike) -> NDArray[np.intp]:
        """The index of a control of largest Hamiltonian (the maximum condition).

        Parameters
        ----------
        mu, pose : array_like
            As :meth:`hamiltonian`.

        Returns
        -------
        ndarray of intp, shape (...)
            ``argmax_u H_u``; where several controls tie exactly, the first. Ties that
            last (singular arcs) are decided by higher derivatives, which a single pose
            does not show: read :meth:`hamiltonian` where the top values are close.

        Examples
        --------
        >>> import numpy as np
        >>> from ksynth import systems
        >>> car = systems.dubins()
        >>> mu = (-np.sqrt(0.5), -np.sqrt(0.5), 1 + np.sqrt(0.5))
        >>> car.names[int(car.optimal_control(mu, (0, 0, 0)))]      # the last L of LSL
        'L'
        >>> [car.names[i] for i in car.optimal_control(mu, [(0, 0, 0), (1, 1, 0)])]
        ['L', 'L']
        """
        return np.argmax(self.hamiltonian(mu, pose), axis=-1)

    @property
    def is_reversible(self) -> bool:
        """True when the set is closed under negation (``U = -U``, references §1.1)."""
        tw = {c.twist for c in self.controls}
        return all(tuple(-x + 0.0 for x in t) in tw for t in tw)

    # -- serialisation ----------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "dim": self.dim, "controls": [c.to_dict() for c in self]}

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> System:
        """Build a system from ``{"name": ..., "dim": ..., "controls": [control dicts]}``.

        Raises
        ------
        ControlError
            If ``data`` is not a mapping with a ``controls`` list, or a control is malformed.
        DimensionMismatchError
            If ``dim`` is not 2 or 3.
        """
        if not isinstance(data, Mapping) or "controls" not in data:
            raise ControlError(f"a system must be a mapping with a 'controls' list, got {data!r}")
        raw = data["controls"]
        if isinstance(raw, str | bytes | Mapping) or not isinstance(raw, Iterable):
            raise ControlError(f"a system's 'controls' must be a list of controls, got {raw!r}")
        controls = [Control.from_dict(c) for c in raw]
        dim = data.get("dim", 0)
        if isinstance(dim, bool) or not isinstance(dim, int | float) or dim not in (0, 2, 3):
            raise DimensionMismatchError(f"a system's 'dim' must be 2 or 3, got {dim!r}")
        name = data.get("name", "custom")
        return cls(tuple(controls), name=str(name), dim=int(dim))

    @classmethod
    def from_file(cls, path: str | _FsPath) -> System:
        """Read a system from a JSON or TOML file (``[[controls]]`` tables in TOML).

        The format is chosen by the suffix: ``.toml`` is TOML, anything else JSON.

        Raises
        ------
        FileFormatError
            If the file is missing, a directory, unreadable, not UTF-8 text, or not valid
            JSON/TOML.
        ControlError
            If the file parses but does not describe a system (see :meth:`from_dict`).
        """
        p = _FsPath(path)
        text = _validate.read_text(p, "system file")
        if p.suffix.lower() == ".toml":
            try:
                data: Any = tomllib.loads(text)
            except tomllib.TOMLDecodeError as exc:
                raise FileFormatError(f"system file {str(p)!r} is not valid TOML: {exc}") from None
        else:
            data = _validate.parse_json(text, p, "system file")
        return cls.from_dict(data)

    def __repr__(self) -> str:
        return f"System({self.name!r}, controls=[{', '.join(self.names)}], dim={self.dim})"


def _chattering_translations(tw: NDArray[np.float64]) -> NDArray[np.float64]:
    """Translations that are averages of two rotations but not in the set's own hull.

    The slice ``ω = 0`` of the convex hull of the twists is the polygon of relaxed pure
    translations (references §2.6); its vertices that are not translations of the set (and
    move) are the averaged controls of chattering. Returns them, shape (k, 2).
    """
    rot = tw[:, 2] != 0
    real = [tw[i, :2] for i in range(len(tw)) if not rot[i]]
    pts = list(real)
    idx = np.flatnonzero(rot)
    for a in idx:
        for b in idx:
            if a < b and tw[a, 2] * tw[b, 2] < 0:
                lam = tw[b, 2] / (tw[b, 2] - tw[a, 2])
                pts.append(lam * tw[a, :2] + (1 - lam) * tw[b, :2])
    if not pts:
        return np.zeros((0, 2))
    hull = _hull(np.array(pts))
    scale = float(np.abs(tw[:, :2]).max()) or 1.0
    out = []
    for v in hull:
        if np.hypot(*v) <= 1e-12 * scale:
            continue
        if any(np.abs(v - r).max() <= 1e-12 * scale for r in real):
            continue
        out.append(v)
    return np.array(out).reshape(-1, 2)


def _hull(p: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """Vertices of the convex hull of 2-D points (monotone chain; degenerate sets kept)."""
    pts = sorted({(round(float(x), 15), round(float(y), 15)) for x, y in p})
    if len(pts) <= 2:
        return [np.array(q) for q in pts]

    def cross(o: tuple[float, float], a: tuple[float, float], b: tuple[float, float]) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower: list[tuple[float, float]] = []
    for q in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], q) <= 1e-15:
            lower.pop()
        lower.append(q)
    upper: list[tuple[float, float]] = []
    for q in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], q) <= 1e-15:
            upper.pop()
        upper.append(q)
    return [np.array(q) for q in lower[:-1] + upper[:-1]]


_T = TypeVar("_T")


class PerSystem(Generic[_T]):
    """``compute(system)`` cached per System object (Systems are immutable).

    At most 256 systems are kept (then the cache starts again); each entry holds its System,
    so an id is never reused while its entry lives.
    """

    def __init__(self, compute: Callable[[System], _T]) -> None:
        self._compute = compute
        self._cache: dict[int, tuple[System, _T]] = {}

    def __call__(self, system: System) -> _T:
        hit = self._cache.get(id(system))
        if hit is not None and hit[0] is system:
            return hit[1]
        value = self._compute(system)
        if len(self._cache) >= 256:
            self._cache.clear()
        self._cache[id(system)] = (system, value)
        return value
