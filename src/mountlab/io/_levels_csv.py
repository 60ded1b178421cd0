"""CSV of an equivalent linearisation: today's frequency-response columns per level, stacked, with the
level, the converged amplitude of every amplitude-dependent axis and the iteration count."""

from __future__ import annotations

import csv
import io
from typing import TYPE_CHECKING

from mountlab.io.results import frf_csv_text

if TYPE_CHECKING:
    from mountlab.analysis._linearise import EquivalentLinearisation

__all__ = ["levels_csv_text"]


def levels_csv_text(result: EquivalentLinearisation, *, forces: bool = False, points: bool = False) -> str:
    """Columns ``level [-]``, the columns of :func:`~mountlab.io.results.frf_csv_text`, then
    ``MOUNT.AXIS.amplitude [m]`` per amplitude-dependent axis and ``iterations [-]``; one block of rows
    per level."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    for n, level in enumerate(result.levels):
        rows = list(csv.reader(frf_csv_text(level.response, forces=forces, points=points).splitlines()))
        if n == 0:
            extra = [f"{name}.amplitude [m]" for name in level.axis_labels]
            writer.writerow(["level [-]", *rows[0], *extra, "iterations [-]"])
        for i, row in enumerate(rows[1:]):
            amplitudes = [repr(float(v)) for v in level.amplitude[i]]
            writer.writerow([repr(level.level), *row, *amplitudes, str(int(level.iterations[i]))])
    return buffer.getvalue()
