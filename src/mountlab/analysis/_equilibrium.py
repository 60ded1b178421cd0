"""Static equilibrium of the rigid body on nonlinear mounts, with exact rigid-body kinematics.

The pose is the CG translation c and a rotation vector θ (Rodrigues, global axes). A body point at r
(from the CG) moves by u = c + (R(θ) − I) r. Mount axes E = [u v w] are fixed to the base, so the
deflection is δ = Eᵀu, the force on the body −E f(δ) and its moment about the moved CG (R r) × (−E f(δ)).
Applied loads are dead loads at the CG in global axes. The residual

    g(c, θ) = [F_a + Σ F_i ; T_a + Σ (R r_i) × F_i],   F_i = −E_i f_i(E_iᵀ u_i)

is solved by Newton's method with its analytic Jacobian (d(R r) = −[R r]× J_l(θ) dθ, J_l the left
Jacobian of SO(3)), a backtracking line search on the scaled residual norm and, when the full load
fails, load stepping with adaptive steps. Only the kept dofs (``System.dofs``) move.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation
from mountlab.model.curves import Curve, StopCurve
from mountlab.model.system import AXES, DOF_NAMES, System

__all__ = [
    "EQUILIBRIUM_TOLERANCE",
    "MAX_ITERATIONS",
    "AxisModel",
    "Equilibrium",
    "NewtonFailure",
    "Stepping",
    "left_jacobian",
    "newton",
    "rodrigues",
    "runaway_detail",
    "skew",
    "solve_equilibrium",
    "step_loads",
]

FloatArray = NDArray[np.float64]

# Converged when the scaled residual ‖[g_F; g_M/ℓ]‖ / ‖[F_a; T_a/ℓ]‖ is below this (the issue asks for
# 1e-9 of the applied load; Newton's last step usually lands near 1e-15).
EQUILIBRIUM_TOLERANCE = 1e-10
# Newton iterations per load step, and the most load steps of one solve.
MAX_ITERATIONS = 60
MAX_LOAD_STEPS = 200
# Smallest load-step fraction before the solve gives up, and smallest line-search step.
MIN_LOAD_STEP = 1.0 / 4096
MIN_LINE_STEP = 1.0 / 1024
# A Jacobian with condition number above this leaves the body free (or nearly) in some direction.
SINGULAR_CONDITION = 1e13
# Below this |θ| [rad] the Rodrigues coefficients are taken from their Taylor series.
SMALL_ANGLE = 1e-4


def skew(v: FloatArray) -> FloatArray:
    """[v]×, shape (3, 3): [v]× w = v × w."""
    x, y, z = (float(a) for a in v)
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _coefficients(theta: FloatArray) -> tuple[float, float, float, float]:
    """sin φ/φ, (1 − cos φ)/φ², (φ − sin φ)/φ³ and φ = |θ|."""
    phi = float(np.linalg.norm(theta))
    if phi < SMALL_ANGLE:
        p2 = phi * phi
        return 1.0 - p2 / 6.0, 0.5 - p2 / 24.0, 1.0 / 6.0 - p2 / 120.0, phi
    s, c = np.sin(phi), np.cos(phi)
    return float(s / phi), float((1.0 - c) / phi**2), float((phi - s) / phi**3), phi


def rodrigues(theta: FloatArray) -> FloatArray:
    """R(θ) = I + (sin φ/φ) [θ]× + ((1 − cos φ)/φ²) [θ]×², φ = |θ|."""
    a, b, _, _ = _coefficients(theta)
    k = skew(theta)
    return np.asarray(np.eye(3) + a * k + b * (k @ k), dtype=float)


def left_jacobian(theta: FloatArray) -> FloatArray:
    """J_l(θ) with R(θ + dθ) = exp([J_l dθ]×) R(θ): I + ((1 − cos φ)/φ²)[θ]× + ((φ − sin φ)/φ³)[θ]×²."""
    _, b, c, _ = _coefficients(theta)
    k = skew(theta)
    return np.asarray(np.eye(3) + b * k + c * (k @ k), dtype=float)


@dataclass(frozen=True, eq=False)
class AxisModel:
    """The static model of every mount axis: positions, axes and curves (linear where none is given).

    Attributes
    ----------
    positions : ndarray, shape (n_mounts, 3) [m]
    axes : ndarray, shape (n_mounts, 3, 3)
        Columns u, v, w of each mount in global axes.
    curves : tuple of Curve
        3 n_mounts curves, mount by mount, u, v, w; an axis without a curve has a linear StopCurve at its
        element's static rate Re K(j0).
    labels : tuple of str
        ``"MOUNT.AXIS"`` per axis.
    has_curve : tuple of bool
    """

    positions: FloatArray
    axes: FloatArray
    curves: tuple[Curve, ...]
    labels: tuple[str, ...]
    has_curve: tuple[bool, ...]

    @classmethod
    def of(cls, system: System) -> AxisModel:
        curves: list[Curve] = []
        has: list[bool] = []
        for mount in system.mounts:
            for axis, element, curve in zip(AXES, mount.elements, mount.curves, strict=True):
                has.append(curve is not None)
                if curve is not None:
                    curves.append(curve)
                    continue
                try:
                    rate = float(np.real(element.dynamic_stiffness(np.zeros(1))[0]))
                except InputError as exc:
                    raise InputError(
                        f"mount {mount.name!r} axis {axis}: {exc.message}; or give the axis a static "
                        "'curve:'",
                        exc.location,
                    ) from None
                if not rate > 0:
                    raise InputError(
                        f"mount {mount.name!r} axis {axis}: the element's static rate is {rate:g} N/m; an "
                        "operating point needs a positive static rate or a 'curve:' on the axis"
                    )
                curves.append(StopCurve(rate))
        return cls(
            positions=np.array([m.position for m in system.mounts]),
            axes=np.array([m.rotation for m in system.mounts]),
            curves=tuple(curves),
            labels=tuple(f"{m.name}.{a}" for m in system.mounts for a in AXES),
            has_curve=tuple(has),
        )

    def evaluate(self, deflection: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Forces f(δ) [N] and tangent rates f'(δ) [N/m], shape (n_mounts, 3), at deflections (n_mounts, 3)."""
        pairs = [curve.evaluate(d) for curve, d in zip(self.curves, deflection.ravel().tolist(), strict=True)]
        values = np.array(pairs, dtype=float)
        shape = deflection.shape
        return values[:, 0].reshape(shape), values[:, 1].reshape(shape)


@dataclass(frozen=True, eq=False)
class _State:
    """Everything at one pose."""

    rotation: FloatArray
    arms: FloatArray  # R r_i, (n, 3)
    deflection: FloatArray  # (n, 3)
    force: FloatArray  # f(δ) along u, v, w, (n, 3)
    rate: FloatArray  # f'(δ), (n, 3)
    body_force: FloatArray  # −E f on the body, global, (n, 3)
    residual: FloatArray  # (6,)


def _state(model: AxisModel, pose: FloatArray, load: FloatArray) -> _State:
    rotation = rodrigues(pose[3:])
    arms = model.positions @ rotation.T
    u = pose[:3] + arms - model.positions
    deflection = np.einsum("nia,ni->na", model.axes, u)
    force, rate = model.evaluate(deflection)
    body_force = -np.einsum("nia,na->ni", model.axes, force)
    residual = np.concatenate(
        [load[:3] + body_force.sum(axis=0), load[3:] + np.cross(arms, body_force).sum(axis=0)]
    )
    return _State(rotation, arms, deflection, force, rate, body_force, residual)


def tangent_parts(model: AxisModel, state: _State) -> tuple[FloatArray, FloatArray]:
    """Material and geometric tangent stiffness, each shape (6, 6), in q = [dc; δφ] (δφ a small rotation
    of the posed body, global axes: R → exp([δφ]×) R): K = −∂g/∂q = K_mat + K_geo.

    K_mat = Σ Tᵢᵀ Eᵢ diag(f') Eᵢᵀ Tᵢ with Tᵢ = [I, −[R rᵢ]×] (the linear assembly at the pose);
    K_geo = −Σ [[0, 0], [0, [Fᵢ]× [R rᵢ]×]] with Fᵢ the mount force on the body (asymmetric in general).
    """
    n = model.positions.shape[0]
    t = np.zeros((n, 3, 6))
    t[:, :, :3] = np.eye(3)
    for i in range(n):
        t[i, :, 3:] = -skew(state.arms[i])
    local = np.einsum("nia,na,nja->nij", model.axes, state.rate, model.axes)  # E diag(f') Eᵀ
    k_mat = np.einsum("nip,nij,njq->pq", t, local, t)
    k_geo = np.zeros((6, 6))
    for i in range(n):
        k_geo[3:, 3:] -= skew(state.body_force[i]) @ skew(state.arms[i])
    return k_mat, k_geo


def _jacobian(model: AxisModel, state: _State, theta: FloatArray) -> FloatArray:
    """∂g/∂(c, θ), shape (6, 6): −(K_mat + K_geo) with the θ columns mapped by J_l(θ)."""
    k_mat, k_geo = tangent_parts(model, state)
    jac = -(k_mat + k_geo)
    jac[:, 3:] = jac[:, 3:] @ left_jacobian(theta)
    return jac


@dataclass(frozen=True, eq=False)
class Equilibrium:
    """The solved pose and what the operating point is built from."""

    pose: FloatArray  # [c; θ], (6,)
    rotation: FloatArray
    arms: FloatArray
    deflection: FloatArray
    force: FloatArray
    rate: FloatArray
    body_force: FloatArray
    residual: float
    iterations: int
    load_steps: int
    material_stiffness: FloatArray
    geometric_stiffness: FloatArray


def _scales(model: AxisModel, load: FloatArray, mask: FloatArray) -> tuple[float, float]:
    length = float(np.max(np.linalg.norm(model.positions, axis=1))) or 1.0
    size = float(np.linalg.norm(np.concatenate([load[:3], load[3:] / length]) * mask))
    return length, size


def _measure(residual: FloatArray, mask: FloatArray, length: float, size: float) -> float:
    """‖[g_F; g_M/ℓ]‖ over the kept dofs, relative to the load's ``size``."""
    return float(np.linalg.norm(np.concatenate([residual[:3], residual[3:] / length]) * mask)) / size


class NewtonFailure(Exception):
    """Newton's method gave up at ``pose``: ``why`` is "singular", "stalled" or "iterations"."""

    def __init__(self, pose: Any, why: str, iterations: int) -> None:
        self.pose = pose
        self.why = why
        self.iterations = iterations


S = TypeVar("S")


def newton(
    evaluate: Callable[[FloatArray], tuple[S, float]],
    direction: Callable[[FloatArray, S], FloatArray | None],
    pose: FloatArray,
) -> tuple[FloatArray, S, int]:
    """Newton's method with backtracking from ``pose``: ``evaluate`` gives a pose's state and scaled
    residual measure, ``direction`` the Newton step at a state (None: the Jacobian is singular). Converged
    at a measure below EQUILIBRIUM_TOLERANCE; raises NewtonFailure."""
    state, measure = evaluate(pose)
    for iteration in range(MAX_ITERATIONS + 1):
        if measure <= EQUILIBRIUM_TOLERANCE:
            return pose, state, iteration
        if iteration == MAX_ITERATIONS:
            break
        step = direction(pose, state)
        if step is None:
            raise NewtonFailure(pose, "singular", iteration)
        alpha = 1.0
        while True:
            trial = pose + alpha * step
            trial_state, trial_measure = evaluate(trial)
            if np.isfinite(trial_measure) and trial_measure <= (1.0 - 1e-4 * alpha) * measure:
                break
            alpha *= 0.5
            if alpha < MIN_LINE_STEP:
                raise NewtonFailure(pose, "stalled", iteration)
        pose, state, measure = trial, trial_state, trial_measure
    raise NewtonFailure(pose, "iterations", MAX_ITERATIONS)


@dataclass(frozen=True, eq=False)
class Stepping:
    """The outcome of :func:`step_loads`: the last converged pose, Newton iterations over every attempt,
    converged load steps, the load fraction reached, and the last failure (None if there was none)."""

    pose: FloatArray
    iterations: int
    steps: int
    reached: float
    failure: NewtonFailure | None

    @property
    def converged(self) -> bool:
        return self.reached >= 1.0


def step_loads(solve: Callable[[FloatArray, float], tuple[FloatArray, int]], pose: FloatArray) -> Stepping:
    """Adaptive load stepping: ``solve(pose, fraction)`` (Newton under that fraction of the load, from
    ``pose``; raises NewtonFailure) is tried on the full load first, then on shorter steps (a quarter,
    halving on each failure, doubling after each success) until the full load or MIN_LOAD_STEP."""
    iterations = 0
    steps = 0  # attempted load steps (bounded); ``done``: those that converged
    done = 0
    reached = 0.0
    fraction = 1.0
    failure: NewtonFailure | None = None
    while reached < 1.0:
        target = min(1.0, reached + fraction)
        steps += 1
        if steps > MAX_LOAD_STEPS:
            break
        try:
            pose_new, used = solve(pose, target)
        except NewtonFailure as exc:
            iterations += exc.iterations
            failure = exc
            fraction *= 0.25 if reached == 0.0 and fraction == 1.0 else 0.5
            if fraction < MIN_LOAD_STEP:
                break
            continue
        iterations += used
        done += 1
        pose, reached = pose_new, target
        fraction = min(1.0 - reached, 2.0 * fraction) if reached < 1.0 else fraction
    return Stepping(pose, iterations, done, reached, failure)


def _newton(
    model: AxisModel, pose: FloatArray, load: FloatArray, keep: NDArray[np.int_], scales: tuple[float, float]
) -> tuple[FloatArray, _State, int]:
    """Newton with backtracking from ``pose`` under ``load``; raises NewtonFailure."""
    mask = np.zeros(6)
    mask[keep] = 1.0
    length, size = scales

    def evaluate(p: FloatArray) -> tuple[_State, float]:
        state = _state(model, p, load)
        return state, _measure(state.residual, mask, length, size)

    def direction(p: FloatArray, state: _State) -> FloatArray | None:
        jac = _jacobian(model, state, p[3:])[np.ix_(keep, keep)]
        if np.linalg.cond(jac) > SINGULAR_CONDITION:
            return None
        step = np.zeros(6)
        step[keep] = np.linalg.solve(jac, -state.residual[keep])
        return step

    return newton(evaluate, direction, pose)


def solve_equilibrium(
    system: System, load: FloatArray, name: str = "", location: SourceLocation | None = None
) -> Equilibrium:
    """Solve g(c, θ) = 0 under the generalised dead load ``load`` (6,) [N, N m] at the CG.

    Raises
    ------
    InputError
        No equilibrium (a curve that saturates below the load, a body left free in some direction), at
        ``location`` (the load case), naming the case and the mount axis that ran away.
    """
    model = AxisModel.of(system)
    keep = system.dof_indices  # held dofs carry their load to the supports; only the kept rows are solved
    mask = np.zeros(6)
    mask[keep] = 1.0
    length, size = _scales(model, load, mask)
    pose = np.zeros(6)
    if size == 0.0:
        state = _state(model, pose, load)
        return _result(model, pose, state, 0.0, 0, 1)

    def solve(p: FloatArray, target: float) -> tuple[FloatArray, int]:
        found, _, used = _newton(model, p, target * load, keep, (length, size * target))
        return found, used

    run = step_loads(solve, pose)
    if run.converged:
        final = _state(model, run.pose, load)
        residual = _measure(final.residual, mask, length, size)
        return _result(model, run.pose, final, residual, run.iterations, run.steps)
    raise _no_equilibrium(model, system, run.failure, run.pose, run.reached, name, location)


def _result(
    model: AxisModel, pose: FloatArray, state: _State, residual: float, iterations: int, steps: int
) -> Equilibrium:
    k_mat, k_geo = tangent_parts(model, state)
    return Equilibrium(
        pose=pose,
        rotation=state.rotation,
        arms=state.arms,
        deflection=state.deflection,
        force=state.force,
        rate=state.rate,
        body_force=state.body_force,
        residual=residual,
        iterations=iterations,
        load_steps=steps,
        material_stiffness=k_mat,
        geometric_stiffness=k_geo,
    )


def _no_equilibrium(
    model: AxisModel,
    system: System,
    failure: NewtonFailure | None,
    pose: FloatArray,
    reached: float,
    name: str,
    location: SourceLocation | None,
) -> InputError:
    where = failure.pose if failure is not None else pose
    state = _state(model, where, np.zeros(6))
    deflection = state.deflection.ravel()
    j = int(np.argmax(np.abs(deflection)))
    found, ran = runaway_message(name, reached, model.labels[j], float(deflection[j]))
    saturates, detail = runaway_detail(model.curves[j], float(deflection[j]))
    if not saturates and failure is not None and failure.why == "singular":
        jac = _jacobian(model, state, where[3:])
        keep = system.dof_indices
        _, _, vt = np.linalg.svd(jac[np.ix_(keep, keep)])
        free = np.zeros(6)
        free[keep] = vt[-1]
        dominant = DOF_NAMES[int(np.argmax(np.abs(free)))]
        return InputError(
            f"{found}: the body is left free (or nearly) in the direction dominated by {dominant} "
            f"({', '.join(f'{d} {v:.3g}' for d, v in zip(DOF_NAMES, free, strict=True) if abs(v) > 1e-3)}); "
            f"{ran}",
            location,
        )
    return InputError(f"{found}: {ran}{detail}", location)


def runaway_message(name: str, reached: float, label: str, deflection: float) -> tuple[str, str]:
    """The opening of a failed solve's message (the case and how much of its load was reached) and the
    axis that ran away, shared by the one-body and the several-body solvers."""
    case = f"load case {name!r}" if name else "the load"
    found = f"no static equilibrium for {case} (reached {100 * reached:.3g} % of the load)"
    return found, f"mount axis {label} ran away to {1e3 * deflection:.4g} mm"


def runaway_detail(curve: Curve, deflection: float) -> tuple[bool, str]:
    """Whether the curve of the axis that ran away saturates there, and the message's ending."""
    rate0 = curve.evaluate(0.0)[1]
    force, rate = curve.evaluate(deflection)
    saturates = abs(rate) < 1e-6 * rate0
    detail = (
        f"; its curve saturates at {force:.6g} N (tangent rate 0 beyond it), below what the load needs: "
        "extend the curve or add a stop"
        if saturates
        else "; check the curves and the load (a curve that flattens out cannot carry more)"
    )
    return saturates, detail
