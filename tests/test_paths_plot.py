"""Transfer-path plots (plotting/paths.py): object API, the given axes returned, no global state."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import mountlab

pytest.importorskip("matplotlib")

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "measured" / "vehicle_frf.yaml"


def test_plots_draw_on_the_given_axes_and_the_sum_lies_on_the_total() -> None:
    import matplotlib
    from matplotlib.figure import Figure

    from mountlab.plotting.paths import plot_path_ranking, plot_path_sum, plot_paths

    before = dict(matplotlib.rcParams)
    system = mountlab.load(EXAMPLE)
    result = mountlab.paths(system, system.measured_receivers[0].f_hz)
    ax = Figure().add_subplot()
    assert plot_path_ranking(result, "seat_z", ax, bands_hz=[[10, 30], [30, 60]], top=2) is ax
    assert len(ax.patches) == 2 * 2  # two paths in two bands
    ax2 = Figure().add_subplot()
    assert plot_path_sum(result, "wheel_y", ax2) is ax2
    lines = {line.get_label(): line for line in ax2.get_lines()}
    np.testing.assert_allclose(
        lines["sum of paths"].get_ydata(), lines["total (coupled)"].get_ydata(), rtol=1e-12
    )
    assert len(plot_paths(result, "seat_z").axes) == 2
    assert dict(matplotlib.rcParams) == before
