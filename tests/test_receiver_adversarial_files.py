"""Adversarial pass over the receiver files (issue 13): a mode CSV with a unit row whose damping unit is
'1', a target without its axis, and an FRF value above the receptance bound (reported at its data row)."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _error(system: Path) -> str:
    result = CliRunner().invoke(app, ["validate", str(system)])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    errors = [line for line in result.output.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1, result.output
    return errors[0]


def _modal(tmp_path: Path) -> Path:
    for name in ("vehicle_receiver.yaml", "vehicle_modes.csv"):
        shutil.copy(EXAMPLES / name, tmp_path / name)
    return tmp_path / "vehicle_receiver.yaml"


def test_a_unit_row_with_damping_in_1_is_read_as_units(tmp_path: Path) -> None:
    """The module docs allow the units in a second row; 'damping' in '1' (a number) made it a data row."""
    system = _modal(tmp_path)
    reference = mountlab.load(system).receivers[0]
    csv = tmp_path / "vehicle_modes.csv"
    lines = csv.read_text().splitlines()
    header = lines[2].split(",")
    names = [cell.split(" [")[0] for cell in header]
    units = [cell.split(" [")[1].rstrip("]") for cell in header]
    assert units[:2] == ["Hz", "1"]
    csv.write_text("\n".join([*lines[:2], ",".join(names), ",".join(units), *lines[3:]]) + "\n")
    receiver = mountlab.load(system).receivers[0]
    # Same numbers as with the units in the header: the same text parsed, so exact.
    assert receiver.n_modes == reference.n_modes == 39
    np.testing.assert_array_equal(receiver.natural_frequencies, reference.natural_frequencies)
    np.testing.assert_array_equal(receiver.damping_ratios, reference.damping_ratios)
    np.testing.assert_array_equal(receiver.shapes, reference.shapes)


def test_a_target_without_its_axis_names_the_form(tmp_path: Path) -> None:
    """Was: "receiver vehicle has no node ''" for 'vehicle.seat'."""
    system = _modal(tmp_path)
    text = system.read_text()
    for bad in ("vehicle.seat", "vehicle", "vehicle..z", "vehicle.seat.z.z"):
        system.write_text(text.replace("seat_z: vehicle.seat.z", f"seat_z: '{bad}'"))
        line = text[: text.index("targets:")].count("\n") + 1
        message = _error(system)
        assert message.startswith(f"error: {system}:{line}: targets.seat_z: "), message
        assert "is not RECEIVER.NODE.AXIS" in message and "'vehicle.fr.z'" in message, message
        assert "no node ''" not in message


def test_an_frf_value_beyond_the_bound_names_its_data_row(tmp_path: Path) -> None:
    """Was reported at the header line, with the pair's label twice."""
    for name in ("vehicle_frf.yaml", "vehicle_frf.csv"):
        shutil.copy(EXAMPLES / "measured" / name, tmp_path / name)
    csv = tmp_path / "vehicle_frf.csv"
    lines = csv.read_text().splitlines()
    header = lines[1].split(",")
    k = header.index("fl.x/fl.z.re [m/s^2/N]")
    row = lines[5].split(",")  # file line 6: 5 Hz
    assert float(row[0]) == 5.0
    row[k] = "1e300"
    lines[5] = ",".join(row)
    csv.write_text("\n".join(lines) + "\n")
    message = _error(tmp_path / "vehicle_frf.yaml")
    # 1e300 m/s^2/N at 5 Hz is 1e300 / (2 pi 5)^2 = 1.01e297 m/N as a receptance.
    assert message.startswith("error: vehicle_frf.csv:6: fl.x/fl.z: |H| = 1.01e+297 m/N at 5 Hz"), message
    assert message.count("fl.x/fl.z") == 1, message
