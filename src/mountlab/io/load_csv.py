"""Read a load history f(t) from CSV: a time column and any of fx, fy, fz [N], tx, ty, tz [N m].

Layouts as for tables (:mod:`mountlab.io._csv`), e.g. ``t [s],tx [N*m]``. Forces act at the system
file's excitation point (the CG if it gives none); moments are about the CG.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation
from mountlab.io._csv import Columns, ColumnSpec, read_columns
from mountlab.model import limits
from mountlab.model.body import skew_L
from mountlab.signals import LoadHistory

__all__ = ["MAX_LOAD_DURATION", "check_magnitudes", "check_times", "read_load_history"]

# Longest load history [s] (and largest |time| of a sample): 10^6 s, about 11.6 days; a longer one is
# a unit slip (ms read as s) or would need far more samples than a transient can hold.
MAX_LOAD_DURATION = 1.0e6

_SPEC = {
    "t": ColumnSpec(("t", "time"), "time"),
    "fx": ColumnSpec(("fx",), "force"),
    "fy": ColumnSpec(("fy",), "force"),
    "fz": ColumnSpec(("fz",), "force"),
    "tx": ColumnSpec(("tx", "mx"), "torque"),
    "ty": ColumnSpec(("ty", "my"), "torque"),
    "tz": ColumnSpec(("tz", "mz"), "torque"),
}


def read_load_history(
    path: Path, force_point: np.ndarray | None = None, shown: str | None = None
) -> LoadHistory:
    """Generalised load at the CG from a CSV of time and load components."""
    cols = read_columns(path, _SPEC, required=("t",), example="t [s],tx [N*m]", shown=shown, strict=True)
    loads = [key for key in _SPEC if key != "t" and key in cols.values]
    if not loads:
        raise InputError(
            "no load column; add one or more of fx, fy, fz [N] and tx, ty, tz [N*m]",
            SourceLocation(cols.path, cols.header_line),
        )
    check_magnitudes(
        cols,
        {
            key: (limits.MAX_FORCE, "N") if key.startswith("f") else (limits.MAX_TORQUE, "N*m")
            for key in loads
        },
    )
    t = check_times(cols, "load")
    n = t.size
    force = np.column_stack([cols.values.get(k, np.zeros(n)) for k in ("fx", "fy", "fz")])
    torque = np.column_stack([cols.values.get(k, np.zeros(n)) for k in ("tx", "ty", "tz")])
    point = np.zeros(3) if force_point is None else np.asarray(force_point, dtype=float)
    load = np.hstack([force, torque + force @ skew_L(point)])
    return LoadHistory(time_s=t, load=load)


def check_times(cols: Columns, what: str) -> NDArray[np.float64]:
    """The time column of a history CSV (``what``: "load", "base"): at least two rows, increasing, no
    longer than :data:`MAX_LOAD_DURATION`."""
    t = cols.values["t"]
    n = t.size
    if n < 2:
        raise InputError(
            f"the {what} history has {n} data row{'s' if n != 1 else ''}; it needs at least two samples "
            f"(a time and the {what} values at that time on each row)",
            SourceLocation(cols.path, cols.lines[-1] if cols.lines else cols.header_line),
        )
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise InputError(
            f"time {t[i]:.6g} s does not increase on the previous row's {t[i - 1]:.6g} s",
            SourceLocation(cols.path, cols.lines[i], "t"),
        )
    if t[-1] - t[0] > MAX_LOAD_DURATION:
        raise InputError(
            f"the {what} history lasts {t[-1] - t[0]:.6g} s, longer than the limit of {MAX_LOAD_DURATION:g} s; "
            "check the time unit (e.g. 't [ms]')",
            SourceLocation(cols.path, cols.lines[-1], "t"),
        )
    return np.asarray(t, dtype=float)


def check_magnitudes(cols: Columns, bounds: Mapping[str, tuple[float, str]]) -> None:
    """Every value finite and within its bound (``bounds``: column to (bound, SI unit); the time column's
    is :data:`MAX_LOAD_DURATION`), before any arithmetic on the columns."""
    for key, values in cols.values.items():
        bound, unit = (MAX_LOAD_DURATION, "s") if key == "t" else bounds[key]
        bad = ~(np.abs(values) <= bound)  # NaN and inf are out of bounds too
        if np.any(bad):
            i = int(np.flatnonzero(bad)[0])
            value = values[i]
            message = (
                f"{key} is {value:.6g} {unit}, beyond the bound of {bound:g} {unit} in magnitude; check the value "
                "and the column's unit"
                if np.isfinite(value)
                else f"{key} is {value}, not a finite number; write a finite number in the column's unit"
            )
            raise InputError(message, SourceLocation(cols.path, cols.lines[i], key))
