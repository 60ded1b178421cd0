"""Bad input: every fault in an input file or option gets exit code 2, no traceback and one message line

    error: {file}:{line}: {field}: {what is wrong and what would be right}

Each fixture in tests/fixtures/bad/ is the valid system of tests/fixtures/good_minimal.yaml (four mounts)
with exactly one fault; the comment at its top says which. The expected lines below are read off the
fixtures by hand (1-based; a scalar's error at its value's line, a mapping- or list-valued field at its
key's line, a duplicate at its second occurrence). An error inside a table CSV is reported against the CSV
file, its line (header and unit rows count) and the column name.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from mountlab.cli import app

FIXTURES = Path(__file__).parent / "fixtures"
BAD = FIXTURES / "bad"
GOOD = FIXTURES / "good_minimal.yaml"

# (fixture, file the error is reported against, line, field, regex the message text must match)
BAD_FILES = [
    ("mass_nonpositive.yaml", "mass_nonpositive.yaml", 4, "body.mass", r"positive"),
    ("mass_nan.yaml", "mass_nan.yaml", 4, "body.mass", r"nan|finite"),
    ("mass_wrong_dimension.yaml", "mass_wrong_dimension.yaml", 4, "body.mass", r"mass|kg|dimension"),
    (
        "inertia_not_positive_definite.yaml",
        "inertia_not_positive_definite.yaml",
        5,
        "body.inertia",
        r"definite",
    ),
    ("inertia_triangle_inequality.yaml", "inertia_triangle_inequality.yaml", 5, "body.inertia", r"triangle"),
    (
        "stiffness_wrong_dimension.yaml",
        "stiffness_wrong_dimension.yaml",
        25,
        "mounts[2].u.k",
        r"stiffness|N/mm|dimension",
    ),
    (
        "stiffness_wrong_dimension.json",
        "stiffness_wrong_dimension.json",
        23,
        "mounts[1].v.k",
        r"stiffness|N/mm|dimension",
    ),
    ("unknown_unit.yaml", "unknown_unit.yaml", 20, "mounts[1].w.k", r"unit|furlongz"),
    ("misspelt_key.yaml", "misspelt_key.yaml", 10, "mounts[0].postion", r"position|unknown"),
    ("duplicate_key.yaml", "duplicate_key.yaml", 6, "body.mass", r"duplicate"),
    ("duplicate_mount_names.yaml", "duplicate_mount_names.yaml", 15, "mounts[1].name", r"duplicate|unique"),
    ("no_mounts.yaml", "no_mounts.yaml", 8, "mounts", r"mount|empty"),
    # The mounts have stiffness along global z only: the body is free in x, y and rz.
    ("unrestrained.yaml", "unrestrained.yaml", 8, "mounts", r"\b(x|y|rz)\b"),
    (
        "table_not_increasing.yaml",
        "table_not_increasing.yaml",
        16,
        "mounts[0].w.table.f",
        r"increas|ascend|sorted|order",
    ),
    (
        "table_duplicate_frequency.yaml",
        "table_duplicate_frequency.yaml",
        22,
        "mounts[1].w.table.f",
        r"duplicate|increas|repeat|twice|distinct|unique",
    ),
    (
        "table_negative_stiffness.yaml",
        "table_negative_stiffness.yaml",
        29,
        "mounts[2].w.table.k",
        r"negative|positive",
    ),
    (
        "table_csv_duplicate_frequency.yaml",
        "dup_freq.csv",
        5,
        "f",
        r"duplicate|increas|repeat|twice|distinct|unique",
    ),
    ("table_csv_negative_stiffness.yaml", "neg_stiffness.csv", 4, "k", r"negative|positive"),
    ("tf_unstable_pole.yaml", "tf_unstable_pole.yaml", 36, "mounts[3].w.tf.den", r"right.half|stable|pole"),
]


def _run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(app, list(args))
    return result.exit_code, result.output


def _error_line(output: str) -> str:
    lines = [line for line in output.splitlines() if line.startswith("error: ")]
    assert len(lines) == 1, f"expected exactly one 'error: ' line, got:\n{output}"
    return lines[0]


# Fixture groups with their own tables: test_units_strict.py, test_input_limits.py, test_passivity.py.
OWN_TABLES = ("units_", "limit_", "active_", "magnitude_", "review_", "oppoint_")


def test_every_bad_fixture_is_in_the_table() -> None:
    fixtures = {
        p.name
        for p in BAD.iterdir()
        if p.suffix in {".yaml", ".json", ".toml"} and not p.name.startswith((*OWN_TABLES, "numeric_"))
    }
    assert fixtures == {row[0] for row in BAD_FILES}


def test_good_minimal_validates() -> None:
    code, output = _run("validate", str(GOOD))
    assert code == 0, output
    assert "Traceback" not in output
    assert "error:" not in output


@pytest.mark.parametrize(
    ("fixture", "reported", "line", "field", "pattern"), BAD_FILES, ids=[row[0] for row in BAD_FILES]
)
def test_bad_file(fixture: str, reported: str, line: int, field: str, pattern: str) -> None:
    path = BAD / fixture
    code, output = _run("validate", str(path))
    assert code == 2, output
    assert "Traceback" not in output
    message = _error_line(output)
    if reported == fixture:
        # The file is named as given on the command line.
        assert message.startswith(f"error: {path}:{line}: "), message
    # The field may carry a list index of the offending element (e.g. table.k[1]).
    location = re.search(rf"{re.escape(f'{reported}:{line}: {field}')}(\[\d+\])?: ", message)
    assert location is not None, f"expected '{reported}:{line}: {field}: ' in:\n{message}"
    what = message[location.end() :]
    assert re.search(pattern, what, flags=re.IGNORECASE), f"expected /{pattern}/ in: {what}"


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "no_such_system.yaml"
    code, output = _run("validate", str(path))
    assert code == 2, output
    assert "Traceback" not in output
    assert path.name in output


def test_good_frequency_grid(tmp_path: Path) -> None:
    out = tmp_path / "frf.csv"
    code, output = _run("frf", str(GOOD), "--fmin", "1", "--fmax", "100", "--points", "10", "--csv", str(out))
    assert code == 0, output
    assert out.exists()


@pytest.mark.parametrize(
    ("fmin", "fmax", "points", "option"),
    [
        ("10", "1", "10", "--fmax"),  # reversed
        ("-1", "100", "10", "--fmin"),  # negative
        ("1", "100", "0", "--points"),  # empty
    ],
    ids=["reversed", "negative", "empty"],
)
def test_bad_frequency_grid(tmp_path: Path, fmin: str, fmax: str, points: str, option: str) -> None:
    out = tmp_path / "frf.csv"
    code, output = _run(
        "frf", str(GOOD), "--fmin", fmin, "--fmax", fmax, "--points", points, "--csv", str(out)
    )
    assert code == 2, output
    assert "Traceback" not in output
    assert option in output
    assert not out.exists(), "an output file must be written whole or not at all"
