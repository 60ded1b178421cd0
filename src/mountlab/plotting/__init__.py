"""Plots of results. Needs the ``plot`` extra (matplotlib); the core never imports this package."""

from mountlab.plotting._fit import plot_fit
from mountlab.plotting._frf import plot_frf, save_figure
from mountlab.plotting._study import plot_study_histogram
from mountlab.plotting._time import plot_time_response
from mountlab.plotting._transmissibility import plot_transmissibility, transmissibility

__all__ = [
    "plot_fit",
    "plot_frf",
    "plot_study_histogram",
    "plot_time_response",
    "plot_transmissibility",
    "save_figure",
    "transmissibility",
]
