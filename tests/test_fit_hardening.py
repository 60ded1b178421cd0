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


# --- Kramers-Kronig check: O(n) memory, fast for many points ----------------------------------------------


def _dense_reference(omega: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """The dense matrix of the old implementation, re-implemented as the independent reference: per
    linear piece y = α + βω' on [a, b] the closed form
    (1/π)[2β(b − a) + (α + βω) ln|(b − ω)/(a − ω)| + (α − βω) ln((b + ω)/(a + ω))], ln 0 taken as 0."""
    T = np.zeros((omega.size, nodes.size))
    for j in range(nodes.size - 1):
        a, b = nodes[j], nodes[j + 1]
        h = b - a
        with np.errstate(divide="ignore"):
            lb = np.where(np.abs(b - omega) > 0, np.log(np.abs(b - omega)), 0.0)
            la = np.where(np.abs(a - omega) > 0, np.log(np.abs(a - omega)), 0.0)
        l1 = lb - la
        l2 = np.log(b + omega) - np.log(a + omega)
        # value = (1/π)[2(y_b − y_a) + α(l1 + l2) + βω(l1 − l2)], α = (y_a b − y_b a)/h, β = (y_b − y_a)/h
        T[:, j] += (-2.0 + b / h * (l1 + l2) - omega / h * (l1 - l2)) / np.pi
        T[:, j + 1] += (2.0 - a / h * (l1 + l2) + omega / h * (l1 - l2)) / np.pi
    return T


def _nodes(n: int, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    omega = 2 * np.pi * np.geomspace(0.5, 100.0, n)
    lo = omega[0] * np.logspace(-3, 0, 61)[:-1]
    hi = omega[-1] * np.logspace(0, 3, 61)[1:]
    nodes = np.concatenate([[0.0], lo, omega, hi])
    y = np.concatenate([[0.0], 1e3 * (1.0 + 0.2 * rng.normal(size=nodes.size - 1))])
    return omega, nodes, y, 1 + lo.size


def test_blocked_transform_equals_the_dense_formula() -> None:
    """Same closed form, evaluated by blocks of rows (more than one block at 700 rows): to 1e-12."""
    from mountlab.fitting._hilbert import BLOCK_ROWS, transform_exact

    omega, nodes, y, _ = _nodes(700, np.random.default_rng(3))
    assert omega.size > 2 * BLOCK_ROWS
    reference = _dense_reference(omega, nodes) @ y
    got = transform_exact(omega, nodes, y)
    assert np.max(np.abs(got - reference)) <= 1e-12 * np.max(np.abs(reference))


def test_kramers_kronig_unchanged_against_the_dense_formula(monkeypatch: pytest.MonkeyPatch) -> None:
    """The whole check on the bundled data (300 rows), new against the dense matrix: to 1e-12."""
    import mountlab.fitting._causality as causality
    from mountlab.fitting import kramers_kronig

    data = read_measured(DATA)
    new = kramers_kronig(data.f_hz, data.K)
    monkeypatch.setattr(
        causality, "transform", lambda w, nodes, y, first, last: _dense_reference(w, nodes) @ y
    )
    old = kramers_kronig(data.f_hz, data.K)
    scale = np.max(np.abs(old.re_predicted))
    assert np.max(np.abs(new.re_predicted - old.re_predicted)) <= 1e-12 * scale
    assert new.residual == pytest.approx(old.residual, rel=1e-10)
    assert new.subtraction == pytest.approx(old.subtraction, rel=1e-9)


def test_fast_kernel_sum_against_direct_summation() -> None:
    from mountlab.fitting._hilbert import kernel_sum

    rng = np.random.default_rng(4)
    x = np.sort(rng.uniform(1.0, 600.0, 2500))
    c = rng.normal(size=x.size)
    s = np.concatenate([x[::7], -x[::5], rng.uniform(0.0, 700.0, 40), [x[0], x[-1]]])
    d = x[None, :] - s[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        reference = np.where(d == 0, 0.0, d * np.log(np.abs(d))) @ c
    got = kernel_sum(x, c, s)
    assert np.max(np.abs(got - reference)) <= 1e-13 * np.max(np.abs(reference))


def test_fast_transform_against_exact_above_the_switch() -> None:
    """Above FAST_MIN_POINTS the data pieces use the node form (cancellation costs a few digits)."""
    from mountlab.fitting._hilbert import FAST_MIN_POINTS, transform, transform_exact

    omega, nodes, y, first = _nodes(FAST_MIN_POINTS + 500, np.random.default_rng(5))
    exact = transform_exact(omega, nodes, y)
    fast = transform(omega, nodes, y, first, first + omega.size - 1)
    assert np.max(np.abs(fast - exact)) <= 1e-10 * np.max(np.abs(exact))


def test_kramers_kronig_memory_is_linear() -> None:
    """10^4 rows: the dense matrix and its temporaries took 5.6 GB; now a few MB."""
    import tracemalloc

    from mountlab.fitting import kramers_kronig
    from mountlab.model.elements import Hydraulic

    f = np.geomspace(0.5, 100.0, 10_000)
    K = Hydraulic(512.95e3, 198.0, 62.8, 2666.0, 436.95e3).dynamic_stiffness(2 * np.pi * f)
    tracemalloc.start()
    try:
        check = kramers_kronig(f, K)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 100e6, f"peak {peak / 1e6:.0f} MB"
    assert check.causal and check.residual < 1e-3  # a causal model's exact K passes


def test_estimate_noise_vectorised_equals_the_pointwise_formula() -> None:
    from mountlab.fitting import estimate_noise

    rng = np.random.default_rng(6)
    f = np.geomspace(1.0, 100.0, 200)
    K = (1e5 + 300j * f) * (1 + 0.01 * rng.normal(size=f.size))
    x = np.log(f)
    ratios = []
    for i in range(2, f.size - 2):  # the cubic through two neighbours on each side, on log f
        nb = [i - 2, i - 1, i + 1, i + 2]
        w = np.array([np.prod([(x[i] - x[b]) / (x[a] - x[b]) for b in nb if b != a]) for a in nb])
        ratios.append(abs(K[i] - w @ K[nb]) ** 2 / abs(K[i]) ** 2 / (1 + w @ w))
    assert estimate_noise(f, K) == pytest.approx(np.sqrt(np.median(ratios) / np.log(2.0)), rel=1e-12)
