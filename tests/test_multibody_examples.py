"""The issue-12 examples: examples/transverse_pendulum.yaml and examples/engine_shake*.yaml.

Checks with reasons independent of the code: the pendulum's six lowest modes are the powertrain's (its
mounts are 4-6 times softer than the subframe's bushings), the rod's spin is no coordinate (17 = 6 + 6 + 5);
engine shake transmits the road at low frequency (→ 1) and isolates above √2 times the highest body mode
(< 1), and the hydraulic mount's extra damping near bounce lowers the bounce peak.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app
from mountlab.plotting import plot_transmissibility, transmissibility

EXAMPLES = Path(__file__).parent.parent / "examples"


def test_transverse_pendulum() -> None:
    system = mountlab.load(EXAMPLES / "transverse_pendulum.yaml")
    assert system.body_names == ("powertrain", "subframe", "lower_rod") and system.n_dof == 17
    modes = mountlab.modes(system, "mechanical")
    assert modes.natural_frequencies_hz.size == 17
    assert np.all(modes.body_share[:6, 0] > 0.95)
    # The mounts sit on the torque roll axis: without the rod nothing but the mounts' lever about that
    # line holds the roll, so the rod carries a share of the drive torque's static reaction.
    static = mountlab.static(system)
    rod = [i for i, name in enumerate(static.mount_names) if name.startswith("lower_rod.")]
    assert np.all(np.abs(static.force[rod, 0]) > 0.1 * np.abs(static.force).max())
    result = CliRunner().invoke(
        app,
        [
            "frf",
            str(EXAMPLES / "transverse_pendulum.yaml"),
            "--fmin",
            "1",
            "--fmax",
            "50",
            "--points",
            "10",
            "--json",
        ],
    )
    assert result.exit_code == 0, result.output


def test_engine_shake_hydraulic_against_rubber(tmp_path: Path) -> None:
    f = np.geomspace(0.2, 100.0, 300)
    peaks = {}
    for name in ("engine_shake", "engine_shake_rubber"):
        result = mountlab.frf(mountlab.load(EXAMPLES / f"{name}.yaml"), f)
        t = transmissibility(result, "body", "z")
        # (f/f_1)² at 0.2 Hz against a 10 Hz first mode: 4e-4 from 1 (plus the coupling of z to the others).
        assert abs(t[0] - 1.0) < 1e-3
        # Above √2 × 36 Hz (the highest body mode) the mounts isolate.
        assert np.all(t[f > 60.0] < 1.0)
        peaks[name] = float(t.max())
        ax = plot_transmissibility(result, "body", "z", label=name)
        assert ax.get_lines()
    assert peaks["engine_shake"] < 0.6 * peaks["engine_shake_rubber"]
