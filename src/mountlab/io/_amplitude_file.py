"""The amplitude-dependent parts of a system file: tables with an amplitude column and ``amplitude:`` laws.

Called by :mod:`mountlab.io.system_file` for each mount axis; every problem is an
:class:`~mountlab.errors.InputError` naming the file, the line and the field.

A table file with an ``amplitude`` column holds one row per (frequency, amplitude) pair of a full grid,
in any order: ``f [Hz],amplitude [mm],k [N/mm],c [N*s/m]``.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from mountlab.errors import InputError, SourceLocation
from mountlab.io._csv import ColumnSpec, read_columns, read_text
from mountlab.io._locate import Locator
from mountlab.io._schema import TableSpec
from mountlab.model import limits
from mountlab.model.amplitude import AmplitudeTable, PayneScaled
from mountlab.model.elements import Element
from mountlab.model.limits import MAX_AMPLITUDE  # a table or reference amplitude's bound

__all__ = ["amplitude_element", "has_amplitude_column"]

_COLUMNS = {
    "f": ColumnSpec(("f", "freq", "frequency"), "frequency"),
    "amplitude": ColumnSpec(("amplitude", "a", "amp"), "length"),
    "k": ColumnSpec(("k", "stiffness"), "stiffness"),
    "c": ColumnSpec(("c", "damping"), "damping"),
}
# Most grid points of one amplitude table (frequencies × amplitudes).
MAX_GRID_POINTS = 100_000


class _Builder(Protocol):
    si: bool
    locator: Locator

    def error(self, message: str, *loc: str | int) -> InputError: ...

    def data_file(self, name: str, what: str, *loc: str | int) -> Path: ...


def has_amplitude_column(path: Path) -> bool:
    """True when the CSV's header row names an amplitude column."""
    for line in read_text(path, str(path)).splitlines():
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        cells = [c.split("[")[0].split("(")[0].strip().lower() for c in line.split(",")]
        return any(c in _COLUMNS["amplitude"].aliases for c in cells)
    return False


def amplitude_element(
    builder: _Builder,
    spec: Any,
    i: int,
    axis: str,
    mount: str,
    build: Callable[[Any, int, str], Element],
) -> Element:
    """The element of axis ``axis`` of mount ``i``: ``build`` (the plain element), or an amplitude table,
    with an ``amplitude:`` law and ``reference_amplitude`` applied."""
    at = ("mounts", i, axis)
    label = f"mount {mount!r} axis {axis}"
    reference = spec.reference_amplitude
    if reference is not None and not 0 < reference <= MAX_AMPLITUDE:
        raise builder.error(
            f"reference_amplitude {reference:g} m must be positive and at most {MAX_AMPLITUDE:g} m",
            *at,
            "reference_amplitude",
        )
    element: Element
    table = None
    if isinstance(spec, TableSpec) and spec.table.file is not None:
        path = builder.data_file(spec.table.file, "table file", *at, "table", "file")
        if has_amplitude_column(path):
            table = _table(builder, path, label, reference)
    if table is not None:
        if spec.amplitude is not None:
            raise builder.error(
                "the table already depends on the amplitude (its amplitude column); drop 'amplitude:'",
                *at,
                "amplitude",
            )
        return table
    element = build(spec, i, axis)
    if spec.amplitude is None:
        if reference is not None:
            raise builder.error(
                "reference_amplitude is for amplitude-dependent elements (a table with an amplitude "
                "column, or 'amplitude: {model: payne, ...}'); drop it",
                *at,
                "reference_amplitude",
            )
        return element
    law = spec.amplitude
    if not 0 < law.k_ratio_inf <= 1:
        raise builder.error(
            f"k_ratio_inf {law.k_ratio_inf:g} must be in (0, 1] (the softened share of K)",
            *at,
            "amplitude",
            "k_ratio_inf",
        )
    if not 0 < law.a_c <= MAX_AMPLITUDE:
        raise builder.error(
            f"a_c {law.a_c:g} m must be positive and at most {MAX_AMPLITUDE:g} m", *at, "amplitude", "a_c"
        )
    return PayneScaled(element, law.k_ratio_inf, law.a_c, reference, source=label)


def _table(builder: _Builder, path: Path, label: str, reference: float | None) -> AmplitudeTable:
    cols = read_columns(
        path,
        _COLUMNS,
        required=("f", "amplitude", "k", "c"),
        example="f [Hz],amplitude [mm],k [N/mm],c [N*s/m]",
        shown=str(path),
        si=builder.si,
    )
    f, a, k, c = (cols.values[key] for key in ("f", "amplitude", "k", "c"))

    def where(row: int, key: str) -> SourceLocation:
        return SourceLocation(cols.path, cols.lines[row], key)

    if f.size > MAX_GRID_POINTS:
        raise InputError(
            f"{f.size} rows; an amplitude table holds at most {MAX_GRID_POINTS} grid points",
            SourceLocation(cols.path, cols.header_line),
        )
    for key, values, low, high, unit in (
        ("f", f, 0.0, 1e6, "Hz"),
        ("amplitude", a, 0.0, MAX_AMPLITUDE, "m"),
        ("k", k, 0.0, limits.MAX_STIFFNESS, "N/m"),
    ):
        bad = np.flatnonzero(~((values > low) & (values <= high)))
        if bad.size:
            row = int(bad[0])
            raise InputError(
                f"row {row}: {key} = {values[row]:g} {unit} must be positive and at most {high:g} {unit}",
                where(row, key),
            )
    bad = np.flatnonzero(~((c >= 0) & (c <= limits.MAX_DAMPING)))
    if bad.size:
        row = int(bad[0])
        raise InputError(
            f"row {row}: c = {c[row]:g} N*s/m must be non-negative and at most {limits.MAX_DAMPING:g}",
            where(row, "c"),
        )
    fs, ai = np.unique(f), np.unique(a)
    if ai.size < 2:
        raise InputError(
            "the table has one amplitude; give at least two (or drop the amplitude column)",
            SourceLocation(cols.path, cols.header_line, "amplitude"),
        )
    kk = np.full((fs.size, ai.size), np.nan)
    cc = np.full((fs.size, ai.size), np.nan)
    fi, aj = np.searchsorted(fs, f), np.searchsorted(ai, a)
    for row in range(f.size):
        if np.isfinite(kk[fi[row], aj[row]]):
            raise InputError(
                f"row {row}: f = {f[row]:g} Hz, amplitude = {1e3 * a[row]:g} mm appears twice",
                where(row, "f"),
            )
        kk[fi[row], aj[row]] = k[row]
        cc[fi[row], aj[row]] = c[row]
    missing = np.argwhere(~np.isfinite(kk))
    if missing.size:
        p, q = missing[0]
        raise InputError(
            f"the grid is incomplete: no row for f = {fs[p]:g} Hz, amplitude = {1e3 * ai[q]:g} mm "
            f"({fs.size} frequencies x {ai.size} amplitudes need {fs.size * ai.size} rows, got {f.size})",
            SourceLocation(cols.path, cols.header_line),
        )
    return AmplitudeTable(fs, ai, kk, cc, reference, source=f"{cols.path} ({label})")
