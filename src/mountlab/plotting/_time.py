"""Time-response plots (object API only: no pyplot, no global state)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from mountlab.analysis._time import TimeResponse
from mountlab.model.system import DOF_NAMES

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_time_response"]

_UNITS = {"x": "m", "y": "m", "z": "m", "rx": "rad", "ry": "rad", "rz": "rad"}


def plot_time_response(
    result: TimeResponse, axes: Sequence[Axes] | None = None, *, label: str | None = None
) -> Sequence[Axes]:
    """The six CG responses against time, one panel per dof (as the paper's Figs. 8 and 9).

    Parameters
    ----------
    result : TimeResponse
    axes : sequence of 6 Axes, optional
        Where to draw; a new 3 x 2 :class:`~matplotlib.figure.Figure` is made if omitted.
    label : str, optional
        Legend label (default: the method).
    """
    if axes is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(10, 9), layout="constrained")
        axes = list(fig.subplots(3, 2).T.ravel())
    if len(axes) != 6:
        raise ValueError(f"plot_time_response needs 6 axes (one per dof), got {len(axes)}")
    for ax, (i, name) in zip(axes, enumerate(DOF_NAMES), strict=True):
        ax.plot(result.time_s, result.response[:, i], label=label or result.method)
        ax.set_title(name)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{name} [{_UNITS[name]}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    return axes
