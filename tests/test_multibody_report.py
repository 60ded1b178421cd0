"""The HTML report of a system of several bodies (issue 12): the transverse pendulum (powertrain, subframe,
torque rod).

Every number cell is checked against the ``--json`` output of the CLI command the page names for it (as
tests/test_report.py does for one body), and the tables against the YAML by hand: the bodies table, the
per-body mode tables, the coupling of each body, and the notes where a section shows the first body only.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from _report_page import cells, check_cells, page_data, read

pytest.importorskip("plotly")
pytest.importorskip("jinja2")

from mountlab.cli import app

runner = CliRunner()


def _run(*args: str) -> Any:
    result = runner.invoke(app, list(args))
    assert result.exit_code == 0, (result.stdout, result.stderr, result.exception)
    return result


@pytest.fixture(scope="module")
def pendulum_page(tmp_path_factory: pytest.TempPathFactory, examples_dir: Path) -> Path:
    out = tmp_path_factory.mktemp("report") / "report.html"
    result = _run("report", str(examples_dir / "transverse_pendulum.yaml"), "-o", str(out), "--points", "60")
    assert f"wrote {out}" in result.stdout
    return out


@pytest.fixture(scope="module")
def cli_documents(pendulum_page: Path) -> dict[str, Any]:
    out = {}
    for key, argv in page_data(read(pendulum_page))["sources"].items():
        doc = json.loads(_run(*argv, "--json").stdout)
        doc.pop("warnings", None)
        doc.pop("response_note", None)
        out[key] = doc
    return out


def test_documents_and_cells_equal_the_cli(pendulum_page: Path, cli_documents: dict[str, Any]) -> None:
    text = read(pendulum_page)
    data = page_data(text)["data"]
    embedded = {k: v for k, v in data.items() if k in cli_documents}
    assert set(embedded) >= {"modes.real", "modes.tf", "modes.mechanical", "static", "coupling"}
    for key, doc in embedded.items():
        assert doc == cli_documents[key], key  # bit for bit (JSON floats round-trip)
    found = cells(text)
    # Per-body mode tables (3 bodies x 17 modes x 8 numbers), the coupling of two bodies: well over 1000.
    assert check_cells(text, cli_documents) > 1000
    sources = {src.split(":", 1)[1].split("/")[:2][-1] for src, *_ in found if src.startswith("coupling:")}
    assert sources == {"powertrain", "subframe"}  # bodies/NAME/...: both bodies' coupling is shown


def test_bodies_table_and_notes(pendulum_page: Path) -> None:
    text = read(pendulum_page)
    doc = page_data(text)["data"]["system"]
    # From the YAML: the subframe 32 kg at (-120, 0, -280) mm; the rod 1.4 kg at the middle of its ends
    # ((-150 - 420) / 2, 0, (-220 - 250) / 2) = (-285, 0, -235) mm.
    names = [b["name"] for b in doc["bodies"]]
    assert names == ["powertrain", "subframe", "lower_rod"]
    assert doc["bodies"][1]["mass_kg"] == 32.0
    np.testing.assert_allclose(doc["bodies"][1]["cg_m"], [-0.12, 0.0, -0.28], atol=1e-15)
    np.testing.assert_allclose(doc["bodies"][2]["cg_m"], [-0.285, 0.0, -0.235], atol=1e-15)
    assert doc["bodies"][2]["torque_rod"] is True
    assert doc["mounts"][0]["connects"] == ["powertrain", "subframe"]
    assert doc["mounts"][2]["connects"] == ["subframe", "ground"]
    assert "<h3>Kinetic energy per body</h3>" in text
    assert text.count("share %</th>") >= 3 + 2  # a table per body, and the in-system coupling of two
    assert "the animated mode shape draws one body" in text  # the animation is left out, with a note
    assert text.count("Several bodies: the curves are the first body") == 1
    assert "Several bodies: the body curves are the first body" in text
    assert "each body on its own mounts with every other body" in text
    assert "Of the first body, powertrain, on its own mounts" in text


def test_report_figures(pendulum_page: Path) -> None:
    from _report_page import figure_specs

    specs = figure_specs(read(pendulum_page))
    # system view, KE map, |FRF|, phase, mount forces, impulse body and forces (no animation).
    assert list(specs) == [
        "fig-system",
        "fig-ke",
        "fig-frf-magnitude",
        "fig-frf-phase",
        "fig-frf-forces",
        "fig-impulse-body",
        "fig-impulse-forces",
    ]
    names = [t.get("name") for t in specs["fig-system"]["data"]]
    assert "subframe inertia ellipsoid" in names and "torque rod lower_rod" in names


def test_base_excited_report_notes_what_takes_loads(tmp_path: Path, examples_dir: Path) -> None:
    # Engine shake (base excitation): static, impulse and coupling take loads, so the page says why each
    # is missing instead of stopping; the frequency responses are shown and equal the CLI.
    out = tmp_path / "shake.html"
    _run("report", str(examples_dir / "engine_shake.yaml"), "-o", str(out), "--points", "40")
    text = read(out)
    for what in ("static response", "impulse response", "coupling"):
        assert f"{what} not shown: " in text and "the excitation is a base motion" in text
    documents = {}
    for key, argv in page_data(text)["sources"].items():
        doc = json.loads(_run(*argv, "--json").stdout)
        doc.pop("warnings", None)
        documents[key] = doc
    assert {"frf.direct", "modes.real"} <= set(documents)
    check_cells(text, documents)
