"""The command line at the operating points of several bodies, and bad input (one clear line, exit 2).

static --case/--all/--gravity print per-body rows and JSON keyed by body; every analysis that runs on
several bodies takes --case; single-body output keeps its form.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from _multibody_statics import G, chain_file
from mountlab import loads
from mountlab.cli import app
from mountlab.errors import InputError
from mountlab.model.load_cases import LoadCase

EXAMPLES = Path(__file__).parent.parent / "examples"
CASES = str(EXAMPLES / "transverse_pendulum_cases.yaml")


def _run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(app, list(args))
    return result.exit_code, result.output


def test_static_case_json_is_keyed_by_body() -> None:
    code, out = _run("static", CASES, "--case", "curb", "--json")
    assert code == 0, out
    data = json.loads(out)
    assert list(data["bodies"]) == ["powertrain", "subframe", "lower_rod"]
    assert data["case"] == "curb" and data["residual"] < 1e-9
    # Every body's weight is its load (the rod's 1.4 kg too).
    for name, mass in (("powertrain", 185.0), ("subframe", 32.0), ("lower_rod", 1.4)):
        assert data["bodies"][name]["load"]["z"] == pytest.approx(-mass * G, rel=1e-15)
    assert {m["name"] for m in data["mounts"]} >= {"engine", "lower_rod.1", "lower_rod.2"}


def test_static_case_and_all_print_a_row_per_body() -> None:
    code, out = _run("static", CASES, "--case", "drive_1st")
    assert code == 0, out
    assert "each body's CG" in out
    assert all(name in out for name in ("powertrain", "subframe", "lower_rod"))
    code, out = _run("static", CASES, "--all")
    assert code == 0, out
    assert "pose of each body" in out and out.count("lower_rod") >= 3  # a rod row per case
    code, out = _run("static", CASES, "--all", "--json")
    assert code == 0
    assert [c["case"] for c in json.loads(out)["cases"]] == ["curb", "drive_1st", "braking"]


def test_static_gravity_adds_every_weight(tmp_path: Path) -> None:
    path = tmp_path / "chain.yaml"
    path.write_text(
        chain_file(extra="excitation: {force: [0 N, 0 N, 0 N], torque: [0 N*m, 0 N*m, 1e-9 N*m]}")
    )
    code, out = _run("static", str(path), "--gravity", "--json")
    assert code == 0, out
    data = json.loads(out)
    # Linear static of the chain under both weights: the same hand sag (m1 g/k1 + (m1 + m2) g/k2); the
    # 1e-9 N m torque moves z by nothing (1e-12 relative).
    sag_bottom = 160.0 * G / 800e3
    assert data["bodies"]["bottom"]["z"] == pytest.approx(-sag_bottom, rel=1e-12)
    assert data["bodies"]["top"]["z"] == pytest.approx(-(120.0 * G / 200e3 + sag_bottom), rel=1e-12)


@pytest.mark.parametrize(
    "args",
    [
        ("modes", CASES, "--case", "drive_1st", "--json"),
        ("modes", CASES, "--case", "drive_1st", "--geometric-stiffness", "--json"),
        ("frf", CASES, "--case", "braking", "--fmin", "1", "--fmax", "50", "--points", "4", "--json"),
        ("impulse", CASES, "--case", "curb", "--duration", "0.2", "--json"),
        ("transient", CASES, "--case", "curb", "--generator", "step", "--duration", "0.2", "--json"),
    ],
)
def test_every_several_body_analysis_runs_at_a_case(args: tuple[str, ...]) -> None:
    code, out = _run(*args)
    assert code == 0, out
    data = json.loads(out)
    if args[0] == "modes":
        assert data["case"] == "drive_1st"
        assert set(data["modes"][0]["ke_fraction_bodies"]) == {"powertrain", "subframe", "lower_rod"}
    else:
        assert set(data["bodies"]) == {"powertrain", "subframe", "lower_rod"}


def test_modes_at_a_case_are_those_of_the_posed_system() -> None:
    """modes --case equals modes of operating_point(...).system, and differs from the unloaded file's
    (the snubbers engage in drive_1st: the upper mounts' u rate is 11 times its free rate)."""
    system = mountlab.load(CASES)
    code, out = _run("modes", CASES, "--case", "drive_1st", "--method", "real", "--json")
    assert code == 0, out
    cli = np.array([m["frequency_hz"] for m in json.loads(out)["modes"]])
    lib = mountlab.modes(mountlab.operating_point(system, "drive_1st").system, "real").natural_frequencies_hz
    # The same computation on both paths: to rounding (1e-12 relative).
    np.testing.assert_allclose(cli, lib, rtol=1e-12)
    free = mountlab.modes(system, "real").natural_frequencies_hz
    assert np.abs(lib - free).max() > 0.5


def test_unknown_body_in_a_load_case_is_one_line(tmp_path: Path) -> None:
    text = chain_file().replace("body: bottom", "body: wheel")
    path = tmp_path / "chain.yaml"
    path.write_text(text)
    code, out = _run("static", str(path), "--case", "push")
    assert code == 2 and "Traceback" not in out
    assert "no body 'wheel'" in out and "top, bottom" in out and "load_cases[1].body" in out
    assert len(out.strip().splitlines()) == 1
    with pytest.raises(InputError, match="no body 'wheel'"):
        loads(text, file="chain.yaml")
    # A single-body file names its body "body": the same check.
    single = (
        (EXAMPLES / "powertrain_load_cases.yaml")
        .read_text()
        .replace(
            "  - name: curb                           # weight only",
            "  - name: curb\n    body: engine",
        )
    )
    assert "body: engine" in single
    with pytest.raises(InputError, match="no body 'engine'; a load case's 'body:' names one of: body"):
        loads(single, file="p.yaml", base_dir=EXAMPLES)


def test_bad_load_cases_from_python_are_clear() -> None:
    import dataclasses

    system = mountlab.load(CASES)
    with pytest.raises(InputError, match="no body 'wheel'; the bodies are: powertrain, subframe, lower_rod"):
        mountlab.operating_point(system, LoadCase("x", body="wheel"))
    with pytest.raises(InputError, match="torque on the torque rod 'lower_rod' is not carried"):
        mountlab.operating_point(system, LoadCase("x", torque=[0, 1, 0], body="lower_rod"))
    with pytest.raises(InputError, match="no gravity vector"):
        mountlab.operating_point(dataclasses.replace(system, gravity=None), "curb")
    code, out = _run("static", CASES, "--case", "launch")
    assert code == 2 and "the load cases are: curb, drive_1st, braking" in out


def test_no_equilibrium_of_several_bodies_names_the_case(tmp_path: Path) -> None:
    """The lower stage's vertical curves flatten at ±401 N a mount; 'push' needs (160 g + 5000) / 4 N."""
    flat = (
        "curve: {points: [[-20 mm, -401 N], [-10 mm, -400 N], [0 mm, 0 N], [10 mm, 400 N], [20 mm, 401 N]]}"
    )
    text = chain_file().replace("-500 N", "-5000 N")
    text = text.replace("w: {k: 200.0 N/mm}}", "w: {k: 200.0 N/mm, " + flat + "}}")
    assert text.count("curve:") == 4
    path = tmp_path / "chain.yaml"
    path.write_text(text)
    code, out = _run("static", str(path), "--case", "push")
    assert code == 2 and "Traceback" not in out and len(out.strip().splitlines()) == 1, out
    assert "load case 'push'" in out and "lower" in out and "load_cases[1]" in out
    # The weight alone (392 N a mount) is carried.
    assert _run("static", str(path), "--case", "curb")[0] == 0


def test_written_file_keeps_each_case_body() -> None:
    from mountlab.io.write_system import dump_system

    system = mountlab.load(CASES)
    again = loads(dump_system(system), file="again.yaml")
    assert [c.body for c in again.load_cases] == [None, "powertrain", None]
    a, b = mountlab.operating_point(system, "drive_1st"), mountlab.operating_point(again, "drive_1st")
    # The same file content: the same solve, to rounding of the written numbers (6+ digits; 1e-9 m).
    np.testing.assert_allclose(a.body_displacements, b.body_displacements, rtol=0, atol=1e-9)
