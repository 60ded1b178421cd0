"""The study command: the example, resume, and every kind of bad input as one error line."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from conftest import cli_refused_check
from mountlab.cli import app

pytest.importorskip("pyarrow")
runner = CliRunner()

BASE = {
    "system": "park_singh_sec52_hydraulic.yaml",
    "method": "mechanical",
    "sampler": "{kind: random, samples: 64, seed: 3}",
    "parameters": '\n  - {field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}',
    "outputs": "[modes, roll_purity]",
}


def invoke(*args: object):  # type: ignore[no-untyped-def]
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def folder(tmp_path: Path, examples_dir: Path) -> Path:
    shutil.copy(examples_dir / "park_singh_sec52_hydraulic.yaml", tmp_path)
    return tmp_path


def write(folder: Path, **changes: str) -> Path:
    fields = {**BASE, **changes}
    text = "\n".join(f"{k}: {v}" for k, v in fields.items() if v != "") + "\n"
    path = folder / "study.yaml"
    path.write_text(text)
    return path


def test_example_study_runs(examples_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "results"
    result = invoke(
        "study", examples_dir / "tolerance_study.yaml", "--out", out, "--samples", "256", "--json"
    )
    assert result.exit_code == 0, result.stdout + result.stderr
    data = json.loads(result.stdout)
    assert data["summary"]["n_variants"] == 256
    assert {r["output"] for r in data["summary"]["requirements"]} == {
        "mode[rx].frequency_hz",
        "mode[z].frequency_hz",
        "roll_purity",
    }
    for r in data["summary"]["requirements"]:
        assert 0 <= r["ci_low"] <= r["probability"] <= r["ci_high"] <= 1
    assert (out / "manifest.json").is_file() and (out / "summary.json").is_file()
    text = invoke(
        "study", examples_dir / "tolerance_study.yaml", "--out", tmp_path / "r2", "--samples", "256"
    )
    assert (
        text.exit_code == 0
        and "P(roll_purity >= 0.79)" in text.stdout
        and "mode[rx].frequency_hz" in text.stdout
    )


def test_resume_keeps_chunks_and_refuses_other_studies(folder: Path) -> None:
    study = write(folder)
    out = folder / "out"
    first = invoke("study", study, "--out", out, "--chunk", "16", "--json")
    assert first.exit_code == 0, first.stderr
    (out / "chunk-000002.parquet").unlink()
    again = invoke("study", study, "--out", out, "--chunk", "16", "--json")
    cli_refused_check(again, "already holds a study", "--resume")
    resumed = invoke("study", study, "--out", out, "--chunk", "16", "--resume", "--json")
    assert resumed.exit_code == 0, resumed.stderr
    a, b = json.loads(first.stdout), json.loads(resumed.stdout)
    assert b["chunks_skipped"] == 3
    assert a["summary"]["statistics"] == b["summary"]["statistics"]
    other = write(folder, sampler="{kind: random, samples: 64, seed: 4}")
    cli_refused_check(invoke("study", other, "--out", out, "--chunk", "16", "--resume"), "different study")


@pytest.mark.parametrize(
    ("changes", "needles"),
    [
        (
            {"parameters": '\n  - {field: "mounts[9].w", kind: scale, distribution: normal, sigma: 0.1}'},
            ("study.yaml:5", "parameters[0].field", "matches nothing"),
        ),
        (
            {"parameters": '\n  - {field: "mounts[0].q", kind: scale, distribution: normal, sigma: 0.1}'},
            ("cannot read the field",),
        ),
        (
            {"parameters": '\n  - {field: "mounts[1].w.m_M", kind: scale, distribution: normal, sigma: 0.1}'},
            ("matches nothing", "m_M"),
        ),
        (
            {"parameters": '\n  - {field: "mounts[0].w", kind: scale, distribution: normal}'},
            ("needs 'sigma'",),
        ),
        (
            {"parameters": '\n  - {field: "mounts[0].w", kind: scale, distribution: uniform, low: 0.9}'},
            ("'high' is missing",),
        ),
        (
            {
                "parameters": '\n  - {field: "mounts[0].w", kind: scale, distribution: uniform, low: 0.9, high: 1.1, sigma: 0.1}'
            },
            ("belongs to a normal",),
        ),
        (
            {"parameters": '\n  - {field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.2}'},
            ("makes a rate", "negative"),
        ),
        (
            {
                "parameters": '\n  - {field: "mounts[0].position.z", kind: offset, distribution: uniform, low: -3, high: 3}'
            },
            ("bare number", "mm"),
        ),
        ({"sampler": "{kind: random, samples: 20000000}"}, ("more than the cap of 10,000,000",)),
        ({"sampler": "{kind: sobol, samples: 1000}"}, ("power of 2", "512 or 1024")),
        ({"case": "curb"}, ("study.yaml:7", "case", "load case")),
        (
            {"requirements": '\n  - {output: "mode[qq].frequency", within: [1 Hz, 2 Hz]}'},
            ("study.yaml:8", "no output column", "tracked modes"),
        ),
        ({"requirements": '\n  - {output: "roll_purity", within: [0.9]}'}, ("requirements[0].within",)),
        ({"outputs": "[modes, power]"}, ("outputs[1]", "an output is one of")),
        ({"colour": "red"}, ("unknown key 'colour'",)),
        ({"system": "missing.yaml"}, ("no system file",)),
    ],
)
def test_bad_study_files(folder: Path, changes: dict[str, str], needles: tuple[str, ...]) -> None:
    study = write(folder, **changes)
    out = folder / "out"
    cli_refused_check(invoke("study", study, "--out", out), *needles)
    assert not out.exists()  # checked before any result is written


def test_bad_options(folder: Path) -> None:
    study = write(folder)
    cli_refused_check(invoke("study", study, "--out", folder / "o", "--chunk", "0"), "--chunk")
    cli_refused_check(
        invoke("study", study, "--out", folder / "o", "--scheduler", "tcp://127.0.0.1:9"), "--executor dask"
    )
    (folder / "file").write_text("x")
    cli_refused_check(invoke("study", study, "--out", folder / "file"), "not a folder")
