"""The report's load-cases and study sections (issue 15, with issues 11 and 14): every number against the
CLI's ``--json`` output or the study folder's ``summary.json``, the operating points against hand checks
from the system file, and the histograms against the Parquet files read directly."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("plotly")
pytest.importorskip("jinja2")
pytest.importorskip("pyarrow")

from _report_page import cells, decode, figure_specs, lookup, page_data, read
from conftest import cli_refused_check
from mountlab.cli import app

runner = CliRunner()
PAGE_LIMIT_BYTES = 6_000_000
# The powertrain example's 190 kg under standard gravity [N].
WEIGHT_N = 190.0 * 9.80665
STUDY = """\
# A small tolerance study of the load-case powertrain about its drive_1st operating point.
system: powertrain_load_cases.yaml
method: mechanical
case: drive_1st
sampler: {{kind: {kind}, samples: {samples}, seed: 3}}
parameters:
  - {{field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}}
  - {{field: "mounts[*].u", kind: scale, distribution: uniform, low: 0.85, high: 1.15, common: true}}
  - {{field: "body.mass", kind: scale, distribution: uniform, low: 0.97, high: 1.03}}
outputs: [modes, roll_purity]
requirements:
  - {{output: "roll_purity", above: 0.5}}
  - {{output: "mode[rx].frequency", within: [23.2 Hz, 23.4 Hz]}}
"""
# Names of the load cases of examples/powertrain_load_cases.yaml, in the file's order.
CASES = ("curb", "drive_1st", "reverse", "braking", "cornering")


def _run(*args: str) -> Any:
    result = runner.invoke(app, list(args))
    assert result.exit_code == 0, (result.stdout, result.stderr, result.exception)
    return result


def _copy_example(folder: Path, examples_dir: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for path in examples_dir.glob("powertrain_*"):
        shutil.copy(path, folder / path.name)
    return folder / "powertrain_load_cases.yaml"


def _study(folder: Path, kind: str, samples: int) -> tuple[Path, dict[str, Any]]:
    spec = folder / f"study_{kind}.yaml"
    spec.write_text(STUDY.format(kind=kind, samples=samples), encoding="utf-8")
    out = folder / f"results_{kind}"
    doc = json.loads(_run("study", str(spec), "--out", str(out), "--json").stdout)
    return out, doc


@pytest.fixture(scope="module")
def setup(tmp_path_factory: pytest.TempPathFactory, examples_dir: Path) -> dict[str, Any]:
    folder = tmp_path_factory.mktemp("cases")
    system = _copy_example(folder, examples_dir)
    results, study_json = _study(folder, "sobol", 128)
    page = folder / "report.html"
    result = _run("report", str(system), "--study", str(results), "-o", str(page), "--points", "200")
    assert f"wrote {page}" in result.stdout
    return {"page": page, "system": system, "results": results, "study_json": study_json}


@pytest.fixture(scope="module")
def cli_documents(setup: dict[str, Any]) -> dict[str, Any]:
    out = {}
    for key, argv in page_data(read(setup["page"]))["sources"].items():
        doc = json.loads(_run(*argv, "--json").stdout)
        doc.pop("warnings", None)
        doc.pop("response_note", None)
        out[key] = doc
    return out


def test_sections_and_figures(setup: dict[str, Any]) -> None:
    text = read(setup["page"])
    assert setup["page"].stat().st_size < PAGE_LIMIT_BYTES
    for section in ('id="static"', 'id="load-cases"', 'id="study"'):
        assert section in text
    for i, name in enumerate(CASES):
        assert f'<h3 id="case-{i}">Load case {name}</h3>' in text
    data = page_data(text)
    specs = figure_specs(text)
    assert data["figure_count"] == len(specs) == len(data["figure_ids"])
    assert f'<meta name="mountlab-figures" content="{len(specs)}">' in text
    # Two requirement outputs -> two histograms, the probabilities and the sensitivities.
    study_figures = [i for i in data["figure_ids"] if i.startswith("fig-study-")]
    assert study_figures == [
        "fig-study-hist-0",
        "fig-study-hist-1",
        "fig-study-probabilities",
        "fig-study-sensitivities",
    ]


def test_case_documents_and_cells_equal_the_cli(setup: dict[str, Any], cli_documents: dict[str, Any]) -> None:
    text = read(setup["page"])
    data = page_data(text)
    sources = data["sources"]
    for i, name in enumerate(CASES):
        assert sources[f"case.{i}"] == ["static", str(setup["system"]), "--case", name]
        assert data["data"][f"case.{i}"] == cli_documents[f"case.{i}"]  # bit for bit
    per_case = dict.fromkeys(range(len(CASES)), 0)
    for src, scale, fmt, shown in cells(text):
        key, path = src.split(":", 1)
        if key in cli_documents:
            value = lookup(cli_documents[key], path)
            if fmt is None:
                assert shown == value, src
            else:
                assert scale is not None
                assert shown == format(float(value) * scale, fmt), src
        if key.startswith("case."):
            per_case[int(key.split(".")[1])] += 1
    # Per case: the overview row (14 cells), the pose (6), load and solve (9), and per mount axis
    # (4 mounts x 3 axes) name-once + deflection, force, rate, scale (4 + 4 names) plus the travels that exist.
    for i, count in per_case.items():
        assert count >= 14 + 6 + 9 + 12 * 4 + 4, (CASES[i], count)


def test_operating_points_by_hand(setup: dict[str, Any]) -> None:
    """From the system file: the mount forces on the base balance the dead load (Σ f = F, to the solver's
    residual), the engine's u stops are 4 mm either side (travel = 4 mm ∓ δ), and off its stops the
    engine's u axis has its linear 90 N/mm."""
    data = page_data(read(setup["page"]))["data"]
    curb = data["case.0"]
    assert curb["load"]["z"] == pytest.approx(-WEIGHT_N, rel=1e-12)
    for i in range(len(CASES)):
        doc = data[f"case.{i}"]
        total = np.sum([[m["force_global"][a] for a in "xyz"] for m in doc["mounts"]], axis=0)
        load = np.array([doc["load"][a] for a in "xyz"])
        # The residual is ‖g‖/‖load‖ with g the force and moment imbalance: allow 10x it, plus 1e-9 N.
        np.testing.assert_allclose(total, load, atol=10 * doc["residual"] * np.linalg.norm(load) + 1e-9)
        engine = doc["mounts"][0]
        assert engine["name"] == "engine"
        d = engine["deflection"]["u"]
        neg, pos = engine["travel"]["u"]
        assert neg == pytest.approx(4e-3 + d, abs=1e-12)
        assert pos == pytest.approx(4e-3 - d, abs=1e-12)
        if neg > 0 and pos > 0:
            assert engine["rate"]["u"] == pytest.approx(90e3, rel=1e-9)
        # The front restrictor's u axis has no curve: no stops, and its travel is null.
        assert doc["mounts"][2]["travel"]["u"] is None


def test_study_document_is_the_folder_summary(setup: dict[str, Any]) -> None:
    text = read(setup["page"])
    data = page_data(text)
    summary_path = setup["results"] / "summary.json"
    on_disk = json.loads(summary_path.read_text(encoding="utf-8"))
    cli = dict(setup["study_json"])
    cli.pop("warnings", None)
    assert data["data"]["study"] == on_disk == cli
    assert data["files"]["study"] == str(summary_path)
    shown = 0
    for src, scale, fmt, value_text in cells(text):
        key, path = src.split(":", 1)
        if key != "study":
            continue
        value = lookup(on_disk, path)
        shown += 1
        if fmt is None:
            assert value_text == value, src
        else:
            assert scale is not None
            assert value_text == format(float(value) * scale, fmt), src
    # variants and ambiguous (2); 2 requirements x (text + 5 numbers) + all requirements x 5; 2 outputs x
    # 3 parameters x (output, parameter, rank correlation); 7 modes x (frequency, damping) + roll purity
    # rows x 7 statistics.
    assert shown == 2 + (2 * 6 + 5) + 6 * 3 + (7 * 2 + 1) * 7


def test_study_figures_against_the_parquet_files(setup: dict[str, Any]) -> None:
    """The histograms count the stored variants (read here with pyarrow, not through mountlab); the
    fraction inside each band is the folder's probability; the bands are the study file's bounds."""
    import pyarrow.parquet as pq

    text = read(setup["page"])
    data = page_data(text)["data"]
    specs = figure_specs(text)
    files = sorted(setup["results"].glob("chunk-*.parquet"))
    table = pq.read_table(files[0]) if len(files) == 1 else None
    assert table is not None and table.num_rows == 128
    ok = ~table.column("tracking_ambiguous").to_numpy()
    summary = data["study"]["summary"]
    bands = {"roll_purity": (0.5, None), "mode[rx].frequency_hz": (23.2, 23.4)}
    for k, (name, (low, high)) in enumerate(bands.items()):
        values = table.column(name).to_numpy()[ok]
        # Rice's rule for 128 variants: ceil(2 * 128^(1/3)) = ceil(10.08) = 11 bins.
        counts, edges = np.histogram(values, bins=11)
        hist = data["study.histograms"][name]
        assert hist["counts"] == counts.tolist()
        np.testing.assert_allclose(hist["edges"], edges, rtol=0, atol=0)
        assert sum(hist["counts"]) == summary["n_variants"] - summary["n_ambiguous"]
        trace = specs[f"fig-study-hist-{k}"]["data"][0]
        assert decode(trace["y"]).tolist() == counts.tolist()
        np.testing.assert_allclose(decode(trace["x"]), 0.5 * (edges[1:] + edges[:-1]), rtol=1e-15)
        inside = (values >= low) & (values <= (np.inf if high is None else high))
        req = next(r for r in summary["requirements"] if r["output"] == name)
        assert req["met"] == int(inside.sum()) and req["n"] == values.size
        (shape,) = specs[f"fig-study-hist-{k}"]["layout"]["shapes"]
        assert shape["x0"] == max(low, edges[0])
        assert shape["x1"] == (edges[-1] if high is None else min(high, edges[-1]))
    probs = specs["fig-study-probabilities"]["data"][0]
    expected = [r["probability"] for r in summary["requirements"]] + [
        summary["all_requirements"]["probability"]
    ]
    assert decode(probs["y"]).tolist() == expected
    sens = summary["sensitivities"]
    for trace in specs["fig-study-sensitivities"]["data"]:
        rows = trace["meta"]["rows"]
        assert decode(trace["y"]).tolist() == [sens[i]["spearman"] for i in rows]
        assert {sens[i]["parameter"] for i in rows} == {trace["name"]}


def test_sobol_sensitivities(tmp_path: Path, examples_dir: Path) -> None:
    """A Saltelli study (128 base samples: Sobol indices) shows first-order and total indices with their
    bootstrap half-widths, as in its summary.json."""
    system = _copy_example(tmp_path, examples_dir)
    results, _ = _study(tmp_path, "saltelli", 128)
    page = tmp_path / "sobol.html"
    _run("report", str(system), "--study", str(results), "-o", str(page), "--points", "50", "--dt", "5e-3")
    text = read(page)
    summary = json.loads((results / "summary.json").read_text(encoding="utf-8"))["summary"]
    assert summary["sensitivity_method"] == "sobol"
    assert "Sobol first-order and total indices" in text
    sens = summary["sensitivities"]
    traces = figure_specs(text)["fig-study-sensitivities"]["data"]
    assert len(traces) == 2 * 3  # first-order and total for each of the 3 parameters
    for trace in traces:
        field = trace["meta"]["op"]
        rows = trace["meta"]["rows"]
        assert decode(trace["y"]).tolist() == [sens[i][field] for i in rows]
        assert decode(trace["error_y"]["array"]).tolist() == [sens[i][f"{field}_conf"] for i in rows]
    found = [c for c in cells(text) if c[0].startswith("study:summary/sensitivities/")]
    assert len(found) == 6 * 6  # output, parameter, first, ±, total, ± of 2 outputs x 3 parameters
    for src, scale, fmt, shown in found:
        value = lookup({"summary": summary}, src.split(":", 1)[1])
        if fmt is None:
            assert shown == value
        else:
            assert scale is not None
            assert shown == format(float(value) * scale, fmt)


def test_no_load_cases_no_study_no_sections(tmp_path: Path, examples_dir: Path) -> None:
    page = tmp_path / "plain.html"
    _run("report", str(examples_dir / "park_singh_sec52_rubber.yaml"), "-o", str(page), "--points", "50")
    text = read(page)
    assert 'id="load-cases"' not in text and 'id="study"' not in text


def test_bad_study_folders_are_refused(setup: dict[str, Any], tmp_path: Path) -> None:
    system = str(setup["system"])
    out = tmp_path / "r.html"
    empty = tmp_path / "empty"
    empty.mkdir()
    result = runner.invoke(app, ["report", system, "--study", str(empty), "-o", str(out)])
    cli_refused_check(result, "manifest.json", "--out folder of mountlab study")
    unfinished = tmp_path / "unfinished"
    shutil.copytree(setup["results"], unfinished)
    (unfinished / "summary.json").unlink()
    result = runner.invoke(app, ["report", system, "--study", str(unfinished), "-o", str(out)])
    cli_refused_check(result, "has not finished", "--resume")
    chunkless = tmp_path / "chunkless"
    shutil.copytree(setup["results"], chunkless)
    for chunk in chunkless.glob("chunk-*.parquet"):
        chunk.unlink()
    result = runner.invoke(app, ["report", system, "--study", str(chunkless), "-o", str(out)])
    cli_refused_check(result, "lacks chunk 0")
    result = runner.invoke(app, ["report", system, "--study", str(tmp_path / "missing"), "-o", str(out)])
    cli_refused_check(result, "is not a folder")
    assert not out.exists()


def test_sections_from_python(setup: dict[str, Any]) -> None:
    import mountlab
    from mountlab.report import Report, ReportOptions, collect, load_cases_section, study_section

    system = mountlab.load(setup["system"])
    results = mountlab.read_study_folder(setup["results"])
    assert isinstance(results, mountlab.StudyFolder)
    assert results.n_variants == 128 and results.columns["variant"].tolist() == list(range(128))
    inputs = collect(system, options=ReportOptions(points=20, duration_s=0.1), study=results)
    assert [p.case for p in inputs.operating_points] == list(CASES)
    cases, study = load_cases_section(inputs), study_section(inputs)
    assert cases is not None and study is not None
    page = Report("mine").add(cases, study)
    assert [s.id for s in page.sections] == ["load-cases", "study"]
    assert len(page.figures) == 4
    assert page.data["case.1"] == inputs.operating_points[1].to_dict()


def test_a_case_without_equilibrium_is_named(setup: dict[str, Any], monkeypatch: pytest.MonkeyPatch) -> None:
    """A case whose equilibrium fails is left out with its reason in the header; the others are shown."""
    import mountlab
    from mountlab.errors import InputError
    from mountlab.report import ReportOptions, build, collect

    solve = mountlab.operating_point

    def failing(system: Any, case: Any, **kwargs: Any) -> Any:
        if case == "braking":
            raise InputError("load case 'braking': no equilibrium (test)")
        return solve(system, case, **kwargs)

    monkeypatch.setattr(mountlab, "operating_point", failing)
    system = mountlab.load(setup["system"])
    inputs = collect(system, options=ReportOptions(points=20, duration_s=0.1))
    assert [p.case for p in inputs.operating_points] == [c for c in CASES if c != "braking"]
    assert any("load case braking not shown" in n and "no equilibrium (test)" in n for n in inputs.notes)
    text = build(inputs).html()
    assert "Not shown, no equilibrium: braking" in text
    assert "Load case braking</h3>" not in text and "Load case cornering</h3>" in text
