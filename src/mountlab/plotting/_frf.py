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

__all__ = ["plot_frf", "save_figure"]

_UNITS = {"x": "m/N m", "y": "m/N m", "z": "m/N m", "rx": "rad/N m", "ry": "rad/N m", "rz": "rad/N m"}


def plot_frf(
    result: FrequencyResponse,
    axes: Sequence[Axes] | None = None,
    *,
    label: str | None = None,
) -> Sequence[Axes]:
    """Magnitude of the six CG responses against frequency, one panel per dof (as the paper's Fig. 5).

    Parameters
    ----------
    result : FrequencyResponse
    axes : sequence of 6 Axes, optional
        Where to draw; a new 3 x 2 :class:`~matplotlib.figure.Figure` is made if omitted.
    label : str, optional
        Legend label for the curves (default: the method).

    Returns
    -------
    sequence of Axes
    """
    if axes is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(10, 9), layout="constrained")
        axes = list(fig.subplots(3, 2).T.ravel())
    if len(axes) != 6:
        raise ValueError(f"plot_frf needs 6 axes (one per dof), got {len(axes)}")
    for ax, (i, name) in zip(axes, enumerate(DOF_NAMES), strict=True):
        magnitude = np.abs(result.response[:, i])
        ax.loglog(result.f_hz, np.where(magnitude > 0, magnitude, np.nan), label=label or result.method)
        ax.set_title(name)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel(f"|{name}| [{_UNITS[name]}]")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    return axes


def save_figure(figure: Figure, path: str | Path, *, dpi: int = 120) -> None:
    """Save a figure whole or not at all (temporary file, then rename)."""
    from mountlab.io.results import atomic_path

    with atomic_path(path) as tmp:
        figure.savefig(tmp, dpi=dpi, format=Path(path).suffix.lstrip(".") or "png")
