"""CSV of a transfer path analysis (``paths --csv``): the total and every path of every target.

Columns ``f [Hz]``, then per target ``TARGET.total.re [m]``, ``TARGET.total.im [m]`` and
``TARGET.MOUNT.AXIS.re [m]``, ``TARGET.MOUNT.AXIS.im [m]`` for each path (per unit excitation).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from mountlab.io.results import _table_text

if TYPE_CHECKING:
    from mountlab.analysis._tpa import PathContributions

__all__ = ["paths_csv_text"]


def paths_csv_text(result: PathContributions) -> str:
    header = ["f [Hz]"]
    columns: list[np.ndarray] = [np.asarray(result.f_hz, dtype=float)]
    for t, target in enumerate(result.target_names):
        series = [("total", result.total[:, t])] + [
            (path, result.contributions[:, t, j]) for j, path in enumerate(result.paths)
        ]
        for name, values in series:
            header += [f"{target}.{name}.re [m]", f"{target}.{name}.im [m]"]
            columns += [values.real, values.imag]
    return _table_text(header, columns)
