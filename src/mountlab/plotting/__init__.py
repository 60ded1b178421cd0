"""Plots of results. Needs the ``plot`` extra (matplotlib); the core never imports this package."""

from mountlab.plotting._frf import plot_frf, save_figure

__all__ = ["plot_frf", "save_figure"]
