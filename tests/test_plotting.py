"""Plot functions (issue 9): magnitude and phase, unit labels, mm/mrad, optional axes, no global state."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")

import mountlab  # noqa: E402
from mountlab.plotting import plot_frf, plot_time_response, save_figure  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.fixture(scope="module")
def cli_frf() -> mountlab.FrequencyResponse:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_rubber.yaml")
    return mountlab.frf(system, np.geomspace(1.0, 100.0, 50))


@pytest.fixture(scope="module")
def cli_impulse() -> object:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_rubber.yaml")
    return mountlab.impulse(system, duration_s=0.05, dt_s=1e-3)


@pytest.fixture
def cli_no_pyplot(monkeypatch: pytest.MonkeyPatch) -> None:
    """Fail if a plot function touches pyplot's global figure state or rcParams."""
    import matplotlib.pyplot as plt

    def forbidden(*args: object, **kwargs: object) -> None:
        raise AssertionError("the library must not use pyplot's global state")

    for name in ("show", "gca", "gcf", "figure", "subplots"):
        monkeypatch.setattr(plt, name, forbidden)
    before = dict(matplotlib.rcParams)
    yield
    after = dict(matplotlib.rcParams)
    assert after == before


def test_plot_frf_magnitude_and_phase(cli_frf: mountlab.FrequencyResponse, cli_no_pyplot: None) -> None:
    axes = plot_frf(cli_frf)
    assert len(axes) == 12
    for i in range(6):
        magnitude = axes[i].get_lines()[0].get_ydata()
        phase = axes[6 + i].get_lines()[0].get_ydata()
        # The plotted values are |q| and arg q of the result itself (closed form of a complex number).
        np.testing.assert_allclose(magnitude, np.abs(cli_frf.response[:, i]), rtol=1e-15)
        np.testing.assert_allclose(phase, np.degrees(np.angle(cli_frf.response[:, i])), rtol=1e-15)
        assert axes[6 + i].get_ylabel().endswith("[deg]")
    assert axes[0].get_ylabel() == "|x| [m/(N·m)]"
    assert axes[3].get_ylabel() == "|rx| [rad/(N·m)]"


def test_plot_frf_units_of_a_force_and_of_the_load_as_it_stands(cli_frf: mountlab.FrequencyResponse) -> None:
    assert plot_frf(cli_frf, excitation_unit="N")[2].get_ylabel() == "|z| [m/N]"
    assert plot_frf(cli_frf, excitation_unit=None)[5].get_ylabel() == "|rz| [rad]"


def test_plot_frf_into_given_axes_returns_them(
    cli_frf: mountlab.FrequencyResponse, cli_no_pyplot: None
) -> None:
    from matplotlib.figure import Figure

    fig = Figure()
    given = list(fig.subplots(2, 3).ravel())
    returned = plot_frf(cli_frf, given, phase=False)
    assert list(returned) == given
    with pytest.raises(ValueError, match="12 axes"):
        plot_frf(cli_frf, given)


def test_plot_time_in_mm_and_mrad(cli_impulse: object, cli_no_pyplot: None) -> None:
    si = plot_time_response(cli_impulse)  # type: ignore[arg-type]
    mm = plot_time_response(cli_impulse, length_unit="mm")  # type: ignore[arg-type]
    assert si[0].get_ylabel() == "x [m]" and mm[0].get_ylabel() == "x [mm]"
    assert si[3].get_ylabel() == "rx [rad]" and mm[3].get_ylabel() == "rx [mrad]"
    for i in range(6):
        np.testing.assert_allclose(
            mm[i].get_lines()[0].get_ydata(), 1e3 * si[i].get_lines()[0].get_ydata(), rtol=1e-15
        )
    with pytest.raises(ValueError, match="length_unit"):
        plot_time_response(cli_impulse, length_unit="km")  # type: ignore[arg-type]


def test_saving_as_documented(cli_frf: mountlab.FrequencyResponse, tmp_path: Path) -> None:
    axes = plot_frf(cli_frf)
    figure = axes[0].get_figure()
    assert figure is not None
    figure.savefig(tmp_path / "a.png", dpi=20)
    from matplotlib.figure import Figure

    small = Figure(figsize=(1, 1))
    small.subplots().plot([0, 1])
    save_figure(small, tmp_path / "b.svg")
    assert (tmp_path / "a.png").read_bytes().startswith(b"\x89PNG")
    assert b"<svg" in (tmp_path / "b.svg").read_bytes()[:500]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "b.svg"]


def test_cli_time_plot_in_mm(tmp_path: Path) -> None:
    from typer.testing import CliRunner

    from mountlab.cli import app

    out = tmp_path / "i.png"
    result = CliRunner().invoke(
        app,
        [
            "impulse",
            str(EXAMPLES / "park_singh_sec52_rubber.yaml"),
            "--duration",
            "0.02",
            "--plot",
            str(out),
            "--plot-units",
            "mm",
        ],
    )
    assert result.exit_code == 0, result.stderr
    assert out.read_bytes().startswith(b"\x89PNG")
