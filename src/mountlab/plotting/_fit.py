"""Plots of measured dynamic stiffness and its fit (as the paper's Figs. 2 and 6), with the error."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from mountlab.fitting import FitResult

__all__ = ["plot_fit"]


def plot_fit(result: FitResult, axes: Sequence[Axes] | None = None) -> Sequence[Axes]:
    """Stiffness k(f) = Re K, damping c(f) = Im K/ω, and the relative error |K_fit − K|/|K|.

    Parameters
    ----------
    result : FitResult
    axes : sequence of 3 Axes, optional
        Where to draw; a new 3 x 1 :class:`~matplotlib.figure.Figure` is made if omitted.
    """
    if axes is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(7, 9), layout="constrained")
        axes = list(fig.subplots(3, 1, sharex=True))
    if len(axes) != 3:
        raise ValueError(f"plot_fit needs 3 axes, got {len(axes)}")
    f = result.f_hz
    omega = 2.0 * np.pi * f
    dense = np.geomspace(f.min(), f.max(), 400)
    k_dense = result.element.dynamic_stiffness(2.0 * np.pi * dense)
    ax_k, ax_c, ax_e = axes
    ax_k.plot(f, result.K_data.real / 1e3, "x", ms=3, label="measured")
    ax_k.plot(dense, k_dense.real / 1e3, label=f"{result.model} fit")
    ax_k.set_ylabel("k = Re K [N/mm]")
    ax_c.plot(f, result.K_data.imag / omega, "x", ms=3, label="measured")
    ax_c.plot(dense, k_dense.imag / (2.0 * np.pi * dense), label=f"{result.model} fit")
    ax_c.set_ylabel("c = Im K / ω [N s/m]")
    ax_e.semilogy(f, 100.0 * np.maximum(result.error, 1e-16))
    ax_e.set_ylabel("|K_fit − K| / |K| [%]")
    ax_e.set_xlabel("frequency [Hz]")
    for ax in axes:
        ax.set_xscale("log")
        ax.grid(True, which="both", alpha=0.3)
    ax_k.legend()
    return axes
