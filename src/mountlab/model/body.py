"""The rigid body: mass and inertia tensor about its centre of gravity."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

__all__ = ["Body", "orientation_angles", "rotation_xyz", "skew_L"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Body:
    """A rigid body with coordinates q = [x, y, z, θx, θy, θz] at its CG (paper notes, item 1).

    Parameters
    ----------
    mass : float [kg]
    inertia : ndarray, shape (3, 3) [kg m^2]
        Inertia tensor about the CG in global axes, as it enters M (Eq. 20d-f): off-diagonal entries are the
        tensor components, i.e. minus the products of inertia ∫xy dm.
    name : str
        The body's name in a system of several bodies (default ``"body"``); ``"ground"`` is reserved.
    cg : ndarray, shape (3,) [m]
        The CG in the system's frame, the frame of the mount positions (default the origin: a single body's
        mount positions are CG-relative; a file of several bodies puts the origin at the first body's CG).
    axes : ndarray, shape (3, 3)
        Columns: the axes of the body's rotation coordinates θx, θy, θz in global coordinates (default the
        global axes); ``inertia`` is then about these axes. A torque rod uses its own (u, v, w).
    dofs : tuple of str
        The body's kept coordinates (default all six); the first body's are the system's ``dofs``.
    """

    mass: float
    inertia: FloatArray
    name: str = "body"
    cg: FloatArray = field(default_factory=lambda: np.zeros(3))
    axes: FloatArray = field(default_factory=lambda: np.eye(3))
    dofs: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")

    def __post_init__(self) -> None:
        object.__setattr__(self, "inertia", np.array(self.inertia, dtype=float).reshape(3, 3))
        object.__setattr__(self, "cg", np.array(self.cg, dtype=float).reshape(3))
        object.__setattr__(self, "axes", np.array(self.axes, dtype=float).reshape(3, 3))
        names = ("x", "y", "z", "rx", "ry", "rz")
        dofs = tuple(self.dofs)
        if not dofs or len(set(dofs)) != len(dofs) or any(d not in names for d in dofs):
            raise ValueError(f"body {self.name!r}: dofs must be distinct names among {', '.join(names)}")
        object.__setattr__(self, "dofs", tuple(d for d in names if d in dofs))

    @property
    def mass_matrix(self) -> FloatArray:
        """M, shape (6, 6) [kg, kg m^2]."""
        m = np.zeros((6, 6))
        m[:3, :3] = self.mass * np.eye(3)
        m[3:, 3:] = self.inertia
        return m


def skew_L(r: FloatArray) -> FloatArray:
    """L of Eq. 9: mount-point displacement q_m = q_t + θ × r = [I, L] q (paper notes, item 2)."""
    rx, ry, rz = (float(v) for v in r)
    return np.array([[0.0, rz, -ry], [-rz, 0.0, rx], [ry, -rx, 0.0]])


def rotation_xyz(angles_rad: FloatArray) -> FloatArray:
    """R = Rz · Ry · Rx for rotations about global X, then Y, then Z (paper notes, item 3)."""
    ax, ay, az = (float(v) for v in angles_rad)
    cx, sx, cy, sy, cz, sz = np.cos(ax), np.sin(ax), np.cos(ay), np.sin(ay), np.cos(az), np.sin(az)
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return np.asarray(rz @ ry @ rx, dtype=float)


def orientation_angles(rotation: FloatArray) -> FloatArray:
    """Angles [a, b, c] [rad] about global X, Y, Z with ``rotation_xyz([a, b, c]) == rotation``.

    Inverts R = Rz(c) Ry(b) Rx(a) (paper notes, item 3) with b in [-π/2, π/2]. At gimbal lock
    (|b| = π/2) c is set to 0 and a carries the remaining rotation.
    """
    r = np.asarray(rotation, dtype=float).reshape(3, 3)
    b = float(np.arctan2(-r[2, 0], np.hypot(r[0, 0], r[1, 0])))
    if np.hypot(r[0, 0], r[1, 0]) > 1e-12:
        a = float(np.arctan2(r[2, 1], r[2, 2]))
        c = float(np.arctan2(r[1, 0], r[0, 0]))
    else:
        # R = Ry(±π/2) Rx(a) with c = 0: row 1 is [0, cos a, -sin a].
        a = float(np.arctan2(-r[1, 2], r[1, 1]))
        c = 0.0
    return np.array([a, b, c])
