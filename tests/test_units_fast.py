"""The table of common units that bypasses pint agrees with pint, entry by entry.

pint is the independent reference here: every unit of the table is converted by a fresh pint registry
and must give the same SI factor (to 1e-15 relative: both are one floating-point product) and the same
dimension as the table says.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pint
import pytest

from mountlab import _units

REGISTRY = pint.UnitRegistry()
KIND_UNIT = {
    "mass": "kg",
    "inertia": "kg*m^2",
    "length": "m",
    "angle": "radian",
    "stiffness": "N/m",
    "damping": "N*s/m",
    "force": "N",
    "torque": "N*m",
    "frequency": "Hz",
    "time": "s",
    "acceleration": "m/s^2",
    "receptance": "m/N",
    "mobility": "m/s/N",
    "accelerance": "m/s^2/N",
}


@pytest.mark.parametrize("unit", sorted(_units._KNOWN_UNITS))
def test_every_known_unit_agrees_with_pint(unit: str) -> None:
    kind, factor = _units._KNOWN_UNITS[unit]
    reference = REGISTRY.Quantity(1.0, unit).to(KIND_UNIT[kind]).magnitude
    assert math.isclose(factor, reference, rel_tol=1e-15), (unit, factor, reference)
    # through the public parser, as a file writes it
    assert math.isclose(_units.parse_quantity(f"2.5 {unit}", kind), 2.5 * reference, rel_tol=1e-15)


@pytest.mark.parametrize(
    ("text", "kind", "si"),
    [
        ("12 N s / m", "damping", 12.0),
        ("1.65 kg * m**2", "inertia", 1.65),
        ("280N/mm", "stiffness", 280e3),
        ("-30 deg", "angle", -math.pi / 6),
        ("2 kg m^2", "inertia", 2.0),
    ],
)
def test_spellings_of_known_units(text: str, kind: str, si: float) -> None:
    assert math.isclose(_units.parse_quantity(text, kind), si, rel_tol=1e-15)


def test_a_known_unit_of_the_wrong_dimension_is_still_an_error() -> None:
    with pytest.raises(_units.QuantityError, match="dimension"):
        _units.parse_quantity("30 mm", "angle")


def test_loading_the_bundled_example_does_not_import_pint() -> None:
    code = (
        "import sys, mountlab; mountlab.load('examples/park_singh_sec52_hydraulic.yaml'); "
        "print('pint' in sys.modules)"
    )
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=root)
    assert out.stdout.strip() == "False"
