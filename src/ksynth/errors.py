"""Errors raised by ksynth.

Every error is a subclass of :class:`KsynthError`, itself a :class:`ValueError`, so
``except ValueError`` catches them all. Messages name the offending argument and value.

Hierarchy::

    KsynthError (ValueError)
    ├── NonFiniteError          NaN or inf where a finite number is needed
    ├── ShapeError              an array of the wrong shape, or shapes that do not broadcast
    ├── DomainError             a finite value outside its domain
    │   ├── NonPositiveError    e.g. radius <= 0
    │   ├── NegativeDurationError
    │   └── OutOfRangeError     a query beyond what double precision resolves
    ├── ControlError            a single control that is not allowed (zero twist, screw motion)
    ├── ControlSetError         a control set that is not allowed
    │   ├── EmptyControlSetError
    │   ├── DuplicateControlError
    │   ├── DimensionMismatchError   a 2-D control in a 3-D system, a 3-D pose for a 2-D path
    │   └── UnknownControlError      a control name the system does not have
    ├── FileFormatError         a file that is missing, unreadable, or not what it should hold
    ├── UnreachableGoalError    no path of the system reaches the goal
    └── NoMinimizerError        the infimum is not attained (chattering)
"""

from __future__ import annotations

__all__ = [
    "ControlError",
    "ControlSetError",
    "DimensionMismatchError",
    "DomainError",
    "DuplicateControlError",
    "EmptyControlSetError",
    "FileFormatError",
    "KsynthError",
    "NegativeDurationError",
    "NoMinimizerError",
    "NonFiniteError",
    "NonPositiveError",
    "OutOfRangeError",
    "SearchFailedError",
    "ShapeError",
    "UnknownControlError",
    "UnreachableGoalError",
]


class KsynthError(ValueError):
    """Base class of every error ksynth raises on bad input."""


class NonFiniteError(KsynthError):
    """An argument holds NaN or inf."""


class ShapeError(KsynthError):
    """An argument has the wrong shape, or arguments do not broadcast together."""


class DomainError(KsynthError):
    """A finite argument lies outside its domain."""


class NonPositiveError(DomainError):
    """An argument that must be > 0 (a radius, a rate) is not."""


class NegativeDurationError(DomainError):
    """A segment duration is negative."""


class OutOfRangeError(DomainError):
    """A closed-form query outside the range double precision resolves.

    Raised by :mod:`ksynth.dubins` and :mod:`ksynth.reeds_shepp` when ``goal - start``
    overflows or is more than ``1e150`` turning radii, or when a query other than the
    identity is smaller than ``1e-150`` radii or ``1e-290`` length units (squares
    underflow). The message names the arguments, their values and the limit.
    """


class ControlError(KsynthError):
    """A control is not admissible (zero twist, screw motion, bad name)."""


class ControlSetError(KsynthError):
    """A set of controls is not admissible."""


class EmptyControlSetError(ControlSetError):
    """A system was given no controls."""


class DuplicateControlError(ControlSetError):
    """Two controls of a system share a name (or a twist)."""


class DimensionMismatchError(ControlSetError):
    """Objects of different dimension (2-D and 3-D) were mixed."""


class UnknownControlError(ControlSetError):
    """A control name that the system does not define."""


class FileFormatError(KsynthError):
    """A file is missing, unreadable, not text, malformed JSON/TOML, or lacks a needed key."""


class UnreachableGoalError(KsynthError):
    """No path of the system reaches the goal."""


class SearchFailedError(UnreachableGoalError):
    """The search found no certified path within its bounds.

    Raised only for goals that may be reachable (the system is controllable, or the goal
    may lie on the start's orbit) but for which nothing the search tried reached them:
    raise ``max_length`` or the search's resolution options (``dpsi`` in 2-D;
    ``max_segments``, ``starts`` in 3-D).
    """


class NoMinimizerError(KsynthError):
    """The shortest time is an infimum that no path attains (chattering)."""
