"""examples/vehicle_receiver.yaml: the Sec. 5.2 powertrain on a synthetic modal vehicle body, through the CLI;
and the analyses that do not handle receivers refuse them with one line."""

from __future__ import annotations

import json
import runpy
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app
from mountlab.errors import MethodError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
VEHICLE = EXAMPLES / "vehicle_receiver.yaml"


def _script() -> dict[str, object]:
    return runpy.run_path(str(EXAMPLES / "make_vehicle_modes.py"), run_name="not_main")


def test_committed_mode_file_is_what_the_script_writes() -> None:
    script = _script()
    modes_csv = script["modes_csv"]
    assert callable(modes_csv)
    assert (EXAMPLES / "vehicle_modes.csv").read_text() == modes_csv()


def test_example_nodes_are_the_script_nodes_and_the_modes_its_eigensolution() -> None:
    script = _script()
    nodes = script["NODES"]
    model = script["model"]
    assert isinstance(nodes, dict) and callable(model)
    system = mountlab.load(VEHICLE)
    (receiver,) = system.receivers
    for name, position in zip(receiver.node_names, receiver.node_positions, strict=True):
        np.testing.assert_allclose(position, nodes[name][0], atol=1e-12)  # the powertrain CG is the origin
    m, k = model()
    w2 = scipy.linalg.eigh(k, m, eigvals_only=True)
    # The CSV carries 10 significant digits: 1e-9 relative.
    np.testing.assert_allclose(receiver.natural_frequencies, np.sqrt(w2), rtol=1e-9)
    np.testing.assert_allclose(receiver.damping_ratios, 0.02)
    # Mass normalisation over the whole model: Σ_r φ_ir φ_jr = (M⁻¹)_ij, here 1/6 kg^-1 on every attachment
    # dof (point masses of 6 kg), to the CSV's 10 digits.
    flex = np.einsum("rna,rnb->nab", receiver.shapes, receiver.shapes)
    for n, name in enumerate(receiver.node_names):
        np.testing.assert_allclose(flex[n], np.eye(3) / nodes[name][1], atol=1e-8)


def test_frf_json_has_the_targets() -> None:
    result = CliRunner().invoke(
        app, ["frf", str(VEHICLE), "--fmin", "1", "--fmax", "100", "--points", "5", "--json"]
    )
    assert result.exit_code == 0, result.output
    data = json.loads(result.output)
    assert set(data["targets"]) == {"seat_z", "wheel_y"}
    assert len(data["targets"]["seat_z"]["re"]) == len(data["targets"]["seat_z"]["im"]) == 5
    # The same numbers as the library: the seat node's z displacement per unit roll torque.
    frf = mountlab.frf(mountlab.load(VEHICLE), data["frequency_hz"])
    np.testing.assert_allclose(data["targets"]["seat_z"]["re"], frf.target_responses[:, 0].real)
    np.testing.assert_allclose(data["targets"]["wheel_y"]["im"], frf.target_responses[:, 1].imag)


@pytest.mark.parametrize(
    "args",
    [
        ["modes", "--method", "real"],
        ["modes"],
        ["modes", "--json"],
        ["static"],
        ["impulse", "--duration", "0.05", "--dt", "0.001"],
        ["frf", "--fmin", "1", "--fmax", "200", "--points", "20", "--method", "III"],
    ],
    ids=lambda a: " ".join(a),
)
def test_analyses_run_on_the_example(args: list[str]) -> None:
    result = CliRunner().invoke(app, [args[0], str(VEHICLE), *args[1:]])
    assert result.exit_code == 0, result.output


def test_modes_show_the_vehicle_share() -> None:
    result = CliRunner().invoke(app, ["modes", str(VEHICLE), "--json"])
    data = json.loads(result.output)
    for mode in data["modes"]:
        total = sum(mode["body_share"].values()) + sum(mode["receiver_share"].values())
        assert total == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize(
    "args",
    [
        ["coupling"],
        ["decouple", "--vary", "1.rate.w=100 N/mm,400 N/mm"],
        ["report", "-o", "REPORT"],
        ["static", "--gravity"],
        ["frf", "--level", "1", "--fmin", "1", "--fmax", "10", "--points", "3"],
        ["export", "-o", "DECK"],
    ],
    ids=lambda a: a[0],
)
def test_unported_commands_refuse_receivers_in_one_line(args: list[str], tmp_path: Path) -> None:
    args = [
        str(tmp_path / "out.html") if a == "REPORT" else str(tmp_path / "out.bdf") if a == "DECK" else a
        for a in args
    ]
    result = CliRunner().invoke(app, [args[0], str(VEHICLE), *args[1:]])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert "receiver" in result.output or "several bodies" in result.output, result.output
    assert not list(tmp_path.iterdir())  # nothing written


def test_unported_library_analyses_refuse_receivers() -> None:
    system = mountlab.load(VEHICLE)
    for call in (
        lambda: mountlab.coupling(system),
        lambda: mountlab.elastic_centre(system),
        lambda: mountlab.torque_roll_axis(system),
    ):
        with pytest.raises(
            MethodError, match=r"single rigid body so far; the system has the flexible receiver\(s\) vehicle"
        ):
            call()
