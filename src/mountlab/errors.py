"""Exception and warning classes of mountlab.

Every error that a user can cause by what they wrote says where (file, line, field), what is wrong and
what would be right. The CLI turns :class:`MountlabError` into a one-line message and exit code 2.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "ActiveElementWarning",
    "ExtrapolationWarning",
    "InputError",
    "MethodError",
    "MountlabError",
    "NonCausalWarning",
    "NumericalError",
    "SourceLocation",
    "UnrestrainedError",
]


# Longest field path shown in a message (a path of a bad file's own long keys is cut).
FIELD_SHOWN = 80


@dataclass(frozen=True)
class SourceLocation:
    """Where a value came from: file, 1-based line (``None`` when unknown) and dotted field path."""

    file: str | None = None
    line: int | None = None
    field: str | None = None

    def prefix(self) -> str:
        parts = []
        if self.file is not None:
            parts.append(self.file if self.line is None else f"{self.file}:{self.line}")
        elif self.line is not None:
            parts.append(f"line {self.line}")
        if self.field:
            field = self.field
            parts.append(field if len(field) <= FIELD_SHOWN else field[: FIELD_SHOWN - 3] + "...")
        return ": ".join(parts)


class MountlabError(Exception):
    """Base class of all errors mountlab raises on purpose."""


class InputError(MountlabError, ValueError):
    """A value in an input file or argument is wrong.

    Parameters
    ----------
    message : str
        What is wrong and what would be right.
    location : SourceLocation, optional
        Where the value stands.
    """

    def __init__(self, message: str, location: SourceLocation | None = None) -> None:
        self.location = location or SourceLocation()
        self.message = message
        prefix = self.location.prefix()
        super().__init__(f"{prefix}: {message}" if prefix else message)


class UnrestrainedError(InputError):
    """The mounts leave the body free, or nearly free, to move in some direction."""


class MethodError(MountlabError, ValueError):
    """An element cannot serve the analysis method that was asked for."""


class NumericalError(MountlabError, ArithmeticError):
    """A solve failed or would be unreliable (singular or defective pencil, huge residual)."""


class NonCausalWarning(UserWarning):
    """An element model is not causal (e.g. a constant loss factor); fine in frequency domain only."""


class ExtrapolationWarning(UserWarning):
    """A measured table was evaluated outside its band and its end value was held."""


class ActiveElementWarning(UserWarning):
    """The system has an element that is not passive (allowed with ``allow_active: true``): results that
    depend on it may show negative damping or growing responses."""
