"""Every number that reaches a result is finite, or the analysis raises :class:`NumericalError`.

Extreme but finite inputs (1e300 N s/m of damping, positions of 1e-200 m, a mass of 1e-300 kg) pass the
model's own checks when a system is built in Python, but make the matrices span more orders of magnitude
than double precision resolves: eigenvalues overflow, solves meet singular matrices, products turn into
NaN. :func:`checked` wraps each public analysis: it runs it with numpy's floating-point warnings off
(the result is checked instead), turns a failed solve (``LinAlgError``, a division by zero, scipy's refusal
of infinite entries) into a :class:`NumericalError`, and walks the fields of the returned result object
(arrays, numbers, nested result objects) so that a NaN or an infinity anywhere is an error that names the
field and says what to check.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Callable, Iterable, Mapping
from typing import Any, ParamSpec, TypeVar

import numpy as np

from mountlab.errors import MountlabError, NumericalError

__all__ = ["MAGNITUDE_HINT", "checked", "nonfinite_fields", "require_finite"]

P = ParamSpec("P")
R = TypeVar("R")

#: What to check when a result is not finite (appended to every such message).
MAGNITUDE_HINT = (
    "check the magnitudes in the system for a typo or a wrong unit: masses (1e-6 to 1e9 kg), inertias, "
    "positions (within 1 km of the CG, not all at it), and stiffness and damping rates (e.g. 1e300 N*s/m); "
    "they must stay within about 1e12 of each other once scaled by the body's mass and size"
)

# Fields that hold inputs, not results, and are never walked.
_INPUT_FIELDS = frozenset({"system", "spec", "extended", "variables"})
# Nesting depth of result objects walked (a CouplingReport holds ModalCoupling objects, etc.).
_MAX_DEPTH = 4


def _bad_number(value: Any) -> bool:
    if isinstance(value, bool | int | str) or value is None:
        return False
    if isinstance(value, float | complex | np.floating | np.complexfloating):
        return not bool(np.isfinite(value))
    if isinstance(value, np.ndarray) and value.dtype.kind in "fc":
        return not bool(np.all(np.isfinite(value)))
    return False


def nonfinite_fields(obj: Any, skip: Iterable[str] = (), prefix: str = "", depth: int = 0) -> list[str]:
    """Dotted names of the fields of ``obj`` (a result dataclass) that hold a NaN or an infinity."""
    if _bad_number(obj):
        return [prefix or "value"]
    if depth > _MAX_DEPTH:
        return []
    skipped = _INPUT_FIELDS | frozenset(skip)
    found: list[str] = []
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for item in dataclasses.fields(obj):
            if item.name in skipped:
                continue
            name = f"{prefix}.{item.name}" if prefix else item.name
            found += nonfinite_fields(getattr(obj, item.name), skip, name, depth + 1)
    elif isinstance(obj, tuple | list):
        for i, value in enumerate(obj):
            found += nonfinite_fields(value, skip, f"{prefix}[{i}]", depth + 1)
    elif isinstance(obj, Mapping):
        for key, value in obj.items():
            found += nonfinite_fields(value, skip, f"{prefix}[{key!r}]", depth + 1)
    return found


def require_finite(result: R, what: str, skip: Iterable[str] = ()) -> R:
    """Return ``result`` unchanged if every number in it is finite, else raise :class:`NumericalError`."""
    bad = nonfinite_fields(result, skip)
    if bad:
        shown = ", ".join(bad[:4]) + (f" (and {len(bad) - 4} more)" if len(bad) > 4 else "")
        raise NumericalError(
            f"{what}: the result is not finite (NaN or infinite) in {shown}; {MAGNITUDE_HINT}"
        )
    return result


def checked(what: str, *, skip: Iterable[str] = ()) -> Callable[[Callable[P, R]], Callable[P, R]]:
    """Decorator of a public analysis: failed solves and non-finite results become :class:`NumericalError`.

    Parameters
    ----------
    what : str
        The analysis, for the message (``"static response"``).
    skip : iterable of str
        Result fields that may hold NaN by design (documented on the result, written as null in JSON).
    """
    skipped = tuple(skip)

    def decorate(function: Callable[P, R]) -> Callable[P, R]:
        @functools.wraps(function)
        def run(*args: P.args, **kwargs: P.kwargs) -> R:
            try:
                with np.errstate(all="ignore"):
                    result = function(*args, **kwargs)
            except MountlabError:
                raise
            except (np.linalg.LinAlgError, ZeroDivisionError, FloatingPointError, OverflowError) as exc:
                raise NumericalError(
                    f"{what}: a solve failed ({type(exc).__name__}: {exc}); a singular matrix means a motion "
                    f"the mounts do not restrain or rates negligible next to the others; {MAGNITUDE_HINT}"
                ) from None
            except ValueError as exc:
                if "infs or NaNs" not in str(exc):
                    raise
                raise NumericalError(
                    f"{what}: an intermediate matrix is not finite (overflow); {MAGNITUDE_HINT}"
                ) from None
            return require_finite(result, what, skipped)

        return run

    return decorate
