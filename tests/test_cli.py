"""The command-line interface on the example files (typer's CliRunner, in process)."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner, Result

import mountlab
from mountlab.cli import app

EXAMPLES = ("park_singh_sec52_rubber", "park_singh_sec52_damped", "park_singh_sec52_hydraulic")
DOFS = ("x", "y", "z", "rx", "ry", "rz")
runner = CliRunner()


@pytest.fixture(params=EXAMPLES)
def example(request: pytest.FixtureRequest, examples_dir: Path) -> Path:
    return examples_dir / f"{request.param}.yaml"


def invoke(*args: str | Path) -> Result:
    return runner.invoke(app, [str(a) for a in args])


def ok(*args: str | Path) -> Result:
    result = invoke(*args)
    assert result.exit_code == 0, (result.stdout, result.stderr, result.exception)
    return result


@pytest.mark.parametrize(
    "args",
    [
        ("validate",),
        ("validate", "--json"),
        ("modes",),
        ("modes", "--method", "real"),
        ("modes", "--method", "real", "--reference-frequency", "20"),
        ("static",),
        ("static", "--json"),
        ("frf", "--points", "50"),
        ("frf", "--points", "50", "--spacing", "log", "--fmin", "1", "--fmax", "80"),
    ],
    ids=lambda a: " ".join(a),
)
def test_every_command_runs_on_every_example(example: Path, args: tuple[str, ...]) -> None:
    ok(args[0], example, *args[1:])


def test_validate_json(example: Path) -> None:
    data = json.loads(ok("validate", example, "--json").stdout)
    assert data["valid"] is True
    assert data["mounts"] == 4


@pytest.mark.parametrize("method", [None, "real"])
def test_modes_json_layout(example: Path, method: str | None) -> None:
    args = ["modes", example, "--json"] + ([] if method is None else ["--method", method])
    data = json.loads(ok(*args).stdout)
    assert {"method", "modes"} <= set(data)
    if method is not None:
        assert data["method"] == method
    frequencies = [m["frequency_hz"] for m in data["modes"]]
    assert frequencies == sorted(frequencies)
    assert len(frequencies) >= 6
    for mode in data["modes"]:
        assert {"frequency_hz", "damping_ratio", "ke_fraction", "dominant"} <= set(mode)
        assert set(mode["ke_fraction"]) == set(DOFS)
        assert mode["dominant"] in DOFS
        # Fractions of the kinetic energy: they sum to 1 (paper notes, item 7); 1e-9 allows rounding.
        assert sum(mode["ke_fraction"].values()) == pytest.approx(1.0, abs=1e-9)
        assert mode["dominant"] == max(mode["ke_fraction"], key=mode["ke_fraction"].get)
        assert mode["damping_ratio"] >= 0
        if method == "real":
            assert mode["damping_ratio"] == 0.0


def test_modes_json_real_matches_table_3a_order(examples_dir: Path) -> None:
    data = json.loads(
        ok("modes", examples_dir / "park_singh_sec52_rubber.yaml", "--json", "--method", "real").stdout
    )
    # Table 3(a), first column: 10.4, 12.5, 15.5, 22.2, 28.2, 32.3 Hz; 0.1 Hz as in test_paper_real.py.
    np.testing.assert_allclose(
        [m["frequency_hz"] for m in data["modes"]], [10.4, 12.5, 15.5, 22.2, 28.2, 32.3], rtol=0, atol=0.1
    )
    assert [m["dominant"] for m in data["modes"]] == ["x", "y", "z", "rx", "rz", "ry"]


def test_frf_json_layout_and_grid(example: Path) -> None:
    data = json.loads(ok("frf", example, "--fmin", "2", "--fmax", "60", "--points", "30", "--json").stdout)
    assert {"frequency_hz", "response"} <= set(data)
    # The grid is np.linspace(2, 60, 30) (lin spacing is the default); exact to rounding of linspace.
    np.testing.assert_allclose(data["frequency_hz"], np.linspace(2.0, 60.0, 30), rtol=1e-15)
    assert set(data["response"]) == set(DOFS)
    for dof in DOFS:
        assert set(data["response"][dof]) == {"re", "im"}
        assert len(data["response"][dof]["re"]) == len(data["response"][dof]["im"]) == 30


def test_frf_json_log_spacing(examples_dir: Path) -> None:
    args = ("frf", examples_dir / "park_singh_sec52_rubber.yaml", "--fmin", "1", "--fmax", "100")
    data = json.loads(ok(*args, "--points", "3", "--spacing", "log", "--json").stdout)
    # A log grid from 1 to 100 Hz with 3 points is 1, 10, 100 Hz; 1e-13 for geomspace rounding.
    np.testing.assert_allclose(data["frequency_hz"], [1.0, 10.0, 100.0], rtol=1e-13)


def test_frf_json_is_the_api_response(examples_dir: Path) -> None:
    """The CLI is a thin layer: its numbers are the API's for the same file and grid (a consistency check,
    the values themselves are tested in the tier 1-4 files)."""
    path = examples_dir / "park_singh_sec52_hydraulic.yaml"
    data = json.loads(ok("frf", path, "--fmin", "1", "--fmax", "50", "--points", "20", "--json").stdout)
    response = mountlab.frf(mountlab.load(path), np.linspace(1.0, 50.0, 20)).response
    for i, dof in enumerate(DOFS):
        cli = np.array(data["response"][dof]["re"]) + 1j * np.array(data["response"][dof]["im"])
        # JSON floats round-trip exactly (repr), so any difference is a different computation.
        np.testing.assert_array_equal(cli, response[:, i])


def test_frf_csv_and_plot_files(example: Path, tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    out_csv, out_png = tmp_path / "out.csv", tmp_path / "out.png"
    result = ok("frf", example, "--points", "40", "--csv", out_csv, "--plot", out_png)
    assert "wrote" in result.stdout
    rows = list(csv.reader(io.StringIO(out_csv.read_text(encoding="utf-8"))))
    units = {"x": "m", "y": "m", "z": "m", "rx": "rad", "ry": "rad", "rz": "rad"}
    header = ["f [Hz]"] + [f"{d}.{part} [{units[d]}]" for d in DOFS for part in ("re", "im", "abs")]
    assert rows[0] == header
    table = np.array(rows[1:], dtype=float)
    assert table.shape == (40, len(header))
    np.testing.assert_allclose(table[:, 0], np.linspace(0.5, 100.0, 40), rtol=1e-15)
    re, im, ab = table[:, 1::3], table[:, 2::3], table[:, 3::3]
    # |z| = hypot(re, im); 1e-14 relative allows the rounding of abs().
    np.testing.assert_allclose(ab, np.hypot(re, im), rtol=1e-14)
    assert out_png.read_bytes().startswith(b"\x89PNG\r\n\x1a\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv", "out.png"]  # no temporary files left


SENTINEL = "previous,results\n1,2\n"


@pytest.mark.parametrize(
    ("args", "file"),
    [
        (("--fmin", "-1"), "park_singh_sec52_rubber.yaml"),
        (("--fmin", "50", "--fmax", "10"), "park_singh_sec52_rubber.yaml"),
        (("--points", "0"), "park_singh_sec52_rubber.yaml"),
        (("--spacing", "log", "--fmin", "0"), "park_singh_sec52_rubber.yaml"),
        (("--plot", "out.txt"), "park_singh_sec52_rubber.yaml"),
        ((), "does_not_exist.yaml"),
        ((), "../tests/fixtures/bad/mass_nan.yaml"),
        ((), "../tests/fixtures/bad/unrestrained.yaml"),
    ],
    ids=[
        "negative fmin",
        "reversed band",
        "no points",
        "log from 0",
        "bad plot suffix",
        "missing",
        "nan",
        "free",
    ],
)
def test_failed_frf_leaves_existing_csv_intact(
    examples_dir: Path, tmp_path: Path, args: tuple[str, ...], file: str
) -> None:
    out_csv = tmp_path / "out.csv"
    out_csv.write_text(SENTINEL, encoding="utf-8")
    fixed = [a if a != "out.txt" else str(tmp_path / "out.txt") for a in args]
    points = [] if "--points" in args else ["--points", "10"]
    result = invoke("frf", examples_dir / file, *points, *fixed, "--csv", out_csv)
    assert result.exit_code == 2, (result.stdout, result.stderr)
    assert result.stderr.startswith("error: ")
    assert "Traceback" not in result.stderr + result.stdout
    assert out_csv.read_text(encoding="utf-8") == SENTINEL
    assert [p.name for p in tmp_path.iterdir()] == ["out.csv"]  # no temporary files, no out.txt


def test_csv_into_missing_folder_fails_cleanly(examples_dir: Path, tmp_path: Path) -> None:
    target = tmp_path / "no_such_folder" / "out.csv"
    result = invoke("frf", examples_dir / "park_singh_sec52_rubber.yaml", "--points", "5", "--csv", target)
    assert result.exit_code == 2
    assert "does not exist" in result.stderr
    assert not target.parent.exists()


def test_failed_plot_leaves_existing_csv_intact(examples_dir: Path, tmp_path: Path) -> None:
    """Every output target is checked before anything is written: a bad --plot folder must not cost the
    existing CSV (all or nothing)."""
    pytest.importorskip("matplotlib")
    out_csv = tmp_path / "out.csv"
    out_csv.write_text(SENTINEL, encoding="utf-8")
    plot = tmp_path / "no_such_folder" / "out.png"
    result = invoke(
        "frf",
        examples_dir / "park_singh_sec52_rubber.yaml",
        "--points",
        "5",
        "--csv",
        out_csv,
        "--plot",
        plot,
    )
    assert result.exit_code == 2
    assert out_csv.read_text(encoding="utf-8") == SENTINEL


def test_schema_is_json_with_body_and_mounts() -> None:
    data = json.loads(ok("schema").stdout)
    assert {"body", "mounts"} <= set(data["properties"])


def test_static_json(examples_dir: Path) -> None:
    data = json.loads(ok("static", examples_dir / "park_singh_sec52_rubber.yaml", "--json").stdout)
    assert set(data["displacement"]) == set(DOFS)
    assert len(data["mounts"]) == 4
    # The file applies T = [1, 0, 0] N m; the mounts pass no net force to the base (ΣF = 0 at equilibrium)
    # and carry the torque. 1e-9 N of a ~1e3 N scale of element forces is rounding.
    total = np.sum([[m["force_global"][a] for a in "xyz"] for m in data["mounts"]], axis=0)
    np.testing.assert_allclose(total, 0.0, atol=1e-9)
    assert data["load"]["rx"] == 1.0


def test_errors_are_one_line_exit_2(tmp_path: Path) -> None:
    result = invoke("modes", tmp_path / "missing.yaml")
    assert result.exit_code == 2
    assert result.stderr.startswith("error: ")
    assert result.stderr.count("\n") == 1
