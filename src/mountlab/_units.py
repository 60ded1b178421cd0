"""Quantity parsing at the file boundary: strings with units -> SI floats.

One private pint registry, built on first use, so that importing mountlab neither pays for pint nor
touches pint's global application registry.

Strict by default: a bare number (``30``, ``"112"``) where a dimensional quantity is expected is refused,
with the fix in the message (``write '30 deg' or '0.5236 rad'``); zero may be bare. ``si=True`` (a file
that says ``units: SI``) reads bare numbers as SI. The text of a quantity is checked before pint sees it:
a number first (at most :data:`MAX_DIGITS` digits), then a unit expression of names, ``*``, ``/``,
parentheses and small integer powers (no powers of powers), at most :data:`MAX_QUANTITY_LENGTH` characters.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import pint

__all__ = [
    "DIMENSIONS",
    "FILE_OPT_IN_HINT",
    "MAX_DIGITS",
    "MAX_QUANTITY_LENGTH",
    "QuantityError",
    "check_number_text",
    "known_kind",
    "parse_quantity",
    "parse_unit",
    "plain_float",
    "short_repr",
    "underscore_fix",
]

# Named physical dimensions used in the system file, with an example that is right and the SI unit.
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
    "acceleration": ("[length] / [time] ** 2", "9.80665 m/s^2"),
    "angular_acceleration": ("1 / [time] ** 2", "10 rad/s^2"),
    "dimensionless": ("", "0.1"),
    "mode shape": ("[mass] ** -0.5", "0.012 kg^-0.5"),
    "receptance": ("[time] ** 2 / [mass]", "2e-6 m/N"),
    "mobility": ("[time] / [mass]", "1e-4 m/s/N"),
    "accelerance": ("1 / [mass]", "0.02 m/s^2/N"),
}
# The SI unit of each kind, as written in a fix.
SI_UNITS: dict[str, str] = {
    "mass": "kg",
    "inertia": "kg*m^2",
    "length": "m",
    "angle": "rad",
    "stiffness": "N/m",
    "damping": "N*s/m",
    "force": "N",
    "torque": "N*m",
    "frequency": "Hz",
    "time": "s",
    "acceleration": "m/s^2",
    "angular_acceleration": "rad/s^2",
    "dimensionless": "",
    "mode shape": "kg^-0.5",
    "receptance": "m/N",
    "mobility": "m/s/N",
    "accelerance": "m/s^2/N",
}
# Most digits in one number of an input file: more is a typo or an attack (pint would evaluate it).
MAX_DIGITS = 100
# Longest quantity text read [characters].
MAX_QUANTITY_LENGTH = 200
# Largest |power| in a unit expression (m^2, s^-1, kg*m^2 need 2).
MAX_UNIT_POWER = 12
_NUMBER = re.compile(r"^\s*([+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*(.*?)\s*$", re.DOTALL)
_UNIT_CHARS = re.compile(r"^[A-Za-zµμΩ°%_ */^().\-0-9]*$")
_DIGIT_RUN = re.compile(rf"\d{{{MAX_DIGITS + 1},}}")

# The units that system files use most, with their SI factor: a quantity in one of them is converted
# without pint, so that a typical run does not pay for importing pint and building its registry (about
# 0.3 s at every start). Every entry is checked against pint in tests/test_units_fast.py; any other unit
# goes to pint. Keys are normalised by :func:`_unit_key` ('N s / m' -> 'N*s/m', 'kg*m**2' -> 'kg*m^2').
_DEG = math.pi / 180.0
_KNOWN_UNITS: dict[str, tuple[str, float]] = {
    **{u: ("length", f) for u, f in (("m", 1.0), ("mm", 1e-3), ("cm", 1e-2), ("km", 1e3), ("um", 1e-6))},
    **{u: ("mass", f) for u, f in (("kg", 1.0), ("g", 1e-3), ("t", 1e3))},
    **{
        u: ("inertia", f)
        for u, f in (
            ("kg*m^2", 1.0),
            ("kg*mm^2", 1e-6),
            ("kg*cm^2", 1e-4),
            ("g*mm^2", 1e-9),
            ("t*mm^2", 1e-3),
            ("g*cm^2", 1e-7),
        )
    },
    **{u: ("angle", f) for u, f in (("deg", _DEG), ("degree", _DEG), ("rad", 1.0), ("radian", 1.0))},
    **{
        u: ("stiffness", f)
        for u, f in (("N/m", 1.0), ("N/mm", 1e3), ("N/cm", 1e2), ("kN/m", 1e3), ("kN/mm", 1e6), ("MN/m", 1e6))
    },
    **{
        u: ("damping", f)
        for u, f in (("N*s/m", 1.0), ("N*s/mm", 1e3), ("kN*s/m", 1e3), ("N*ms/mm", 1.0), ("kg/s", 1.0))
    },
    **{u: ("force", f) for u, f in (("N", 1.0), ("kN", 1e3))},
    **{u: ("torque", f) for u, f in (("N*m", 1.0), ("kN*m", 1e3), ("N*mm", 1e-3))},
    **{u: ("frequency", f) for u, f in (("Hz", 1.0), ("kHz", 1e3), ("1/s", 1.0))},
    **{u: ("time", f) for u, f in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6), ("min", 60.0))},
    **{u: ("acceleration", f) for u, f in (("m/s^2", 1.0), ("mm/s^2", 1e-3))},
    **{u: ("receptance", f) for u, f in (("m/N", 1.0), ("mm/N", 1e-3))},
    **{u: ("mobility", f) for u, f in (("m/s/N", 1.0), ("mm/s/N", 1e-3))},
    **{u: ("accelerance", f) for u, f in (("m/s^2/N", 1.0), ("mm/s^2/N", 1e-3))},
}
_UNIT_SPACING = re.compile(r"\s*(\*\*|[*/^])\s*")


def _unit_key(unit: str) -> str:
    """A unit expression in one spelling: no spaces around operators, '**' as '^', a space as '*'."""
    key = _UNIT_SPACING.sub(lambda m: "^" if m.group(1) == "**" else m.group(1), unit.strip())
    return re.sub(r"\s+", "*", key)


@lru_cache(maxsize=1)
def _registry() -> pint.UnitRegistry:
    """The registry, from pint's own cache of the parsed definitions (``~/.cache/pint``) when it can be
    used: building it from the definition files costs about 0.3 s at every start, the cache about 0.05 s.
    Without a usable cache folder (read-only home, no permission) the registry is built from scratch."""
    import pint

    try:
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True, cache_folder=":auto:")
    except Exception:  # an unwritable or damaged cache must not stop the program
        return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def _dimensionality(kind: str) -> Any:
    ureg = _registry()
    expr = DIMENSIONS[kind][0]
    if not expr:
        return ureg.dimensionless.dimensionality
    return ureg.get_dimensionality(expr)


class QuantityError(ValueError):
    """Raised by :func:`parse_quantity`; the caller adds the location."""


def check_number_text(text: str) -> None:
    """Refuse a text with a run of more than :data:`MAX_DIGITS` digits or more than the length limit."""
    if len(text) > MAX_QUANTITY_LENGTH:
        raise QuantityError(
            f"a quantity of {len(text)} characters is more than the limit of {MAX_QUANTITY_LENGTH}; "
            "write a number and a unit such as '280 N/mm'"
        )
    if _DIGIT_RUN.search(text):
        raise QuantityError(
            f"a number with more than {MAX_DIGITS} digits; write it with an exponent, e.g. '1.5e3 N/mm'"
        )


# The number at the start of a text, underscores included (Python's float() and pint read '1_0' as 10).
_LEADING_NUMBER = re.compile(r"^\s*[+-]?[0-9_]*\.?[0-9_]*(?:[eE][+-]?[0-9_]+)?")


def underscore_fix(text: str) -> str | None:
    """The fix for a text whose leading number holds a '_' (``'1_0 N/mm'``), or None when it holds none.

    Python's ``float()``, pydantic and pint accept '_' between digits (``'1_0'`` is 10), which would read
    a typo as another number; an input file's numbers are written with digits only."""
    match = _LEADING_NUMBER.match(text)
    if match is None or "_" not in match.group(0) or not any(c.isdigit() for c in match.group(0)):
        return None
    fixed = match.group(0).replace("_", "").strip() + text[match.end() :]
    return f"{_short(text.strip())} has a '_' inside the number; write the number with digits only, e.g. {_short(fixed)}"


def plain_float(text: str) -> float | None:
    """``float(text)`` for a plain decimal number, or None: also None for a text that Python reads but an
    input file must not hold, a '_' between digits (``'1_0'``)."""
    if "_" in text:
        return None
    try:
        return float(text)
    except ValueError:
        return None


def _bare_fix(value: float, kind: str) -> str:
    """The fix for a bare number ``value`` of kind ``kind``."""
    if kind == "angle":
        return f"write '{value:g} deg' or '{math.radians(value):.4g} rad'"
    example = DIMENSIONS[kind][1]
    fix = f"write it with its unit, e.g. '{value:g} {SI_UNITS[kind]}'"
    if example.split(" ", 1)[1] != SI_UNITS[kind]:
        fix += f" or '{example}'"
    return fix


def _article(word: str) -> str:
    return "an" if word[0] in "aeiou" else "a"


# Added to the message of a bare number in a file (not for command-line options).
FILE_OPT_IN_HINT = "(or put 'units: SI' at the top of the file to read bare numbers as SI)"


def _bare(value: float, kind: str, si: bool, hint: str = "") -> float:
    if si or kind == "dimensionless" or value == 0.0:
        return value
    message = f"a bare number {value:g} where {_article(kind)} {kind} is needed; {_bare_fix(value, kind)}"
    raise QuantityError(f"{message} {hint}".rstrip())


def parse_quantity(value: object, kind: str, *, si: bool = False, hint: str = "") -> float:
    """Parse ``value`` (a string such as ``"280 N/mm"``, or a number) into an SI float of dimension ``kind``.

    A bare number is an error for a dimensional ``kind`` unless it is zero or ``si`` is true (then it is
    SI); ``hint`` is added to that error (files pass :data:`FILE_OPT_IN_HINT`). Angles are returned in
    radians and must name an angle unit (``deg``, ``rad``).

    Raises
    ------
    QuantityError
        A bare number, no number, unknown unit, wrong dimension, a text over the limits, or NaN/inf.
    """
    example = DIMENSIONS[kind][1]
    if isinstance(value, bool):
        raise QuantityError(f"expected a {kind} such as '{example}', got a boolean")
    if isinstance(value, int):
        if abs(value) >= 10**MAX_DIGITS:
            raise QuantityError(f"a number with more than {MAX_DIGITS} digits; write it with an exponent")
        result = _bare(float(value), kind, si, hint)
    elif isinstance(value, float):
        result = _bare(value, kind, si, hint)
    elif isinstance(value, str):
        text = value.strip()
        if not text:
            raise QuantityError(f"expected a {kind} such as '{example}', got an empty string")
        check_number_text(text)
        underscore = underscore_fix(text)
        if underscore is not None:
            raise QuantityError(underscore)
        number = plain_float(text)
        if number is None:
            result = _parse_with_units(text, kind, example)
        else:
            result = _bare(number, kind, si, hint)
    else:
        raise QuantityError(f"expected a {kind} such as '{example}', got {type(value).__name__}")
    if not math.isfinite(result):
        raise QuantityError(f"expected a finite {kind} such as '{example}', got {_short(value)}")
    return result


def known_kind(unit: str) -> str | None:
    """The kind of ``unit`` when it is one of the common units read without pint, else None."""
    known = _KNOWN_UNITS.get(_unit_key(unit))
    return None if known is None else known[0]


def parse_unit(unit: str, kind: str) -> float:
    """SI value of one ``unit`` (e.g. ``"N/mm"`` -> 1000.0) for a column of kind ``kind``."""
    return parse_quantity(f"1 {unit}", kind)


# Longest repr of an input value quoted in a message: the content of a bad file is not echoed beyond it.
SHOWN_LENGTH = 40


def short_repr(value: object) -> str:
    """``repr(value)``, cut to :data:`SHOWN_LENGTH` characters."""
    text = repr(value)
    return text if len(text) <= SHOWN_LENGTH else text[: SHOWN_LENGTH - 3] + "..."


_short = short_repr


_POWER_SIGN = re.compile(r"\*\*|\^")
# The argument of a power: a plain number, or one in parentheses (``m^2``, ``s**-1``, ``m^(2)``).
_POWER_ARG = re.compile(r"\s*(?:\(\s*([+-]?\d+(?:\.\d+)?)\s*\)|([+-]?\d+(?:\.\d+)?))")


def _check_unit_text(unit: str, text: str, kind: str, example: str) -> None:
    """Refuse a unit text pint would evaluate expensively or read as something else than written.

    After the number comes one unit expression: names, ``*``, ``/``, spaces, parentheses and powers that
    are plain integers up to :data:`MAX_UNIT_POWER`, never a power of a power and never a second number
    (pint would multiply ``'1 120 N/mm'`` into 120 N/mm and ``'280 N/mm 2'`` into 560 N/mm).
    """
    if not unit:
        return
    if not _UNIT_CHARS.match(unit) or unit[0] in "*/^)":
        raise QuantityError(
            f"cannot read {_short(text)} as {_article(kind)} {kind}; write a number and then a unit, such as '{example}'"
        )
    rest = []
    position = 0
    for sign in _POWER_SIGN.finditer(unit):
        if sign.start() < position:
            continue  # the second '*' of '**'
        rest.append(unit[position : sign.start()])
        argument = _POWER_ARG.match(unit, sign.end())
        if argument is None:
            raise QuantityError(f"{_short(text)}: a power must be a plain integer, such as 'kg*m^2'")
        power = argument.group(1) or argument.group(2)
        if abs(float(power)) > MAX_UNIT_POWER:
            raise QuantityError(
                f"{_short(text)}: the power {power} is beyond +-{MAX_UNIT_POWER}; "
                f"write a unit such as '{example}'"
            )
        position = argument.end()
        if _POWER_SIGN.match(unit[position:].lstrip()):
            raise QuantityError(
                f"{_short(text)}: a power of a power in a unit; write plain powers such as 'kg*m^2'"
            )
    rest.append(unit[position:])
    names = "".join(rest).strip()
    if names.startswith("1/"):
        names = names[2:]  # '1/s'
    if re.search(r"\d", names):
        raise QuantityError(
            f"{_short(text)}: a second number after the first; write one number and then a unit, such as "
            f"'{example}' (no spaces inside a number: '1120 N/mm', not '1 120 N/mm')"
        )


def _parse_with_units(text: str, kind: str, example: str) -> float:
    match = _NUMBER.match(text)
    if match is None and "\u2212" in text:
        raise QuantityError(f"{_short(text)}: write the minus sign as the ASCII '-', not '\u2212'")
    if match is None:
        raise QuantityError(
            f"{_short(text)} has no number; write a number and then a unit, such as '{example}'"
        )
    unit = match.group(2)
    _check_unit_text(unit, text, kind, example)
    known = _KNOWN_UNITS.get(_unit_key(unit))
    if known is not None and known[0] == kind:
        return float(match.group(1)) * known[1]
    return _parse_with_pint(text, kind, example)


def _parse_with_pint(text: str, kind: str, example: str) -> float:
    import pint

    ureg = _registry()
    try:
        quantity: Any = ureg.Quantity(text)
    except pint.UndefinedUnitError as exc:
        raise QuantityError(
            f"unknown unit {exc.unit_names!s} in {_short(text)}; write {_article(kind)} {kind} such as '{example}'"
        ) from None
    except Exception:
        raise QuantityError(
            f"cannot read {_short(text)} as {_article(kind)} {kind}; write it such as '{example}'"
        ) from None
    if not isinstance(quantity, ureg.Quantity):
        return _bare(float(quantity), kind, si=False)
    want = _dimensionality(kind)
    if quantity.dimensionality != want:
        got = str(quantity.dimensionality) if quantity.dimensionality else "dimensionless"
        raise QuantityError(
            f"{_short(text)} has dimension {got}, but {_article(kind)} {kind} is needed; "
            f"write it such as '{example}'"
        )
    base_units = dict(quantity.to_base_units().unit_items())
    angular = base_units.get("radian", 0)
    if kind == "angle":
        if angular != 1 or len(base_units) != 1:
            raise QuantityError(
                f"{_short(text)} is not an angle; write it in degrees or radians, such as '{example}' "
                "or '0.5236 rad'"
            )
        return float(quantity.to("radian").magnitude)
    if kind == "angular_acceleration":
        # rad/s^2 or deg/s^2 (an angle over time squared), or a bare 1/s^2 read as rad/s^2.
        if angular not in (0, 1):
            raise QuantityError(
                f"{_short(text)} is not an angular acceleration; write it such as '{example}'"
            )
        return float(quantity.to_base_units().magnitude)
    if angular:
        if kind == "frequency" and angular == 1:
            # rpm, cycle/s, turn/s, rad/s, deg/s: Hz are turns per second (pint's 1/s is rad/s).
            return float(quantity.to("turn / second").magnitude)
        needed = "a plain number" if kind == "dimensionless" else f"{_article(kind)} {kind}"
        raise QuantityError(
            f"{_short(text)} carries an angle unit, but {needed} is needed; write it such as '{example}'"
        )
    if kind == "dimensionless":
        return float(quantity.to("dimensionless").magnitude)
    return float(quantity.to_base_units().magnitude)
