"""Dynamic stiffness from a UFF 58 file (pyuff, the ``io`` extra): frequency, K(jω), source and notes.

A dataset of force over displacement is taken as it is; an FRF (displacement, velocity or acceleration
over force) is inverted. :func:`mountlab.io.measured.read_measured` checks the file
(``check_input_file``) and builds the :class:`MeasuredData`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab._units import short_repr
from mountlab.errors import InputError, SourceLocation

__all__ = ["complex_function", "read_uff_sets", "read_uff_stiffness"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# UFF specific data types (record 8/9/10, field 1) that matter here.
_UFF_DISPLACEMENT = 8
_UFF_FORCES = (9, 13)  # reaction force, excitation force
_UFF_VELOCITY = 11
_UFF_ACCELERATION = 12
_UFF_FREQUENCY = 18
_UFF_GENERAL = (0, 1)  # unknown, general: taken as dynamic stiffness
# The records of an ASCII dataset that hold numbers only (dataset 58: record 7 and the data from record
# 12 on; dataset 164: the conversion factors, records 2 and 3); the others hold text as well.
_NUMBER_RECORDS = {"58": (lambda k: k == 7 or k >= 12), "164": (lambda k: k in (2, 3))}


def _refuse_underscores(path: Path, name: str) -> None:
    """Refuse a '_' in a number record of an ASCII dataset 58 or 164: pyuff reads the fixed-width fields
    with Python's ``float()``, which takes ``'1.0_00e+01'`` for 10. Scanning stops at the first binary
    dataset (58b), whose data are bytes."""
    lines = path.read_bytes().decode("latin-1").split("\n")
    kind: str | None = None  # None: between datasets; "": the type line comes next; else inside one
    record = 0
    for number, line in enumerate(lines, start=1):
        if line.strip() == "-1":
            kind = "" if kind is None else None
            continue
        if kind is None:
            continue
        if kind == "":
            words = line.split()
            if not words or words[0].endswith("b"):
                return
            kind, record = words[0], 0
            continue
        record += 1
        numbers = _NUMBER_RECORDS.get(kind or "")
        if numbers is not None and numbers(record) and "_" in line:
            field = f"dataset {kind} " + (f"record {record}" if kind != "58" or record < 12 else "data")
            raise InputError(
                f"{short_repr(line.strip())} has a '_' inside a number; write the numbers with digits only",
                SourceLocation(name, number, field),
            )


def read_uff_sets(path: Path, name: str) -> list[dict[str, Any]]:
    """Every dataset of a UFF file (pyuff), refusing a dataset 164 with another unit system than SI."""
    try:
        import pyuff
    except ImportError:
        raise InputError(
            "reading UFF files needs pyuff; install it with: pip install 'mountlab[io]'", SourceLocation(name)
        ) from None
    _refuse_underscores(path, name)
    try:
        sets = pyuff.UFF(str(path)).read_sets()
    except Exception as exc:  # pyuff raises bare Exceptions and others on malformed files
        raise InputError(f"cannot read the file as UFF: {exc}", SourceLocation(name)) from None
    if isinstance(sets, dict):
        sets = [sets]
    for s in sets:
        if s.get("type") == 164 and int(s.get("units_code", 1)) != 1:
            raise InputError(
                f"the file declares unit system {s.get('units_code')} ({s.get('units_description', '')!s}); "
                "mountlab reads UFF data in SI only (units code 1): export in SI",
                SourceLocation(name, None, "dataset 164"),
            )
    return list(sets)


def complex_function(s: dict[str, Any], where: SourceLocation, what: str) -> tuple[FloatArray, ComplexArray]:
    """The abscissa and the complex ordinate of a dataset 58 (``what`` names the data in the message)."""
    try:
        x = np.asarray(s.get("x"), dtype=float)
        y = np.asarray(s.get("data"))
        if y.dtype == object:
            y = y.astype(complex)
    except (TypeError, ValueError) as exc:
        raise InputError(f"the dataset's abscissa or data cannot be read as numbers ({exc})", where) from None
    if not np.iscomplexobj(y):
        raise InputError(f"the ordinate is real; {what} needs complex data (ord_data_type 5 or 6)", where)
    return x, y.astype(complex)


def read_uff_stiffness(
    path: Path, dataset: int | None
) -> tuple[FloatArray, ComplexArray, str, tuple[str, ...]]:
    name = str(path)
    sets = read_uff_sets(path, name)
    found = [s for s in sets if s.get("type") == 58]
    if not found:
        raise InputError("the file has no dataset 58 (function at nodal DOF)", SourceLocation(name))
    if dataset is None:
        if len(found) > 1:
            listing = "; ".join(f"{i}: {str(s.get('id1', '')).strip()!r}" for i, s in enumerate(found))
            raise InputError(
                f"the file has {len(found)} datasets 58 ({listing}); choose one with dataset=<index>",
                SourceLocation(name),
            )
        dataset = 0
    if not 0 <= dataset < len(found):
        raise InputError(
            f"dataset {dataset} does not exist; the file has {len(found)} datasets 58", SourceLocation(name)
        )
    s = found[dataset]
    where = SourceLocation(name, None, f"dataset 58 #{dataset}")
    if int(s.get("abscissa_spec_data_type", _UFF_FREQUENCY)) not in (_UFF_FREQUENCY, 0, 1):
        raise InputError(
            f"the abscissa has specific data type {s.get('abscissa_spec_data_type')}, not frequency (18); "
            "give a frequency-domain function",
            where,
        )
    x, y = complex_function(s, where, "dynamic stiffness")
    if x.shape != y.shape or x.size == 0:
        raise InputError(f"abscissa and ordinate differ in length ({x.size}, {y.size})", where)
    bad = np.flatnonzero(~(np.isfinite(x) & np.isfinite(y)))
    if bad.size:
        raise InputError(f"point {bad[0]} is not finite", where)
    keep = x > 0
    notes = [f"UFF dataset 58 #{dataset}: {str(s.get('id1', '')).strip()}", "UFF data taken as SI (N, m, Hz)"]
    if not np.all(keep):
        notes.append(f"{int(np.sum(~keep))} point(s) at f <= 0 dropped")
    x, y = x[keep], y[keep]
    numer = int(s.get("ordinate_spec_data_type", 0))
    denom = int(s.get("orddenom_spec_data_type", 0))
    omega = 2.0 * np.pi * x
    if numer in _UFF_FORCES and denom == _UFF_DISPLACEMENT:
        K = y
    elif numer in _UFF_GENERAL and denom in _UFF_GENERAL:
        K = y
        notes.append("ordinate type not stated; taken as dynamic stiffness force/displacement")
    elif denom in _UFF_FORCES and numer in (_UFF_DISPLACEMENT, _UFF_VELOCITY, _UFF_ACCELERATION):
        if np.any(y == 0):
            raise InputError("the FRF is zero at some frequency; it cannot be inverted to a stiffness", where)
        factor = {_UFF_DISPLACEMENT: 1.0 + 0j, _UFF_VELOCITY: 1j, _UFF_ACCELERATION: -1.0 + 0j}[numer]
        K = factor * omega ** {_UFF_DISPLACEMENT: 0, _UFF_VELOCITY: 1, _UFF_ACCELERATION: 2}[numer] / y
        kind = {_UFF_DISPLACEMENT: "receptance", _UFF_VELOCITY: "mobility", _UFF_ACCELERATION: "accelerance"}
        notes.append(f"{kind[numer]} inverted to dynamic stiffness")
    else:
        raise InputError(
            f"ordinate {numer} over {denom} (UFF specific data types) is not a dynamic stiffness "
            "(force 9/13 over displacement 8) or an FRF to invert",
            where,
        )
    return np.asarray(x, dtype=float), np.asarray(K, dtype=complex), name, tuple(notes)
