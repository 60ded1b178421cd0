"""The paths command on the measured-receiver example: --json layout, --csv, --plot, --scale, the
ranking table, and exit 2 with one line (no traceback) for bad input."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner, Result

import mountlab
from mountlab.cli import app

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "measured" / "vehicle_frf.yaml"
runner = CliRunner()


def invoke(*args: str | Path) -> Result:
    return runner.invoke(app, [str(a) for a in args])


def test_json_has_exactly_the_issue_layout() -> None:
    result = invoke("paths", EXAMPLE, "--target", "seat_z", "--fmin", "10", "--fmax", "20", "--json")
    assert result.exit_code == 0, result.output
    data = json.loads(result.stdout)
    assert list(data) == ["frequency_hz", "targets"]
    assert data["frequency_hz"] == [float(f) for f in range(10, 21)]  # the measured grid, 1 Hz steps
    assert list(data["targets"]) == ["seat_z"]
    seat = data["targets"]["seat_z"]
    assert list(seat) == ["total", "paths"]
    assert list(seat["paths"]) == [f"{m}.{a}" for m in ("front_left", "front_right", "rear") for a in "uvw"]
    total = np.array(seat["total"]["re"]) + 1j * np.array(seat["total"]["im"])
    parts = sum(np.array(p["re"]) + 1j * np.array(p["im"]) for p in seat["paths"].values())
    assert np.max(np.abs(parts - total)) <= 1e-12 * np.max(np.abs(total))
    # The same numbers as the API.
    system = mountlab.load(EXAMPLE)
    api = mountlab.paths(system, np.arange(10.0, 21.0), targets=["seat_z"])
    np.testing.assert_allclose(total, api.total[:, 0], rtol=1e-15)


def test_table_csv_plot_and_what_if(tmp_path: Path) -> None:
    out_csv, out_png = tmp_path / "paths.csv", tmp_path / "paths.png"
    result = invoke(
        "paths", EXAMPLE, "--scale", "front_left.w=2", "--band", "10-30", "--csv", out_csv, "--plot", out_png
    )
    assert result.exit_code == 0, result.output
    assert "elements front_left.w=2" in result.stdout
    assert "seat_z: paths ranked by RMS" in result.stdout and "wheel_y: paths ranked by RMS" in result.stdout
    assert "10-30" in result.stdout
    with out_csv.open() as f:
        rows = list(csv.reader(f))
    assert rows[0][:3] == ["f [Hz]", "seat_z.total.re [m]", "seat_z.total.im [m]"]
    assert "wheel_y.rear.w.im [m]" in rows[0]
    assert len(rows) == 1 + 199
    assert out_png.stat().st_size > 1000
    # The what-if equals the API solved on the system with that element doubled.
    system = mountlab.load(EXAMPLE)
    doubled = mountlab.paths(system, system.measured_receivers[0].f_hz, scale={"front_left.w": 2.0})
    column = rows[0].index("seat_z.total.re [m]")
    np.testing.assert_allclose([float(r[column]) for r in rows[1:]], doubled.total[:, 0].real, rtol=1e-15)


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--scale", "front_left.q=2"), "no element 'front_left.q'"),
        (("--scale", "front_left.w"), "write MOUNT.AXIS=FACTOR"),
        (("--scale", "front_left.w=1e9"), "from 0.001 to 1000"),
        (("--target", "roof"), "no target 'roof'"),
        (("--band", "30-10"), "LOW-HIGH"),
        (("--fmin", "1", "--points", "10"), "measured from 2 to 200 Hz"),
        (("--top", "0"), "--top is 0"),
        (("--via", "modal"), "FBS only"),
    ],
)
def test_bad_input_exits_2_with_one_line(args: tuple[str, ...], message: str) -> None:
    result = invoke("paths", EXAMPLE, *args)
    assert result.exit_code == 2, result.output
    assert message in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_no_traceback_from_the_console_script(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    text = EXAMPLE.read_text().replace("file: vehicle_frf.csv", f"file: {tmp_path / 'short.csv'}")
    bad.write_text(text)
    lines = (EXAMPLE.parent / "vehicle_frf.csv").read_text().splitlines()
    header = lines[1].split(",")
    keep = [i for i, h in enumerate(header) if not h.startswith("fl.x/rear.z")]  # drop one pair
    (tmp_path / "short.csv").write_text(
        "\n".join(",".join(row.split(",")[i] for i in keep) for row in lines[1:]) + "\n"
    )
    done = subprocess.run(
        [sys.executable, "-m", "mountlab.cli", "paths", str(bad), "--allow-outside"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert "lacks 1 FRF pair(s) (neither direction measured): fl.x/rear.z" in done.stderr
    # frf refuses other methods than Method I in one line.
    done = subprocess.run(
        [sys.executable, "-m", "mountlab.cli", "frf", str(EXAMPLE), "--fmin", "2", "--method", "II"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2 and "Traceback" not in done.stderr
    assert "in Method I only" in done.stderr
