"""``modes(system, method=...)``: one entry point for every eigensolution."""

from __future__ import annotations

from typing import Literal

from mountlab.analysis._common import warn_if_active
from mountlab.analysis._complex import ComplexModes, complex_modes
from mountlab.analysis._real import RealModes, real_modes
from mountlab.assembly import METHOD_ALIASES, methods_supported
from mountlab.errors import MethodError
from mountlab.model.system import System

__all__ = ["MODES_METHODS", "ModesMethod", "default_modes_method", "modes"]

ModesMethod = Literal["auto", "real", "mechanical", "tf", "tf-paper", "III", "II", "II-paper"]
MODES_METHODS: tuple[str, ...] = ("real", "mechanical", "tf", "tf-paper")


def default_modes_method(system: System) -> str:
    """The richest method every element supports: Method III, else Method II, else real modes."""
    supported = methods_supported(system)
    for method in ("mechanical", "tf"):
        if method in supported:
            return method
    return "real"


def modes(
    system: System, method: ModesMethod | str = "auto", *, reference_frequency_hz: float = 0.0
) -> RealModes | ComplexModes:
    """Modes of a system.

    Parameters
    ----------
    system : System
    method : {"auto", "real", "mechanical", "tf", "tf-paper"} or an alias ("III", "II", "II-paper")
        ``"real"``: undamped modes with mount stiffness at ``reference_frequency_hz``;
        ``"mechanical"`` (Method III), ``"tf"`` (Method II, remainder form) and ``"tf-paper"`` (Method II,
        the paper's form): complex modes of the extended system. ``"auto"``: the richest method that every
        element supports (see :func:`default_modes_method`).
    reference_frequency_hz : float [Hz]
        Only for ``"real"``.
    """
    warn_if_active(system)
    name = METHOD_ALIASES.get(method, method)
    if name == "auto":
        name = default_modes_method(system)
    if name == "real":
        return real_modes(system, reference_frequency_hz)
    if name in MODES_METHODS:
        return complex_modes(system, name)
    raise MethodError(f"unknown modes method {method!r}; use one of auto, {', '.join(MODES_METHODS)}")
