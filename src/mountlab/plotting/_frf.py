"""Frequency-response plots. Uses matplotlib's object API only: no pyplot, no global state."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from mountlab.analysis._frf import FrequencyResponse
from mountlab.model.system import DOF_NAMES

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["frf_unit", "plot_frf", "save_figure"]


def frf_unit(dof: str, excitation_unit: str | None) -> str:
    """The unit of a response ``dof`` per unit excitation: ``m/(N·m)``, ``rad/N``, ... or ``m`` / ``rad``
    (the response to the file's load as it stands) when ``excitation_unit`` is None."""
    motion = "m" if dof in ("x", "y", "z") else "rad"
    if excitation_unit is None:
        return motion
    per = f"({excitation_unit})" if any(c in excitation_unit for c in " ·*/") else excitation_unit
    return f"{motion}/{per}"


def plot_frf(
    result: FrequencyResponse,
    axes: Sequence[Axes] | None = None,
    *,
    label: str | None = None,
    phase: bool = True,
    excitation_unit: str | None = "N·m",
) -> Sequence[Axes]:
    """Magnitude (log-log) and phase of the six CG responses against frequency (as the paper's Fig. 5).

    Parameters
    ----------
    result : FrequencyResponse
    axes : sequence of 12 Axes (6 with ``phase=False``), optional
        Where to draw: the six magnitude panels (x, y, z, rx, ry, rz), then the six phase panels. If
        omitted, a new :class:`~matplotlib.figure.Figure` (4 x 3 panels: magnitude rows above phase
        rows) is made; it is not registered with pyplot.
    label : str, optional
        Legend label for the curves (default: the method).
    phase : bool
        Draw the phase panels [deg].
    excitation_unit : str or None
        Unit of the (unit) excitation for the axis labels: ``"N·m"`` (a unit torque, the default:
        ``m/(N·m)``) or ``"N"`` (a unit force: ``m/N``); None labels the response to the file's load
        as it stands (``m``, ``rad``).

    Returns
    -------
    sequence of Axes
        The axes drawn into. Save with their figure: ``axes[0].get_figure().savefig("frf.png")``, or
        :func:`save_figure` (whole or not at all).
    """
    panels = 12 if phase else 6
    if axes is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(12, 10 if phase else 6), layout="constrained")
        grid = fig.subplots(4 if phase else 2, 3, sharex=True)
        rows = [grid[0], grid[2], grid[1], grid[3]] if phase else [grid[0], grid[1]]
        axes = [ax for row in rows for ax in row]  # magnitudes x..rz, then phases x..rz
    if len(axes) != panels:
        raise ValueError(f"plot_frf needs {panels} axes (6 magnitudes, then 6 phases), got {len(axes)}")
    for i, name in enumerate(DOF_NAMES):
        values = result.response[:, i]
        magnitude = np.abs(values)
        ax = axes[i]
        ax.loglog(result.f_hz, np.where(magnitude > 0, magnitude, np.nan), label=label or result.method)
        ax.set_title(name)
        ax.set_ylabel(f"|{name}| [{frf_unit(name, excitation_unit)}]")
        ax.grid(True, which="both", alpha=0.3)
        if phase:
            ax_phase = axes[6 + i]
            ax_phase.semilogx(result.f_hz, np.degrees(np.angle(values)), label=label or result.method)
            ax_phase.set_ylabel(f"phase {name} [deg]")
            ax_phase.set_ylim(-180.0, 180.0)
            ax_phase.set_yticks([-180, -90, 0, 90, 180])
            ax_phase.grid(True, which="both", alpha=0.3)
    for ax in axes:
        ax.set_xlabel("frequency [Hz]")
    axes[0].legend()
    return axes


def save_figure(figure: Figure, path: str | Path, *, dpi: int = 120) -> None:
    """Save a figure whole or not at all (temporary file, then rename; the user's umask applies)."""
    from mountlab.io.results import atomic_path

    with atomic_path(path) as tmp:
        figure.savefig(tmp, dpi=dpi, format=Path(path).suffix.lstrip(".") or "png")
