"""``modes(system, method=...)``: one entry point for every eigensolution."""

from __future__ import annotations

from typing import Literal

from mountlab.analysis._real import RealModes, real_modes
from mountlab.errors import InputError
from mountlab.model.system import System

__all__ = ["ModesMethod", "modes"]

ModesMethod = Literal["real"]


def modes(system: System, method: ModesMethod = "real", *, reference_frequency_hz: float = 0.0) -> RealModes:
    """Modes of a system.

    Parameters
    ----------
    system : System
    method : {"real"}
        ``"real"``: undamped modes with mount stiffness at ``reference_frequency_hz``.
    reference_frequency_hz : float [Hz]
    """
    if method == "real":
        return real_modes(system, reference_frequency_hz)
    raise InputError(f"unknown modes method {method!r}; use 'real'")
