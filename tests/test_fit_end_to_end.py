"""Measured mount data end to end: fit at load time, complex modes, frequency and impulse response, CLI."""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app
from mountlab.errors import InputError
from mountlab.model import Hydraulic

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
# The synthetic data were made from the paper's Sec. 5.2 hydraulic mount (examples/measured_hydromount.md).
TRUE = Hydraulic(k_r=512.95e3, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=436.95e3)


def test_measured_system_end_to_end() -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_measured.yaml")
    element = system.mounts[0].elements[2]
    assert isinstance(element, Hydraulic)
    for name in ("k_r", "c_r", "m_M", "c_M", "k_M"):
        # Issue 6: recovered to 2 % in each parameter from 0.5 % complex noise.
        assert getattr(element, name) == pytest.approx(getattr(TRUE, name), rel=0.02), name
    f_hz = np.linspace(0.5, 100, 500)
    direct = mountlab.frf(system, f_hz).response
    w = np.sqrt(np.diag(system.body.mass_matrix))
    for method in ("mechanical", "tf", "tf-paper"):
        modal = mountlab.frf(system, f_hz, method).response
        assert (
            np.max(np.linalg.norm((modal - direct) * w, axis=1) / np.linalg.norm(direct * w, axis=1)) < 1e-9
        )
    modes = mountlab.modes(system, "mechanical")
    reference = mountlab.modes(mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml"), "mechanical")
    # The fitted mount moves the complex modes by well under 1 % (its parameters are within 0.5 %).
    np.testing.assert_allclose(modes.natural_frequencies_hz, reference.natural_frequencies_hz, rtol=1e-2)
    impulse = mountlab.impulse(system, 0.5, 1e-3)
    assert np.all(np.isfinite(impulse.response)) and np.max(np.abs(impulse.response[:, 3])) > 0


def test_fit_element_is_cached_by_content(tmp_path: Path) -> None:
    data = tmp_path / "mount.csv"
    data.write_bytes((EXAMPLES / "measured_hydromount.csv").read_bytes())
    text = (EXAMPLES / "park_singh_sec52_measured.yaml").read_text(encoding="utf-8")
    text = text.replace("file: measured_hydromount.csv", f"file: {data}")
    start = time.perf_counter()
    first = mountlab.loads(text, base_dir=tmp_path)
    again = mountlab.loads(text, base_dir=tmp_path)
    assert again.mounts[0].elements[2] is first.mounts[0].elements[2]
    assert time.perf_counter() - start < 30  # generous: a fit is well under a second here
    missing = text.replace(str(data), str(tmp_path / "nope.csv"))
    with pytest.raises(InputError, match=r"mounts\[0\]\.w\.fit\.file"):
        mountlab.loads(missing, base_dir=tmp_path)


def test_cli_fit_writes_an_element_that_loads(tmp_path: Path) -> None:
    out = tmp_path / "element.yaml"
    result = CliRunner().invoke(
        app, ["fit", str(EXAMPLES / "measured_hydromount.csv"), "--model", "hydraulic", "--out", str(out)]
    )
    assert result.exit_code == 0, result.output
    element_line = next(
        line for line in out.read_text(encoding="utf-8").splitlines() if not line.startswith("#")
    )
    assert element_line.startswith("hydraulic: {k_r: ")
    text = (EXAMPLES / "park_singh_sec52_hydraulic.yaml").read_text(encoding="utf-8")
    original = next(line for line in text.splitlines() if "hydraulic:" in line)
    system = mountlab.loads(text.replace(original.strip(), "w: {" + element_line + "}"))
    assert system.mounts[0].elements[2].k_r == pytest.approx(TRUE.k_r, rel=0.02)
    bad = CliRunner().invoke(app, ["fit", str(tmp_path / "missing.csv")])
    assert bad.exit_code == 2 and "Traceback" not in bad.output
