"""A flexible receiver given by modal data (the vehicle side of a mounting system), and its targets.

A receiver's coordinates are η = [q_rb; η_e]: the six rigid-body coordinates of ``rigid_body`` at its CG
(when given) and one modal coordinate per elastic mode. Its equations are those of modal superposition,

    M_r η̈ + C_r η̇ + K_r η = Nᵀ f,   M_r = diag(M_rb, I), K_r = diag(0, ω_r²), C_r = diag(0, 2 ζ_r ω_r),

with the elastic shapes mass-normalised (φᵀ M φ = 1) and orthogonal to the rigid-body motions (true of the
free-free modes of a finite-element model), so that the mass matrix is block-diagonal. The damping is modal
viscous damping, 2 ζ_r ω_r per mode. A node carries translations only: its displacement in global axes is
u_n = N_n η, N_n = [[I, L(p_n − c)], Φ_nᵀ] (:meth:`ModalReceiver.node_shape`); a mount attached there sees
u_n and nothing of the node's rotation, so it must sit at the node (see :data:`NODE_POSITION_TOLERANCE`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.model.body import Body, skew_L

__all__ = [
    "NODE_POSITION_TOLERANCE",
    "RIGID_LABELS",
    "TARGET_AXES",
    "ModalReceiver",
    "Target",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# A mount attached at a receiver node must sit at the node, within this distance [m] (1 µm): a node has
# no rotation, so an offset would be a lever whose arm the receiver cannot carry.
NODE_POSITION_TOLERANCE = 1.0e-6
# The axes a target may name (global).
TARGET_AXES: tuple[str, ...] = ("x", "y", "z")
# Labels of the rigid-body coordinates of a receiver with ``rigid_body``.
RIGID_LABELS: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")


@dataclass(frozen=True, eq=False)
class ModalReceiver:
    """A flexible receiver from modal data: natural frequencies, modal damping and mass-normalised shapes
    at named nodes, with an optional rigid body that adds its six rigid-body modes.

    Parameters
    ----------
    name : str
    node_names : tuple of str
    node_positions : ndarray, shape (n_nodes, 3) [m]
        In the system's frame (global axes).
    natural_frequencies : ndarray, shape (n_modes,) [rad/s]
        Of the elastic modes, positive.
    damping_ratios : ndarray, shape (n_modes,) [1]
        Modal viscous damping ratio ζ_r of each mode, in [0, 1).
    shapes : ndarray, shape (n_modes, n_nodes, 3) [kg^-0.5]
        Mass-normalised translations of each node in global axes.
    rigid_body : Body or None
        The receiver's mass, inertia and CG (``cg`` in the system's frame): adds the six rigid-body
        coordinates at the CG, so the receiver floats freely unless mounts tie it to the ground.
    """

    name: str
    node_names: tuple[str, ...]
    node_positions: FloatArray
    natural_frequencies: FloatArray
    damping_ratios: FloatArray
    shapes: FloatArray
    rigid_body: Body | None = None

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.node_names)
        object.__setattr__(self, "node_names", names)
        n_nodes = len(names)
        if not n_nodes or len(set(names)) != n_nodes or any(not n or "." in n for n in names):
            raise ValueError(f"receiver {self.name!r}: node names must be distinct, non-empty, without '.'")
        if not self.name or "." in self.name:
            raise ValueError(f"receiver name {self.name!r} must be non-empty and without '.'")
        positions = np.array(self.node_positions, dtype=float).reshape(n_nodes, 3)
        omega = np.array(self.natural_frequencies, dtype=float).reshape(-1)
        zeta = np.array(self.damping_ratios, dtype=float).reshape(omega.size)
        shapes = np.array(self.shapes, dtype=float).reshape(omega.size, n_nodes, 3)
        if omega.size == 0 and self.rigid_body is None:
            raise ValueError(f"receiver {self.name!r} has no modes")
        for what, values in (("node positions", positions), ("frequencies", omega), ("shapes", shapes)):
            if not np.all(np.isfinite(values)):
                raise ValueError(f"receiver {self.name!r}: the {what} are not all finite")
        if np.any(omega <= 0):
            raise ValueError(f"receiver {self.name!r}: natural frequencies must be positive")
        if np.any(~np.isfinite(zeta)) or np.any(zeta < 0) or np.any(zeta >= 1):
            raise ValueError(f"receiver {self.name!r}: damping ratios must be in [0, 1)")
        for key, value in (("node_positions", positions), ("natural_frequencies", omega)):
            value.flags.writeable = False
            object.__setattr__(self, key, value)
        zeta.flags.writeable = False
        shapes.flags.writeable = False
        object.__setattr__(self, "damping_ratios", zeta)
        object.__setattr__(self, "shapes", shapes)

    @property
    def n_nodes(self) -> int:
        return len(self.node_names)

    @property
    def n_modes(self) -> int:
        """Number of elastic modes."""
        return int(self.natural_frequencies.size)

    @property
    def n_rigid(self) -> int:
        """6 with a rigid body, else 0."""
        return 0 if self.rigid_body is None else 6

    @property
    def n_coordinates(self) -> int:
        """Rigid-body coordinates (0 or 6) plus one per elastic mode."""
        return self.n_rigid + self.n_modes

    @property
    def coordinate_labels(self) -> tuple[str, ...]:
        """``"NAME.x"`` … ``"NAME.rz"`` for the rigid coordinates, then ``"NAME.m1"``, ``"NAME.m2"``, …"""
        rigid = RIGID_LABELS if self.rigid_body is not None else ()
        return tuple(f"{self.name}.{d}" for d in rigid) + tuple(
            f"{self.name}.m{r + 1}" for r in range(self.n_modes)
        )

    @property
    def mass_matrix(self) -> FloatArray:
        """M_r = diag(M_rb, I), shape (n_coordinates, n_coordinates) [kg, kg m², 1]."""
        m = np.eye(self.n_coordinates)
        if self.rigid_body is not None:
            m[:6, :6] = self.rigid_body.mass_matrix
        return m

    @property
    def stiffness_matrix(self) -> FloatArray:
        """K_r = diag(0, ω_r²), shape (n_coordinates, n_coordinates) [N/m per kg]."""
        return np.diag(np.concatenate([np.zeros(self.n_rigid), self.natural_frequencies**2]))

    @property
    def damping_matrix(self) -> FloatArray:
        """C_r = diag(0, 2 ζ_r ω_r) (modal viscous damping), shape (n_coordinates, n_coordinates)."""
        return np.diag(
            np.concatenate([np.zeros(self.n_rigid), 2.0 * self.damping_ratios * self.natural_frequencies])
        )

    @property
    def rigid_follow(self) -> FloatArray:
        """R_r, shape (n_coordinates, 6): the receiver's coordinates when it moves rigidly with the ground's
        q_g = [d; θ] at the origin (rigid part at the CG; the elastic modes, orthogonal to rigid motion, stay
        at rest). Only meaningful with a rigid body."""
        out = np.zeros((self.n_coordinates, 6))
        if self.rigid_body is not None:
            out[:3, :3] = np.eye(3)
            out[:3, 3:] = skew_L(self.rigid_body.cg)
            out[3:6, 3:] = np.eye(3)
        return out

    def node_index(self, name: str) -> int:
        """Position of the node called ``name``; ValueError listing the nodes if there is none."""
        if name not in self.node_names:
            raise ValueError(
                f"receiver {self.name!r} has no node {name!r}; its nodes are: {', '.join(self.node_names)}"
            )
        return self.node_names.index(name)

    def node_shape(self, node: str | int) -> FloatArray:
        """N_n, shape (3, n_coordinates): the node's translation in global axes from the receiver's
        coordinates, [I, L(p_n − c)] for the rigid part and Φ_nᵀ for the modes."""
        n = self.node_index(node) if isinstance(node, str) else int(node)
        out = np.zeros((3, self.n_coordinates))
        if self.rigid_body is not None:
            out[:, :3] = np.eye(3)
            out[:, 3:6] = skew_L(self.node_positions[n] - self.rigid_body.cg)
        out[:, self.n_rigid :] = self.shapes[:, n, :].T
        return out

    def dof_shape(self, dofs: Sequence[str]) -> FloatArray:
        """Rows of the node shapes for ``"NODE.AXIS"`` names (AXIS x, y or z), shape (n_dofs, n_coordinates)."""
        rows = []
        for dof in dofs:
            node, _, axis = str(dof).rpartition(".")
            if axis not in TARGET_AXES:
                raise ValueError(f"{dof!r}: name a node dof as NODE.AXIS with AXIS one of x, y, z")
            rows.append(self.node_shape(node)[TARGET_AXES.index(axis)])
        return np.array(rows, dtype=float).reshape(len(rows), self.n_coordinates)

    def receptance(self, omega: ArrayLike, rows: Sequence[str], cols: Sequence[str]) -> ComplexArray:
        """The free receiver's receptance H_ij(ω) between node dofs, by modal synthesis.

        H(ω) = Σ_r φ_ir φ_jr / (ω_r² − ω² + 2j ζ_r ω_r ω) + N_i M_rb⁻¹ N_jᵀ / (−ω²) (the rigid-body part,
        with a rigid body).

        Parameters
        ----------
        omega : array_like, shape (n,) [rad/s]
            Positive where the receiver has a rigid body (its receptance is unbounded at 0).
        rows, cols : sequence of str
            ``"NODE.AXIS"`` (AXIS x, y, z, global): response and excitation dofs.

        Returns
        -------
        ndarray, shape (n, n_rows, n_cols) complex [m/N]
        """
        w = np.atleast_1d(np.asarray(omega, dtype=float))
        if not np.all(np.isfinite(w)) or np.any(w < 0):
            raise ValueError("omega must be finite and non-negative [rad/s]")
        if self.rigid_body is not None and np.any(w == 0):
            raise ValueError(f"receiver {self.name!r} floats freely: its receptance is unbounded at 0 rad/s")
        a, b = self.dof_shape(rows), self.dof_shape(cols)
        nr = self.n_rigid
        wr, zr = self.natural_frequencies, self.damping_ratios
        modal = 1.0 / (wr[None, :] ** 2 - w[:, None] ** 2 + 2j * zr[None, :] * wr[None, :] * w[:, None])
        out = np.einsum("ir,fr,jr->fij", a[:, nr:], modal, b[:, nr:])
        if self.rigid_body is not None:
            rigid = a[:, :6] @ np.linalg.solve(self.rigid_body.mass_matrix, b[:, :6].T)
            out = out - rigid[None] / (w**2)[:, None, None]
        return np.asarray(out, dtype=complex)


@dataclass(frozen=True, eq=False)
class Target:
    """A response point of a receiver: the translation of ``node`` along global ``axis``.

    Parameters
    ----------
    name : str
    receiver : str
    node : str
    axis : {"x", "y", "z"}
    """

    name: str
    receiver: str
    node: str
    axis: str

    def __post_init__(self) -> None:
        if self.axis not in TARGET_AXES:
            raise ValueError(f"target {self.name!r}: axis must be one of x, y, z, got {self.axis!r}")

    @property
    def label(self) -> str:
        """``"RECEIVER.NODE.AXIS"``."""
        return f"{self.receiver}.{self.node}.{self.axis}"
