"""A powertrain on three mounts on a small finite-element 'vehicle' of point masses and springs, written
out here: its modes (scipy.linalg.eigh), the modal and the measured-FRF receivers made from them, and
the coupled response assembled directly from the FE matrices (the independent reference of the FBS and
path tests)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from mountlab.model.body import Body
from mountlab.model.elements import Hysteretic, KelvinVoigt
from mountlab.model.measured_receiver import MeasuredReceiver
from mountlab.model.receiver import ModalReceiver, Target
from mountlab.model.system import Excitation, Mount, System

NODES = ("fl", "fr", "rear", "seat")
POSITIONS = np.array([[0.30, -0.35, -0.10], [0.30, 0.35, -0.10], [-0.35, 0.02, -0.15], [-1.20, 0.40, 0.20]])
NODE_MASS = np.array([8.0, 8.0, 10.0, 25.0])  # [kg]
# Springs between nodes (i, j, [kx, ky, kz] N/m) and from nodes to the ground (the road).
SPRINGS = [
    (0, 1, [2.0e6, 2.6e6, 1.6e6]),
    (0, 2, [1.5e6, 1.2e6, 1.9e6]),
    (1, 2, [1.4e6, 1.8e6, 1.1e6]),
    (2, 3, [8.0e5, 6.0e5, 9.0e5]),
    (0, 3, [5.0e5, 7.0e5, 4.0e5]),
]
GROUND = [(0, [3.0e6, 2.5e6, 3.5e6]), (1, [3.2e6, 2.4e6, 3.3e6]), (2, [2.8e6, 3.1e6, 2.9e6])]
ZETA = 0.02
MOUNT_NODES = ("fl", "fr", "rear")
ATTACHMENT_DOFS = tuple(f"{n}.{a}" for n in MOUNT_NODES for a in "xyz")
TARGETS = (("seat_z", "seat", "z"), ("seat_x", "seat", "x"), ("fl_y", "fl", "y"))


@dataclass(frozen=True)
class FeVehicle:
    mass: np.ndarray
    stiffness: np.ndarray
    damping: np.ndarray
    omega_r: np.ndarray
    shapes: np.ndarray  # (n_modes, n_nodes, 3)


def fe_vehicle() -> FeVehicle:
    n = 3 * len(NODES)
    m = np.diag(np.repeat(NODE_MASS, 3))
    k = np.zeros((n, n))
    for i, j, kk in SPRINGS:
        for a in range(3):
            p, q = 3 * i + a, 3 * j + a
            k[p, p] += kk[a]
            k[q, q] += kk[a]
            k[p, q] -= kk[a]
            k[q, p] -= kk[a]
    for i, kk in GROUND:
        for a in range(3):
            k[3 * i + a, 3 * i + a] += kk[a]
    lam, phi = scipy.linalg.eigh(k, m)  # Φᵀ M Φ = I
    omega_r = np.sqrt(lam)
    c = m @ phi @ np.diag(2.0 * ZETA * omega_r) @ phi.T @ m  # modal damping ζ in every mode
    return FeVehicle(m, k, c, omega_r, phi.T.reshape(n, len(NODES), 3))


def powertrain() -> Body:
    return Body(
        mass=185.0,
        inertia=np.array([[6.0, 0.3, 0.1], [0.3, 7.0, 0.2], [0.1, 0.2, 5.0]]),
        name="powertrain",
    )


def _rotation(angle_deg: float) -> np.ndarray:
    t = np.radians(angle_deg)
    return np.array([[np.cos(t), 0.0, np.sin(t)], [0.0, 1.0, 0.0], [-np.sin(t), 0.0, np.cos(t)]])


def mounts(receiver: str = "vehicle") -> tuple[Mount, ...]:
    kv = KelvinVoigt
    return (
        Mount(
            "front_left",
            POSITIONS[0],
            _rotation(20.0),
            (kv(2.4e5, 150.0), kv(1.8e5, 110.0), kv(4.0e5, 260.0)),
            connects=("powertrain", f"{receiver}.fl"),
        ),
        Mount(
            "front_right",
            POSITIONS[1],
            _rotation(-20.0),
            (kv(2.4e5, 150.0), Hysteretic(1.8e5, 0.12), kv(4.0e5, 260.0)),
            connects=("powertrain", f"{receiver}.fr"),
        ),
        Mount(
            "rear",
            POSITIONS[2],
            np.eye(3),
            (Hysteretic(3.0e5, 0.1), kv(1.2e5, 90.0), kv(1.5e5, 100.0)),
            connects=("powertrain", f"{receiver}.rear"),
        ),
    )


EXCITATION = Excitation(
    torque=np.array([1.0, 0.3, 0.0]), force=np.array([0.0, 0.0, 0.5]), point=np.array([0.1, 0, 0])
)


def targets(receiver: str = "vehicle") -> tuple[Target, ...]:
    return tuple(Target(name, receiver, node, axis) for name, node, axis in TARGETS)


def modal_receiver(fe: FeVehicle) -> ModalReceiver:
    return ModalReceiver(
        name="vehicle",
        node_names=NODES,
        node_positions=POSITIONS,
        natural_frequencies=fe.omega_r,
        damping_ratios=np.full(fe.omega_r.size, ZETA),
        shapes=fe.shapes,
    )


def modal_system(fe: FeVehicle) -> System:
    return System(
        body=powertrain(),
        mounts=mounts(),
        excitation=EXCITATION,
        receivers=(modal_receiver(fe),),
        targets=targets(),
    )


def synthesised_pairs() -> tuple[list[str], list[str]]:
    """The measured pairs: the attachment block's upper triangle (one direction only) and each target per
    force at each attachment."""
    rows, cols = [], []
    for a, i in enumerate(ATTACHMENT_DOFS):
        for j in ATTACHMENT_DOFS[a:]:
            rows.append(i)
            cols.append(j)
    for _, node, axis in TARGETS:
        for j in ATTACHMENT_DOFS:
            if f"{node}.{axis}" in ATTACHMENT_DOFS:
                continue  # a target at an attachment: its pairs are in the block already
            rows.append(f"{node}.{axis}")
            cols.append(j)
    return rows, cols


def measured_receiver(
    fe: FeVehicle, f_hz: np.ndarray, noise: np.ndarray | None = None
) -> tuple[MeasuredReceiver, np.ndarray]:
    """The receiver from the modal receiver's synthesised receptances on ``f_hz`` (times 1 + noise per
    pair and frequency when given); also returns the clean data (n_f, n_pairs)."""
    modal = modal_receiver(fe)
    rows, cols = synthesised_pairs()
    omega = 2 * np.pi * f_hz
    clean = np.stack(
        [modal.receptance(omega, [r], [c])[:, 0, 0] for r, c in zip(rows, cols, strict=True)], axis=1
    )
    data = clean if noise is None else clean * (1.0 + noise)
    return (
        MeasuredReceiver(
            name="vehicle",
            node_names=NODES,
            node_positions=POSITIONS,
            f_hz=f_hz,
            responses=tuple(rows),
            references=tuple(cols),
            data=data,
        ),
        clean,
    )


def measured_system(receiver: MeasuredReceiver) -> System:
    return System(
        body=powertrain(),
        mounts=mounts(),
        excitation=EXCITATION,
        measured_receivers=(receiver,),
        targets=targets(),
    )


def direct_coupled(
    fe: FeVehicle, f_hz: np.ndarray, element_scale: dict[tuple[int, int], float] | None = None
):
    """The coupled response assembled directly: u = [q (6); x (12 FE dofs)], Z = −ω² M + jω C + K +
    Σ K_j t_j t_jᵀ with t_j = [e_jᵀ [I, L(p)] ; −e_jᵀ at the node]. Returns (q, x, element forces on
    the receiver along their axes (n_f, 9))."""
    from mountlab.model.body import skew_L

    body = powertrain()
    omega = 2 * np.pi * f_hz
    n = 6 + 3 * len(NODES)
    m = np.zeros((n, n))
    m[:6, :6] = body.mass_matrix
    m[6:, 6:] = fe.mass
    c = np.zeros((n, n))
    c[6:, 6:] = fe.damping
    k = np.zeros((n, n))
    k[6:, 6:] = fe.stiffness
    z = -(omega**2)[:, None, None] * m + 1j * omega[:, None, None] * c + k
    ts, ks = [], []
    for mi, mount in enumerate(mounts()):
        node = NODES.index(mount.connects[1].split(".")[1])
        lever = np.hstack([np.eye(3), skew_L(mount.position)])
        for a in range(3):
            e = mount.rotation[:, a]
            t = np.zeros(n)
            t[:6] = e @ lever
            t[6 + 3 * node : 9 + 3 * node] = -e
            kj = mount.elements[a].dynamic_stiffness(omega) * (element_scale or {}).get((mi, a), 1.0)
            z += kj[:, None, None] * np.outer(t, t)[None]
            ts.append(t)
            ks.append(kj)
    f = np.zeros(n)
    f[:6] = EXCITATION.generalized
    u = np.linalg.solve(z, np.broadcast_to(f, (omega.size, n))[..., None])[..., 0]
    forces = np.stack([ks[j] * (u @ ts[j]) for j in range(len(ts))], axis=1)  # K δ on the receiver
    return u[:, :6], u[:, 6:].reshape(omega.size, len(NODES), 3), forces


def target_values(x: np.ndarray) -> np.ndarray:
    """The targets (n_f, n_targets) from the FE node displacements."""
    return np.stack([x[:, NODES.index(node), "xyz".index(axis)] for _, node, axis in TARGETS], axis=1)
