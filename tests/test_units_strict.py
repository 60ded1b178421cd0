"""Bare numbers where a dimensional quantity is expected are errors (issue 9, "Bare numbers").

Each units_* fixture in tests/fixtures/bad/ is good_minimal.yaml with one quantity written without its
unit (or a unit without a number, or a percentage for an angle); the expected lines were read off the
fixtures by hand. The opt-in ``units: SI`` must give exactly the system written with units.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

import mountlab
from _bad_fixtures import check_bad_fixture, fixture_tests
from mountlab._units import FILE_OPT_IN_HINT, QuantityError, parse_quantity
from mountlab.errors import InputError
from mountlab.io.load_csv import read_load_history
from mountlab.io.measured import read_measured
from mountlab.io.spec_file import loads_spec, spec_schema

FIXTURES = Path(__file__).parent / "fixtures"
GOOD = FIXTURES / "good_minimal.yaml"

# (fixture, file the error is reported against, line, field, regex the message must match)
UNITS_BAD = [
    (
        "units_bare_angle.yaml",
        "units_bare_angle.yaml",
        11,
        "mounts[0].orientation[0]",
        r"'-30 deg' or '-0.5236 rad'",
    ),
    (
        "units_bare_stiffness.yaml",
        "units_bare_stiffness.yaml",
        20,
        "mounts[1].w.k",
        r"bare .*stiffness.*'280 N/m'",
    ),
    ("units_no_number.yaml", "units_no_number.yaml", 24, "mounts[2].u.k", r"no number"),
    ("units_percent_angle.yaml", "units_percent_angle.yaml", 11, "mounts[0].orientation[0]", r"not an angle"),
    ("units_bare_mass.yaml", "units_bare_mass.yaml", 4, "body.mass", r"bare .*mass.*'100.5 kg'"),
    ("units_bare_inertia.yaml", "units_bare_inertia.yaml", 5, "body.inertia.xx", r"inertia.*kg\*m\^2"),
    (
        "units_bare_position_string.yaml",
        "units_bare_position_string.yaml",
        28,
        "mounts[3].position[1]",
        r"length",
    ),
    ("units_bare_damping.yaml", "units_bare_damping.yaml", 19, "mounts[1].v.c", r"damping.*N\*s/m"),
    ("units_bare_torque.yaml", "units_bare_torque.yaml", 7, "excitation.torque[0]", r"torque.*N\*m"),
    ("units_bare_hydraulic.yaml", "units_bare_hydraulic.yaml", 14, "mounts[0].w.hydraulic.m_M", r"mass"),
    (
        "units_bare_maxwell.yaml",
        "units_bare_maxwell.yaml",
        26,
        "mounts[2].w.maxwell.branches[0].c",
        r"damping",
    ),
    (
        "units_table_inline_bare.yaml",
        "units_table_inline_bare.yaml",
        20,
        "mounts[1].w.table.f[1]",
        r"frequency.*Hz",
    ),
    ("units_table_csv_no_unit.yaml", "units_no_unit.csv", 1, "k", r"no unit.*k \[N/m\]"),
    ("units_opt_in_not_si.yaml", "units_opt_in_not_si.yaml", 2, "units", r"units: SI"),
    ("units_power_word.yaml", "units_power_word.yaml", 30, "mounts[3].u.k", r"no number"),
    ("units_bare_point.yaml", "units_bare_point.yaml", 9, "excitation.point[2]", r"length"),
]

test_every_units_fixture_is_in_the_table, test_bad_units_fixture = fixture_tests("units_", UNITS_BAD)


def test_bare_number_messages_show_the_opt_in() -> None:
    for fixture, reported, line, field, pattern in UNITS_BAD:
        if fixture.startswith("units_bare_"):
            assert "units: SI" in check_bad_fixture(fixture, reported, line, field, pattern)


SI_TEXT = GOOD.read_text(encoding="utf-8")


def _si_version() -> str:
    """good_minimal.yaml with every quantity as a bare SI number (converted by hand: mm/1000, N/mm*1000, deg->rad)."""
    text = "units: SI\n" + SI_TEXT
    for old, new in [
        ("100.5 kg", "100.5"),
        ("1.65 kg*m^2", "1.65"),
        ("2.43 kg*m^2", "2.43"),
        ("2.54 kg*m^2", "2.54"),
        ("1 N*m", "1"),
        ("0 N*m", "0"),
        ("318 mm", "0.318"),
        ("198 mm", "0.198"),
        ("94 mm", "0.094"),
        ("-30 deg", f"{-math.pi / 6!r}"),
        ("30 deg", f"{math.pi / 6!r}"),
        ("0 deg", "0"),
        ("112 N/mm", "112000"),
        ("280 N/mm", "280000"),
        ("12 N*s/m", "12"),
        ("30 N*s/m", "30"),
    ]:
        text = text.replace(old, new)
    return text


def test_units_si_opt_in_reads_bare_numbers_as_si() -> None:
    text = _si_version()
    assert " mm" not in text and "deg" not in text
    with_units = mountlab.load(GOOD)
    bare = mountlab.loads(text)
    assert bare.body.mass == with_units.body.mass
    for a, b in zip(bare.mounts, with_units.mounts, strict=True):
        np.testing.assert_allclose(a.position, b.position, rtol=1e-15)
        np.testing.assert_allclose(a.rotation, b.rotation, rtol=1e-15, atol=1e-16)
        assert [e.reference_stiffness() for e in a.elements] == [e.reference_stiffness() for e in b.elements]
    with pytest.raises(InputError, match=r"bare number 100\.5"):
        mountlab.loads(text.removeprefix("units: SI\n"))


def test_zero_dimensionless_and_tf_coefficients_stay_bare() -> None:
    text = SI_TEXT.replace("[318 mm, -198 mm, -94 mm]", "[0, -198 mm, -94 mm]", 1)
    text = text.replace("u: {k: 112 N/mm, c: 12 N*s/m}", "u: {k: 112 N/mm, loss_factor: 0.1}", 1)
    text = text.replace("v: {k: 112 N/mm, c: 12 N*s/m}", "v: {tf: {num: [12, 112000], den: [1]}}", 1)
    text = text.replace(
        "orientation: [30 deg, 0 deg, 0 deg]", "axes: {u: [1, 0, 0], v: [0, 1, 0], w: [0, 0, 1]}", 1
    )
    system = mountlab.loads(text)
    assert system.mounts[0].position[0] == 0.0
    assert system.mounts[0].elements[1].reference_stiffness() == pytest.approx(112000.0)


@pytest.mark.parametrize(
    ("value", "kind", "pattern"),
    [
        (30, "angle", r"'30 deg' or '0.5236 rad'"),
        ("30", "angle", r"'30 deg' or '0.5236 rad'"),
        ("-30 %", "angle", r"not an angle"),
        ("0.5 m/m", "angle", r"not an angle"),
        ("N/mm", "stiffness", r"no number"),
        (112, "stiffness", r"'112 N/m' or '280 N/mm'"),
        ("1.5e3", "damping", r"bare"),
        ("3 kg", "stiffness", r"dimension"),
    ],
)
def test_parse_quantity_refuses(value: object, kind: str, pattern: str) -> None:
    with pytest.raises(QuantityError, match=pattern):
        parse_quantity(value, kind)


def test_bare_number_hint_is_for_files_only() -> None:
    with pytest.raises(QuantityError) as plain_error:
        parse_quantity(0.3, "length")  # e.g. a command-line option
    assert "units: SI" not in str(plain_error.value)
    with pytest.raises(QuantityError, match="units: SI"):
        parse_quantity(0.3, "length", hint=FILE_OPT_IN_HINT)


def test_parse_quantity_accepts() -> None:
    assert parse_quantity(0, "stiffness") == 0.0
    assert parse_quantity("0", "length") == 0.0
    assert parse_quantity(112, "stiffness", si=True) == 112.0
    assert parse_quantity("30 deg", "angle") == pytest.approx(math.pi / 6, rel=1e-15)
    assert parse_quantity("0.5236 rad", "angle") == pytest.approx(0.5236, rel=1e-15)
    assert parse_quantity("10 %", "dimensionless") == pytest.approx(0.1, rel=1e-15)
    assert parse_quantity(0.12, "dimensionless") == 0.12
    assert parse_quantity("2.5 kN/mm", "stiffness") == pytest.approx(2.5e6, rel=1e-15)


def test_table_csv_si_comment_and_system_opt_in(tmp_path: Path) -> None:
    rows = "1,280000,30\n10,290000,30\n100,300000,30\n"
    (tmp_path / "t.csv").write_text("f,k,c\n" + rows, encoding="utf-8")
    system = SI_TEXT.replace(
        "w: {k: 280 N/mm, c: 30 N*s/m}", "w: {table: {file: t.csv, extrapolate: hold}}", 1
    )
    (tmp_path / "s.yaml").write_text(system, encoding="utf-8")
    with pytest.raises(InputError, match=r"t\.csv:1: f: column 'f' has no unit"):
        mountlab.load(tmp_path / "s.yaml")
    (tmp_path / "t.csv").write_text("# units: SI\nf,k,c\n" + rows, encoding="utf-8")
    table = mountlab.load(tmp_path / "s.yaml").mounts[0].elements[2]
    assert table.reference_stiffness() > 0
    (tmp_path / "t.csv").write_text("f,k,c\n" + rows, encoding="utf-8")
    (tmp_path / "s.yaml").write_text("units: SI\n" + system, encoding="utf-8")
    assert mountlab.load(tmp_path / "s.yaml").mounts[0].elements[2].reference_stiffness() > 0
    (tmp_path / "t.csv").write_text(
        "f,k,c\nHz,N/mm,N*s/m\n1,280,30\n10,290,30\n100,300,30\n", encoding="utf-8"
    )
    (tmp_path / "s.yaml").write_text(system, encoding="utf-8")
    k = mountlab.load(tmp_path / "s.yaml").mounts[0].elements[2].k
    np.testing.assert_allclose(k, [280e3, 290e3, 300e3], rtol=1e-15)


def test_load_history_and_measured_csv_need_units(tmp_path: Path) -> None:
    path = tmp_path / "load.csv"
    path.write_text("t,tx\n0,0\n0.01,1\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"load\.csv:1: t: column 't' has no unit"):
        read_load_history(path)
    path.write_text("# units: SI\nt,tx\n0,0\n0.01,1\n", encoding="utf-8")
    assert read_load_history(path).time_s[-1] == 0.01
    path = tmp_path / "m.csv"
    path.write_text("f,k,c\n1,2000,3\n2,2100,3\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"m\.csv:1: k: column 'k' has no unit"):
        read_measured(path)
    path.write_text("# units: SI\nf,k,c\n1,2000,3\n2,2100,3\n", encoding="utf-8")
    assert read_measured(path).k[0] == 2000.0


SPEC = """\
variables:
  - {mount: "1", kind: position, axis: z, bounds: [BOUND, 0 mm]}
  - {mount: "1", kind: rate, axis: w, bounds: [0.5, 2]}
"""


def test_spec_file_bounds_need_units() -> None:
    with pytest.raises(
        InputError, match=r"line 2: variables\[0\]\.bounds\[0\]: a bare number -0.12 where a length"
    ):
        loads_spec(SPEC.replace("BOUND", "-0.12"))
    spec = loads_spec("units: SI\n" + SPEC.replace("BOUND", "-0.12"))
    assert spec.variables[0].lower == pytest.approx(-0.12)
    assert loads_spec(SPEC.replace("BOUND", "-120 mm")).variables[0].lower == pytest.approx(-0.12)
    assert spec.variables[1].lower == 0.5  # rate factors stay bare


def test_schemas_say_bare_numbers_need_units() -> None:
    schema = mountlab.schema()
    mass = schema["$defs"]["BodySpec"]["properties"]["mass"]["description"]
    assert "bare number is an error" in mass and "units: SI" in mass
    assert "SI" in str(schema["properties"]["units"])
    assert "units: SI" in str(spec_schema())


# ---------------------------------------------------------------- start-up (issue 10)


def test_validate_imports_no_scipy_linalg() -> None:
    # pint itself imports the top-level scipy package when it is installed (pint.compat, ~10 ms); what
    # validate must not import is scipy's linear algebra, optimisation or interpolation.
    import subprocess
    import sys

    example = Path(__file__).parents[1] / "examples" / "park_singh_sec52_hydraulic.yaml"
    run = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "mountlab.cli", "validate", str(example)],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    heavy = [
        line
        for line in run.stderr.splitlines()
        if re.search(r"\bscipy\.(linalg|optimize|interpolate|signal)\b", line)
    ]
    assert not heavy, heavy[:3]


def test_numpy_generalized_eigh_matches_scipy() -> None:
    from scipy.linalg import eigh

    from mountlab.assembly._checks import _generalized_eigh

    rng = np.random.default_rng(3)
    a = rng.standard_normal((6, 6))
    k = a @ a.T
    b = rng.standard_normal((6, 6))
    m = b @ b.T + 6 * np.eye(6)
    values, vectors = _generalized_eigh(k, m)
    expected = eigh(k, m, eigvals_only=True)
    np.testing.assert_allclose(values, expected, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(vectors.T @ m @ vectors, np.eye(6), atol=1e-10)  # M-orthonormal
    np.testing.assert_allclose(k @ vectors, m @ vectors * values, atol=1e-9)
