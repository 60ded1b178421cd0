"""Checks on input files before they are read: a regular file, within a size limit.

Every reader of user files (system files, tables, measured data, load histories, spec files) goes
through :func:`check_input_file` first, so that ``/dev/zero``, a FIFO or a 5 GB file is refused with a
one-line error instead of hanging or exhausting memory.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from mountlab.errors import InputError, SourceLocation

__all__ = ["DATA_FILE_LIMIT", "SYSTEM_FILE_LIMIT", "check_input_file", "read_input_text"]

# Largest system or spec file read [bytes]; a real system file is a few kB.
SYSTEM_FILE_LIMIT = 20 * 1024 * 1024
# Largest data file (tables, measured data, load histories, UFF, Excel) read [bytes].
DATA_FILE_LIMIT = 200 * 1024 * 1024


def _megabytes(size: int) -> str:
    return f"{size / (1024 * 1024):.3g} MB"


def check_input_file(path: str | Path, limit_bytes: int, shown: str | None = None) -> Path:
    """Return ``path`` if it is an existing regular file of at most ``limit_bytes``.

    Raises
    ------
    InputError
        Missing, not a regular file (directory, device, FIFO, socket), or too large; the message names
        the file and the limit.
    """
    if not str(path).strip():
        raise InputError("the file name is empty; give the path of a file")
    p = Path(path)
    name = str(path) if shown is None else shown
    where = SourceLocation(file=name)
    try:
        info = os.stat(p)  # follows symlinks: the target must be a regular file
    except FileNotFoundError:
        raise InputError("no such file", where) from None
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror}", where) from None
    if stat.S_ISDIR(info.st_mode):
        raise InputError("is a directory; give a file", where)
    if not stat.S_ISREG(info.st_mode):
        raise InputError("not a regular file (a device, FIFO or socket); give a regular file", where)
    if info.st_size > limit_bytes:
        raise InputError(
            f"the file is {_megabytes(info.st_size)}, more than the limit of {_megabytes(limit_bytes)}; "
            "split it or reduce it",
            where,
        )
    return p


def read_input_text(
    path: str | Path, limit_bytes: int, shown: str | None = None, *, what: str = "file"
) -> str:
    """The UTF-8 text (a BOM is dropped) of a checked input file; a decoding error names its line."""
    p = check_input_file(path, limit_bytes, shown)
    name = str(path) if shown is None else shown
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise InputError(f"cannot read the file: {exc.strerror}", SourceLocation(file=name)) from None
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise InputError(
            f"not UTF-8 text (column {column}); save the {what} as UTF-8",
            SourceLocation(file=name, line=line),
        ) from None
