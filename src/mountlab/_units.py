"""Quantity parsing at the file boundary: strings with units -> SI floats.

One private pint registry, built on first use, so that importing mountlab neither pays for pint nor
touches pint's global application registry.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import pint

__all__ = ["DIMENSIONS", "parse_quantity"]

# Named physical dimensions used in the system file, with an example that is right.
DIMENSIONS: dict[str, tuple[str, str]] = {
    "mass": ("[mass]", "100.5 kg"),
    "inertia": ("[mass] * [length] ** 2", "1.65 kg*m^2"),
    "length": ("[length]", "318 mm"),
    "angle": ("", "30 deg"),
    "stiffness": ("[mass] / [time] ** 2", "280 N/mm"),
    "damping": ("[mass] / [time]", "30 N*s/m"),
    "force": ("[mass] * [length] / [time] ** 2", "100 N"),
    "torque": ("[mass] * [length] ** 2 / [time] ** 2", "1 N*m"),
    "frequency": ("1 / [time]", "10 Hz"),
    "time": ("[time]", "0.01 s"),
    "dimensionless": ("", "0.1"),
}


@lru_cache(maxsize=1)
def _registry() -> pint.UnitRegistry:
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def _dimensionality(kind: str) -> Any:
    ureg = _registry()
    expr = DIMENSIONS[kind][0]
    if not expr:
        return ureg.dimensionless.dimensionality
    return ureg.get_dimensionality(expr)


class QuantityError(ValueError):
    """Raised by :func:`parse_quantity`; the caller adds the location."""


def parse_quantity(value: object, kind: str) -> float:
    """Parse ``value`` (a number, or a string such as ``"280 N/mm"``) into an SI float of dimension ``kind``.

    A bare number is taken as SI. Angles are returned in radians.

    Raises
    ------
    QuantityError
        Unknown unit, wrong dimension, not a number, or NaN/inf.
    """
    example = DIMENSIONS[kind][1]
    if isinstance(value, bool):
        raise QuantityError(f"expected a {kind} such as '{example}', got a boolean")
    if isinstance(value, int | float):
        result = float(value)
    elif isinstance(value, str):
        text = value.strip()
        if not text:
            raise QuantityError(f"expected a {kind} such as '{example}', got an empty string")
        try:
            result = float(text)
        except ValueError:
            result = _parse_with_units(text, kind, example)
    else:
        raise QuantityError(f"expected a {kind} such as '{example}', got {type(value).__name__} {value!r}")
    if not math.isfinite(result):
        raise QuantityError(f"expected a finite {kind} such as '{example}', got {value!r}")
    return result


def _parse_with_units(text: str, kind: str, example: str) -> float:
    import pint

    ureg = _registry()
    try:
        quantity: Any = ureg.Quantity(text)
    except pint.UndefinedUnitError as exc:
        raise QuantityError(
            f"unknown unit {exc.unit_names!s} in {text!r}; write a {kind} such as '{example}'"
        ) from None
    except Exception:
        raise QuantityError(f"cannot read {text!r} as a {kind}; write it such as '{example}'") from None
    if not isinstance(quantity, ureg.Quantity):
        return float(quantity)
    want = _dimensionality(kind)
    if quantity.dimensionality != want:
        got = str(quantity.dimensionality) if quantity.dimensionality else "dimensionless"
        raise QuantityError(
            f"{text!r} has dimension {got}, but a {kind} is needed; write it such as '{example}'"
        )
    if kind == "angle":
        return float(quantity.to("radian").magnitude)
    return float(quantity.to_base_units().magnitude)
