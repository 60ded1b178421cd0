"""Limits on input (issue 9): physical ranges of values, and resource limits of the file layer.

The magnitude_* fixtures are good_minimal.yaml with one value far outside its physical range (a unit
slip); the limit_* fixtures attack the parser (aliases, nesting, digits, powers of powers). Expected
lines were read off the fixtures by hand.
"""

from __future__ import annotations

from pathlib import Path

import pytest

import mountlab
from _bad_fixtures import check_bad_fixture, fixtures_with_prefixes
from mountlab.errors import InputError
from mountlab.model import limits

GOOD = Path(__file__).parent / "fixtures" / "good_minimal.yaml"

# (fixture, file the error is reported against, line, field, regex the message must match)
MAGNITUDE_BAD = [
    ("magnitude_position_far.yaml", "magnitude_position_far.yaml", 16, "mounts[1].position[0]", r"1000 m"),
    (
        "magnitude_position_tiny.yaml",
        "magnitude_position_tiny.yaml",
        10,
        "mounts[0].position[2]",
        r"less than 1e-09",
    ),
    ("magnitude_mass_tiny.yaml", "magnitude_mass_tiny.yaml", 4, "body.mass", r"less than 1e-06 kg"),
    ("magnitude_mass_huge.yaml", "magnitude_mass_huge.yaml", 4, "body.mass", r"more than 1e\+09 kg"),
    ("magnitude_inertia_huge.yaml", "magnitude_inertia_huge.yaml", 5, "body.inertia.zz", r"more than 1e\+15"),
    ("magnitude_inertia_tiny.yaml", "magnitude_inertia_tiny.yaml", 5, "body.inertia.xx", r"less than 1e-12"),
    ("magnitude_damping_huge.yaml", "magnitude_damping_huge.yaml", 26, "mounts[2].w.c", r"damping .*1e\+09"),
    (
        "magnitude_stiffness_huge.yaml",
        "magnitude_stiffness_huge.yaml",
        31,
        "mounts[3].v.k",
        r"stiffness .*1e\+12",
    ),
    ("magnitude_torque_huge.yaml", "magnitude_torque_huge.yaml", 7, "excitation.torque[0]", r"torque"),
    ("magnitude_cg_far.yaml", "magnitude_cg_far.yaml", 5, "body.cg[1]", r"5000 m"),
    (
        "magnitude_hydraulic_mass.yaml",
        "magnitude_hydraulic_mass.yaml",
        14,
        "mounts[0].w.hydraulic.m_M",
        r"mass",
    ),
    (
        "magnitude_tf_static_huge.yaml",
        "magnitude_tf_static_huge.yaml",
        20,
        "mounts[1].w.tf.num",
        r"static stiffness",
    ),
    ("magnitude_maxwell_k0.yaml", "magnitude_maxwell_k0.yaml", 26, "mounts[2].w.maxwell.k0", r"stiffness"),
    ("magnitude_table_csv_huge.yaml", "magnitude_huge.csv", 3, "c", r"1e\+20 N\*s/m"),
]


def test_every_magnitude_fixture_is_in_the_table() -> None:
    assert fixtures_with_prefixes("magnitude_") == {row[0] for row in MAGNITUDE_BAD}


@pytest.mark.parametrize(
    ("fixture", "reported", "line", "field", "pattern"), MAGNITUDE_BAD, ids=[r[0] for r in MAGNITUDE_BAD]
)
def test_bad_magnitude_fixture(fixture: str, reported: str, line: int, field: str, pattern: str) -> None:
    check_bad_fixture(fixture, reported, line, field, pattern)


def test_limits_keep_the_state_matrix_representable() -> None:
    # Entries of the Method II/III state matrix are up to k/m and c/m; with the bounds they stay below 1e18,
    # so that their squares (1e36) are far from overflow (1.8e308).
    assert limits.MAX_STIFFNESS / limits.MIN_MASS <= 1e18
    assert limits.MAX_DAMPING / limits.MIN_MASS <= 1e18
    assert limits.MIN_INERTIA == pytest.approx(limits.MIN_MASS * 1e-3**2)
    assert limits.MAX_INERTIA == pytest.approx(limits.MAX_MASS * limits.MAX_POSITION**2)


def test_values_just_inside_the_ranges_load() -> None:
    text = GOOD.read_text(encoding="utf-8")
    system = mountlab.loads(text.replace("[318 mm, -198 mm", "[1e-9 m, -198 mm", 1))
    assert system.mounts[0].position[0] == pytest.approx(1e-9)
    with pytest.raises(InputError, match=r"mounts\[0\]\.position\[2\]: coordinate -1001 m"):
        mountlab.loads(text.replace("-94 mm]", "-1001 m]", 1))
