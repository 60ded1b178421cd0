"""Read measured dynamic stiffness K(jω) from CSV, Excel (.xlsx) or Universal File Format dataset 58.

One result type, :class:`MeasuredData` (SI: f in Hz, K in N/m), whatever the file. The complex stiffness
is given by one of five pairs of columns (names are case-insensitive; a unit in brackets or in a second
row; a dimensional column without a unit is an error unless the file says ``# units: SI`` (CSV) or has
a row ``units | SI`` above the header (Excel)):

- storage stiffness and damping: ``k`` (``stiffness``) and ``c`` (``damping``), K = k + jω c;
- storage stiffness and loss factor: ``k`` and ``loss_factor`` (``eta``, ``tan_delta``), K = k (1 + jη);
- magnitude and loss angle: ``mag`` (``abs_k``, ``|k|``, ``magnitude``) and ``loss_angle`` (``phase``,
  ``delta``), K = |K| e^{jδ};
- magnitude and loss factor: ``mag`` and ``loss_factor``, K = |K| e^{j atan η};
- real and imaginary part: ``re`` (``re_k``, ``real``) and ``im`` (``im_k``, ``imag``).

The frequency column is ``f`` (``freq``, ``frequency``, ``f_hz``) in Hz unless its unit says otherwise
(``rad/s`` is understood). A loss angle needs its unit (``deg`` or ``rad``); with ``units: SI`` and none it
is taken as radians and refused if it looks like degrees. When a file holds several pairs the first in the list
above is used and the others are noted. ``columns=`` maps these roles to other header names.

Metadata: comment lines ``# preload: 1.5 kN`` and ``# amplitude: 0.1 mm`` (CSV), or rows ``preload | 1.5
kN`` above the header (Excel), set :attr:`MeasuredData.preload` and :attr:`MeasuredData.amplitude`; other
comment lines are kept in :attr:`MeasuredData.notes`.

CSV: the separator (``,`` ``;`` or tab) and the decimal mark (``.`` or ``,``) are detected from the header
and the data, or given. Excel needs openpyxl and UFF needs pyuff (``pip install mountlab[io]``), both
imported only when such a file is read. Nothing here needs pandas.

Every error names the file, the line (Excel: the row; UFF: the dataset) and the column.
"""

from __future__ import annotations

import csv
import math
import re
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any
from xml.etree.ElementTree import ParseError

import numpy as np
from numpy.typing import NDArray

from mountlab._units import QuantityError, parse_quantity, plain_float, short_repr, underscore_fix
from mountlab.errors import InputError, SourceLocation
from mountlab.io._csv import _NAME_UNIT, missing_unit, read_text
from mountlab.io._files import DATA_FILE_LIMIT, check_input_file
from mountlab.io._uff import read_uff_stiffness
from mountlab.model.measured import MeasuredData

__all__ = ["COLUMN_ROLES", "MeasuredData", "read_measured"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Role -> (accepted header names after normalisation, physical kind of the values).
COLUMN_ROLES: dict[str, tuple[tuple[str, ...], str]] = {
    "f": (("f", "freq", "frequency", "f_hz"), "frequency"),
    "k": (("k", "stiffness", "storage_stiffness", "k'"), "stiffness"),
    "c": (("c", "damping"), "damping"),
    "mag": (("mag", "abs_k", "|k|", "magnitude", "k_dyn", "kdyn"), "stiffness"),
    "loss_angle": (("loss_angle", "phase", "delta", "loss_angle_deg"), "angle"),
    "loss_factor": (("loss_factor", "eta", "tan_delta", "tandelta"), "dimensionless"),
    "re": (("re", "re_k", "real"), "stiffness"),
    "im": (("im", "im_k", "imag"), "stiffness"),
}
# The pairs that define K(jω), in order of preference.
_PAIRS: tuple[tuple[str, str], ...] = (
    ("k", "c"),
    ("k", "loss_factor"),
    ("mag", "loss_angle"),
    ("mag", "loss_factor"),
    ("re", "im"),
)
_EXAMPLE = "f [Hz],k [N/mm],c [N*s/m]"
_METADATA = {"preload": "force", "amplitude": "length"}
_META_LINE = re.compile(r"^#\s*([A-Za-z_ ]+?)\s*[:=]\s*(.+?)\s*$")
_DECIMAL_COMMA = re.compile(r"^[+-]?\d*,\d+(?:[eE][+-]?\d+)?$")


def read_measured(
    path: str | Path,
    *,
    sheet: str | None = None,
    columns: Mapping[str, str] | None = None,
    sep: str | None = None,
    decimal: str | None = None,
    dataset: int | None = None,
) -> MeasuredData:
    """Read measured dynamic stiffness from a CSV, Excel (.xlsx/.xlsm) or UFF (.uff/.unv) file.

    Parameters
    ----------
    path : str or Path
    sheet : str, optional
        Excel sheet name (default: the first sheet).
    columns : mapping, optional
        Header name for a role, e.g. ``{"f": "Frequenz", "k": "K'", "c": "Daempfung"}``; roles are
        ``f, k, c, mag, loss_angle, loss_factor, re, im`` (see the module docstring).
    sep : str, optional
        CSV separator; detected from the header line (``;``, tab, else ``,``) if not given.
    decimal : {".", ","}, optional
        CSV decimal mark; detected from the data if not given.
    dataset : int, optional
        0-based index among the file's dataset-58 records (UFF), required if there are several.

    Raises
    ------
    InputError
        Unreadable file, missing or unknown columns, a cell that is not a number, a missing optional
        reader (``pip install mountlab[io]``); the message names the file, line and column.
    """
    p = check_input_file(path, DATA_FILE_LIMIT, str(path))
    suffix = p.suffix.lower()
    if columns is not None:
        unknown = sorted(set(columns) - set(COLUMN_ROLES))
        if unknown:
            raise InputError(
                f"unknown column role(s) {', '.join(map(repr, unknown))}; roles are "
                f"{', '.join(COLUMN_ROLES)}",
                SourceLocation(str(p)),
            )
    if suffix in (".xlsx", ".xlsm"):
        rows, shown = _excel_rows(p, sheet)
        return _from_rows(rows, shown, columns, decimal=".")
    if suffix == ".xls":
        raise InputError(
            "old .xls workbooks are not read; save the sheet as .xlsx or CSV", SourceLocation(str(p))
        )
    if suffix in (".uff", ".unv", ".uf"):
        f_hz, K, name, notes = read_uff_stiffness(p, dataset)
        return MeasuredData(f_hz=f_hz, K=K, source=name, notes=notes, lines=None, fields=("re", "im"))
    return _read_csv(p, columns, sep, decimal)


# ---------------------------------------------------------------- CSV


def _read_csv(
    path: Path, columns: Mapping[str, str] | None, sep: str | None, decimal: str | None
) -> MeasuredData:
    name = str(path)
    text = read_text(path, name)
    lines = text.splitlines()
    content = [
        (i + 1, line) for i, line in enumerate(lines) if line.strip() and not line.lstrip().startswith("#")
    ]
    if not content:
        raise InputError(
            f"the file holds no table; write a header such as {_EXAMPLE!r} and data rows",
            SourceLocation(name),
        )
    if decimal not in (None, ".", ","):
        raise InputError(f"decimal mark {decimal!r} is not '.' or ','", SourceLocation(name))
    if sep is None:
        header = content[0][1]
        sep = ";" if ";" in header else "\t" if "\t" in header else ","
    if decimal is None:
        decimal = "."
        if sep != ",":
            for _, line in content[1:50]:
                if any(_DECIMAL_COMMA.match(cell.strip()) for cell in line.split(sep)):
                    decimal = ","
                    break
    if decimal == sep:
        raise InputError(
            f"separator and decimal mark are both {sep!r}; use ';' as separator with a decimal comma",
            SourceLocation(name),
        )
    rows: list[tuple[int, list[Any]]] = []
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        if line.lstrip().startswith("#"):
            rows.append((number, [line.strip()]))
            continue
        cells = next(csv.reader([line], delimiter=sep))
        rows.append((number, cells))
    return _from_rows(rows, name, columns, decimal=decimal)


# ---------------------------------------------------------------- Excel


def _excel_rows(path: Path, sheet: str | None) -> tuple[list[tuple[int, list[Any]]], str]:
    try:
        import openpyxl
        from openpyxl.utils.exceptions import InvalidFileException
    except ImportError:
        raise InputError(
            "reading Excel files needs openpyxl; install it with: pip install 'mountlab[io]'",
            SourceLocation(str(path)),
        ) from None
    # A file that is not a zip archive, a zip without the workbook parts, or broken XML inside: openpyxl
    # lets zipfile's, its own and the XML parser's exceptions through, none of them a user's bug.
    unreadable = (
        OSError,
        ValueError,
        KeyError,
        EOFError,
        zipfile.BadZipFile,
        InvalidFileException,
        ParseError,
    )
    try:
        book = openpyxl.load_workbook(path, read_only=True, data_only=True)
    except unreadable as exc:
        raise InputError(
            f"cannot open the workbook ({exc}); give an .xlsx file saved by a spreadsheet program, or a CSV",
            SourceLocation(str(path)),
        ) from None
    try:
        if sheet is None:
            ws = book.worksheets[0]
        elif sheet in book.sheetnames:
            ws = book[sheet]
        else:
            raise InputError(
                f"no sheet {sheet!r}; the workbook has {', '.join(map(repr, book.sheetnames))}",
                SourceLocation(str(path)),
            )
        shown = f"{path}[{ws.title}]"
        try:
            rows = [(i, list(row)) for i, row in enumerate(ws.iter_rows(values_only=True), start=1)]
        except unreadable as exc:
            raise InputError(
                f"cannot read the sheet {ws.title!r}: {exc}", SourceLocation(str(path))
            ) from None
    finally:
        book.close()
    return rows, shown


# ---------------------------------------------------------------- rows (CSV and Excel)


def _label(cell: Any) -> tuple[str, str | None]:
    text = "" if cell is None else str(cell)
    match = _NAME_UNIT.match(text)
    label = (match.group(1) if match else text).strip().lower()
    label = re.sub(r"[\s\-]+", "_", label)
    unit = match.group(2) if match and match.group(2) else None
    return label, unit


def _is_number(cell: Any, decimal: str) -> bool:
    return _number(cell, decimal) is not None


def _number(cell: Any, decimal: str) -> float | None:
    if isinstance(cell, bool):
        return None
    if isinstance(cell, int | float):
        return float(cell)
    if not isinstance(cell, str):
        return None
    text = cell.strip()
    if decimal == ",":
        text = text.replace(",", ".")
    return plain_float(text)  # None for '1_0' too, which Python's float() reads as 10


def _factor(unit: str, kind: str, where: SourceLocation) -> float:
    text = unit.strip().replace("°", "deg")
    if kind == "frequency" and text.replace(" ", "") in ("rad/s", "rad*s^-1", "rad/sec"):
        return 1.0 / (2.0 * np.pi)
    try:
        return parse_quantity(f"1 {text}", kind)
    except QuantityError as exc:
        raise InputError(f"unit {short_repr(unit)}: {exc}", where) from None


def _from_rows(
    rows: Sequence[tuple[int, list[Any]]],
    name: str,
    columns: Mapping[str, str] | None,
    *,
    decimal: str,
) -> MeasuredData:
    aliases = {role: names for role, (names, _) in COLUMN_ROLES.items()}
    if columns:
        for role, heading in columns.items():
            aliases[role] = (_label(heading)[0],)
    notes: list[str] = []
    meta: dict[str, float] = {}
    si = [False]

    def metadata(key: str, value: Any, line: int) -> bool:
        key = re.sub(r"\s+", "_", key.strip().lower())
        if key == "units" and str(value).strip().upper() == "SI":
            si[0] = True
            return True
        if key not in _METADATA:
            return False
        try:
            meta[key] = parse_quantity(
                value if isinstance(value, int | float) else str(value), _METADATA[key]
            )
        except QuantityError as exc:
            raise InputError(str(exc), SourceLocation(name, line, key)) from None
        return True

    header_at: int | None = None
    for pos, (line, cells) in enumerate(rows):
        filled = [c for c in cells if c is not None and str(c).strip()]
        if not filled:
            continue
        first = str(filled[0]).strip()
        if first.startswith("#"):
            match = _META_LINE.match(first)
            if not (match and metadata(match.group(1), match.group(2), line)):
                notes.append(first.lstrip("#").strip())
            continue
        labels = [_label(c)[0] for c in cells]
        if any(label in aliases["f"] for label in labels):
            header_at = pos
            break
        if len(filled) >= 2 and metadata(first, filled[1], line):
            continue
        notes.append(" ".join(str(c).strip() for c in filled))
    if header_at is None:
        raise InputError(
            f"no header row with a frequency column; write a header such as {_EXAMPLE!r}",
            SourceLocation(name),
        )
    header_line, header = rows[header_at]
    index: dict[str, int] = {}
    units: dict[str, str] = {}
    for i, cell in enumerate(header):
        label, unit = _label(cell)
        for role, names in aliases.items():
            if label in names:
                if role in index:
                    raise InputError(
                        f"column {role!r} appears twice (columns {index[role] + 1} and {i + 1}); keep one",
                        SourceLocation(name, header_line, role),
                    )
                index[role] = i
                if unit:
                    units[role] = unit
    pair = next((p for p in _PAIRS if p[0] in index and p[1] in index), None)
    if pair is None:
        found = ", ".join(repr(r) for r in index if r != "f") or "none"
        raise InputError(
            f"the header has no complete pair of stiffness columns (found {found}); give k and c, k and "
            "loss_factor, mag and loss_angle, or re and im, e.g. " + repr(_EXAMPLE),
            SourceLocation(name, header_line),
        )
    extra = sorted(set(index) - {"f", *pair})
    if extra:
        notes.append(f"K from columns {pair[0]!r} and {pair[1]!r}; column(s) {', '.join(extra)} not used")
    used = ("f", *pair)
    data_rows = [
        (line, cells)
        for line, cells in rows[header_at + 1 :]
        if any(c is not None and str(c).strip() for c in cells)
    ]
    data_rows = [
        (line, cells) for line, cells in data_rows if not str(cells[0] or "").strip().startswith("#")
    ]
    if data_rows:
        first_row = data_rows[0][1]
        cells0 = [first_row[index[r]] if index[r] < len(first_row) else None for r in used]
        if not any(_is_number(c, decimal) for c in cells0):
            for role in used:
                i = index[role]
                if i < len(first_row) and first_row[i] is not None and str(first_row[i]).strip():
                    units[role] = str(first_row[i]).strip()
            data_rows = data_rows[1:]
    if not data_rows:
        raise InputError("the table has a header but no data rows", SourceLocation(name, header_line))
    factors: dict[str, float] = {}
    for role in used:
        kind = COLUMN_ROLES[role][1]
        if role in units:
            factors[role] = _factor(units[role], kind, SourceLocation(name, header_line, role))
        else:
            factors[role] = 1.0
            if role != "f" and kind != "dimensionless":
                if not si[0]:
                    raise missing_unit(role, kind, _EXAMPLE, SourceLocation(name, header_line, role))
                notes.append(f"column {role!r} has no unit; read as SI ('units: SI')")
    values: dict[str, list[float]] = {role: [] for role in used}
    lines: list[int] = []
    for line, cells in data_rows:
        for role in used:
            i = index[role]
            cell = cells[i] if i < len(cells) else None
            number = _number(cell, decimal)
            if number is None or not math.isfinite(number):
                shown = "an empty cell" if cell is None or not str(cell).strip() else short_repr(cell)
                raise InputError(
                    (isinstance(cell, str) and underscore_fix(cell))
                    or f"{shown} is not a finite number; write a plain number in the column's unit"
                    + (" (decimal mark ',')" if decimal == "," else ""),
                    SourceLocation(name, line, role),
                )
            values[role].append(number * factors[role])
        lines.append(line)
    arrays = {role: np.array(v, dtype=float) for role, v in values.items()}
    f = arrays["f"]
    bad = np.flatnonzero(f <= 0)
    if bad.size:
        raise InputError(
            f"frequency {f[bad[0]]:.6g} Hz must be positive", SourceLocation(name, lines[bad[0]], "f")
        )
    if "loss_angle" in pair and "loss_angle" not in units:
        big = np.flatnonzero(np.abs(arrays["loss_angle"]) > np.pi / 2)
        if big.size:
            raise InputError(
                f"loss angle {arrays['loss_angle'][big[0]]:.6g} without a unit looks like degrees; write the "
                "unit in the header, e.g. 'loss_angle [deg]'",
                SourceLocation(name, lines[big[0]], "loss_angle"),
            )
    K = _complex_stiffness(pair, arrays)
    return MeasuredData(
        f_hz=f,
        K=K,
        source=name,
        notes=tuple(notes),
        preload=meta.get("preload"),
        amplitude=meta.get("amplitude"),
        lines=tuple(lines),
        fields=pair,
    )


def _complex_stiffness(pair: tuple[str, str], a: Mapping[str, FloatArray]) -> ComplexArray:
    omega = 2.0 * np.pi * a["f"]
    if pair == ("k", "c"):
        K = a["k"] + 1j * omega * a["c"]
    elif pair == ("k", "loss_factor"):
        K = a["k"] * (1.0 + 1j * a["loss_factor"])
    elif pair == ("mag", "loss_angle"):
        K = a["mag"] * np.exp(1j * a["loss_angle"])
    elif pair == ("mag", "loss_factor"):
        K = a["mag"] * np.exp(1j * np.arctan(a["loss_factor"]))
    else:
        K = a["re"] + 1j * a["im"]
    return np.asarray(K, dtype=complex)


# ---------------------------------------------------------------- UFF dataset 58
