"""CLI: ``mountlab coupling`` and ``mountlab focalize``."""

from __future__ import annotations

import json
import math
from pathlib import Path

from typer.testing import CliRunner

from mountlab.cli import app

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_coupling_json_and_table() -> None:
    runner = CliRunner()
    path = str(EXAMPLES / "park_singh_sec83_two_hydraulic.yaml")
    result = runner.invoke(app, ["coupling", path, "--json", "--fmin", "1", "--fmax", "40", "--points", "50"])
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert set(data) == {"tra", "elastic_centre", "real", "modal", "decoupling", "response"}
    # Sec. 8.3: the static (real) system is focalized, the frequency-dependent one is not (Table 6).
    assert data["decoupling"]["decoupled"] is False
    result = runner.invoke(app, ["coupling", path])
    assert result.exit_code == 0 and "not decoupled" in result.output


def test_focalize_solves_eq_38() -> None:
    r_y, phi, lk = 0.198, math.radians(30.0), 2.5
    expected_mm = -1e3 * r_y * (lk - 1) * math.tan(phi) / (lk * math.tan(phi) ** 2 + 1)  # Eq. 38
    result = CliRunner().invoke(
        app, ["focalize", "--r-y", "198 mm", "--phi", "30 deg", "--lk", "2.5", "--json"]
    )
    assert result.exit_code == 0, result.output
    solution = json.loads(result.stdout)["solutions"][0]
    assert abs(1e3 * solution["r_z_m"] - expected_mm) < 1e-9
    bad = CliRunner().invoke(app, ["focalize", "--r-y", "198 mm", "--r-z", "-94 mm", "--lk", "2.5"])
    assert bad.exit_code == 2 and "no inclination focalizes" in bad.output and "Traceback" not in bad.output


def test_decouple_reaches_the_paper_design_and_writes_a_loadable_file(tmp_path: Path) -> None:
    import mountlab

    out = tmp_path / "decoupled.yaml"
    result = CliRunner().invoke(
        app,
        [
            "decouple",
            str(EXAMPLES / "park_singh_sec83_two_hydraulic.yaml"),
            "--vary",
            "1.orientation.x=-45 deg,45 deg,mirror=2",
            "--vary",
            "1.position.z=-120 mm,50 mm,mirror=2",
            "--output",
            str(out),
            "--json",
        ],
    )
    assert result.exit_code == 0, result.output
    # Sec. 8.3: phi = 0 decouples the roll mode with frequency-dependent mounts (Table 6).
    design = mountlab.load(out)
    check = mountlab.decoupling_check(design, "mechanical", tolerance=1e-3)
    assert check.decoupled
    bad = CliRunner().invoke(
        app, ["decouple", str(EXAMPLES / "park_singh_sec83_two_hydraulic.yaml"), "--vary", "9.x"]
    )
    assert bad.exit_code == 2 and "Traceback" not in bad.output


def test_optimize_example_meets_its_spec(tmp_path: Path) -> None:
    out = tmp_path / "optimized.yaml"
    result = CliRunner().invoke(
        app,
        [
            "optimize",
            str(EXAMPLES / "optimize_coupled_hydraulic.yaml"),
            "--spec",
            str(EXAMPLES / "optimize_coupled_hydraulic.spec.yaml"),
            "--output",
            str(out),
            "--json",
        ],
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert data["success"] is True
    assert all(row["ok"] for row in data["table"])
    assert out.exists()
