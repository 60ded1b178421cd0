"""Fitting hardening (issue 9): non-passive fits are errors, bounded orders, unreadable data files.

CLI paths run through typer's CliRunner: exit code 2 with exactly one ``error:`` line (no traceback) for
bad input, exit 1 with the best passive fit's report for a fit that is not passive, and no NaN anywhere
in a report. Fixtures: tests/fixtures/bad/fit_*.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab.io.measured as measured_module
from mountlab.cli import app
from mountlab.errors import InputError
from mountlab.fitting import MAX_MAXWELL_BRANCHES, MAX_RATIONAL_ORDER, NonPassiveFitError, fit
from mountlab.io.measured import MeasuredData, read_measured

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "examples" / "measured_hydromount.csv"
BAD = Path(__file__).parent / "fixtures" / "bad"


def _run(*args: str) -> tuple[int, str, str]:
    result = CliRunner().invoke(app, list(args))
    return result.exit_code, result.stdout, result.stderr


def _one_error_line(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    assert "Traceback" not in stderr
    return lines[0]


def test_order_100_is_not_passive_exit_1_with_best_passive_report() -> None:
    """The issue's case: 100 poles in num/den form overflow on the passivity grid (s^100 at 1 kHz)."""
    code, out, err = _run("fit", str(DATA), "--order", "100")
    assert code == 1
    line = _one_error_line(err)
    assert "not passive" in line and "100 poles" in line and "best passive fit" in line
    assert "nan" not in (out + err).lower()
    # The report on stdout is the criterion's choice: passive, with its element.
    assert "# passive: min Im K/|K| = " in out and "NOT passive" not in out
    assert out.rstrip().splitlines()[-1].startswith("tf: {num: [")


@pytest.fixture(scope="module")
def refusal() -> NonPassiveFitError:
    """The library's refusal of 100 poles (computed once: the fit takes seconds)."""
    with pytest.raises(NonPassiveFitError) as info:
        fit(read_measured(DATA), "rational", order=100)
    return info.value


def test_library_refusal_names_the_fallback(refusal: NonPassiveFitError) -> None:
    fallback = refusal.fallback
    assert fallback is not None and fallback.passive and fallback.order < 100
    assert np.isfinite(fallback.passivity_margin)
    assert "overflows" in str(refusal)


def test_order_100_json_carries_the_fallback_as_strict_json(
    refusal: NonPassiveFitError, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    def refuse(*args: object, **kwargs: object) -> None:
        raise refusal

    monkeypatch.setattr("mountlab.fitting.fit", refuse)
    target = tmp_path / "element.yaml"
    code, out, err = _run("fit", str(DATA), "--order", "100", "--json", "--out", str(target))
    assert code == 1
    _one_error_line(err)
    data = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-finite {c} in JSON"))
    assert data["best_passive_fit"]["passivity_margin"] >= 0
    assert "not passive" in data["error"]
    assert not target.exists()  # a failed fit writes nothing


def test_not_passive_without_a_fallback_exits_2(monkeypatch: pytest.MonkeyPatch) -> None:
    def refuse(*args: object, **kwargs: object) -> None:
        raise NonPassiveFitError("the rational fit is not passive; no passive fit was found", source="d.csv")

    monkeypatch.setattr("mountlab.fitting.fit", refuse)
    code, out, err = _run("fit", str(DATA))
    assert code == 2 and out == ""
    assert _one_error_line(err) == "error: d.csv: the rational fit is not passive; no passive fit was found"


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (("--order", "0"), "order: 0 is not possible; give a whole number of poles from 1 to 100"),
        (("--order", "-3"), "order: -3 is not possible"),
        (("--order", str(MAX_RATIONAL_ORDER + 1)), "from 1 to 100"),
        (("--order", "100000"), "from 1 to 100"),
        (
            ("--model", "maxwell", "--branches", "0"),
            "branches: 0 is not possible; give a whole number of branches",
        ),
        (("--model", "maxwell", "--branches", "-1"), "branches: -1 is not possible"),
        (("--model", "maxwell", "--branches", str(MAX_MAXWELL_BRANCHES + 1)), "from 1 to 20"),
    ],
)
def test_order_and_branches_out_of_range_are_clean_errors(args: tuple[str, ...], pattern: str) -> None:
    code, out, err = _run("fit", str(DATA), *args)
    assert code == 2 and out == ""
    assert pattern in _one_error_line(err)


def test_order_limited_by_the_number_of_points() -> None:
    """12 points give 24 real equations: with d + e s, at most (24 - 2 - 1) // 2 = 10 poles."""
    f = np.geomspace(1.0, 100.0, 12)
    data = MeasuredData(f_hz=f, K=1e5 * (1 + 0.01j * f), source="twelve.csv")
    with pytest.raises(InputError, match=r"12 points determine at most 10"):
        fit(data, "rational", order=11)


@pytest.mark.parametrize(
    ("fixture", "pattern"),
    [
        ("fit_not_a_zip.xlsx", "cannot open the workbook"),
        ("fit_truncated_zip.xlsx", "cannot open the workbook"),
        ("fit_corrupt.uff", "cannot read the file as UFF"),
    ],
)
def test_unreadable_data_files_are_clean_errors(fixture: str, pattern: str, tmp_path: Path) -> None:
    code, out, err = _run("fit", str(BAD / fixture), "--out", str(tmp_path / "e.yaml"))
    assert code == 2 and out == ""
    line = _one_error_line(err)
    assert line.startswith(f"error: {BAD / fixture}: ") and pattern in line
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "members",
    [
        {"[Content_Types].xml": "<not xml", "xl/workbook.xml": "<<<"},  # a zip with broken XML
        {"hello.txt": "a zip, but no workbook in it"},
    ],
)
def test_zip_that_is_not_a_workbook_is_a_clean_error(members: dict[str, str], tmp_path: Path) -> None:
    path = tmp_path / "book.xlsx"
    with zipfile.ZipFile(path, "w") as archive:
        for name, text in members.items():
            archive.writestr(name, text)
    with pytest.raises(InputError, match="cannot open the workbook"):
        read_measured(path)


@pytest.mark.parametrize("suffix", [".xlsx", ".uff", ".csv"])
def test_readers_check_the_input_file_first(
    suffix: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Every reader goes through check_input_file(path, DATA_FILE_LIMIT, shown) before opening."""
    seen: list[tuple[str, int]] = []

    def spy(path: object, limit: int, shown: str | None = None) -> Path:
        seen.append((str(path), limit))
        raise InputError("refused by the check", None)

    monkeypatch.setattr(measured_module, "check_input_file", spy)
    path = tmp_path / f"data{suffix}"
    path.write_text("x")
    with pytest.raises(InputError, match="refused by the check"):
        read_measured(path)
    assert seen and seen[0] == (str(path), measured_module.DATA_FILE_LIMIT)


def test_directory_and_device_are_refused(tmp_path: Path) -> None:
    folder = tmp_path / "book.xlsx"
    folder.mkdir()
    for target, pattern in ((folder, "is a directory"), (Path("/dev/null"), "not a regular file")):
        code, _, err = _run("fit", str(target))
        assert code == 2
        assert pattern in _one_error_line(err)


def test_fit_report_has_no_nan_when_the_noise_is_unknown() -> None:
    """to_dict maps a NaN noise estimate to null (strict JSON)."""
    import dataclasses

    result = fit(read_measured(DATA), "hydraulic")
    unknown = dataclasses.replace(result, check=dataclasses.replace(result.check, noise=float("nan")))
    json.dumps(unknown.to_dict(), allow_nan=False)
    assert unknown.to_dict()["noise"] is None
