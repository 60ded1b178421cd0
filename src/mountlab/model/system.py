"""Mounts, excitation and the whole mounting system (frozen inputs)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from mountlab.model.body import Body, skew_L
from mountlab.model.elements import Element

__all__ = ["AXES", "DOF_NAMES", "Excitation", "Mount", "System"]

FloatArray = NDArray[np.float64]

DOF_NAMES: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")
AXES: tuple[str, ...] = ("u", "v", "w")


@dataclass(frozen=True, eq=False)
class Mount:
    """A tri-axial mount.

    Parameters
    ----------
    name : str
    position : ndarray, shape (3,) [m]
        Elastic-centre position of the mount relative to the body CG, global axes.
    rotation : ndarray, shape (3, 3)
        Columns are the mount's local axes u, v, w in global coordinates (orthonormal, right-handed).
    elements : tuple of 3 Element
        The element along u, v and w.
    """

    name: str
    position: FloatArray
    rotation: FloatArray
    elements: tuple[Element, Element, Element]

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", np.array(self.position, dtype=float).reshape(3))
        object.__setattr__(self, "rotation", np.array(self.rotation, dtype=float).reshape(3, 3))
        if len(self.elements) != 3:
            raise ValueError("a mount has exactly three elements (u, v, w)")

    @property
    def transformation(self) -> FloatArray:
        """T = [I, L], shape (3, 6): mount-point displacement in global axes from q (Eq. 8)."""
        return np.hstack([np.eye(3), skew_L(self.position)])

    @property
    def axis_vectors(self) -> FloatArray:
        """Shape (3, 6): row a is t_a with deflection along local axis a equal to t_a · q (Eqs. 10, 14)."""
        return np.asarray(self.rotation.T @ self.transformation, dtype=float)


@dataclass(frozen=True, eq=False)
class Excitation:
    """External load on the body: a torque about the CG plus a force at a point.

    Parameters
    ----------
    torque : ndarray, shape (3,) [N m]
    force : ndarray, shape (3,) [N]
    point : ndarray, shape (3,) [m]
        Where the force acts, relative to the CG.
    """

    torque: FloatArray = field(default_factory=lambda: np.zeros(3))
    force: FloatArray = field(default_factory=lambda: np.zeros(3))
    point: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        for name in ("torque", "force", "point"):
            object.__setattr__(self, name, np.array(getattr(self, name), dtype=float).reshape(3))

    @property
    def generalized(self) -> FloatArray:
        """f, shape (6,): [F; T + r × F] = [F; T + Lᵀ F] (Eq. 11)."""
        return np.concatenate([self.force, self.torque + skew_L(self.point).T @ self.force])

    @property
    def is_zero(self) -> bool:
        return not np.any(self.generalized)


@dataclass(frozen=True, eq=False)
class System:
    """A rigid body on mounts, with its excitation. Make variants with ``dataclasses.replace``.

    Parameters
    ----------
    body : Body
    mounts : tuple of Mount
    excitation : Excitation
    name : str
    source : str or None
        The file it was loaded from, for messages.
    dofs : tuple of str
        The body dofs kept (default all six); a plane model such as the paper's Fig. 10 keeps
        ``("y", "z", "rx")``. The others are held at zero; results keep six columns with zeros there.
    active_elements : tuple of str
        Elements that are not passive and were allowed with ``allow_active: true``, as ``"MOUNT.AXIS"``;
        every analysis warns (:class:`~mountlab.errors.ActiveElementWarning`) while it is not empty.
    input_files : tuple of str
        Resolved absolute paths of the system file and of every data file it read (tables, fits).
    """

    body: Body
    mounts: tuple[Mount, ...]
    excitation: Excitation = field(default_factory=Excitation)
    name: str = ""
    source: str | None = None
    dofs: tuple[str, ...] = DOF_NAMES
    active_elements: tuple[str, ...] = ()
    input_files: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "mounts", tuple(self.mounts))
        dofs = tuple(self.dofs)
        unknown = [d for d in dofs if d not in DOF_NAMES]
        if unknown or not dofs or len(set(dofs)) != len(dofs):
            raise ValueError(f"dofs must be distinct names among {', '.join(DOF_NAMES)}, got {list(dofs)}")
        object.__setattr__(self, "dofs", tuple(d for d in DOF_NAMES if d in dofs))

    @property
    def dof_indices(self) -> NDArray[np.int_]:
        """Indices (into x, y, z, rx, ry, rz) of the kept dofs."""
        return np.array([DOF_NAMES.index(d) for d in self.dofs], dtype=int)

    @property
    def body_basis(self) -> FloatArray:
        """S, shape (6, n_kept): q = S q_kept (a selection of the identity's columns)."""
        return np.asarray(np.eye(6)[:, self.dof_indices], dtype=float)

    def elements(self) -> list[tuple[Mount, str, Element]]:
        """Every (mount, axis name, element), in mount order then u, v, w."""
        return [(m, a, e) for m in self.mounts for a, e in zip(AXES, m.elements, strict=True)]

    @property
    def n_dof(self) -> int:
        """Number of kept body dofs."""
        return len(self.dofs)
