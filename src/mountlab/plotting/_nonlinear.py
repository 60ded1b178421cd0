"""Plot of a nonlinear transient: deflection of every axis with stops, the clearances drawn."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from mountlab.analysis._nonlinear_time import NonlinearTransient

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_stops"]


def plot_stops(result: NonlinearTransient, system: Any, axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
    """One panel per axis that has stops: its deflection [mm] against time [ms], with the clearances as
    dashed lines; axes without stops are left out. Returns the axes drawn into."""
    from mountlab.model.curves import StopCurve

    panels = []
    for m, mount in enumerate(system.mounts):
        for a, curve in enumerate(mount.curves):
            if isinstance(curve, StopCurve) and curve.has_stops:
                panels.append((m, a, f"{mount.name}.{'uvw'[a]}", curve))
    if axes is None:
        from matplotlib.figure import Figure

        n = max(len(panels), 1)
        cols = 2 if n > 1 else 1
        rows = int(np.ceil(n / cols))
        figure = Figure(figsize=(6 * cols, 2.4 * rows), layout="constrained")
        axes = list(np.atleast_1d(figure.subplots(rows, cols, sharex=True)).ravel())
    t_ms = 1e3 * result.time_s
    for ax, (m, a, label, curve) in zip(axes, panels, strict=False):
        ax.plot(t_ms, 1e3 * result.deflection[:, m, a], label=label)
        for stop, sign in ((curve.positive, 1.0), (curve.negative, -1.0)):
            if stop is not None:
                ax.axhline(sign * 1e3 * stop.clearance, color="k", linestyle="--", linewidth=0.8)
        ax.set_ylabel(f"{label} [mm]")
        ax.grid(True, alpha=0.3)
    for ax in list(axes)[-2:]:
        ax.set_xlabel("t [ms]")
    return axes
