"""Write results: whole or not at all (temporary file in the same folder, then rename)."""

from __future__ import annotations

import contextlib
import csv
import io
import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from mountlab.analysis._frf import FrequencyResponse
from mountlab.errors import InputError, SourceLocation
from mountlab.model.system import DOF_NAMES

__all__ = ["atomic_path", "frf_csv_text", "time_csv_text", "write_atomic", "write_frf_csv"]


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success it replaces ``path``, on error it is removed."""
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    if not folder.is_dir():
        raise InputError(f"the folder {str(folder)!r} does not exist", SourceLocation(file=str(path)))
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=target.suffix, dir=folder)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except BaseException:
        tmp_path.unlink(missing_ok=True)
        raise


def write_atomic(path: str | Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def frf_csv_text(result: FrequencyResponse) -> str:
    """CSV of the CG response: f_hz, then re, im and abs of every dof (SI: m or rad per unit excitation)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    header = ["f_hz"]
    for name in DOF_NAMES:
        header += [f"{name}_re", f"{name}_im", f"{name}_abs"]
    writer.writerow(header)
    for i, f in enumerate(result.f_hz):
        row = [repr(float(f))]
        for j in range(len(DOF_NAMES)):
            value = complex(result.response[i, j])
            row += [repr(value.real), repr(value.imag), repr(abs(value))]
        writer.writerow(row)
    return buffer.getvalue()


def write_frf_csv(
    result: FrequencyResponse, path: str | Path, writer: Callable[[str | Path, str], None] = write_atomic
) -> None:
    writer(path, frf_csv_text(result))


def time_csv_text(time_s: np.ndarray, response: np.ndarray) -> str:
    """CSV of a time response: time_s, then x, y, z [m] and rx, ry, rz [rad]."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["time_s", *DOF_NAMES])
    for t, row in zip(time_s, response, strict=True):
        writer.writerow([repr(float(t)), *(repr(float(v)) for v in row)])
    return buffer.getvalue()
