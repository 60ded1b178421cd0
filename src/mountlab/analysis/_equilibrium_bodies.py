"""Static equilibrium of several rigid bodies on nonlinear mounts, with exact kinematics of every body.

Body i has the pose [c_i; θ_i]: its CG translation and a rotation vector θ_i = A_i ϑ_i, where A_i holds
the axes of its rotation coordinates (the identity, or a torque rod's (u, v, w)) and ϑ_i the kept
components: a torque rod keeps ϑ_v, ϑ_w only, so it swings without spin about its own axis, which no
force resists (its bushings act at points on that axis). A body point at r from the CG moves to
x = cg_i + c_i + R(θ_i) r.

A mount between A and B at p deflects by the relative displacement of the two bodies' material points at
p, δ = Eᵀ (x_A − x_B) (x_B = p for the ground). Its axes E stay fixed to the base, as in the one-body
solver (:mod:`mountlab.analysis._equilibrium`): under finite rotation of A or B the deflection is still
measured along the file's u, v, w. The force F = E f(δ) acts on B at x_B and −F on A at x_A; moments are
taken about each body's moved CG. Dead loads (each body's weight, the load case's loads on its body) act
at the CGs in global axes.

The residual per body is [F_i; A_iᵀ M_i] over the kept coordinates. Its analytic Jacobian: with
W_j = [I, −[a_A]×] on A, −[I, −[a_B]×] on B (a = R r), the tangent stiffness in (c, δφ) is
Σ W_jᵀ E diag(f') Eᵀ W_j (material) plus, per mount, [F]×[a_A]× in A's rotation block and −[F]×[a_B]× in
B's (geometric); δφ_i = J_l(θ_i) A_i dϑ_i. Newton's method with backtracking and load stepping, as for one
body.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._equilibrium import (
    SINGULAR_CONDITION,
    SMALL_ANGLE,
    AxisModel,
    NewtonFailure,
    left_jacobian,
    newton,
    rodrigues,
    runaway_detail,
    runaway_message,
    step_loads,
)
from mountlab.errors import InputError, SourceLocation
from mountlab.model.system import DOF_NAMES, System

__all__ = ["BodiesEquilibrium", "BodiesModel", "rotation_coefficients", "skews", "solve_bodies_equilibrium"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class BodiesModel:
    """The static model of a set of bodies: the mounts' axis model and who they join.

    Attributes
    ----------
    axes_model : AxisModel
    n_bodies : int
    cgs : ndarray, shape (n_bodies, 3) [m]
    body_axes : ndarray, shape (n_bodies, 3, 3)
        A_i: columns are the axes of body i's rotation coordinates.
    first, second : ndarray of int, shape (n_mounts,)
        Bodies A and B of each mount; B = -1 for the ground.
    arm_first, arm_second : ndarray, shape (n_mounts, 3) [m]
        p − cg_A and p − cg_B (zero for the ground).
    keep : ndarray of int
        Kept coordinates of the 6 n_bodies.
    """

    axes_model: AxisModel
    n_bodies: int
    cgs: FloatArray
    body_axes: FloatArray
    first: NDArray[np.int_]
    second: NDArray[np.int_]
    arm_first: FloatArray
    arm_second: FloatArray
    keep: NDArray[np.int_]

    @classmethod
    def of(cls, system: System) -> BodiesModel:
        bodies = system.bodies
        pairs = [system.mount_bodies(m) for m in system.mounts]
        first = np.array([a for a, _ in pairs], dtype=int)
        second = np.array([-1 if b is None else b for _, b in pairs], dtype=int)
        cgs = np.array([b.cg for b in bodies])
        positions = np.array([m.position for m in system.mounts])
        arm_second = np.where((second >= 0)[:, None], positions - cgs[np.maximum(second, 0)], 0.0)
        return cls(
            axes_model=AxisModel.of(system),
            n_bodies=len(bodies),
            cgs=cgs,
            body_axes=np.array([b.axes for b in bodies]),
            first=first,
            second=second,
            arm_first=positions - cgs[first],
            arm_second=arm_second,
            keep=system.dof_indices,
        )

    def global_rotations(self, pose: FloatArray) -> FloatArray:
        """θ_i = A_i ϑ_i, shape (n_bodies, 3), from the pose (n_bodies, 6)."""
        return np.einsum("nij,nj->ni", self.body_axes, pose[:, 3:])


@dataclass(frozen=True, eq=False)
class _State:
    rotations: FloatArray  # (n_bodies, 3, 3)
    arms_first: FloatArray  # R_A r_A, (m, 3)
    arms_second: FloatArray  # R_B r_B, zero for the ground, (m, 3)
    deflection: FloatArray  # (m, 3)
    force: FloatArray  # f(δ), (m, 3)
    rate: FloatArray  # f'(δ), (m, 3)
    mount_force: FloatArray  # F = E f, on B, global, (m, 3)
    residual: FloatArray  # (n_bodies, 6): [force; A_iᵀ moment]


def _cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """a × b row by row, shapes (m, 3) (np.cross costs more in its axis handling than in the products)."""
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def skews(v: FloatArray) -> FloatArray:
    """[v]× of every vector of a stack, shape (..., 3) → (..., 3, 3)."""
    out = np.zeros((*v.shape, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -v[..., 2], v[..., 1], -v[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = v[..., 2], -v[..., 1], v[..., 0]
    return out


def rotation_coefficients(thetas: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """sin φ/φ, (1 − cos φ)/φ² and (φ − sin φ)/φ³ of each row's φ = |θ| (Taylor series below
    SMALL_ANGLE), shapes (m,): the Rodrigues and left-Jacobian coefficients of a stack of rotations."""
    phi = np.linalg.norm(thetas, axis=1)
    small = phi < SMALL_ANGLE
    safe = np.where(small, 1.0, phi)
    p2 = phi * phi
    a = np.where(small, 1.0 - p2 / 6.0, np.sin(safe) / safe)
    b = np.where(small, 0.5 - p2 / 24.0, (1.0 - np.cos(safe)) / safe**2)
    c = np.where(small, 1.0 / 6.0 - p2 / 120.0, (safe - np.sin(safe)) / safe**3)
    return a, b, c


def _turn(thetas: FloatArray, arms: FloatArray) -> FloatArray:
    """(R(θ) − I) r = (sin φ/φ) θ × r + ((1 − cos φ)/φ²) θ × (θ × r) row by row, shapes (m, 3)."""
    a, b, _ = rotation_coefficients(thetas)
    cross = _cross(thetas, arms)
    return np.asarray(a[:, None] * cross + b[:, None] * _cross(thetas, cross), dtype=float)


def _state(model: BodiesModel, pose: FloatArray, load: FloatArray) -> _State:
    """Everything at the pose (n_bodies, 6) under the dead loads ``load`` (n_bodies, 6) [N, N m]."""
    thetas = model.global_rotations(pose)
    rotations = np.array([rodrigues(t) for t in thetas])
    ground = model.second < 0
    b = np.maximum(model.second, 0)
    # x_A − x_B = c_A + (R_A − I) r_A − c_B − (R_B − I) r_B (p = cg + r on each side cancels), with
    # (R − I) r from the series, not as R r − r: the difference would lose |r| ε k of force to rounding
    turn_a = _turn(thetas[model.first], model.arm_first)
    turn_b = np.where(ground[:, None], 0.0, _turn(thetas[b], model.arm_second))
    arms_a = model.arm_first + turn_a
    arms_b = np.where(ground[:, None], 0.0, model.arm_second + turn_b)
    move_b = np.where(ground[:, None], 0.0, pose[b, :3] + turn_b)
    d = pose[model.first, :3] + turn_a - move_b
    axes = model.axes_model.axes
    deflection = np.einsum("mia,mi->ma", axes, d)
    force, rate = model.axes_model.evaluate(deflection)
    mount_force = np.einsum("mia,ma->mi", axes, force)
    residual = np.array(load, dtype=float, copy=True)
    np.add.at(residual[:, :3], model.first, -mount_force)
    np.add.at(residual[:, 3:], model.first, -_cross(arms_a, mount_force))
    on_b = ~ground
    np.add.at(residual[:, :3], model.second[on_b], mount_force[on_b])
    np.add.at(residual[:, 3:], model.second[on_b], _cross(arms_b[on_b], mount_force[on_b]))
    residual[:, 3:] = np.einsum("nji,nj->ni", model.body_axes, residual[:, 3:])
    return _State(rotations, arms_a, arms_b, deflection, force, rate, mount_force, residual)


def tangent_parts(model: BodiesModel, state: _State) -> tuple[FloatArray, FloatArray]:
    """Material and geometric tangent stiffness, each shape (6 n_bodies, 6 n_bodies), in q = [dc_i; δφ_i]
    per body (δφ_i a small rotation of the posed body i, global axes); the geometric part is asymmetric
    in general."""
    n6 = 6 * model.n_bodies
    m = model.first.size
    w = np.zeros((m, 3, n6))
    rows = np.arange(m)
    eye = np.eye(3)
    skew_a = skews(state.arms_first)
    skew_b = skews(state.arms_second)
    for k in range(3):
        w[rows, :, 6 * model.first + k] += eye[:, k]
        w[rows, :, 6 * model.first + 3 + k] -= skew_a[:, :, k]
    on_b = model.second >= 0
    rb, sb = rows[on_b], model.second[on_b]
    for k in range(3):
        w[rb, :, 6 * sb + k] -= eye[:, k]
        w[rb, :, 6 * sb + 3 + k] += skew_b[on_b][:, :, k]
    axes = model.axes_model.axes
    local = np.einsum("mia,ma,mja->mij", axes, state.rate, axes)
    k_mat = np.einsum("mip,mij,mjq->pq", w, local, w)
    skew_f = skews(state.mount_force)
    on_a = np.einsum("mij,mjk->mik", skew_f, skew_a)
    on_second = np.einsum("mij,mjk->mik", skew_f, skew_b)
    blocks = np.zeros((model.n_bodies, 3, 3))
    np.add.at(blocks, model.first, on_a)
    np.add.at(blocks, model.second[on_b], -on_second[on_b])
    k_geo = np.zeros((n6, n6))
    for i in range(model.n_bodies):
        k_geo[6 * i + 3 : 6 * i + 6, 6 * i + 3 : 6 * i + 6] = blocks[i]
    return k_mat, k_geo


def _jacobian(model: BodiesModel, state: _State, pose: FloatArray) -> FloatArray:
    """∂(residual)/∂(pose), shape (6 n_bodies, 6 n_bodies), both flattened body by body."""
    k_mat, k_geo = tangent_parts(model, state)
    thetas = model.global_rotations(pose)
    n = model.n_bodies
    columns = np.zeros((6 * n, 6 * n))  # δq = C δpose
    rows = np.zeros((6 * n, 6 * n))  # residual = Rw g: moments onto A_i
    for i in range(n):
        s = slice(6 * i, 6 * i + 3)
        r = slice(6 * i + 3, 6 * i + 6)
        columns[s, s] = rows[s, s] = np.eye(3)
        columns[r, r] = left_jacobian(thetas[i]) @ model.body_axes[i]
        rows[r, r] = model.body_axes[i].T
    return np.asarray(-rows @ (k_mat + k_geo) @ columns, dtype=float)


@dataclass(frozen=True, eq=False)
class BodiesEquilibrium:
    """The solved poses and what the operating point is built from.

    ``pose`` (n_bodies, 6) holds [c_i; θ_i] with θ_i the global rotation vector, ``coordinates`` the same
    with ϑ_i about the body's rotation axes (θ_i = A_i ϑ_i; a torque rod's spin exactly zero); the
    stiffnesses are in q = [dc_i; δφ_i] (global axes), shape (6 n_bodies, 6 n_bodies).
    """

    pose: FloatArray
    coordinates: FloatArray
    rotations: FloatArray
    arms_first: FloatArray
    arms_second: FloatArray
    deflection: FloatArray
    force: FloatArray
    rate: FloatArray
    residual: float
    iterations: int
    load_steps: int
    material_stiffness: FloatArray
    geometric_stiffness: FloatArray


def _scales(model: BodiesModel, load: FloatArray, mask: FloatArray) -> tuple[float, float]:
    arms = np.concatenate([model.arm_first, model.arm_second])
    length = float(np.max(np.linalg.norm(arms, axis=1))) if arms.size else 1.0
    length = length or 1.0
    return length, _size(load, mask, length)


def _size(values: FloatArray, mask: FloatArray, length: float) -> float:
    scaled = np.concatenate([values[:, :3], values[:, 3:] / length], axis=1).ravel()
    return float(np.linalg.norm(scaled * mask))


def _newton(
    model: BodiesModel, pose: FloatArray, load: FloatArray, length: float, size: float
) -> tuple[FloatArray, _State, int]:
    n6 = 6 * model.n_bodies
    keep = model.keep
    mask = np.zeros(n6)
    mask[keep] = 1.0

    def evaluate(p: FloatArray) -> tuple[_State, float]:
        state = _state(model, p, load)
        return state, _size(state.residual, mask, length) / size

    def direction(p: FloatArray, state: _State) -> FloatArray | None:
        jac = _jacobian(model, state, p)[np.ix_(keep, keep)]
        if np.linalg.cond(jac) > SINGULAR_CONDITION:
            return None
        flat = np.zeros(n6)
        flat[keep] = np.linalg.solve(jac, -state.residual.ravel()[keep])
        return flat.reshape(-1, 6)

    return newton(evaluate, direction, pose)


def solve_bodies_equilibrium(
    system: System,
    load: FloatArray,
    name: str = "",
    location: SourceLocation | None = None,
    model: BodiesModel | None = None,
) -> BodiesEquilibrium:
    """Solve the equilibrium of every body under the dead loads ``load`` (n_bodies, 6) [N, N m] at the CGs.

    Raises
    ------
    InputError
        No equilibrium (a curve that saturates below the load, a body left free in some direction), at
        ``location``, naming the case and the mount axis that ran away (or the free body coordinate).

    ``model``: ``BodiesModel.of(system)`` when the caller has it already.
    """
    model = BodiesModel.of(system) if model is None else model
    load = np.asarray(load, dtype=float).reshape(model.n_bodies, 6)
    mask = np.zeros(6 * model.n_bodies)
    mask[model.keep] = 1.0
    length, size = _scales(model, load, mask)
    pose = np.zeros((model.n_bodies, 6))
    if size == 0.0:
        return _result(model, pose, _state(model, pose, load), 0.0, 0, 1)

    def solve(p: FloatArray, target: float) -> tuple[FloatArray, int]:
        found, _, used = _newton(model, p, target * load, length, size * target)
        return found, used

    run = step_loads(solve, pose)
    if run.converged:
        final = _state(model, run.pose, load)
        residual = _size(final.residual, mask, length) / size
        return _result(model, run.pose, final, residual, run.iterations, run.steps)
    raise _no_equilibrium(model, system, run.failure, run.pose, run.reached, name, location)


def _result(
    model: BodiesModel, pose: FloatArray, state: _State, residual: float, iterations: int, steps: int
) -> BodiesEquilibrium:
    k_mat, k_geo = tangent_parts(model, state)
    out = pose.copy()
    out[:, 3:] = model.global_rotations(pose)
    return BodiesEquilibrium(
        pose=out,
        coordinates=pose.copy(),
        rotations=state.rotations,
        arms_first=state.arms_first,
        arms_second=state.arms_second,
        deflection=state.deflection,
        force=state.force,
        rate=state.rate,
        residual=residual,
        iterations=iterations,
        load_steps=steps,
        material_stiffness=k_mat,
        geometric_stiffness=k_geo,
    )


def _no_equilibrium(
    model: BodiesModel,
    system: System,
    failure: NewtonFailure | None,
    pose: FloatArray,
    reached: float,
    name: str,
    location: SourceLocation | None,
) -> InputError:
    where = failure.pose if failure is not None else pose
    zero = np.zeros((model.n_bodies, 6))
    state = _state(model, where, zero)
    deflection = state.deflection.ravel()
    j = int(np.argmax(np.abs(deflection)))
    found, ran = runaway_message(name, reached, model.axes_model.labels[j], float(deflection[j]))
    saturates, detail = runaway_detail(model.axes_model.curves[j], float(deflection[j]))
    if not saturates and failure is not None and failure.why == "singular":
        keep = model.keep
        _, _, vt = np.linalg.svd(_jacobian(model, state, where)[np.ix_(keep, keep)])
        free = np.zeros(6 * model.n_bodies)
        free[keep] = vt[-1]
        k = int(np.argmax(np.abs(free)))
        dominant = f"{system.body_names[k // 6]}.{DOF_NAMES[k % 6]}"
        return InputError(
            f"{found}: a body is left free (or nearly) in the direction dominated by {dominant}; {ran}",
            location,
        )
    return InputError(f"{found}: {ran}{detail}", location)
