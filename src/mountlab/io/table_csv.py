"""Read a measured k(f), c(f) table from CSV (core reader: the csv module, no pandas).

Two layouts are accepted: a header row of names then a row of units (``f,k,c`` / ``Hz,N/mm,N*s/m``), or
units in the names (``f [Hz],k [N/mm],c [N*s/m]``). Without units a column is SI.
"""

from __future__ import annotations

import csv
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mountlab._units import QuantityError, parse_quantity
from mountlab.errors import InputError, SourceLocation
from mountlab.model.elements import TableRowError, check_table

__all__ = ["TableColumns", "read_table_csv"]

FloatArray = NDArray[np.float64]

_ALIASES = {
    "f": ("f", "freq", "frequency"),
    "k": ("k", "stiffness"),
    "c": ("c", "damping"),
}
_KINDS = {"f": "frequency", "k": "stiffness", "c": "damping"}
_NAME_UNIT = re.compile(r"^\s*([^\[\(]+?)\s*(?:[\[\(]\s*(.*?)\s*[\]\)])?\s*$")


@dataclass(frozen=True, eq=False)
class TableColumns:
    """SI columns of a table file, with the CSV line of each data row."""

    f_hz: FloatArray
    k: FloatArray
    c: FloatArray
    lines: tuple[int, ...]
    path: str


def _float(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def read_table_csv(path: Path, shown: str | None = None) -> TableColumns:
    """Read and check a table CSV; errors name the file, its line and the column."""
    name = shown or str(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise InputError(f"cannot read the table file: {exc.strerror}", SourceLocation(file=name)) from None
    except UnicodeDecodeError as exc:
        raise InputError(
            f"not UTF-8 text (byte {exc.start}); save the table as UTF-8 CSV", SourceLocation(file=name)
        ) from None
    rows = [
        (i + 1, row) for i, row in enumerate(csv.reader(text.splitlines())) if any(c.strip() for c in row)
    ]
    if not rows:
        raise InputError(
            "the table file is empty; write a header 'f,k,c' and data rows", SourceLocation(name)
        )
    header_line, header = rows[0]
    columns: dict[str, int] = {}
    units: dict[str, str] = {}
    for index, cell in enumerate(header):
        match = _NAME_UNIT.match(cell)
        label = (match.group(1) if match else cell).strip().lower()
        for key, aliases in _ALIASES.items():
            if label in aliases:
                if key in columns:
                    raise InputError(
                        f"column {key!r} appears twice (columns {columns[key] + 1} and {index + 1}); keep one",
                        SourceLocation(file=name, line=header_line, field=key),
                    )
                columns[key] = index
                if match and match.group(2):
                    units[key] = match.group(2)
    missing = [key for key in ("f", "k", "c") if key not in columns]
    if missing:
        raise InputError(
            f"the header has no column {', '.join(repr(m) for m in missing)}; write a header such as "
            "'f [Hz],k [N/mm],c [N*s/m]' (or 'f,k,c' then a unit row 'Hz,N/mm,N*s/m')",
            SourceLocation(file=name, line=header_line),
        )
    data = rows[1:]
    if data and all(_float(data[0][1][columns[k]]) is None for k in columns if columns[k] < len(data[0][1])):
        _, unit_row = data[0]
        for key, index in columns.items():
            if index < len(unit_row) and unit_row[index].strip():
                units[key] = unit_row[index].strip()
        data = data[1:]
    factors: dict[str, float] = {}
    for key in ("f", "k", "c"):
        unit = units.get(key)
        if unit is None:
            factors[key] = 1.0
            continue
        try:
            factors[key] = parse_quantity(f"1 {unit}", _KINDS[key])
        except QuantityError as exc:
            raise InputError(f"unit {unit!r}: {exc}", SourceLocation(name, header_line, key)) from None
    values: dict[str, list[float]] = {"f": [], "k": [], "c": []}
    lines: list[int] = []
    for line, row in data:
        for key in ("f", "k", "c"):
            index = columns[key]
            cell = row[index].strip() if index < len(row) else ""
            number = _float(cell)
            if number is None:
                raise InputError(
                    f"{cell!r} is not a number; write a plain number in the column's unit",
                    SourceLocation(name, line, key),
                )
            values[key].append(number * factors[key])
        lines.append(line)
    f, k, c = (np.array(values[key]) for key in ("f", "k", "c"))
    try:
        check_table(f, k, c)
    except TableRowError as exc:
        raise InputError(str(exc), SourceLocation(name, lines[exc.row], exc.column)) from None
    except ValueError as exc:
        raise InputError(str(exc), SourceLocation(name, header_line)) from None
    return TableColumns(f_hz=f, k=k, c=c, lines=tuple(lines), path=name)
