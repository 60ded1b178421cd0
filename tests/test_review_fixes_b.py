"""Regression tests for the second adversarial review of the new features: damaged study chunks, a study
that fails before its first chunk, load cases without equilibrium in a report, the report's overview
against ``static --all``, what a Nastran deck cannot hold, CONM2/CONM1 bounds, and the study file's own
sample count."""

from __future__ import annotations

import json
import shutil
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

from conftest import cli_refused_check
from mountlab.cli import app

runner = CliRunner()
# The quick tolerance study of examples/tolerance_study.yaml: 64 Sobol points (a power of 2), one chunk.
QUICK = ("--samples", "64")


def _run(*args: str) -> Any:
    result = runner.invoke(app, list(args))
    assert result.exit_code == 0, (result.stdout, result.stderr, result.exception)
    return result


def _examples(folder: Path, examples_dir: Path) -> Path:
    """A copy of examples/ in ``folder`` (tests write beside the files)."""
    shutil.copytree(examples_dir, folder, dirs_exist_ok=True)
    return folder


@pytest.fixture(scope="module")
def finished_study(tmp_path_factory: pytest.TempPathFactory, examples_dir: Path) -> Path:
    folder = _examples(tmp_path_factory.mktemp("study"), examples_dir)
    out = folder / "results"
    _run("study", str(folder / "tolerance_study.yaml"), "--out", str(out), *QUICK, "--json")
    return out


def _truncate(path: Path, n_bytes: int = 1000) -> None:
    """``head -c 1000 FILE``: the file's first bytes only (no Parquet footer)."""
    path.write_bytes(path.read_bytes()[:n_bytes])


# -- 1. a damaged chunk file --------------------------------------------------------------------------
def test_report_refuses_a_truncated_chunk(finished_study: Path, tmp_path: Path, examples_dir: Path) -> None:
    broken = tmp_path / "broken"
    shutil.copytree(finished_study, broken)
    chunk = broken / "chunk-000000.parquet"
    _truncate(chunk)
    out = tmp_path / "r.html"
    system = str(examples_dir / "powertrain_load_cases.yaml")
    result = runner.invoke(app, ["report", system, "-o", str(out), "--study", str(broken)])
    cli_refused_check(result, str(chunk), "mountlab study", "--resume")
    assert not out.exists()


def test_study_resume_with_a_damaged_chunk(finished_study: Path, tmp_path: Path) -> None:
    """The study's own read-back names a damaged chunk (no traceback); --resume recomputes a truncated one."""
    from mountlab.errors import InputError
    from mountlab.io.study_output import ParquetStore

    folder = tmp_path / "copy"
    shutil.copytree(finished_study.parent, folder)
    results = folder / "results"
    manifest = json.loads((results / "manifest.json").read_text(encoding="utf-8"))
    expected = json.loads((results / "summary.json").read_text(encoding="utf-8"))["summary"]
    _truncate(results / "chunk-000000.parquet")
    store = ParquetStore(
        results, manifest["identity"], manifest["n_variants"], manifest["chunk"], resume=True
    )
    assert store.completed() == set()  # a truncated chunk is not kept by --resume ...
    with pytest.raises(InputError, match=r"chunk-000000\.parquet.*--resume"):
        store.read()  # ... and reading it without recomputing names the file
    spec = str(folder / "tolerance_study.yaml")
    doc = json.loads(_run("study", spec, "--out", str(results), *QUICK, "--resume", "--json").stdout)
    assert doc["chunks_skipped"] == 0
    assert doc["summary"] == expected  # same seed, same variants: the same statistics, bit for bit


# -- 2. a study that fails before its first chunk leaves no folder ------------------------------------
@pytest.mark.parametrize(
    ("options", "needle"),
    [
        (("--executor", "processes", "--workers", "0"), "--workers"),
        (("--executor", "serial", "--workers", "5000"), "--workers"),
        (("--executor", "serial", "--scheduler", "tcp://127.0.0.1:1"), "needs --executor dask"),
        (("--executor", "dask", "--scheduler", "tcp://127.0.0.1:1"), "cannot reach the Dask scheduler"),
    ],
)
def test_bad_executor_options_leave_no_folder(
    options: tuple[str, ...], needle: str, tmp_path: Path, examples_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    if "dask" in options:
        pytest.importorskip("distributed")
        import mountlab.design._executors as executors

        monkeypatch.setattr(executors, "SCHEDULER_TIMEOUT_S", 1.0)  # nothing listens on port 1: fail fast
    folder = _examples(tmp_path / "ex", examples_dir)
    spec, out = str(folder / "tolerance_study.yaml"), tmp_path / "o_d"
    cli_refused_check(runner.invoke(app, ["study", spec, "--out", str(out), *QUICK, *options]), needle)
    assert not out.exists()
    _run("study", spec, "--out", str(out), *QUICK, "--json")  # the corrected rerun is not refused
    assert (out / "manifest.json").is_file() and (out / "summary.json").is_file()


def test_a_study_failing_before_its_first_chunk_undoes_its_folder(
    tmp_path: Path, examples_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import mountlab.design._study as study_module
    from mountlab.errors import MountlabError

    def failing(*args: Any, **kwargs: Any) -> Any:
        raise MountlabError("a worker process stopped abruptly (test)")

    monkeypatch.setattr(study_module, "study", failing)
    folder = _examples(tmp_path / "ex", examples_dir)
    spec = str(folder / "tolerance_study.yaml")
    new, empty = tmp_path / "new", tmp_path / "empty"
    empty.mkdir()
    for out in (new, empty):
        cli_refused_check(runner.invoke(app, ["study", spec, "--out", str(out), *QUICK]), "(test)")
    assert not new.exists()  # the folder the study made is gone
    assert empty.is_dir() and list(empty.iterdir()) == []  # the user's folder stays, without the manifest


# -- 3 and 4. the report's load cases ----------------------------------------------------------------
@pytest.fixture(scope="module")
def case_report(tmp_path_factory: pytest.TempPathFactory, examples_dir: Path) -> dict[str, Any]:
    pytest.importorskip("plotly")
    pytest.importorskip("jinja2")
    folder = _examples(tmp_path_factory.mktemp("cases"), examples_dir)
    system = folder / "powertrain_load_cases.yaml"
    page = folder / "report.html"
    result = _run("report", str(system), "-o", str(page), "--points", "50", "--duration", "0.1")
    return {"system": system, "page": page, "result": result, "folder": folder}


def test_report_warns_of_a_case_without_equilibrium(case_report: dict[str, Any]) -> None:
    folder = case_report["folder"]
    text = case_report["system"].read_text(encoding="utf-8")
    # 1e8 N m about x: far beyond what the curves' stops carry (no equilibrium).
    big = text.replace("torque: [1600 N*m,", "torque: [1e8 N*m,", 1)
    assert big != text
    system = folder / "big_torque.yaml"
    system.write_text(big, encoding="utf-8")
    page = folder / "big.html"
    result = _run("report", str(system), "-o", str(page), "--points", "50", "--duration", "0.1")
    warned = [line for line in result.stderr.splitlines() if line.startswith("warning: ")]
    assert len(warned) == 1 and "'drive_1st'" in warned[0] and "no equilibrium" in warned[0], result.stderr
    assert "Traceback" not in result.stderr
    assert page.is_file()
    assert case_report["result"].stderr == ""  # every case of the example has an equilibrium: no warning


def _page_overview(text: str) -> list[list[str]]:
    """The text of every cell of the report's load-case overview table, row by row."""
    import html
    import re

    match = re.search(
        r"<table><caption>operating point of every load case.*?<tbody>(.*?)</tbody>", text, re.S
    )
    assert match is not None, "no load-case overview"
    rows = re.findall(r"<tr>(.*?)</tr>", match.group(1), re.S)
    return [[html.unescape(c).strip() for c in re.findall(r"<td[^>]*>(.*?)</td>", row, re.S)] for row in rows]


def _cli_overview(stdout: str) -> list[list[str]]:
    """The cells of the body rows of ``static FILE --all`` (rich's box table: cells between │)."""
    rows = []
    for line in stdout.splitlines():
        if line.startswith("│"):
            rows.append([c.strip() for c in line.strip("│").split("│")])
    return rows


def test_report_overview_shows_what_static_all_prints(case_report: dict[str, Any]) -> None:
    """Every cell of the page's overview (largest |d| unsigned, where, nearest stop, pose, solve) is the
    text ``static --all`` prints, character for character (both format the same numbers to 3 digits)."""
    page = _page_overview(case_report["page"].read_text(encoding="utf-8"))
    cli = _cli_overview(_run("static", str(case_report["system"]), "--all").stdout)
    assert [r[0] for r in cli] == ["curb", "drive_1st", "reverse", "braking", "cornering"]
    assert page == cli
    assert not any(row[1].startswith("-") for row in page)  # a magnitude (cornering's is -4.94 mm signed)
    assert "<th>largest |d| [mm]</th>" in case_report["page"].read_text(encoding="utf-8")


# -- 5. what a Nastran deck cannot hold -------------------------------------------------------------
def test_export_warns_of_what_the_deck_leaves_out(tmp_path: Path, examples_dir: Path) -> None:
    deck = tmp_path / "lc.bdf"
    system = str(examples_dir / "powertrain_load_cases.yaml")
    args = ("--fmin", "1", "--fmax", "50", "--points", "20")
    result = _run("export", system, "--format", "nastran", "-o", str(deck), *args)
    warned = [line for line in result.stderr.splitlines() if line.startswith("warning: ")]
    assert len(warned) == 1, result.stderr
    line = warned[0]
    # Read off examples/powertrain_load_cases.yaml: gravity, five load cases, a curve on these axes, and
    # stops on those whose curve has `stops:` (the engine and transmission w curves are CSV files).
    assert "gravity" in line
    assert "5 load cases (curb, drive_1st, reverse, braking, cornering)" in line
    curves = "engine.u, engine.v, engine.w, transmission.u, transmission.v, transmission.w, front.w, rear.w"
    assert f"curves of {curves}" in line
    assert "stops of engine.u, engine.v, transmission.u, transmission.v, front.w, rear.w" in line
    assert deck.is_file() and "$ not in this deck" in deck.read_text(encoding="utf-8")
    # A system the deck holds whole: no warning.
    plain = _run("export", str(examples_dir / "park_singh_sec52_rubber.yaml"), "-o", str(tmp_path / "p.bdf"))
    assert "warning" not in plain.stderr


# -- 6. CONM2 / CONM1 against the system file's bounds ---------------------------------------------
def _exported_deck(folder: Path, examples_dir: Path) -> tuple[Path, list[str]]:
    """The rubber-mounted Sec. 5.2 system as an SI deck, and its lines."""
    deck = folder / "body.bdf"
    _run("export", str(examples_dir / "park_singh_sec52_rubber.yaml"), "--units", "SI", "-o", str(deck))
    return deck, deck.read_text(encoding="utf-8").splitlines()


def _conm2_span(lines: list[str]) -> tuple[int, int]:
    start = next(i for i, line in enumerate(lines) if line.startswith("CONM2*"))
    end = start + 1
    while lines[end].startswith("*"):
        end += 1
    return start, end


def test_conm2_inertia_beyond_the_bound_names_line_and_field(tmp_path: Path, examples_dir: Path) -> None:
    deck, lines = _exported_deck(tmp_path, examples_dir)
    start, end = _conm2_span(lines)
    # Large-field CONM2: M on the first line; X1-X3, then I11 I21 I22 I31, then I32 I33 on continuations.
    last = lines[end - 1]
    assert last.startswith("*") and len(last) == 8 + 2 * 16
    lines[end - 1] = last[:24] + f"{'1.+30':>16}"  # I33 = 1e30 kg m^2 (SI deck), beyond 1e15
    bad = tmp_path / "bad.bdf"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    result = runner.invoke(app, ["convert", str(bad), "--units", "SI"])
    cli_refused_check(result, f"{bad}:{start + 1}: CONM2 1 I33:", "1e+30 kg m^2", "check --units")
    assert "free" not in result.stderr
    # A negative mass, too.
    lines = deck.read_text(encoding="utf-8").splitlines()
    first = lines[start]
    lines[start] = first[: 8 + 48] + f"{'-' + first[8 + 48 :].strip():>16}"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    cli_refused_check(
        runner.invoke(app, ["convert", str(bad), "--units", "SI"]), "CONM2 1 M:", "check --units"
    )


def test_conm1_inertia_beyond_the_bound_names_line_and_field(tmp_path: Path, examples_dir: Path) -> None:
    _, lines = _exported_deck(tmp_path, examples_dir)
    start, end = _conm2_span(lines)
    # A CONM1 at the CG grid 1: 100 kg, J = diag(1, 2, 1e30) kg m^2 (M66 beyond the bound).
    values = {(0, 0): 100.0, (1, 1): 100.0, (2, 2): 100.0, (3, 3): 1.0, (4, 4): 2.0, (5, 5): 1e30}
    lower = [f"{values.get((i, j), 0.0):.6g}".replace("e+", "+") for i in range(6) for j in range(i + 1)]
    lower = [t if "." in t else (t.replace("+", ".+") if "+" in t else t + ".") for t in lower]
    fields = ["1", "1", "", *lower]
    card = ["CONM1," + ",".join(fields[:8])]
    card += ["," + ",".join(fields[8 + k : 16 + k]) for k in range(0, len(fields) - 8, 8)]
    lines[start:end] = card
    bad = tmp_path / "conm1.bdf"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    result = runner.invoke(app, ["convert", str(bad), "--units", "SI"])
    cli_refused_check(result, f"{bad}:{start + 1}: CONM1 1 M66:", "1e+30 kg m^2", "check --units")


# -- 7 and 8. the study file's system and sample count; --out's parent --------------------------------
def test_a_deck_as_the_study_system_says_to_convert_it(tmp_path: Path, examples_dir: Path) -> None:
    folder = _examples(tmp_path / "ex", examples_dir)
    _run(
        "export",
        str(folder / "park_singh_sec52_hydraulic.yaml"),
        "-o",
        str(folder / "h.bdf"),
        *("--fmin", "1", "--fmax", "50", "--points", "20"),
    )
    text = (folder / "tolerance_study.yaml").read_text(encoding="utf-8")
    spec = folder / "deck_study.yaml"
    spec.write_text(
        text.replace("system: park_singh_sec52_hydraulic.yaml", "system: h.bdf"), encoding="utf-8"
    )
    result = runner.invoke(app, ["study", str(spec), "--out", str(tmp_path / "o"), *QUICK])
    cli_refused_check(result, f"{spec}:3: system:", "mountlab convert h.bdf --units U -o system.yaml")
    assert "give --units" not in result.stderr and "with --units (one of" not in result.stderr


@pytest.mark.parametrize(
    ("samples", "needle"),
    [("0", "at least 1, got 0"), ("-4", "at least 1, got -4"), ("1000", "power of 2 samples")],
)
def test_the_files_own_sample_count_is_checked_under_samples(
    samples: str, needle: str, tmp_path: Path, examples_dir: Path
) -> None:
    folder = _examples(tmp_path / "ex", examples_dir)
    text = (folder / "tolerance_study.yaml").read_text(encoding="utf-8")
    spec = folder / "bad_samples.yaml"
    spec.write_text(text.replace("samples: 65536", f"samples: {samples}"), encoding="utf-8")
    out = tmp_path / "o"
    result = runner.invoke(app, ["study", str(spec), "--out", str(out), *QUICK])
    cli_refused_check(result, f"{spec}:5: sampler.samples:", needle)
    assert not out.exists()


def test_samples_option_is_named_when_it_is_the_bad_one(tmp_path: Path, examples_dir: Path) -> None:
    folder = _examples(tmp_path / "ex", examples_dir)
    out = tmp_path / "o"
    result = runner.invoke(
        app, ["study", str(folder / "tolerance_study.yaml"), "--out", str(out), "--samples", "63"]
    )
    cli_refused_check(result, "--samples:", "got 63; use 32 or 64")
    assert "sampler.samples" not in result.stderr


def test_study_out_refuses_a_missing_parent(tmp_path: Path, examples_dir: Path) -> None:
    folder = _examples(tmp_path / "ex", examples_dir)
    out = tmp_path / "missing" / "dir"
    result = runner.invoke(app, ["study", str(folder / "tolerance_study.yaml"), "--out", str(out), *QUICK])
    cli_refused_check(result, "--out", "does not exist; create it or write elsewhere")
    assert not (tmp_path / "missing").exists()
