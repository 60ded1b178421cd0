"""``transient`` under base excitation: the history of ``--base-input`` or of a generator along the system
file's ``excitation.base``, and the summary line of the result."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["base_summary", "generated_base", "read_base_input"]

# Generators whose signal is a base acceleration [-]; firing and sweep are engine torques [N m].
BASE_GENERATORS = ("step", "ramp", "harmonic", "chirp")


def read_base_input(path: Path, system: Any) -> Any:
    """The BaseHistory of ``--base-input``: linear accelerations at the file's ``excitation.base.at`` if
    it has a base excitation, else at the system's origin (the first body's CG)."""
    from mountlab.io.base_csv import read_base_history

    base = system.excitation.base
    at = np.zeros(3) if base is None else base.at
    return read_base_history(path, at=at, shown=str(path))


def generated_base(system: Any, generator: str, time_s: Any, signal: Any) -> Any:
    """s(t) times the file's base amplitudes (make them a unit acceleration): a BaseHistory."""
    from mountlab.errors import InputError, SourceLocation
    from mountlab.model.base_motion import BaseHistory

    if generator not in BASE_GENERATORS:
        raise InputError(
            f"the {generator} generator is an engine torque [N m]; for the base excitation of "
            f"{system.source or 'the system file'} use one of {', '.join(BASE_GENERATORS)} (its signal "
            "multiplies excitation.base), or give --base-input CSV",
            SourceLocation(field="--generator"),
        )
    return BaseHistory.along(time_s, signal, system.excitation.base)


def base_summary(result: Any) -> str:
    """The peak displacement of the first body relative to the ground's rigid motion (mount travel)."""
    from mountlab.model.system import DOF_NAMES

    relative = result.response if result.relative else result.response - result.base_responses[:, 0]
    peaks = [
        f"{name}: {np.max(np.abs(relative[:, i])):.4g} at {result.time_s[int(np.argmax(np.abs(relative[:, i])))]:.4g} s"
        for i, name in enumerate(DOF_NAMES)
    ]
    view = "relative" if result.relative else "absolute (--relative: relative to the base)"
    return f"base excitation, responses {view}; peak |relative| [m, rad]: " + ", ".join(peaks)
