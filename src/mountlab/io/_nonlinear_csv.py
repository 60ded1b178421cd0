"""CSV of a nonlinear transient: time, CG response, and every axis's deflection and force."""

from __future__ import annotations

from typing import TYPE_CHECKING

from mountlab.io.results import _table_text
from mountlab.model.system import DOF_NAMES

if TYPE_CHECKING:
    from mountlab.analysis._nonlinear_time import NonlinearTransient

__all__ = ["nonlinear_csv_text"]


def nonlinear_csv_text(result: NonlinearTransient) -> str:
    """``t [s]``, ``x [m]`` ... ``rz [rad]``, then ``MOUNT.AXIS.d [m]`` and ``MOUNT.AXIS.F [N]``."""
    header = ["t [s]", *(f"{n} [{'m' if n in 'xyz' else 'rad'}]" for n in DOF_NAMES)]
    columns = [result.time_s, *(result.response[:, i] for i in range(6))]
    for m, name in enumerate(result.mount_names):
        for a, axis in enumerate("uvw"):
            header += [f"{name}.{axis}.d [m]", f"{name}.{axis}.F [N]"]
            columns += [result.deflection[:, m, a], result.axis_force[:, m, a]]
    return _table_text(header, columns)
