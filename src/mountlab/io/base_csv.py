"""Read a base (ground) acceleration history from CSV: a time column and any of the ground's linear
acceleration ax, ay, az [m/s²] and angular acceleration alpha_x, alpha_y, alpha_z [rad/s²].

Layouts as for tables (:mod:`mountlab.io._csv`), e.g. ``t [s],az [m/s^2]``; a missing component is zero.
The linear acceleration is the ground's at the point ``at`` (the caller passes the system file's
``excitation.base.at`` when it has one, else the system's origin, the first body's CG). Every value is
checked against the bounds of the frequency-domain base (1e3 m/s², 1e4 rad/s²) before it is used.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike

from mountlab.errors import InputError, SourceLocation
from mountlab.io._csv import ColumnSpec, read_columns, refuse_unknown
from mountlab.io.load_csv import check_magnitudes, check_times
from mountlab.model.base_motion import BaseHistory
from mountlab.model.limits import MAX_BASE_ACCELERATION, MAX_BASE_ANGULAR_ACCELERATION

__all__ = ["read_base_history"]

_LINEAR = ("ax", "ay", "az")
_ANGULAR = ("alpha_x", "alpha_y", "alpha_z")
_SPEC = {
    "t": ColumnSpec(("t", "time"), "time"),
    **{key: ColumnSpec((key,), "acceleration") for key in _LINEAR},
    **{
        key: ColumnSpec((key, key.replace("_", ""), "a" + key[-2:].replace("_", "r")), "angular_acceleration")
        for key in _ANGULAR
    },
}
_EXAMPLE = "t [s],az [m/s^2]"


def read_base_history(path: Path, at: ArrayLike = (0.0, 0.0, 0.0), shown: str | None = None) -> BaseHistory:
    """The ground's acceleration history from a CSV of time and acceleration components.

    Parameters
    ----------
    path : Path
    at : array_like, shape (3,) [m]
        The point whose acceleration the linear columns give, in the system's frame.
    shown : str, optional
        The file's name in messages.
    """
    cols = read_columns(path, _SPEC, required=("t",), example=_EXAMPLE, shown=shown)
    given = [key for key in (*_LINEAR, *_ANGULAR) if key in cols.values]
    if not given:
        raise InputError(
            "no acceleration column; add one or more of ax, ay, az [m/s^2] and alpha_x, alpha_y, alpha_z "
            "[rad/s^2]",
            SourceLocation(cols.path, cols.header_line),
        )
    refuse_unknown(cols, _SPEC, _EXAMPLE)
    bounds = {key: (MAX_BASE_ACCELERATION, "m/s^2") for key in _LINEAR} | {
        key: (MAX_BASE_ANGULAR_ACCELERATION, "rad/s^2") for key in _ANGULAR
    }
    check_magnitudes(cols, {key: bounds[key] for key in given})
    t = check_times(cols, "base")
    zero = np.zeros(t.size)
    linear = np.column_stack([cols.values.get(key, zero) for key in _LINEAR])
    angular = np.column_stack([cols.values.get(key, zero) for key in _ANGULAR])
    return BaseHistory.from_components(t, linear, angular, at)
