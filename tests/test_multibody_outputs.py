"""CSV and UFF outputs of several bodies hold every body (issue 12), read back.

For several bodies the CG columns are ``BODY.DOF`` of every body in turn (frf: ``BODY.DOF.re [m]`` ...);
UFF 58 records put body number b (1-based) at node 1 (b = 1) or 4000 + b. One body keeps its column names
and nodes. Each file is read back with the csv module or pyuff and compared with the result object (frf)
or the command's ``--json`` (impulse, transient), which is written by a different path.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app

PENDULUM = "examples/transverse_pendulum.yaml"
SINGLE = "examples/park_singh_sec52_rubber.yaml"
DOFS = ("x", "y", "z", "rx", "ry", "rz")
UNITS = ("m", "m", "m", "rad", "rad", "rad")


def _read(path: Path) -> dict[str, np.ndarray]:
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert len(set(header)) == len(header), "column names are unique"
    return {name: data[:, i] for i, name in enumerate(header)}


def _run(*args: str) -> str:
    out = CliRunner().invoke(app, list(args))
    assert out.exit_code == 0, out.output
    return out.output


def test_frf_csv_holds_every_body(tmp_path: Path) -> None:
    path = tmp_path / "frf.csv"
    _run("frf", PENDULUM, "--fmin", "1", "--fmax", "60", "--points", "7", "--csv", str(path), "--forces")
    columns = _read(path)
    system = mountlab.load(PENDULUM)
    result = mountlab.frf(system, columns["f [Hz]"], "direct")
    assert result.body_names == ("powertrain", "subframe", "lower_rod")
    for b, body in enumerate(result.body_names):
        for i, (dof, unit) in enumerate(zip(DOFS, UNITS, strict=True)):
            value = result.body_responses[:, b, i]
            # repr(float) round-trips exactly.
            np.testing.assert_array_equal(columns[f"{body}.{dof}.re [{unit}]"], value.real)
            np.testing.assert_array_equal(columns[f"{body}.{dof}.im [{unit}]"], value.imag)
            np.testing.assert_array_equal(columns[f"{body}.{dof}.abs [{unit}]"], np.abs(value))
    assert "x.re [m]" not in columns  # no first-body-only columns next to the named ones
    # The mount forces follow, as for one body (8 mounts: 6 and the rod's two bushings).
    assert sum(name.endswith(".x.re [N]") for name in columns) == 8


def test_single_body_csv_names_unchanged(tmp_path: Path) -> None:
    path = tmp_path / "frf.csv"
    _run("frf", SINGLE, "--fmin", "1", "--fmax", "30", "--points", "3", "--csv", str(path))
    header = path.read_text().splitlines()[0].split(",")
    expected = ["f [Hz]"] + [
        f"{d}.{p} [{u}]" for d, u in zip(DOFS, UNITS, strict=True) for p in ("re", "im", "abs")
    ]
    assert header == expected


def test_impulse_and_transient_csv_hold_every_body(tmp_path: Path) -> None:
    load = tmp_path / "load.csv"
    load.write_text("t [s],ty [N*m]\n0,0\n0.01,50\n0.05,50\n0.06,0\n0.1,0\n")
    runs = {
        "impulse": ("impulse", PENDULUM, "--duration", "0.05", "--dt", "0.001"),
        "transient": ("transient", PENDULUM, "--input", str(load)),
    }
    for name, args in runs.items():
        path = tmp_path / f"{name}.csv"
        _run(*args, "--csv", str(path))
        columns = _read(path)
        data = json.loads(_run(*args, "--json"))
        np.testing.assert_array_equal(columns["t [s]"], data["time_s"])
        assert list(data["bodies"]) == ["powertrain", "subframe", "lower_rod"]
        for body, values in data["bodies"].items():
            for dof, unit in zip(DOFS, UNITS, strict=True):
                np.testing.assert_array_equal(columns[f"{body}.{dof} [{unit}]"], values[dof])
        # The first body's columns are the response of the one-body output (same numbers).
        np.testing.assert_array_equal(columns["powertrain.ry [rad]"], data["response"]["ry"])


def _uff(path: Path) -> list[dict[str, object]]:
    pyuff = pytest.importorskip("pyuff")
    return [s for s in pyuff.UFF(str(path)).read_sets() if s["type"] == 58]


def test_uff_holds_every_body(tmp_path: Path) -> None:
    path = tmp_path / "frf.uff"
    _run("frf", PENDULUM, "--fmin", "1", "--fmax", "60", "--points", "7", "--uff", str(path))
    sets = _uff(path)
    system = mountlab.load(PENDULUM)
    f_hz = np.asarray(sets[0]["x"], dtype=float)
    result = mountlab.frf(system, f_hz, "direct")
    nodes = {"powertrain": 1, "subframe": 4002, "lower_rod": 4003}
    by_key = {(int(s["rsp_node"]), int(s["rsp_dir"])): s for s in sets}  # type: ignore[call-overload]
    for b, body in enumerate(result.body_names):
        for i, dof in enumerate(DOFS):
            record = by_key[(nodes[body], i + 1)]
            assert record["id4"] == f"{body} CG {dof}"
            # 58b is double precision: exact.
            np.testing.assert_array_equal(record["data"], result.body_responses[:, b, i])
    # The torque [0, 1, 0] N m on the powertrain: FRF per N m, reference node 1 (its CG), direction 5.
    record = by_key[(4002, 3)]
    assert (record["func_type"], record["ref_node"], record["ref_dir"]) == (4, 1, 5)


def test_uff_load_on_second_body_references_its_node(tmp_path: Path) -> None:
    text = Path(PENDULUM).read_text().replace("  body: powertrain\n", "  body: subframe\n")
    file = tmp_path / "on_subframe.yaml"
    file.write_text(text)
    path = tmp_path / "frf.uff"
    _run("frf", str(file), "--fmin", "1", "--fmax", "60", "--points", "3", "--uff", str(path))
    record = _uff(path)[0]
    assert (record["ref_node"], record["ref_dir"]) == (4002, 5)


def test_single_body_uff_unchanged(tmp_path: Path) -> None:
    path = tmp_path / "frf.uff"
    _run("frf", SINGLE, "--fmin", "1", "--fmax", "30", "--points", "3", "--uff", str(path))
    sets = _uff(path)
    cg = [s for s in sets if s["rsp_node"] == 1]
    assert [s["id4"] for s in cg] == [f"CG {d}" for d in DOFS]
    assert all(int(s["rsp_node"]) < 4000 for s in sets)  # type: ignore[call-overload]


def test_modal_frf_with_mount_forces_on_several_bodies() -> None:
    # The modal path that computes the forces in the same pass as q (frf --forces, the report) took six
    # outputs only; Method III must equal Method I (direct), the forces and every body, to 1e-9 (the
    # agreement of the methods issue 12 asks for; here ~2e-13).
    system = mountlab.load(PENDULUM)
    f_hz = np.geomspace(1.0, 100.0, 40)
    modal = mountlab.frf(system, f_hz, "mechanical", mount_forces=True)
    direct = mountlab.frf(system, f_hz, "direct")
    for a, b in ((modal.mount_force, direct.mount_force), (modal.body_responses, direct.body_responses)):
        assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max()
