"""Study plots: the histogram of one output column with its requirement band (object API only)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mountlab.design._study import StudyResult

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_study_histogram"]


def plot_study_histogram(result: StudyResult, output: str, ax: Axes | None = None, *, bins: int = 60) -> Axes:
    """Histogram of ``output`` over the unambiguous variants, with each requirement on it shaded.

    Parameters
    ----------
    result : StudyResult
    output : str
        A column, e.g. ``"mode[rx].frequency_hz"``.
    ax : Axes, optional
        Where to draw; a new :class:`~matplotlib.figure.Figure` (not registered with pyplot) if omitted.
    bins : int

    Returns
    -------
    Axes
    """
    if output not in result.variants.columns:
        raise ValueError(f"no column {output!r}; the outputs are {', '.join(result.output_names)}")
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=(7, 4), layout="constrained").subplots()
    table = result.variants
    values = np.asarray(table.loc[~table["tracking_ambiguous"].to_numpy(), output], dtype=float)
    ax.hist(values, bins=bins, color="C0", alpha=0.8)
    for req, r in zip(result.requirements, result.summary.requirements, strict=True):
        if req.output != output:
            continue
        low, high = ax.get_xlim()
        lo, hi = max(req.low, low), min(req.high, high)
        ax.axvspan(lo, hi, color="C2", alpha=0.15, label=f"{req.text}: P = {r.probability:.3f}")
        ax.set_xlim(low, high)
        ax.legend(loc="upper left", fontsize="small")
    unit = " [Hz]" if output.endswith("frequency_hz") else ""
    ax.set_xlabel(output + unit)
    ax.set_ylabel("variants")
    ax.set_title(f"{values.size:,} variants")
    return ax
