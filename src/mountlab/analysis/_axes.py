"""Geometry of the mount stiffness: torque roll axis, elastic centre and principal elastic axes (Sec. 8).

Coordinates q = [x, y, z, θx, θy, θz] at the CG (paper notes item 1); x is the crankshaft (roll) axis.
For a system that keeps only some dofs (``System.dofs``) every quantity is computed in the kept subspace
and reported with zeros in the dropped dofs.

Change of reference point (used by :func:`elastic_centre`). A point P at p from the CG moves by
t_P = t + θ × p = t − [p]× θ, so q_P = Γ q with Γ = [[I, −[p]×], [0, I]]. The strain energy
½ qᵀ K q = ½ q_Pᵀ K_P q_P gives K_P = Γ⁻ᵀ K Γ⁻¹ with Γ⁻¹ = [[I, [p]×], [0, I]]:

    K_P,tt = K_tt,   K_P,tr = K_tr + K_tt [p]×,   K_P,rr = K_rr + [p]×ᵀ K_tr + K_rt [p]× + [p]×ᵀ K_tt [p]×.

The elastic centre is the p at which K_P,tr vanishes. It exists only when −K_tt⁻¹ K_tr is skew-symmetric;
in general the least-squares point minimising ‖K_P,tr‖_F (linear in p) is reported with its coupling.
The rotational compliance C_rr = (K_rr − K_rt K_tt⁻¹ K_tr)⁻¹ does not depend on p; its eigenvectors are the
principal elastic axes (a moment about one produces a rotation about the same axis).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._blocked import body_system
from mountlab.analysis._common import dof_dict, refuse_geometric
from mountlab.analysis._finite import checked
from mountlab.assembly import mass_matrix, stiffness_matrix
from mountlab.errors import InputError, UnrestrainedError
from mountlab.model.system import System

__all__ = ["EXACT_CENTRE_TOLERANCE", "ElasticCentre", "TorqueRollAxis", "elastic_centre", "torque_roll_axis"]

FloatArray = NDArray[np.float64]

# A dimensionless coupling ‖K_P,tr‖ / sqrt(‖K_tt‖ ‖K_P,rr‖) at most this makes the elastic centre exact
# (a stiffness assembled in double precision leaves about 1e-15; 1e-9 allows for ill-conditioned layouts).
EXACT_CENTRE_TOLERANCE = 1e-9

_TRANSLATIONS = np.arange(3)
_ROTATIONS = np.arange(3, 6)


# Torque roll axis
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class TorqueRollAxis:
    """Torque roll axis (TRA): the rotation a torque starts from rest, q̇(0+) ∝ M⁻¹[0; T] (Eq. 45).

    Attributes
    ----------
    torque : ndarray, shape (3,) [N m]
        The torque that defines the axis.
    vector : ndarray, shape (6,)
        M⁻¹[0; T] in the kept dofs, scaled to a unit rotational part (zeros in dropped dofs). With the
        coordinates at the CG the translational part is zero: the TRA passes through the CG.
    direction : ndarray, shape (3,)
        Unit direction of the axis (rotational part of ``vector``).
    principal_moments : ndarray, shape (3,) [kg m^2]
        Principal moments of inertia, ascending.
    principal_axes : ndarray, shape (3, 3)
        Column j is the principal inertia axis of ``principal_moments[j]`` (largest component positive).
    angles_to_principal_axes : ndarray, shape (3,) [rad]
        Acute angle between the TRA and each principal inertia axis.
    angle_to_x : float [rad]
        Acute angle between the TRA and the crankshaft axis x.
    """

    torque: FloatArray
    vector: FloatArray
    direction: FloatArray
    principal_moments: FloatArray
    principal_axes: FloatArray
    angles_to_principal_axes: FloatArray
    angle_to_x: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "torque_n_m": self.torque.tolist(),
            "vector": dof_dict(self.vector),
            "direction": self.direction.tolist(),
            "principal_moments_kg_m2": self.principal_moments.tolist(),
            "principal_axes": self.principal_axes.T.tolist(),
            "angles_to_principal_axes_rad": self.angles_to_principal_axes.tolist(),
            "angle_to_x_rad": self.angle_to_x,
        }


def _acute_angle(a: FloatArray, b: FloatArray) -> float:
    """Angle between two lines (no sense) with directions a and b [rad], in [0, π/2]."""
    cos = abs(float(a @ b)) / (float(np.linalg.norm(a)) * float(np.linalg.norm(b)))
    return float(np.arccos(min(cos, 1.0)))


def _positive_largest(vectors: FloatArray) -> FloatArray:
    idx = np.argmax(np.abs(vectors), axis=0)
    return np.asarray(vectors * np.sign(vectors[idx, np.arange(vectors.shape[1])]), dtype=float)


def _system_torque(system: System, torque: ArrayLike | None) -> FloatArray:
    t = system.excitation.torque if torque is None else np.asarray(torque, dtype=float).reshape(3)
    if not np.any(t):
        raise InputError(
            "the torque roll axis needs a torque: add 'excitation: {torque: [1 N*m, 0 N*m, 0 N*m]}' to the "
            "system file, or pass torque="
        )
    return np.asarray(t, dtype=float)


def _tra_vector(system: System, torque: FloatArray) -> FloatArray:
    keep = system.dof_indices
    m = mass_matrix(system)
    load = np.concatenate([np.zeros(3), torque])
    d = np.zeros(6)
    d[keep] = np.linalg.solve(m[np.ix_(keep, keep)], load[keep])
    norm = float(np.linalg.norm(d[3:]))
    if norm == 0.0:
        raise InputError(
            f"the torque {torque.tolist()} N m has no component in the kept rotations "
            f"({', '.join(d for d in system.dofs if d.startswith('r')) or 'none'}), so it starts no rotation"
        )
    return np.asarray(d / norm, dtype=float)


@checked("torque roll axis")
def torque_roll_axis(
    system: System, torque: ArrayLike | None = None, *, body: str | None = None
) -> TorqueRollAxis:
    """Torque roll axis of a system, or of one of its bodies.

    Parameters
    ----------
    system : System
    torque : array_like, shape (3,) [N m], optional
        Defaults to the system's excitation torque (whichever body it loads).
    body : str, optional
        For several bodies: the body (default the first). Its TRA is a property of its own inertia,
        M_i⁻¹[0; T], through its CG (see :func:`~mountlab.analysis._blocked.blocked_system`).

    Raises
    ------
    InputError
        No torque, none in the kept rotational dofs, an unknown body or a torque rod.
    """
    system = body_system(system, body)
    t = _system_torque(system, torque)
    vector = _tra_vector(system, t)
    direction = vector[3:].copy()
    moments, axes = np.linalg.eigh(system.body.inertia)
    axes = _positive_largest(axes)
    return TorqueRollAxis(
        torque=t,
        vector=vector,
        direction=direction,
        principal_moments=np.asarray(moments, dtype=float),
        principal_axes=axes,
        angles_to_principal_axes=np.array([_acute_angle(direction, axes[:, j]) for j in range(3)]),
        angle_to_x=_acute_angle(direction, np.array([1.0, 0.0, 0.0])),
    )


# --------------------------------------------------------------------------------------------------
# Elastic centre and principal elastic axes
# --------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ElasticCentre:
    """Elastic centre and principal elastic axes of the mounting, with their relation to the TRA.

    Attributes
    ----------
    omega_ref : float [rad/s]
        Frequency at which the mount stiffness was taken (Re K(jω)).
    position : ndarray, shape (3,) [m]
        Elastic centre relative to the CG (least-squares point when ``exact`` is False). Components that
        cannot move the coupling (e.g. x in the plane model) are zero (minimum-norm solution).
    coupling : float
        ‖K_P,tr‖_F / sqrt(‖K_tt‖_F ‖K_P,rr‖_F) at the elastic centre (dimensionless, 0 when decoupled).
    coupling_at_cg : float
        The same measure with the stiffness taken about the CG.
    exact : bool
        ``coupling <= EXACT_CENTRE_TOLERANCE``: translation and rotation decouple at ``position``.
    translational_stiffness : ndarray, shape (3, 3) [N/m]
        K_tt (the same about every point).
    coupling_stiffness : ndarray, shape (3, 3) [N/rad]
        K_P,tr about the elastic centre (rows x, y, z; columns θx, θy, θz).
    rotational_stiffness : ndarray, shape (3, 3) [N m/rad]
        K_P,rr about the elastic centre.
    principal_axes : ndarray, shape (3, n_rot)
        Unit principal elastic axes (eigenvectors of the rotational compliance C_rr), through ``position``;
        n_rot = number of kept rotations.
    principal_stiffnesses : ndarray, shape (n_rot,) [N m/rad]
        Eigenvalues of C_rr⁻¹ = K_rr − K_rt K_tt⁻¹ K_tr, ascending: the rotational stiffness about each
        axis with the translations free.
    distance_to_cg : float [m]
        ‖position‖.
    tra : TorqueRollAxis
        The TRA the distances and angles refer to.
    distance_to_tra : float [m]
        Distance from the elastic centre to the TRA (a line through the CG).
    axis_angles_to_tra : ndarray, shape (n_rot,) [rad]
        Acute angle between each principal elastic axis and the TRA.
    axis_distances_to_tra : ndarray, shape (n_rot,) [m]
        Shortest distance between each principal elastic axis and the TRA.
    axis_angles_to_inertia : ndarray, shape (n_rot, 3) [rad]
        ``[i, j]``: acute angle between elastic axis i and principal inertia axis j (``tra.principal_axes``).
    """

    omega_ref: float
    position: FloatArray
    coupling: float
    coupling_at_cg: float
    exact: bool
    translational_stiffness: FloatArray
    coupling_stiffness: FloatArray
    rotational_stiffness: FloatArray
    principal_axes: FloatArray
    principal_stiffnesses: FloatArray
    distance_to_cg: float
    tra: TorqueRollAxis
    distance_to_tra: float
    axis_angles_to_tra: FloatArray
    axis_distances_to_tra: FloatArray
    axis_angles_to_inertia: FloatArray

    def to_dict(self) -> dict[str, Any]:
        return {
            "omega_ref_rad_s": self.omega_ref,
            "position_m": self.position.tolist(),
            "coupling": self.coupling,
            "coupling_at_cg": self.coupling_at_cg,
            "exact": self.exact,
            "distance_to_cg_m": self.distance_to_cg,
            "principal_axes": self.principal_axes.T.tolist(),
            "principal_stiffnesses_n_m_per_rad": self.principal_stiffnesses.tolist(),
            "distance_to_tra_m": self.distance_to_tra,
            "axis_angles_to_tra_rad": self.axis_angles_to_tra.tolist(),
            "axis_distances_to_tra_m": self.axis_distances_to_tra.tolist(),
            "axis_angles_to_inertia_rad": self.axis_angles_to_inertia.tolist(),
            "tra": self.tra.to_dict(),
        }


def _skew(p: FloatArray) -> FloatArray:
    """[p]×, with [p]× v = p × v."""
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def _about_point(k: FloatArray, p: FloatArray) -> FloatArray:
    """K_P = Γ⁻ᵀ K Γ⁻¹, Γ⁻¹ = [[I, [p]×], [0, I]] (module docstring)."""
    g = np.eye(6)
    g[:3, 3:] = _skew(p)
    return np.asarray(g.T @ k @ g, dtype=float)


def _coupling_measure(kp: FloatArray) -> float:
    ktt = float(np.linalg.norm(kp[:3, :3]))
    krr = float(np.linalg.norm(kp[3:, 3:]))
    if ktt == 0.0 or krr == 0.0:
        return 0.0
    return float(np.linalg.norm(kp[:3, 3:]) / np.sqrt(ktt * krr))


def _line_distance(p: FloatArray, e: FloatArray, d: FloatArray) -> float:
    """Shortest distance between the line through p along e and the line through the origin along d."""
    n = np.cross(e, d)
    norm = float(np.linalg.norm(n))
    if norm <= 1e-12 * float(np.linalg.norm(e) * np.linalg.norm(d)):
        return float(np.linalg.norm(np.cross(p, d)) / np.linalg.norm(d))
    return abs(float(p @ n)) / norm


@checked("elastic centre")
def elastic_centre(
    system: System, omega_ref: float = 0.0, *, torque: ArrayLike | None = None, body: str | None = None
) -> ElasticCentre:
    """Elastic centre (exact or least-squares) and principal elastic axes, related to the TRA.

    For several bodies, of one body (default the first) on its own mounts with every other body held
    fixed: its block K_ii of the stiffness, positions relative to its CG
    (:func:`~mountlab.analysis._blocked.blocked_system`).

    Parameters
    ----------
    system : System
    omega_ref : float [rad/s]
        Mount stiffness Re K(jω_ref); 0 (default) is static.
    torque : array_like, shape (3,) [N m], optional
        Torque defining the TRA: defaults to the system's excitation torque, or a unit torque about x
        (the crankshaft axis, paper notes item 1) when the system has none.
    body : str, optional
        For several bodies: the body's name (not a torque rod).

    Raises
    ------
    InputError
        No rotational dof is kept, an unknown body or a torque rod.
    UnrestrainedError
        The mounts leave a kept translation free (K_tt singular), so there is no elastic centre.
    """
    system = body_system(system, body)
    refuse_geometric(system, "the elastic centre")
    keep = system.dof_indices
    a = np.array([i for i in keep if i < 3], dtype=int)
    b = np.array([i - 3 for i in keep if i >= 3], dtype=int)
    if b.size == 0:
        raise InputError(f"the system keeps no rotation (dofs {list(system.dofs)}): it has no elastic centre")
    mask = np.zeros(6)
    mask[keep] = 1.0
    k = stiffness_matrix(system, float(omega_ref)) * np.outer(mask, mask)
    ktt = k[:3, :3]
    if a.size:
        if np.linalg.matrix_rank(ktt[np.ix_(a, a)]) < a.size:
            raise UnrestrainedError(
                "the mounts leave a translation free (K_tt is singular), so the mounting has no elastic centre"
            )
        # Least squares in p: vec((K_tr + K_tt [p]×)[a, b]) = 0, linear in p (module docstring).
        columns = [(ktt @ _skew(np.eye(3)[j]))[np.ix_(a, b)].ravel() for j in range(3)]
        design = np.stack(columns, axis=1)
        rhs = -k[:3, 3:][np.ix_(a, b)].ravel()
        p = np.linalg.lstsq(design, rhs, rcond=None)[0]
    else:
        p = np.zeros(3)
    kp = _about_point(k, p)
    measure = _coupling_measure(kp)
    # Principal elastic axes: eigenvectors of C_rr⁻¹ = K_rr − K_rt K_tt⁻¹ K_tr (independent of p).
    if a.size:
        schur = kp[3:, 3:][np.ix_(b, b)] - kp[3:, :3][np.ix_(b, a)] @ np.linalg.solve(
            ktt[np.ix_(a, a)], kp[:3, 3:][np.ix_(a, b)]
        )
    else:
        schur = kp[3:, 3:][np.ix_(b, b)]
    values, vectors = np.linalg.eigh(0.5 * (schur + schur.T))
    axes = np.zeros((3, b.size))
    axes[b] = _positive_largest(vectors)
    t = system.excitation.torque if torque is None else np.asarray(torque, dtype=float).reshape(3)
    tra = torque_roll_axis(system, t if np.any(t) else np.array([1.0, 0.0, 0.0]))
    d = tra.direction
    return ElasticCentre(
        omega_ref=float(omega_ref),
        position=np.asarray(p, dtype=float),
        coupling=measure,
        coupling_at_cg=_coupling_measure(k),
        exact=measure <= EXACT_CENTRE_TOLERANCE,
        translational_stiffness=np.asarray(kp[:3, :3], dtype=float),
        coupling_stiffness=np.asarray(kp[:3, 3:], dtype=float),
        rotational_stiffness=np.asarray(kp[3:, 3:], dtype=float),
        principal_axes=axes,
        principal_stiffnesses=np.asarray(values, dtype=float),
        distance_to_cg=float(np.linalg.norm(p)),
        tra=tra,
        distance_to_tra=_line_distance(p, d, d),
        axis_angles_to_tra=np.array([_acute_angle(axes[:, i], d) for i in range(b.size)]),
        axis_distances_to_tra=np.array([_line_distance(p, axes[:, i], d) for i in range(b.size)]),
        axis_angles_to_inertia=np.array(
            [[_acute_angle(axes[:, i], tra.principal_axes[:, j]) for j in range(3)] for i in range(b.size)]
        ).reshape(b.size, 3),
    )
