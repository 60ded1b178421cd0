"""Transmissibility plots of base excitation. Uses matplotlib's object API only: no pyplot, no global state."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mountlab.analysis._frf import FrequencyResponse
from mountlab.errors import InputError
from mountlab.model.system import DOF_NAMES

if TYPE_CHECKING:
    from matplotlib.axes import Axes

__all__ = ["plot_transmissibility", "transmissibility"]


def transmissibility(result: FrequencyResponse, body: str, dof: str) -> np.ndarray:
    """|q / q_base| of ``body``'s ``dof`` [-], shape (n,): its absolute response over its rigid follow-up
    of the base (1 at low frequency). Raises if the result has no base excitation or the follow-up of
    that dof is zero (the base does not move it)."""
    if body not in result.body_names:
        raise InputError(f"no body {body!r}; the bodies are: {', '.join(result.body_names)}")
    b, i = result.body_names.index(body), DOF_NAMES.index(dof)
    base = result.base_responses[:, b, i]
    if not np.all(np.abs(base) > 0):
        raise InputError(
            f"the base motion does not move {body}.{dof}: no transmissibility; pick a dof it moves"
        )
    if result.relative:
        raise InputError("transmissibility needs absolute responses (relative=False)")
    return np.asarray(np.abs(result.body_responses[:, b, i] / base), dtype=float)


def plot_transmissibility(
    result: FrequencyResponse, body: str, dof: str, ax: Axes | None = None, *, label: str | None = None
) -> Axes:
    """|q / q_base| of one body dof against frequency (log-log), with the unit line; returns the axes."""
    if ax is None:
        from matplotlib.figure import Figure

        ax = Figure(figsize=(6.4, 4.0)).add_subplot()
    ax.loglog(result.f_hz, transmissibility(result, body, dof), label=label or f"{body}.{dof}")
    ax.axhline(1.0, color="0.6", linewidth=0.8)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel(f"transmissibility |{dof} / {dof}_base| [-]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return ax
