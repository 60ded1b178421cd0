"""Time-response plots (object API only: no pyplot, no global state)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Literal

from mountlab.analysis._time import TimeResponse
from mountlab.model.system import DOF_NAMES

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_time_response"]

# Unit of a translation and of a rotation for each length unit, and the factor from SI.
_SCALES = {"m": ("m", "rad", 1.0), "mm": ("mm", "mrad", 1e3)}


def plot_time_response(
    result: TimeResponse,
    axes: Sequence[Axes] | None = None,
    *,
    label: str | None = None,
    length_unit: Literal["m", "mm"] = "m",
) -> Sequence[Axes]:
    """The six CG responses against time, one panel per dof (as the paper's Figs. 8 and 9).

    Parameters
    ----------
    result : TimeResponse
    axes : sequence of 6 Axes, optional
        Where to draw; a new 3 x 2 :class:`~matplotlib.figure.Figure` (not registered with pyplot) is
        made if omitted.
    label : str, optional
        Legend label (default: the method).
    length_unit : {"m", "mm"}
        ``"m"``: translations in m, rotations in rad; ``"mm"``: in mm and mrad.

    Returns
    -------
    sequence of Axes
        The axes drawn into; save with ``axes[0].get_figure().savefig("impulse.png")``.
    """
    if length_unit not in _SCALES:
        raise ValueError(f"length_unit must be 'm' or 'mm', got {length_unit!r}")
    translation, rotation, factor = _SCALES[length_unit]
    if axes is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(10, 9), layout="constrained")
        axes = list(fig.subplots(3, 2).T.ravel())
    if len(axes) != 6:
        raise ValueError(f"plot_time_response needs 6 axes (one per dof), got {len(axes)}")
    for ax, (i, name) in zip(axes, enumerate(DOF_NAMES), strict=True):
        ax.plot(result.time_s, factor * result.response[:, i], label=label or result.method)
        ax.set_title(name)
        ax.set_xlabel("time [s]")
        ax.set_ylabel(f"{name} [{translation if name in ('x', 'y', 'z') else rotation}]")
        ax.grid(True, alpha=0.3)
    axes[0].legend()
    return axes
