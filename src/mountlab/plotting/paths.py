"""Transfer-path plots: the paths ranked in bands, and the total against the sum of the paths.

matplotlib's object API only (no pyplot, no global state); each function takes an optional ``ax`` and
returns it.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from mountlab.analysis._tpa import PathContributions

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["plot_path_ranking", "plot_path_sum", "plot_paths"]


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    from matplotlib.figure import Figure

    return Figure(figsize=(7.0, 4.2)).add_subplot()


def plot_path_ranking(
    result: PathContributions,
    target: str,
    ax: Axes | None = None,
    *,
    bands_hz: ArrayLike | None = None,
    top: int = 6,
) -> Axes:
    """Grouped bars of the ``top`` paths' RMS in each band (log scale), with the total's RMS as a line."""
    ax = _axes(ax)
    ranking = result.ranking(target, bands_hz)
    overall = np.argsort(-ranking.rms.max(axis=0), kind="stable")[: max(1, top)]
    n_b = ranking.bands_hz.shape[0]
    x = np.arange(n_b)
    width = 0.8 / overall.size
    for k, j in enumerate(overall):
        ax.bar(x - 0.4 + (k + 0.5) * width, ranking.rms[:, j], width, label=ranking.paths[j])
    ax.plot(x, ranking.total_rms, "k_", markersize=28, markeredgewidth=2, label="total")
    ax.set_yscale("log")
    ax.set_xticks(x, [f"{lo:.3g}-{hi:.3g}" for lo, hi in ranking.bands_hz])
    ax.tick_params(axis="x", labelrotation=25)
    ax.set_xlabel("band [Hz]")
    ax.set_ylabel(f"{target}: RMS contribution [m]")
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.legend(fontsize="small", ncol=2)
    return ax


def plot_path_sum(result: PathContributions, target: str, ax: Axes | None = None) -> Axes:
    """|total| and |Σ paths| of ``target`` against frequency (they coincide), with each path's |c|."""
    ax = _axes(ax)
    t = result.target_index(target)
    for j, name in enumerate(result.paths):
        ax.loglog(result.f_hz, np.abs(result.contributions[:, t, j]), linewidth=0.7, alpha=0.6, label=name)
    ax.loglog(result.f_hz, np.abs(result.total[:, t]), "k", linewidth=2.0, label="total (coupled)")
    ax.loglog(result.f_hz, np.abs(result.path_sum()[:, t]), "--", color="tab:orange", label="sum of paths")
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"|{target}| [m]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="x-small", ncol=3)
    return ax


def plot_paths(result: PathContributions, target: str, *, bands_hz: ArrayLike | None = None) -> Figure:
    """A figure with the ranking (top) and the total against the sum (bottom)."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(8.0, 8.0), layout="constrained")
    top, bottom = figure.subplots(2, 1)
    plot_path_ranking(result, target, top, bands_hz=bands_hz)
    plot_path_sum(result, target, bottom)
    return figure
