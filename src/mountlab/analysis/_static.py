"""Static response to the excitation."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._common import bodies_dict, dof_dict, refuse_base, refuse_geometric, warn_if_active
from mountlab.analysis._finite import checked
from mountlab.assembly import (
    axis_matrix,
    element_stiffnesses,
    load_vector,
    mount_forces,
    stiffness_matrix,
    target_map,
)
from mountlab.errors import InputError
from mountlab.model.system import AXES, System

__all__ = ["StaticResponse", "static"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class StaticResponse:
    """Static displacement of the body and deflection and force of every mount element.

    Attributes
    ----------
    load : ndarray, shape (6,) [N, N m]
        Generalised static load [F; T + r × F] at the CG (of the first body).
    displacement : ndarray, shape (6,) [m, rad]
        Of the first body.
    mount_names : tuple of str
    deflection : ndarray, shape (n_mounts, 3) [m]
        Along each mount's local u, v, w (positive = body moves along the axis).
    force : ndarray, shape (n_mounts, 3) [N]
        Force each element transmits to the base along u, v, w.
    force_global : ndarray, shape (n_mounts, 3) [N]
        The same forces in global x, y, z.
    residual : float
        ‖K q − f‖ / ‖f‖.
    body_names : tuple of str
    body_displacements : ndarray, shape (n_bodies, 6) [m, rad]
        Every body's displacement (row 0 is ``displacement``).
    target_names : tuple of str
    target_displacements : ndarray, shape (n_targets,) [m]
        Each target's static displacement (a receiver's modal stiffness carries it: the static
        flexibility of the modes given, without the residual of the modes left out).
    """

    load: FloatArray
    displacement: FloatArray
    mount_names: tuple[str, ...]
    deflection: FloatArray
    force: FloatArray
    force_global: FloatArray
    residual: float
    body_names: tuple[str, ...] = ("body",)
    body_displacements: FloatArray = field(default_factory=lambda: np.zeros((1, 6)))
    target_names: tuple[str, ...] = ()
    target_displacements: FloatArray = field(default_factory=lambda: np.zeros(0))

    def to_dict(self) -> dict[str, Any]:
        several = (
            {"bodies": bodies_dict(self.body_displacements, self.body_names)}
            if len(self.body_names) > 1
            else {}
        )
        if self.target_names:
            several["targets"] = dict(zip(self.target_names, self.target_displacements.tolist(), strict=True))
        return several | {
            "load": dof_dict(self.load),
            "displacement": dof_dict(self.displacement),
            "mounts": [
                {
                    "name": name,
                    "deflection": dict(zip(AXES, map(float, self.deflection[i]), strict=True)),
                    "force": dict(zip(AXES, map(float, self.force[i]), strict=True)),
                    "force_global": dict(zip(("x", "y", "z"), map(float, self.force_global[i]), strict=True)),
                }
                for i, name in enumerate(self.mount_names)
            ],
            "residual": self.residual,
        }


@checked("static response")
def static(system: System) -> StaticResponse:
    """Static response K(0) q = f to the system's excitation applied as a constant load."""
    refuse_base(system, "the static response")
    warn_if_active(system)
    refuse_geometric(system, "the linear static response")
    f = load_vector(system)
    if not np.any(f):
        raise InputError(
            "the system has no excitation; add 'excitation: {torque: [1 N*m, 0 N*m, 0 N*m]}' (or a force)",
        )
    k = stiffness_matrix(system, 0.0)
    keep = system.dof_indices
    q = np.zeros(f.size)
    q[keep] = np.linalg.solve(k[np.ix_(keep, keep)], f[keep])
    emap = axis_matrix(system)
    deflection = emap.vectors @ q
    kj = element_stiffnesses(system, np.array([0.0]))[0].real
    force = kj * deflection
    n = len(system.mounts)
    force_global = np.asarray(mount_forces(emap, force).real, dtype=float)
    residual = float(np.linalg.norm((k @ q - f)[keep])) / max(float(np.linalg.norm(f[keep])), 1e-300)
    return StaticResponse(
        load=f[:6],
        displacement=q[:6],
        body_names=system.body_names,
        body_displacements=q[: 6 * system.n_bodies].reshape(-1, 6),
        mount_names=tuple(m.name for m in system.mounts),
        deflection=deflection.reshape(n, 3),
        force=force.reshape(n, 3),
        force_global=force_global,
        residual=residual,
        target_names=tuple(t.name for t in system.targets),
        target_displacements=np.asarray(target_map(system) @ q, dtype=float),
    )
