"""Read a measured k(f), c(f) table from CSV (layouts as in :mod:`mountlab.io._csv`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation
from mountlab.io._csv import ColumnSpec, read_columns
from mountlab.model.elements import TableRowError, check_table

__all__ = ["TableColumns", "read_table_csv"]

FloatArray = NDArray[np.float64]

_SPEC = {
    "f": ColumnSpec(("f", "freq", "frequency"), "frequency"),
    "k": ColumnSpec(("k", "stiffness"), "stiffness"),
    "c": ColumnSpec(("c", "damping"), "damping"),
}


@dataclass(frozen=True, eq=False)
class TableColumns:
    """SI columns of a table file, with the CSV line of each data row."""

    f_hz: FloatArray
    k: FloatArray
    c: FloatArray
    lines: tuple[int, ...]
    path: str


def read_table_csv(path: Path, shown: str | None = None, *, si: bool = False) -> TableColumns:
    """Read and check a table CSV; errors name the file, its line and the column.

    Every column needs its unit (in the header or a unit row) unless ``si`` (the system file says
    ``units: SI``) or the CSV starts with the comment line ``# units: SI``.
    """
    cols = read_columns(
        path, _SPEC, required=("f", "k", "c"), example="f [Hz],k [N/mm],c [N*s/m]", shown=shown, si=si
    )
    f, k, c = (cols.values[key] for key in ("f", "k", "c"))
    try:
        check_table(f, k, c)
    except TableRowError as exc:
        raise InputError(str(exc), SourceLocation(cols.path, cols.lines[exc.row], exc.column)) from None
    except ValueError as exc:
        raise InputError(str(exc), SourceLocation(cols.path, cols.header_line)) from None
    return TableColumns(f_hz=f, k=k, c=c, lines=cols.lines, path=cols.path)
