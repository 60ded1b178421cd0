"""Read a load history f(t) from CSV: a time column and any of fx, fy, fz [N], tx, ty, tz [N m].

Layouts as for tables (:mod:`mountlab.io._csv`), e.g. ``t [s],tx [N*m]``. Forces act at the system
file's excitation point (the CG if it gives none); moments are about the CG.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mountlab.errors import InputError, SourceLocation
from mountlab.io._csv import ColumnSpec, read_columns
from mountlab.model.body import skew_L
from mountlab.signals import LoadHistory

__all__ = ["read_load_history"]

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
    cols = read_columns(path, _SPEC, required=("t",), example="t [s],tx [N*m]", shown=shown)
    loads = [key for key in _SPEC if key != "t" and key in cols.values]
    if not loads:
        raise InputError(
            "no load column; add one or more of fx, fy, fz [N] and tx, ty, tz [N*m]",
            SourceLocation(cols.path, cols.header_line),
        )
    t = cols.values["t"]
    n = t.size
    force = np.column_stack([cols.values.get(k, np.zeros(n)) for k in ("fx", "fy", "fz")])
    torque = np.column_stack([cols.values.get(k, np.zeros(n)) for k in ("tx", "ty", "tz")])
    point = np.zeros(3) if force_point is None else np.asarray(force_point, dtype=float)
    steps = np.diff(t)
    if np.any(steps <= 0):
        i = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise InputError(
            f"time {t[i]:.6g} s does not increase on the previous row's {t[i - 1]:.6g} s",
            SourceLocation(cols.path, cols.lines[i], "t"),
        )
    load = np.hstack([force, torque + force @ skew_L(point)])
    return LoadHistory(time_s=t, load=load)
