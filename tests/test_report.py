"""The HTML report (issue 15) without a browser: size, self-containedness, and every number it shows
against the CLI's ``--json`` output of the same analysis."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

pytest.importorskip("plotly")
pytest.importorskip("jinja2")

from _report_page import cells, check_cells, decode, figure_specs, lookup, page_data, read
from conftest import cli_refused_check
from mountlab.cli import app

runner = CliRunner()
# Issue 15: the page of the bundled example stays under 6 MB (plotly.js alone is about 4.8 MB).
PAGE_LIMIT_BYTES = 6_000_000
# Figure series are stored as float32: rounding to float32 is within 2^-24 ≈ 6e-8 of each value.
FLOAT32_RTOL = 1e-7


def _run(*args: str) -> Any:
    result = runner.invoke(app, list(args))
    assert result.exit_code == 0, (result.stdout, result.stderr, result.exception)
    return result


@pytest.fixture(scope="module")
def hydraulic_page(tmp_path_factory: pytest.TempPathFactory, examples_dir: Path) -> Path:
    out = tmp_path_factory.mktemp("report") / "report.html"
    result = _run(
        "report",
        str(examples_dir / "park_singh_sec52_hydraulic.yaml"),
        "-o",
        str(out),
        "--point",
        "front=400 mm,0 mm,300 mm",
    )
    assert f"wrote {out}" in result.stdout
    return out


@pytest.fixture(scope="module")
def cli_documents(hydraulic_page: Path) -> dict[str, Any]:
    """Every source the page names, printed by the CLI with --json."""
    out = {}
    for key, argv in page_data(read(hydraulic_page))["sources"].items():
        doc = json.loads(_run(*argv, "--json").stdout)
        doc.pop("warnings", None)
        doc.pop("response_note", None)  # the coupling command's note that no response index was asked for
        out[key] = doc
    return out


def test_page_is_small_and_self_contained(hydraulic_page: Path) -> None:
    text = read(hydraulic_page)
    size = hydraulic_page.stat().st_size
    assert size < PAGE_LIMIT_BYTES, f"{size / 1e6:.2f} MB"
    from plotly.offline import get_plotlyjs

    # plotly.js embedded once (its own text names SVG namespaces and the like by URL; the browser test
    # checks that nothing is fetched).
    plotly_js = get_plotlyjs()
    assert text.count(plotly_js) == 1
    lowered = text.replace(plotly_js, "").lower()
    for needle in ("<script src", "<link", "<iframe", "http://", "https://"):
        assert needle not in lowered, needle


def test_declared_figures_match_specs(hydraulic_page: Path) -> None:
    text = read(hydraulic_page)
    data = page_data(text)
    specs = figure_specs(text)
    assert data["figure_count"] == len(specs) == len(data["figure_ids"])
    assert list(specs) == data["figure_ids"]
    assert f'<meta name="mountlab-figures" content="{len(specs)}">' in text
    # system view, KE map, animation, |FRF|, phase, mount forces, body points, impulse body, forces, points
    assert len(specs) == 10


def test_embedded_documents_equal_the_cli(hydraulic_page: Path, cli_documents: dict[str, Any]) -> None:
    data = page_data(read(hydraulic_page))
    embedded = {k: v for k, v in data["data"].items() if k in cli_documents}
    assert set(embedded) >= {"modes.real", "modes.tf", "modes.mechanical", "static", "coupling"}
    for key, doc in embedded.items():
        assert doc == cli_documents[key], key  # the same numbers, bit for bit (JSON floats round-trip)


def test_every_cell_shows_its_cli_number(hydraulic_page: Path, cli_documents: dict[str, Any]) -> None:
    text = read(hydraulic_page)
    assert len(cells(text)) > 150
    assert check_cells(text, cli_documents) > 120


def test_every_traced_series_equals_the_cli(hydraulic_page: Path, cli_documents: dict[str, Any]) -> None:
    specs = figure_specs(read(hydraulic_page))
    checked = 0
    for spec in specs.values():
        for trace in spec["data"]:
            meta = trace.get("meta")
            if not isinstance(meta, dict):
                continue
            key, path = meta["src"].split(":", 1)
            doc = cli_documents[key]
            if meta["op"] == "ke_percent":
                expected = np.array(
                    [
                        [100.0 * m["ke_fraction"][d] for d in ("x", "y", "z", "rx", "ry", "rz")]
                        for m in lookup(doc, path)
                    ]
                )
                np.testing.assert_allclose(decode(trace["z"]), expected, rtol=FLOAT32_RTOL, atol=1e-5)
                checked += 1
                continue
            value = lookup(doc, path)
            if meta["op"] == "value":
                expected = np.asarray(value, dtype=float)
            else:
                z = np.asarray(value["re"]) + 1j * np.asarray(value["im"])
                expected = np.abs(z) if meta["op"] == "abs" else np.degrees(np.angle(z))
            np.testing.assert_allclose(
                decode(trace["y"]), expected * meta["scale"], rtol=FLOAT32_RTOL, atol=0, err_msg=meta["src"]
            )
            x_key, x_path = meta["x_src"].split(":", 1)
            np.testing.assert_allclose(
                decode(trace["x"]), lookup(cli_documents[x_key], x_path), rtol=FLOAT32_RTOL
            )
            checked += 1
    # 6 dofs x 3 methods x (magnitude, phase) + 12 mount forces + 3 point axes + 6 + 12 + 3 impulse + KE map
    assert checked == 36 + 12 + 3 + 6 + 12 + 3 + 1


def test_system_table_shows_the_file(hydraulic_page: Path) -> None:
    """The mounts table against the YAML, by hand: mount 1 at (318, -198, -94) mm, u and v 112 N/mm,
    mount 2's w 280 N/mm; the body 100.5 kg, Ixx 1.65 kg m²."""
    text = read(hydraulic_page)
    doc = page_data(text)["data"]["system"]
    assert doc["mass_kg"] == 100.5
    assert doc["inertia_kg_m2"][0][0] == pytest.approx(1.65, rel=1e-12)
    m1, m2 = doc["mounts"][0], doc["mounts"][1]
    np.testing.assert_allclose(m1["position_m"], [0.318, -0.198, -0.094], rtol=1e-12)
    assert m1["elements"][0]["static_rate_n_per_m"] == pytest.approx(112e3, rel=1e-12)
    assert m2["elements"][2]["static_rate_n_per_m"] == pytest.approx(280e3, rel=1e-12)
    # Orientation -30 deg about x: w = (0, sin 30°, cos 30°) for mount 1 (R = Rx(-30°), w = third column).
    np.testing.assert_allclose(m1["axes"][2], [0.0, 0.5, np.sqrt(3) / 2], atol=1e-12)
    assert '<td class="num">0.000, 0.500, 0.866</td>' in text


def test_fitted_elements_section(tmp_path: Path, examples_dir: Path) -> None:
    out = tmp_path / "measured.html"
    _run(
        "report",
        str(examples_dir / "park_singh_sec52_measured.yaml"),
        "-o",
        str(out),
        "--points",
        "100",
        "--dt",
        "2e-3",
    )
    text = read(out)
    assert 'id="fits"' in text and "Kramers-Kronig: consistent" in text
    shown = page_data(text)["data"]["fit.1.w"]
    cli = json.loads(
        _run("fit", str(examples_dir / "measured_hydromount.csv"), "--model", "hydraulic", "--json").stdout
    )
    cli.pop("warnings", None)
    # The fit behind a loaded element is cached by the data file's SHA-256, so its "source" is the path
    # by which the same bytes were first read in this process (another test reads a copy elsewhere).
    assert Path(shown.pop("source")).name == Path(cli.pop("source")).name
    assert shown == cli


def test_report_api_builds_a_page_of_ones_own(examples_dir: Path, tmp_path: Path) -> None:
    import mountlab
    from mountlab.report import Report, Section, collect, modes_section, static_section

    system = mountlab.load(examples_dir / "park_singh_sec52_rubber.yaml")
    inputs = collect(system, options=mountlab.report.ReportOptions(points=20, duration_s=0.1))
    page = Report("mine").add(static_section(inputs)).add(modes_section(inputs, ""))
    page = page.add(Section(id="notes", title="Notes", body_html="<p>tuned on the test rig</p>"))
    assert [s.id for s in page.sections] == ["static", "modes", "notes"]
    assert len(page.figures) == 2  # KE map, animation
    with pytest.raises(ValueError, match="unique"):
        page.add(Section(id="notes", title="again", body_html=""))
    target = page.write(tmp_path / "mine.html")
    text = read(target)
    assert "tuned on the test rig" in text and page_data(text)["figure_count"] == 2


def test_inertia_ellipsoid_has_the_body_inertia() -> None:
    """A uniform solid ellipsoid of semi-axes a, b, c has I_a = m (b² + c²) / 5 (and cyclically): the
    semi-axes returned give back the principal moments; a sphere of 2/5 m r² has radius r."""
    from mountlab.report._geometry import ellipsoid_semi_axes

    rng = np.random.default_rng(15)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    moments = np.array([1.65, 2.43, 2.54])
    semi, _ = ellipsoid_semi_axes(100.5, q @ np.diag(moments) @ q.T)
    a2 = semi**2
    back = 100.5 / 5 * np.array([a2[1] + a2[2], a2[0] + a2[2], a2[0] + a2[1]])
    np.testing.assert_allclose(back, moments, rtol=1e-12)  # round-off only
    r, _ = ellipsoid_semi_axes(10.0, np.eye(3) * 0.4 * 10.0 * 0.2**2)
    np.testing.assert_allclose(r, 0.2, rtol=1e-12)


def test_bad_options_are_refused_before_work(examples_dir: Path, tmp_path: Path) -> None:
    out = tmp_path / "r.html"
    file = str(examples_dir / "park_singh_sec52_hydraulic.yaml")
    cli_refused_check(runner.invoke(app, ["report", file, "-o", str(out), "--fmin", "0"]), "--fmin")
    cli_refused_check(runner.invoke(app, ["report", file, "-o", str(out), "--points", "0"]), "--points")
    cli_refused_check(runner.invoke(app, ["report", file, "-o", file]), "input")
    assert not out.exists()
