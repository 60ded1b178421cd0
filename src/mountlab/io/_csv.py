"""Numeric CSV columns with units (core reader: the csv module, no pandas).

Two layouts are accepted: a header row of names then a row of units (``f,k,c`` / ``Hz,N/mm,N*s/m``), or
units in the names (``f [Hz],k [N/mm],c [N*s/m]``). A dimensional column without a unit is an error,
unless the file opts in to SI with a comment line ``# units: SI`` (or the caller passes ``si=True``, for
a table of a system file that says ``units: SI``). Other lines starting with ``#`` are comments. Errors
name the file, the line and the column.
"""

from __future__ import annotations

import csv
import difflib
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from mountlab._units import SI_UNITS, QuantityError, parse_unit, plain_float, short_repr, underscore_fix
from mountlab.errors import InputError, SourceLocation
from mountlab.io._files import DATA_FILE_LIMIT, read_input_text

__all__ = ["ColumnSpec", "Columns", "read_columns", "read_text"]

FloatArray = NDArray[np.float64]
_NAME_UNIT = re.compile(r"^\s*([^\[\(]+?)\s*(?:[\[\(]\s*(.*?)\s*[\]\)])?\s*$")
_SI_COMMENT = re.compile(r"^\s*#\s*units\s*[:=]\s*SI\s*$", re.IGNORECASE)


def opts_in_si(line: str) -> bool:
    """True for the comment line ``# units: SI``."""
    return _SI_COMMENT.match(line) is not None


def missing_unit(key: str, kind: str, example: str, where: SourceLocation) -> InputError:
    """The error for a dimensional column ``key`` that has no unit."""
    return InputError(
        f"column {key!r} has no unit; write it in the header as '{key} [{SI_UNITS[kind]}]' "
        f"(e.g. {example!r}) or in a unit row, or start the file with '# units: SI' to read bare "
        "numbers as SI",
        where,
    )


@dataclass(frozen=True)
class ColumnSpec:
    """A column to look for: accepted names (lower case) and the physical kind of its values."""

    aliases: tuple[str, ...]
    kind: str


@dataclass(frozen=True, eq=False)
class Columns:
    """SI columns that were found, with the CSV line of each data row."""

    values: dict[str, FloatArray]
    lines: tuple[int, ...]
    header_line: int
    path: str
    unknown: tuple[str, ...] = ()  # header cells that name no column of the spec


def refuse_unknown(cols: Columns, spec: Mapping[str, ColumnSpec], example: str) -> None:
    """An InputError for the first header cell of ``cols`` that names no column of ``spec`` (for files
    whose every column is an input: a misspelt ``a_z`` would otherwise be a silent zero)."""
    if not cols.unknown:
        return
    label = cols.unknown[0]
    close = difflib.get_close_matches(label, [a for c in spec.values() for a in c.aliases], n=1)
    hint = f"did you mean {close[0]!r}? " if close else ""
    raise InputError(
        f"unknown column {short_repr(label)}; {hint}the columns are {', '.join(spec)} (units in brackets, "
        f"e.g. {example!r})",
        SourceLocation(file=cols.path, line=cols.header_line, field=label),
    )


def read_text(path: Path, name: str) -> str:
    """The text of a UTF-8 (optionally BOM-marked) data file, or an InputError naming the file and line."""
    return read_input_text(path, DATA_FILE_LIMIT, name, what="CSV file")


def data_rows(path: Path, name: str) -> tuple[list[tuple[int, list[str]]], bool]:
    """The non-empty, non-comment rows of a CSV file with their 1-based line numbers, and whether a comment
    line opts in to SI (``# units: SI``). Empty cells at the end of a row (a trailing comma, as spreadsheets
    write) are dropped, in the header as in the data."""
    text_lines = read_text(path, name).splitlines()
    si = any(opts_in_si(line) for line in text_lines if line.lstrip().startswith("#"))
    rows = [
        (i + 1, _without_trailing_empty(row))
        for i, row in enumerate(csv.reader(text_lines))
        if any(c.strip() for c in row) and not row[0].lstrip().startswith("#")
    ]
    return rows, si


def _without_trailing_empty(row: list[str]) -> list[str]:
    end = len(row)
    while end and not row[end - 1].strip():
        end -= 1
    return row[:end]


def _float(text: str) -> float | None:
    """A plain number, or None (also for '1_0', which Python's float() reads as 10)."""
    return plain_float(text)


def not_a_number(cell: str, fix: str = "write a plain number in the column's unit") -> str:
    """The message for a cell that is no number: a '_' inside a number gets its own fix."""
    if not cell.strip():
        return f"the cell is empty; {fix}"
    return underscore_fix(cell) or f"{short_repr(cell)} is not a number; {fix}"


def not_a_finite_number(cell: str, number: float | None) -> str:
    """The message for a cell that is no number (``number`` None) or a NaN or infinity."""
    fix = "write a finite number in the column's unit"
    return not_a_number(cell, fix) if number is None else f"{short_repr(cell)} is not finite; {fix}"


def read_columns(
    path: Path,
    spec: Mapping[str, ColumnSpec],
    *,
    required: tuple[str, ...],
    example: str,
    shown: str | None = None,
    si: bool = False,
    strict: bool = False,
) -> Columns:
    """Read the columns of ``spec`` (those in ``required`` must be present) from a CSV file.

    ``strict``: a header cell that names no column of ``spec`` is an error (:func:`refuse_unknown`);
    otherwise such cells are listed in ``Columns.unknown`` for the caller."""
    name = shown or str(path)
    rows, si_comment = data_rows(path, name)
    si = si or si_comment
    if not rows:
        raise InputError(
            f"the file is empty; write a header such as {example!r} and data rows", SourceLocation(name)
        )
    header_line, header = rows[0]
    columns: dict[str, int] = {}
    units: dict[str, str] = {}
    unknown: list[str] = []
    for index, cell in enumerate(header):
        match = _NAME_UNIT.match(cell)
        label = (match.group(1) if match else cell).strip().lower()
        if label and not any(label in column.aliases for column in spec.values()):
            unknown.append(label)
        for key, column in spec.items():
            if label in column.aliases:
                if key in columns:
                    raise InputError(
                        f"column {key!r} appears twice (columns {columns[key] + 1} and {index + 1}); keep one",
                        SourceLocation(file=name, line=header_line, field=key),
                    )
                columns[key] = index
                if match and match.group(2):
                    units[key] = match.group(2)
    missing = [key for key in required if key not in columns]
    if missing:
        raise InputError(
            f"the header has no column {', '.join(repr(m) for m in missing)}; write a header such as "
            f"{example!r} (units in brackets, or in a second row)",
            SourceLocation(file=name, line=header_line),
        )
    if strict and unknown:
        refuse_unknown(Columns({}, (), header_line, name, tuple(unknown)), spec, example)
    data = rows[1:]
    if data and all(_float(data[0][1][i]) is None for i in columns.values() if i < len(data[0][1])):
        _, unit_row = data[0]
        for key, index in columns.items():
            if index < len(unit_row) and unit_row[index].strip():
                units[key] = unit_row[index].strip()
        data = data[1:]
    factors: dict[str, float] = {}
    for key in columns:
        unit = units.get(key)
        if unit is None:
            if not si and spec[key].kind != "dimensionless":
                raise missing_unit(key, spec[key].kind, example, SourceLocation(name, header_line, key))
            factors[key] = 1.0
            continue
        try:
            factors[key] = parse_unit(unit, spec[key].kind)
        except QuantityError as exc:
            raise InputError(
                f"unit {short_repr(unit)}: {exc}", SourceLocation(name, header_line, key)
            ) from None
    values: dict[str, list[float]] = {key: [] for key in columns}
    lines: list[int] = []
    width = len(header)
    for line, row in data:
        if len(row) > width and any(c.strip() for c in row[width:]):
            raise InputError(
                f"the row has {len(row)} fields but the header names {width} columns; remove the extra "
                "field or name its column in the header",
                SourceLocation(name, line),
            )
        for key, index in columns.items():
            cell = row[index].strip() if index < len(row) else ""
            number = _float(cell)
            if number is None:
                raise InputError(not_a_number(cell), SourceLocation(name, line, key))
            values[key].append(number * factors[key])
        lines.append(line)
    return Columns(
        values={key: np.array(v, dtype=float) for key, v in values.items()},
        lines=tuple(lines),
        header_line=header_line,
        path=name,
        unknown=tuple(unknown),
    )
