"""Regression tests for the adversarial review of operating points, amplitudes and transients.

Each refusal here was an exit-0 absurd result before: a 10^9 N load case whose "equilibrium" turned
the body by 1257 deg on extrapolated curves, a --level whose amplitudes reached kilometres, a nonlinear
transient far outside its linearised kinematics, a harmonic generator sampled to zero, and design
bounds kilometres from the CG.
"""

from __future__ import annotations

import shutil
import warnings
from pathlib import Path

import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app
from mountlab.errors import ExtrapolationWarning, InputError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
runner = CliRunner()


def _with_case(tmp_path: Path, force_z: str) -> Path:
    for csv in EXAMPLES.glob("powertrain_*.csv"):
        shutil.copy(csv, tmp_path / csv.name)
    text = (EXAMPLES / "powertrain_load_cases.yaml").read_text(encoding="utf-8")
    lines = text.splitlines()
    at = next(i for i, line in enumerate(lines) if line.startswith("  - name: curb"))
    lines[at:at] = ["  - name: heavy", f"    force: [0 N, 0 N, {force_z}]"]
    path = tmp_path / "cases.yaml"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _refused(args: list[str], *needles: str) -> None:
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    lines = [line for line in result.output.splitlines() if line.startswith("error:")]
    assert len(lines) == 1, result.output
    for needle in needles:
        assert needle in lines[0], lines[0]


def test_an_equilibrium_no_mount_reaches_is_refused(tmp_path: Path) -> None:
    path = _with_case(tmp_path, "-1e9 N")
    _refused(["static", str(path), "--case", "heavy"], "cases.yaml:", "load case 'heavy'", "deg")
    _refused(["modes", str(path), "--case", "heavy"], "load case 'heavy'")


def test_a_deflection_beyond_a_curve_table_warns(tmp_path: Path) -> None:
    # 90 kN down: about 50 mm on the engine's w axis, whose table ends at -12 mm (a plausible load, far
    # beyond the data: the curve is extrapolated, and mountlab says so).
    system = mountlab.load(_with_case(tmp_path, "-90000 N"))
    with pytest.warns(ExtrapolationWarning, match="outside its curve table") as record:
        mountlab.operating_point(system, "heavy")
    assert any("engine.w deflects" in str(w.message) for w in record)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mountlab.operating_point(system, "curb")  # inside every table: silent


def test_equivalent_linearisation_amplitudes_are_bounded() -> None:
    args = ["frf", str(EXAMPLES / "powertrain_amplitude.yaml"), "--fmin", "5", "--fmax", "40"]
    _refused([*args, "--points", "20", "--level", "1e9"], "level 1e+09", "mm", "lower the level")


def test_a_nonlinear_transient_beyond_its_kinematics_is_refused() -> None:
    args = ["transient", str(EXAMPLES / "tip_in.yaml"), "--nonlinear", "--case", "curb"]
    gen = [
        "--generator",
        "step",
        "--amplitude",
        "1e9",
        "--rise-time",
        "0.08",
        "--duration",
        "0.05",
        "--dt",
        "1e-3",
    ]
    _refused([*args, *gen], "deg", "linearised")


def test_a_generator_above_the_nyquist_frequency_is_refused() -> None:
    args = ["transient", str(EXAMPLES / "park_singh_sec52_rubber.yaml"), "--generator", "harmonic"]
    _refused([*args, "--frequency", "1e6", "--duration", "0.01", "--dt", "1e-3"], "--dt", "Nyquist")
    firing = ["--generator", "firing", "--rpm", "6000", "--duration", "0.1", "--dt", "0.01"]
    _refused(["transient", str(EXAMPLES / "park_singh_sec52_rubber.yaml"), *firing], "--dt", "Nyquist")


def test_design_bounds_stay_near_the_body() -> None:
    with pytest.raises(InputError, match="within 1000 m"):
        mountlab.DesignVariable(mount="front", kind="position", axis="z", lower=-5e3, upper=5e3)
    with pytest.raises(InputError, match="one turn"):
        mountlab.DesignVariable(mount="front", kind="orientation", axis="x", lower=-10.0, upper=10.0)
