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

from mountlab.errors import MethodError
from mountlab.model.body import skew_L
from mountlab.model.system import DOF_NAMES, Mount, Side, System

__all__ = ["Assembly", "assemble", "body_blocks", "dof_labels", "load_vector", "target_map"]

FloatArray = NDArray[np.float64]

# What every analysis but Method I and paths says of a system with a measured receiver.
MEASURED_ONLY = (
    "a receiver given by measured FRFs couples by frequency-based substructuring, in Method I only: use "
    "frf with --method direct, or paths; modes, static and time responses and the modal methods need a "
    "modal receiver (bodies entry with 'modal:')"
)


@dataclass(frozen=True, eq=False)
class Assembly:
    """The assembled geometry of one system.

    Attributes
    ----------
    n_bodies : int
    body_names : tuple of str
    mass : ndarray, shape (n_q, n_q)
        Block-diagonal M [kg, kg m²]: 6 per body, then each receiver's diag(M_rb, I); n_q =
        :attr:`System.n_coordinates` (6 n_bodies without receivers).
    vectors : ndarray, shape (n_elements, n_q)
        Row j maps q to the deflection of element j along its axis.
    connections : tuple of (int, int or None)
        The bodies (A, B) of each mount; None for the ground or a receiver node (see ``vectors``).
    rigid_follow : ndarray, shape (n_q, 6)
        R: every body's coordinates when the whole set moves rigidly with q_g = [d; θ] at the origin
        (body i: [I, L(c_i); 0, I] q_g); it strains no element (t_j R is the ground-side map of element j).
    structural_stiffness, structural_damping : ndarray, shape (n_q, n_q)
        The receivers' own K_r = diag(0, ω_r²) and modal viscous C_r = diag(0, 2 ζ_r ω_r) in their
        blocks (zero without receivers): constant matrices every method adds to the mounts' ones.
    """

    n_bodies: int
    body_names: tuple[str, ...]
    mass: FloatArray
    vectors: FloatArray
    connections: tuple[tuple[int | None, int | None], ...]
    rigid_follow: FloatArray
    structural_stiffness: FloatArray
    structural_damping: FloatArray

    @property
    def n_coordinates(self) -> int:
        return int(self.mass.shape[0])

    def block(self, body: int) -> slice:
        """The slice of q holding body ``body``'s six coordinates."""
        return slice(6 * body, 6 * body + 6)


_CACHE: weakref.WeakKeyDictionary[System, Assembly] = weakref.WeakKeyDictionary()


def assemble(system: System) -> Assembly:
    """The system's :class:`Assembly`, built on first use and reused.

    Raises
    ------
    MethodError
        The system has a measured receiver (FRFs, no coordinates): it couples by FBS only
        (:mod:`mountlab.assembly._source`), in Method I and path analysis.
    """
    if system.measured_receivers:
        raise MethodError(MEASURED_ONLY)
    found = _CACHE.get(system)
    if found is None:
        found = _build(system)
        _CACHE[system] = found
    return found


def _side_map(system: System, side: Side, mount: Mount, second: bool) -> tuple[slice, FloatArray] | None:
    """Where in q one side of a mount sits and the map (3, block size) from that block to the deflections
    along the mount's axes: Eᵀ [I, L(p − c) A] for a body, Eᵀ N_n for a receiver node; None: the ground.
    The second side of a mount posed at an operating point is held at ``mount.position_second``."""
    if side.kind == "body":
        body = system.bodies[side.index]
        held = mount.position if not second or mount.position_second is None else mount.position_second
        return slice(6 * side.index, 6 * side.index + 6), _lever(mount.rotation, held - body.cg, body.axes)
    if side.kind == "receiver":
        receiver = system.receivers[side.index]
        start = system.receiver_offsets[side.index]
        return slice(start, start + receiver.n_coordinates), mount.rotation.T @ receiver.node_shape(side.node)
    return None


def _build(system: System) -> Assembly:
    bodies = system.bodies
    n = len(bodies)
    n_q = system.n_coordinates
    mass = np.zeros((n_q, n_q))
    stiffness = np.zeros((n_q, n_q))
    damping = np.zeros((n_q, n_q))
    for i, body in enumerate(bodies):
        mass[6 * i : 6 * i + 6, 6 * i : 6 * i + 6] = body.mass_matrix
    follow = np.zeros((n_q, 6))
    for i, body in enumerate(bodies):
        follow[6 * i : 6 * i + 3, :3] = np.eye(3)
        follow[6 * i : 6 * i + 3, 3:] = skew_L(body.cg)
        follow[6 * i + 3 : 6 * i + 6, 3:] = body.axes.T  # rotation coordinates about the body's axes
    for receiver, start in zip(system.receivers, system.receiver_offsets, strict=True):
        block = slice(start, start + receiver.n_coordinates)
        mass[block, block] = receiver.mass_matrix
        stiffness[block, block] = receiver.stiffness_matrix
        damping[block, block] = receiver.damping_matrix
        follow[block] = receiver.rigid_follow
    rows = []
    connections: list[tuple[int | None, int | None]] = []
    for mount in system.mounts:
        sides = system.mount_sides(mount)
        a, b = (s.index if s.kind == "body" else None for s in sides)
        connections.append((a, b))
        row = np.zeros((3, n_q))
        for sign, side, second in zip((1.0, -1.0), sides, (False, True), strict=True):
            placed = _side_map(system, side, mount, second)
            if placed is not None:
                row[:, placed[0]] = sign * placed[1]
        rows.append(row)
    vectors = np.vstack(rows) if rows else np.zeros((0, n_q))
    return Assembly(
        n_bodies=n,
        body_names=system.body_names,
        mass=mass,
        vectors=vectors,
        connections=tuple(connections),
        rigid_follow=follow,
        structural_stiffness=stiffness,
        structural_damping=damping,
    )


def _lever(rotation: FloatArray, r: FloatArray, axes: FloatArray) -> FloatArray:
    """Eᵀ [I, L(r) A], shape (3, 6): deflections along the mount's axes from one body's q (Eqs. 10, 14);
    A (the body's rotation axes, identity but for a torque rod) turns its rotation coordinates global."""
    return np.asarray(rotation.T @ np.hstack([np.eye(3), skew_L(r) @ axes]), dtype=float)


def dof_labels(system: System) -> tuple[str, ...]:
    """``"BODY.DOF"`` for every coordinate of q (6 per body), e.g. ``"subframe.rz"``, then each receiver's
    (``"vehicle.m1"``, …; see :attr:`ModalReceiver.coordinate_labels`)."""
    bodies = tuple(f"{name}.{dof}" for name in system.body_names for dof in DOF_NAMES)
    return bodies + tuple(label for r in system.receivers for label in r.coordinate_labels)


def target_map(system: System) -> FloatArray:
    """G, shape (n_targets, n_q): row k maps q to target k's displacement (a receiver node's translation
    along a global axis) [m]."""
    out = np.zeros((len(system.targets), system.n_coordinates))
    for k, target in enumerate(system.targets):
        r = system.receiver_index(target.receiver)
        receiver, start = system.receivers[r], system.receiver_offsets[r]
        out[k, start : start + receiver.n_coordinates] = receiver.dof_shape([f"{target.node}.{target.axis}"])[
            0
        ]
    return out


def load_vector(system: System) -> FloatArray:
    """f, shape (n_q,): the excitation's generalised load [F; T + r × F] (Eq. 11) in the block of the
    loaded body (``excitation.body``, default the first)."""
    out = np.zeros(system.n_coordinates)
    i = system.body_index(system.excitation.body)
    out[6 * i : 6 * i + 6] = system.excitation.generalized
    return out


def body_blocks(values: NDArray[np.generic], n_bodies: int) -> NDArray[np.generic]:
    """``values`` with a last axis of q's coordinates as (..., n_bodies, 6): the bodies' part (a receiver's
    coordinates, which follow the bodies', are left out)."""
    return values[..., : 6 * n_bodies].reshape(*values.shape[:-1], n_bodies, 6)
