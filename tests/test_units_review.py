"""Unit texts that pint would read as something else than written (found by an adversarial review).

Expected values are closed forms: 60 rev/min is one revolution per second, i.e. 1 Hz; 2π rad/s is 1 Hz;
360 deg/s is 1 Hz.
"""

from __future__ import annotations

import math
import time

import pytest

from mountlab._units import QuantityError, parse_quantity


@pytest.mark.parametrize(
    "text",
    ["1 120 N/mm", "1 000 N/mm", "280 N/mm 2", "280 2 N/mm", "5 m 0", "12 112000", "1 mm 2 mm"],
)
def test_a_second_number_is_an_error_not_a_product(text: str) -> None:
    kind = "dimensionless" if text == "12 112000" else ("length" if " m" in text else "stiffness")
    with pytest.raises(QuantityError, match="second number"):
        parse_quantity(text, kind)


@pytest.mark.parametrize(
    ("text", "hz"),
    [
        ("60 rpm", 1.0),
        ("800 rpm", 800 / 60),
        ("1 cycle/s", 1.0),
        ("1 turn/s", 1.0),
        (f"{2 * math.pi!r} rad/s", 1.0),
        ("360 deg/s", 1.0),
        ("10 Hz", 10.0),
        ("10 1/s", 10.0),
        ("10 s^-1", 10.0),
        ("1.5 kHz", 1500.0),
    ],
)
def test_rotational_speeds_are_turns_per_second(text: str, hz: float) -> None:
    assert math.isclose(parse_quantity(text, "frequency"), hz, rel_tol=1e-14)


@pytest.mark.parametrize(("text", "kind"), [("5 deg", "dimensionless"), ("30 deg deg", "angle")])
def test_angle_units_only_where_an_angle_is_meant(text: str, kind: str) -> None:
    with pytest.raises(QuantityError, match="angle"):
        parse_quantity(text, kind)


@pytest.mark.parametrize(
    "text", ["112 N/mm*(9*1)^(9*1)^(9*1)", "1 m^(9*1)^(9*1)^(9*1)", "1 m^2^3", "1 m**(2)**3", "1 m^x"]
)
def test_powers_are_plain_integers_and_refused_fast(text: str) -> None:
    start = time.perf_counter()
    with pytest.raises(QuantityError, match="power"):
        parse_quantity(text, "stiffness" if "N" in text else "length")
    assert time.perf_counter() - start < 1.0  # refused before pint evaluates anything


@pytest.mark.parametrize(
    ("text", "kind", "si"),
    [("1 kg m^(2)", "inertia", 1.0), ("3 N/(mm)", "stiffness", 3000.0), ("2 mm^2/m", "length", 2e-6)],
)
def test_plain_powers_and_groups_still_parse(text: str, kind: str, si: float) -> None:
    assert math.isclose(parse_quantity(text, kind), si, rel_tol=1e-14)


def test_a_unicode_minus_is_named() -> None:
    with pytest.raises(QuantityError, match="ASCII"):
        parse_quantity("\u221294 mm", "length")
