"""Regressions found in review: each test failed before its fix."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app
from mountlab.errors import NumericalError
from mountlab.model import (
    Body,
    Excitation,
    Hydraulic,
    KelvinVoigt,
    Mount,
    System,
    TransferFunction,
    rotation_xyz,
)

GOOD = Path(__file__).parent / "fixtures" / "good_minimal.yaml"


def _system(w_first) -> System:  # type: ignore[no-untyped-def]
    """Four mounts; no damping in the ordinary elements (c0 = 0), so σ_fd has no ḟ term."""
    mounts = []
    for i, (x, y) in enumerate([(0.3, -0.2), (0.3, 0.2), (-0.3, -0.2), (-0.3, 0.2)]):
        rot = rotation_xyz(np.array([np.deg2rad(-20 if y < 0 else 20), 0.0, 0.0]))
        w = w_first if i == 0 else KelvinVoigt(3e5)
        mounts.append(Mount(str(i), [x, y, -0.05], rot, (KelvinVoigt(2e5), KelvinVoigt(1e5), w)))
    body = Body(mass=80.0, inertia=np.array([[2.0, 0.1, 0.0], [0.1, 3.0, 0.0], [0.0, 0.0, 3.5]]))
    return System(body=body, mounts=tuple(mounts), excitation=Excitation(torque=[1.0, 0.2, 0.0]))


def test_paper_form_quartic_numerator_without_fdot_term() -> None:
    """σ_fd with an f̈ term but no ḟ term: f̈ must keep its (jω)² weight."""
    system = _system(TransferFunction.from_coefficients([2.0, 0.0, 3e2, 2e5, 1e8], [1.0, 40.0, 1e4]))
    f_hz = np.linspace(1.0, 300.0, 300)
    direct = mountlab.frf(system, f_hz).response
    paper = mountlab.frf(system, f_hz, "tf-paper").response
    w = np.sqrt(np.diag(system.body.mass_matrix))
    error = np.linalg.norm((paper - direct) * w, axis=1) / np.linalg.norm(direct * w, axis=1)
    assert np.max(error) < 1e-9  # the method-agreement tolerance of issue 3


def test_undamped_inner_pole_is_an_error_not_nan() -> None:
    k_m, m_m = (2 * np.pi * 50.0) ** 2 * 1.0, 1.0
    system = _system(Hydraulic(k_r=2e5, c_r=100.0, m_M=m_m, c_M=0.0, k_M=k_m))
    with pytest.raises(NumericalError, match="50 Hz"):
        mountlab.frf(system, [49.0, 50.0, 51.0])


def _validate(tmp_path: Path, text: str | bytes, name: str = "s.yaml") -> str:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    return result.output


def test_non_utf8_files_are_input_errors(tmp_path: Path) -> None:
    assert "UTF-8" in _validate(tmp_path, b"\xff\xfe\x00")
    (tmp_path / "latin.csv").write_bytes(b"f,k,c\n1,2\xe9,3\n")
    text = GOOD.read_text(encoding="utf-8").replace(
        "w: {k: 280 N/mm, c: 30 N*s/m}", "w: {table: {file: latin.csv, extrapolate: hold}}", 1
    )
    assert "latin.csv:2: not UTF-8" in _validate(tmp_path, text)  # the line, not the byte offset


@pytest.mark.parametrize(
    ("rows", "line", "column"),
    [("1,nan,3\n2,2,3\n", 3, "k"), ("inf,2,3\n", 3, "f"), ("1,2,nan\n", 3, "c")],
)
def test_non_finite_table_value_names_its_column(tmp_path: Path, rows: str, line: int, column: str) -> None:
    (tmp_path / "t.csv").write_text("f,k,c\nHz,N/mm,N*s/m\n" + rows, encoding="utf-8")
    text = GOOD.read_text(encoding="utf-8").replace(
        "w: {k: 280 N/mm, c: 30 N*s/m}", "w: {table: {file: t.csv, extrapolate: hold}}", 1
    )
    assert f"t.csv:{line}: {column}: " in _validate(tmp_path, text)


def test_duplicate_csv_column(tmp_path: Path) -> None:
    (tmp_path / "t.csv").write_text("f,k,c,k\n1,2,3,4\n", encoding="utf-8")
    text = GOOD.read_text(encoding="utf-8").replace(
        "w: {k: 280 N/mm, c: 30 N*s/m}", "w: {table: {file: t.csv, extrapolate: hold}}", 1
    )
    assert "t.csv:1: k: column 'k' appears twice" in _validate(tmp_path, text)


def test_malformed_element_names_the_axis_not_the_union_tag(tmp_path: Path) -> None:
    lines = GOOD.read_text(encoding="utf-8").splitlines()
    index = next(i for i, line in enumerate(lines) if line.strip().startswith("u:"))
    indent = lines[index][: len(lines[index]) - len(lines[index].lstrip())]
    for replacement, expected_line in (("u: soft", index + 1), ("u:", index + 1)):
        lines_copy = list(lines)
        lines_copy[index] = indent + replacement
        output = _validate(tmp_path, "\n".join(lines_copy) + "\n")
        assert f"s.yaml:{expected_line}: mounts[0].u: " in output, output


def test_hydraulic_without_track_damping_is_refused(tmp_path: Path) -> None:
    text = GOOD.read_text(encoding="utf-8").replace(
        "w: {k: 280 N/mm, c: 30 N*s/m}",
        "w: {hydraulic: {k_r: 500 N/mm, c_r: 200 N*s/m, m_M: 60 kg, c_M: 0 N*s/m, k_M: 400 N/mm}}",
        1,
    )
    assert "mounts[0].w.hydraulic.c_M: c_M must be positive" in _validate(tmp_path, text)


def test_paper_form_transient_with_a_load_that_starts_nonzero() -> None:
    """The paper form's force coordinates jump with the load; ζ does not (second review)."""
    system = mountlab.load(
        Path(__file__).resolve().parents[1] / "examples" / "park_singh_sec52_hydraulic.yaml"
    )
    t = np.arange(301) * 1e-3
    f = np.outer(1.0 + np.sin(60.0 * t), system.excitation.generalized)
    history = mountlab.LoadHistory(t, f)
    reference = mountlab.transient(system, history, "tf")
    paper = mountlab.transient(system, history, "tf-paper")
    scale = np.max(np.abs(reference.response))
    assert np.max(np.abs(paper.response - reference.response)) < 1e-9 * scale
    force_scale = np.max(np.abs(reference.mount_force))
    assert np.max(np.abs(paper.mount_force - reference.mount_force)) < 1e-9 * force_scale


def test_paper_form_mount_forces_with_a_quartic_numerator() -> None:
    """A den-order-2 element in the paper form carries its whole force in r: no extra s² term."""
    element = TransferFunction.from_coefficients([0.5, 600.0, 3e5, 2.8e7, 1e9], [1.0, 100.0, 1e4])
    system = _system(element)
    t = np.arange(401) * 5e-4
    signal = np.where(t > 0.02, np.sin(2 * np.pi * 20 * (t - 0.02)), 0.0) + (t > 0.1)
    history = mountlab.signals.scaled(t, signal, system.excitation.generalized)
    reference = mountlab.transient(system, history, "tf")
    paper = mountlab.transient(system, history, "tf-paper")
    force_scale = np.max(np.abs(reference.mount_force))
    assert np.max(np.abs(paper.mount_force - reference.mount_force)) < 1e-9 * force_scale


def test_maxwell_round_trips_through_the_system_writer() -> None:
    from mountlab.model import Maxwell

    element = Maxwell(2.0e5, ((8e4, 300.0), (5e4, 40.0)))
    system = _system(element)
    again = mountlab.loads(mountlab.dump_system(system))
    w = np.geomspace(1.0, 1e3, 20)
    np.testing.assert_allclose(
        again.mounts[0].elements[2].dynamic_stiffness(w), element.dynamic_stiffness(w), rtol=1e-9
    )
