"""The mounting system cut free from its receivers: the source subsystem of frequency-based substructuring.

Coordinates u_s = [q; x]: the rigid bodies' kept coordinates q (6 per body at its CG, as in
:mod:`mountlab.assembly._bodies`) and, for every receiver node a mount attaches to, that mount end's
translation x_n in global axes (3 per node, massless). A mount between body A and node n acts on
δ = Eᵀ(u_A − x_n): its row is Eᵀ [I, L(p − c_A) A_A] in A's block and −Eᵀ in the node's, so the source's
dynamic stiffness is Z_s(ω) = −ω² M + Σ_j K_j(jω) t_j t_jᵀ with M zero on the node coordinates.

Z_s is invertible at ω > 0 when every node direction is held by some element with K ≠ 0 (the massless
node is then a finite spring end); :func:`source_assembly` refuses a node whose attached elements leave
a direction without stiffness. The receivers (modal or measured) are coupled to it by LM-FBS in
:mod:`mountlab.analysis._receiver_fbs`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.assembly._bodies import _lever
from mountlab.errors import InputError, SourceLocation
from mountlab.model.system import AXES, DOF_NAMES, System

__all__ = ["NODE_STIFFNESS_RATIO", "SourceAssembly", "source_assembly"]

FloatArray = NDArray[np.float64]

# A node direction counts as held when the smallest eigenvalue of Σ k_ref d dᵀ over its elements is at
# least this fraction of the largest (a zero-stiffness axis is exactly 0; 1e-12 leaves rounding out).
NODE_STIFFNESS_RATIO = 1.0e-12
RECEIVER_KINDS = ("receiver", "measured")


@dataclass(frozen=True, eq=False)
class SourceAssembly:
    """The source subsystem of a system with receivers.

    Attributes
    ----------
    n_body_coordinates : int
        6 per body.
    nodes : tuple of (str, str)
        (receiver name, node name) of each attached node, in order of first use by a mount.
    receivers : tuple of object
        The receiver (modal or measured) of each entry of ``nodes``.
    kept : ndarray of int
        Indices into u_s = [q (6 n_bodies); x (3 n_nodes)] of the coordinates solved for: the kept body
        dofs and every node coordinate.
    mass : ndarray, shape (n_s, n_s)
        M on u_s (zero on the node coordinates).
    vectors : ndarray, shape (n_elements, n_s)
        Row j maps u_s to element j's deflection along its axis.
    receiver_element : ndarray of int, shape (n_elements,)
        The node (index into ``nodes``) element j is attached to, or −1 (a mount between bodies or to
        the ground).
    receiver_sign : ndarray, shape (n_elements,)
        +1 when the node is the mount's second side (the element force K δ acts on the receiver), −1
        when it is the first side (−K δ does); 0 for the others.
    directions : ndarray, shape (n_elements, 3)
        Each element's unit axis in global axes.
    """

    n_body_coordinates: int
    nodes: tuple[tuple[str, str], ...]
    receivers: tuple[Any, ...]
    kept: NDArray[np.int_]
    mass: FloatArray
    vectors: FloatArray
    receiver_element: NDArray[np.int_]
    receiver_sign: FloatArray
    directions: FloatArray

    @property
    def n_coordinates(self) -> int:
        return self.n_body_coordinates + 3 * len(self.nodes)

    def node_coordinates(self) -> NDArray[np.int_]:
        """Indices into u_s of the node coordinates (x, y, z of each node, node after node)."""
        return np.arange(self.n_body_coordinates, self.n_coordinates)


def _receiver_of(system: System, kind: str, index: int) -> Any:
    return system.receivers[index] if kind == "receiver" else system.measured_receivers[index]


def source_assembly(system: System) -> SourceAssembly:
    """The source subsystem of ``system`` (see the module notes).

    Raises
    ------
    InputError
        A receiver node's attached elements leave a direction without stiffness (the source's
        receptance there would be unbounded), or no mount attaches to a receiver.
    """
    bodies = system.bodies
    nb = 6 * len(bodies)
    nodes: list[tuple[str, str]] = []
    owners: list[Any] = []
    sides = [system.mount_sides(m) for m in system.mounts]
    for pair in sides:
        for side in pair:
            if side.kind in RECEIVER_KINDS:
                receiver = _receiver_of(system, side.kind, side.index)
                key = (receiver.name, receiver.node_names[side.node])
                if key not in nodes:
                    nodes.append(key)
                    owners.append(receiver)
    if not nodes:
        raise InputError(
            "no mount attaches to a receiver node; connect one with 'connects: [BODY, RECEIVER.NODE]'",
            SourceLocation(system.source, None, "mounts"),
        )
    n_s = nb + 3 * len(nodes)
    mass = np.zeros((n_s, n_s))
    for i, body in enumerate(bodies):
        mass[6 * i : 6 * i + 6, 6 * i : 6 * i + 6] = body.mass_matrix
    rows, node_of, sign_of = [], [], []
    for mount, pair in zip(system.mounts, sides, strict=True):
        row = np.zeros((3, n_s))
        node, sign = -1, 0.0
        for s, side in zip((1.0, -1.0), pair, strict=True):
            if side.kind == "body":
                body = bodies[side.index]
                row[:, 6 * side.index : 6 * side.index + 6] = s * _lever(
                    mount.rotation, mount.position - body.cg, body.axes
                )
            elif side.kind in RECEIVER_KINDS:
                receiver = _receiver_of(system, side.kind, side.index)
                node = nodes.index((receiver.name, receiver.node_names[side.node]))
                row[:, nb + 3 * node : nb + 3 * node + 3] = s * mount.rotation.T
                sign = -s  # the element force K δ acts on the second side (+), −K δ on the first
        rows.append(row)
        node_of += [node] * 3
        sign_of += [sign] * 3
    vectors = np.vstack(rows)
    kept = [DOF_NAMES.index(d) for d in system.dofs]
    for i, body in enumerate(system.other_bodies, start=1):
        kept += [6 * i + DOF_NAMES.index(d) for d in body.dofs]
    out = SourceAssembly(
        n_body_coordinates=nb,
        nodes=tuple(nodes),
        receivers=tuple(owners),
        kept=np.array(kept + list(range(nb, n_s)), dtype=int),
        mass=mass,
        vectors=vectors,
        receiver_element=np.array(node_of, dtype=int),
        receiver_sign=np.array(sign_of, dtype=float),
        directions=np.vstack([m.rotation.T for m in system.mounts]),
    )
    _check_nodes_held(system, out)
    return out


def _check_nodes_held(system: System, source: SourceAssembly) -> None:
    k_ref = np.array([element.reference_stiffness() for _, _, element in system.elements()], dtype=float)
    labels = [f"{m.name}.{a}" for m in system.mounts for a in AXES]
    for n, (receiver, node) in enumerate(source.nodes):
        at = np.flatnonzero(source.receiver_element == n)
        d = source.directions[at]
        k = d.T @ (np.abs(k_ref[at])[:, None] * d)
        eig = np.linalg.eigvalsh(0.5 * (k + k.T))
        if eig[-1] <= 0 or eig[0] < NODE_STIFFNESS_RATIO * eig[-1]:
            zero = [labels[j] for j in at if k_ref[j] == 0]
            raise InputError(
                f"the mounts at {receiver}.{node} ({', '.join(dict.fromkeys(labels[j].split('.')[0] for j in at))}) "
                "leave a direction of the node without stiffness"
                + (f" ({', '.join(zero)} have zero stiffness)" if zero else "")
                + "; coupling by FBS needs the mounting system's receptance at the node to be finite: give "
                "every direction at the node a nonzero stiffness",
                SourceLocation(system.source, None, "mounts"),
            )
