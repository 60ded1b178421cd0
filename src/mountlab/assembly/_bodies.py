"""The geometry of a set of bodies: coordinates, the mass matrix and every element's axis vector.

q = [q_1; …; q_n] with q_i = [x, y, z, θx, θy, θz] of body i at its CG (6 per body, :attr:`System.bodies`
order). A mount between bodies A and B at position p acts on the relative displacement of the two bodies'
points at p, δ = Eᵀ(u_A − u_B) with u_i = [I, L(p − c_i)] q_i (Eq. 8); its element along axis a has the
axis vector t_a with t_a · q = δ_a: Eᵀ T(p − c_A) in A's block, −Eᵀ T(p − c_B) in B's (none for the
ground). The force −E K δ on A and +E K δ on B is then −t K tᵀ q in the assembled equations, the same
sum D(ω) = Σ K_j(jω) t_j t_jᵀ as for a single body, so every element kind and every internal coordinate
works between two bodies unchanged. For one body this is exactly Mount.axis_vectors.

:func:`assemble` builds this once per system (cached by identity; systems are frozen).
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mountlab.model.body import skew_L
from mountlab.model.system import DOF_NAMES, System

__all__ = ["Assembly", "assemble", "body_blocks", "dof_labels", "load_vector"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class Assembly:
    """The assembled geometry of one system.

    Attributes
    ----------
    n_bodies : int
    body_names : tuple of str
    mass : ndarray, shape (6 n_bodies, 6 n_bodies)
        Block-diagonal M [kg, kg m²].
    vectors : ndarray, shape (n_elements, 6 n_bodies)
        Row j maps q to the deflection of element j along its axis.
    connections : tuple of (int, int or None)
        The bodies (A, B) of each mount; B None for the ground.
    rigid_follow : ndarray, shape (6 n_bodies, 6)
        R: every body's coordinates when the whole set moves rigidly with q_g = [d; θ] at the origin
        (body i: [I, L(c_i); 0, I] q_g); it strains no element (t_j R is the ground-side map of element j).
    """

    n_bodies: int
    body_names: tuple[str, ...]
    mass: FloatArray
    vectors: FloatArray
    connections: tuple[tuple[int, int | None], ...]
    rigid_follow: FloatArray

    @property
    def n_coordinates(self) -> int:
        return 6 * self.n_bodies

    def block(self, body: int) -> slice:
        """The slice of q holding body ``body``'s six coordinates."""
        return slice(6 * body, 6 * body + 6)


_CACHE: weakref.WeakKeyDictionary[System, Assembly] = weakref.WeakKeyDictionary()


def assemble(system: System) -> Assembly:
    """The system's :class:`Assembly`, built on first use and reused."""
    found = _CACHE.get(system)
    if found is None:
        found = _build(system)
        _CACHE[system] = found
    return found


def _build(system: System) -> Assembly:
    bodies = system.bodies
    n = len(bodies)
    mass = np.zeros((6 * n, 6 * n))
    for i, body in enumerate(bodies):
        mass[6 * i : 6 * i + 6, 6 * i : 6 * i + 6] = body.mass_matrix
    rows = []
    connections = []
    for mount in system.mounts:
        a, b = system.mount_bodies(mount)
        connections.append((a, b))
        block = np.zeros((3, 6 * n))
        block[:, 6 * a : 6 * a + 6] = _lever(mount.rotation, mount.position - bodies[a].cg, bodies[a].axes)
        if b is not None:
            held = mount.position if mount.position_second is None else mount.position_second
            block[:, 6 * b : 6 * b + 6] = -_lever(mount.rotation, held - bodies[b].cg, bodies[b].axes)
        rows.append(block)
    vectors = np.vstack(rows) if rows else np.zeros((0, 6 * n))
    follow = np.zeros((6 * n, 6))
    for i, body in enumerate(bodies):
        follow[6 * i : 6 * i + 3, :3] = np.eye(3)
        follow[6 * i : 6 * i + 3, 3:] = skew_L(body.cg)
        follow[6 * i + 3 : 6 * i + 6, 3:] = body.axes.T  # rotation coordinates about the body's axes
    return Assembly(
        n_bodies=n,
        body_names=system.body_names,
        mass=mass,
        vectors=vectors,
        connections=tuple(connections),
        rigid_follow=follow,
    )


def _lever(rotation: FloatArray, r: FloatArray, axes: FloatArray) -> FloatArray:
    """Eᵀ [I, L(r) A], shape (3, 6): deflections along the mount's axes from one body's q (Eqs. 10, 14);
    A (the body's rotation axes, identity but for a torque rod) turns its rotation coordinates global."""
    return np.asarray(rotation.T @ np.hstack([np.eye(3), skew_L(r) @ axes]), dtype=float)


def dof_labels(system: System) -> tuple[str, ...]:
    """``"BODY.DOF"`` for every coordinate of q (6 per body), e.g. ``"subframe.rz"``."""
    return tuple(f"{name}.{dof}" for name in system.body_names for dof in DOF_NAMES)


def load_vector(system: System) -> FloatArray:
    """f, shape (6 n_bodies,): the excitation's generalised load [F; T + r × F] (Eq. 11) in the block of
    the loaded body (``excitation.body``, default the first)."""
    out = np.zeros(6 * system.n_bodies)
    i = system.body_index(system.excitation.body)
    out[6 * i : 6 * i + 6] = system.excitation.generalized
    return out


def body_blocks(values: NDArray[np.generic], n_bodies: int) -> NDArray[np.generic]:
    """``values`` with a last axis of 6 n_bodies coordinates as (..., n_bodies, 6)."""
    return values.reshape(*values.shape[:-1], n_bodies, 6)
