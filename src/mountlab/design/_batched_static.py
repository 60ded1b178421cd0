"""Static deflections of a chunk of variants under the system's load cases: the exact-kinematics
equilibrium of every variant, solved together.

Each variant is the unloaded system with its parameters applied; a parameter that scales an element
scales that axis's static curve too (``Curve.scaled``: a design variable on the rate). The equilibrium
is the one ``mountlab static --case`` solves (:mod:`mountlab.analysis._equilibrium`): the residual
g(c, θ) and its analytic Jacobian, here evaluated for a stack of variants at once, Newton steps from the
nominal design's equilibrium with a backtracking line search per variant. A variant that has not
converged after ``BATCH_ITERATIONS`` (or whose Jacobian is singular, or whose line search stalls) is
solved alone by :func:`~mountlab.analysis._equilibrium.solve_equilibrium`, with its load stepping.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._equilibrium import (
    EQUILIBRIUM_TOLERANCE,
    MIN_LINE_STEP,
    SINGULAR_CONDITION,
    AxisModel,
    solve_equilibrium,
)
from mountlab.analysis._equilibrium_bodies import rotation_coefficients, skews
from mountlab.analysis._operating import check_plausible, operating_point
from mountlab.design._batched import stacked_inputs
from mountlab.design._variants import apply_values
from mountlab.errors import InputError, NumericalError
from mountlab.model.limits import MAX_OPERATING_DEFLECTION, MAX_OPERATING_ROTATION
from mountlab.model.study_spec import Parameter
from mountlab.model.system import AXES, System

__all__ = ["BATCH_ITERATIONS", "StaticPlan", "static_columns", "static_output_names", "static_plan"]

FloatArray = NDArray[np.float64]

# Newton iterations of the stacked solve; a variant still short of EQUILIBRIUM_TOLERANCE is solved alone.
BATCH_ITERATIONS = 30
# Parameter kinds whose effect on the statics is stacked (factors, positions, mass); the others
# (orientations, element fields) build each variant's mount axes and static rates one by one.
_STACKED = {"element", "position", "mass", "inertia"}


@dataclass(frozen=True, eq=False)
class StaticPlan:
    """What a worker needs for the static columns of a chunk (picklable).

    Attributes
    ----------
    system : System
        The unloaded nominal system.
    parameters : tuple of Parameter
    cases : tuple of str
        The load cases, in column order.
    load_fixed, load_per_mass : ndarray, shape (n_cases, 6)
        Each case's load is ``load_fixed + m · load_per_mass`` for a body mass m [N, N m].
    start : ndarray, shape (n_cases, 6)
        The nominal design's equilibrium pose of each case (the Newton start).
    model : AxisModel
        The nominal mounts' positions, axes and static curves.
    """

    system: System
    parameters: tuple[Parameter, ...]
    cases: tuple[str, ...]
    load_fixed: FloatArray
    load_per_mass: FloatArray
    start: FloatArray
    model: AxisModel

    @property
    def stacked(self) -> bool:
        return {t.kind for p in self.parameters for t in p.targets} <= _STACKED


def static_output_names(system: System, cases: tuple[str, ...]) -> tuple[str, ...]:
    """``static[CASE].MOUNT.AXIS`` for every case, mount and axis (deflections [m])."""
    return tuple(f"static[{c}].{m.name}.{a}" for c in cases for m in system.mounts for a in AXES)


def static_plan(system: System, parameters: tuple[Parameter, ...], cases: tuple[str, ...]) -> StaticPlan:
    """Solve each case for the nominal design (its errors are the file's) and prepare the variants'."""
    starts = []
    fixed, per_mass = [], []
    for name in cases:
        case = system.load_case(name)
        starts.append(operating_point(system, case).displacement)
        fixed.append(case.load(0.0, system.gravity))
        per_mass.append(case.load(1.0, system.gravity) - fixed[-1])
    return StaticPlan(
        system=system,
        parameters=parameters,
        cases=cases,
        load_fixed=np.array(fixed, dtype=float).reshape(-1, 6),
        load_per_mass=np.array(per_mass, dtype=float).reshape(-1, 6),
        start=np.array(starts, dtype=float).reshape(-1, 6),
        model=AxisModel.of(system),
    )


@dataclass(frozen=True, eq=False)
class _Variants:
    """The chunk's inputs to the statics: factors on each axis's curve (n, 3 n_m), mount positions
    (n, n_m, 3), mount axes (n or 1, n_m, 3, 3) and body masses (n,)."""

    factors: FloatArray
    positions: FloatArray
    axes: FloatArray
    mass: FloatArray


def _static_rate(system: System, mount: int, axis: int) -> float:
    element = system.mounts[mount].elements[axis]
    return float(np.real(element.dynamic_stiffness(np.zeros(1))[0]))


def _inputs(plan: StaticPlan, values: FloatArray) -> _Variants:
    if not plan.stacked:
        return _inputs_each(plan, values)
    factors, positions, mass, _ = stacked_inputs(plan.system, plan.parameters, plan.model.positions, values)
    return _Variants(factors, positions, plan.model.axes[None], mass)


def _inputs_each(plan: StaticPlan, values: FloatArray) -> _Variants:
    """One variant at a time (orientations and element fields): its axes, positions, mass, and the
    factor of each axis's curve over the nominal one (a curve axis: the element scale factors on it;
    an axis without a curve: its element's static rate over the nominal's)."""
    system, model = plan.system, plan.model
    n, n_m = values.shape[0], model.positions.shape[0]
    factors = np.ones((n, 3 * n_m))
    positions = np.empty((n, n_m, 3))
    axes = np.empty((n, n_m, 3, 3))
    mass = np.empty(n)
    nominal_rate = [
        _static_rate(system, m, a) if not model.has_curve[3 * m + a] else 1.0
        for m in range(n_m)
        for a in range(3)
    ]
    for v, row in enumerate(values):
        variant = apply_values(system, plan.parameters, row)
        mass[v] = variant.body.mass
        for m, mount in enumerate(variant.mounts):
            positions[v, m] = mount.position
            axes[v, m] = mount.rotation
            for a in range(3):
                j = 3 * m + a
                if not model.has_curve[j]:
                    factors[v, j] = _static_rate(variant, m, a) / nominal_rate[j]
        for p, x in zip(plan.parameters, row, strict=True):
            for t in p.targets:
                if t.kind == "element" and model.has_curve[3 * t.mount + t.axis]:
                    factors[v, 3 * t.mount + t.axis] *= x
    return _Variants(factors, positions, axes, mass)


@dataclass(frozen=True, eq=False)
class _States:
    arms: FloatArray  # (k, n_m, 3)
    deflection: FloatArray  # (k, n_m, 3)
    rate: FloatArray  # (k, n_m, 3)
    body_force: FloatArray  # (k, n_m, 3)
    residual: FloatArray  # (k, 6)


def _states(
    plan: StaticPlan, data: _Variants, rows: NDArray[np.intp], pose: FloatArray, load: FloatArray
) -> _States:
    """The residual and what the Jacobian needs at ``pose`` (k, 6) for the variants ``rows``."""
    a, b, _ = rotation_coefficients(pose[:, 3:])
    k = skews(pose[:, 3:])
    rotation = np.eye(3) + a[:, None, None] * k + b[:, None, None] * (k @ k)
    positions = data.positions[rows]
    axes = data.axes[rows] if data.axes.shape[0] > 1 else data.axes
    arms = np.einsum("kmj,kij->kmi", positions, rotation)
    u = pose[:, None, :3] + arms - positions
    deflection = np.einsum("kmia,kmi->kma", axes, u)
    flat = deflection.reshape(rows.size, -1)
    force = np.empty_like(flat)
    rate = np.empty_like(flat)
    for j, curve in enumerate(plan.model.curves):
        force[:, j], rate[:, j] = curve.evaluate_array(flat[:, j])
    factors = data.factors[rows]
    force = (force * factors).reshape(deflection.shape)
    rate = (rate * factors).reshape(deflection.shape)
    body_force = -np.einsum("kmia,kma->kmi", axes, force)
    residual = np.concatenate(
        [load[:, :3] + body_force.sum(axis=1), load[:, 3:] + np.cross(arms, body_force).sum(axis=1)], axis=1
    )
    return _States(arms, deflection, rate, body_force, residual)


def _jacobian(data: _Variants, rows: NDArray[np.intp], state: _States, theta: FloatArray) -> FloatArray:
    """∂g/∂(c, θ) (k, 6, 6): −(K_mat + K_geo), θ columns by J_l(θ) (as the one-variant solver)."""
    axes = (
        data.axes[rows]
        if data.axes.shape[0] > 1
        else np.broadcast_to(data.axes, (rows.size, *data.axes.shape[1:]))
    )
    n_m = state.arms.shape[1]
    t = np.zeros((rows.size, n_m, 3, 6))
    t[:, :, :, :3] = np.eye(3)
    t[:, :, :, 3:] = -skews(state.arms)
    local = (axes * state.rate[:, :, None, :]) @ np.swapaxes(axes, 2, 3)  # E diag(f') Eᵀ
    k_mat = (np.swapaxes(t, 2, 3) @ local @ t).sum(axis=1)
    k_geo = np.zeros_like(k_mat)
    k_geo[:, 3:, 3:] = -(skews(state.body_force) @ skews(state.arms)).sum(axis=1)
    jac = -(k_mat + k_geo)
    _, b, c = rotation_coefficients(theta)
    s = skews(theta)
    left = np.eye(3) + b[:, None, None] * s + c[:, None, None] * (s @ s)
    jac[:, :, 3:] = jac[:, :, 3:] @ left
    return jac


def _measure(residual: FloatArray, mask: FloatArray, length: float, size: FloatArray) -> FloatArray:
    scaled = np.concatenate([residual[:, :3], residual[:, 3:] / length], axis=1) * mask
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.asarray(np.linalg.norm(scaled, axis=1) / size, dtype=float)


def _solve_case(plan: StaticPlan, data: _Variants, case: int) -> tuple[FloatArray, NDArray[np.bool_]]:
    """Stacked Newton for one case: every variant's pose (n, 6) and which ones converged."""
    n = data.mass.size
    keep = plan.system.dof_indices
    mask = np.zeros(6)
    mask[keep] = 1.0
    load = plan.load_fixed[case][None, :] + data.mass[:, None] * plan.load_per_mass[case][None, :]
    length = float(np.max(np.linalg.norm(plan.model.positions, axis=1))) or 1.0
    size = np.linalg.norm(np.concatenate([load[:, :3], load[:, 3:] / length], axis=1) * mask, axis=1)
    pose = np.broadcast_to(plan.start[case], (n, 6)).copy()
    if not np.all(size > 0):  # an unloaded variant rests at the unloaded pose
        pose[size == 0] = 0.0
    done = size == 0
    failed = np.zeros(n, dtype=bool)
    rows = np.flatnonzero(~done)
    state = _states(plan, data, rows, pose[rows], load[rows])
    measure = _measure(state.residual, mask, length, size[rows])
    for _ in range(BATCH_ITERATIONS + 1):
        converged = measure <= EQUILIBRIUM_TOLERANCE
        done[rows[converged]] = True
        active = ~converged
        if not np.any(active):
            break
        rows, measure = rows[active], measure[active]
        state = _subset(state, active)
        jac = _jacobian(data, rows, state, pose[rows, 3:])[:, keep[:, None], keep[None, :]]
        inverse, singular = _inverse(jac)
        if np.any(singular):  # left to the one-variant solver, which says why
            failed[rows[singular]] = True
            ok = ~singular
            rows, measure, inverse = rows[ok], measure[ok], inverse[ok]
            state = _subset(state, ok)
            if rows.size == 0:
                break
        step = np.zeros((rows.size, 6))
        step[:, keep] = (inverse @ -state.residual[:, keep][..., None])[..., 0]
        alpha = np.ones(rows.size)
        trial_pose = pose[rows] + step
        trial = _states(plan, data, rows, trial_pose, load[rows])
        trial_measure = _measure(trial.residual, mask, length, size[rows])
        accepted = np.isfinite(trial_measure) & (trial_measure <= (1.0 - 1e-4 * alpha) * measure)
        while not np.all(accepted):
            retry = np.flatnonzero(~accepted)
            alpha[retry] *= 0.5
            stalled = retry[alpha[retry] < MIN_LINE_STEP]
            retry = retry[alpha[retry] >= MIN_LINE_STEP]
            if stalled.size:
                failed[rows[stalled]] = True
                accepted[stalled] = True  # out of the line search; dropped below
                trial_measure[stalled] = np.inf
            if retry.size == 0:
                break
            trial_pose[retry] = pose[rows[retry]] + alpha[retry, None] * step[retry]
            again = _states(plan, data, rows[retry], trial_pose[retry], load[rows[retry]])
            m = _measure(again.residual, mask, length, size[rows[retry]])
            ok = np.isfinite(m) & (m <= (1.0 - 1e-4 * alpha[retry]) * measure[retry])
            trial = _merge(trial, again, retry, ok)
            trial_measure[retry[ok]] = m[ok]
            accepted[retry[ok]] = True
        keep_rows = ~failed[rows]
        pose[rows[keep_rows]] = trial_pose[keep_rows]
        rows, measure = rows[keep_rows], trial_measure[keep_rows]
        state = _subset(trial, keep_rows)
        if rows.size == 0:
            break
    return pose, done & ~failed


def _inverse(jac: FloatArray) -> tuple[FloatArray, NDArray[np.bool_]]:
    """The inverses of a stack of Jacobians and which ones are (nearly) singular: a 1-norm condition
    number above ``SINGULAR_CONDITION`` (from the inverse, far cheaper than the SVD of the one-variant
    solver's 2-norm test; it only decides which variants that solver takes over)."""
    try:
        inverse = np.linalg.inv(jac)
    except np.linalg.LinAlgError:  # an exactly singular one: find them one by one
        inverse = np.full_like(jac, np.nan)
        for i, x in enumerate(jac):
            try:
                inverse[i] = np.linalg.inv(x)
            except np.linalg.LinAlgError:
                pass
    with np.errstate(invalid="ignore"):
        cond = np.linalg.norm(jac, 1, axis=(1, 2)) * np.linalg.norm(inverse, 1, axis=(1, 2))
    return np.asarray(inverse, dtype=float), np.asarray(~(cond <= SINGULAR_CONDITION), dtype=bool)


def _subset(state: _States, keep: NDArray[np.bool_] | NDArray[np.intp]) -> _States:
    return _States(
        state.arms[keep],
        state.deflection[keep],
        state.rate[keep],
        state.body_force[keep],
        state.residual[keep],
    )


def _merge(into: _States, new: _States, rows: NDArray[np.intp], ok: NDArray[np.bool_]) -> _States:
    """``into`` with rows ``rows[ok]`` replaced by ``new``'s rows ``ok``."""
    parts = []
    for name in ("arms", "deflection", "rate", "body_force", "residual"):
        target = getattr(into, name).copy()
        target[rows[ok]] = getattr(new, name)[ok]
        parts.append(target)
    return _States(*parts)


def _deflection(plan: StaticPlan, data: _Variants, pose: FloatArray) -> FloatArray:
    rows = np.arange(pose.shape[0])
    load = np.zeros((pose.shape[0], 6))
    return _states(plan, data, rows, pose, load).deflection


def _alone(plan: StaticPlan, values: FloatArray, case: int) -> tuple[FloatArray, FloatArray]:
    """One variant's equilibrium by the one-variant solver: its pose and deflections (n_m, 3)."""
    variant = apply_values(plan.system, plan.parameters, values)
    load_case = plan.system.load_case(plan.cases[case])
    eq = solve_equilibrium(variant, load_case.load(variant.body.mass, variant.gravity), load_case.name)
    return eq.pose, eq.deflection


def _variant(plan: StaticPlan, start: int, row: int | np.integer, values: FloatArray) -> str:
    shown = ", ".join(f"{p.field}={x:.6g}" for p, x in zip(plan.parameters, values[row], strict=True))
    return f"variant {start + int(row)} ({shown})"


def static_columns(plan: StaticPlan, values: FloatArray, start: int = 0) -> dict[str, FloatArray]:
    """The ``static[CASE].MOUNT.AXIS`` deflection columns [m] of the variants ``values`` (n, n_parameters).

    Raises
    ------
    NumericalError
        A variant with no equilibrium under a case, or one that no mount can reach (beyond
        ``MAX_OPERATING_DEFLECTION`` or ``MAX_OPERATING_ROTATION``), naming the variant (``start`` + its
        row) and the case.
    """
    data = _inputs(plan, values)
    names = [m.name for m in plan.system.mounts]
    columns: dict[str, FloatArray] = {}
    for c, case in enumerate(plan.cases):
        pose, converged = _solve_case(plan, data, c)
        deflection = _deflection(plan, data, pose)
        for v in np.flatnonzero(~converged):
            try:
                pose[v], deflection[v] = _alone(plan, values[v], c)
            except InputError as exc:
                raise NumericalError(f"{_variant(plan, start, v, values)}: {exc.message}") from None
        angle = np.linalg.norm(pose[:, 3:], axis=1)
        reach = np.max(np.abs(deflection.reshape(deflection.shape[0], -1)), axis=1)
        for v in np.flatnonzero((angle > MAX_OPERATING_ROTATION) | (reach > MAX_OPERATING_DEFLECTION)):
            variant = apply_values(plan.system, plan.parameters, values[v])
            try:
                check_plausible(variant, pose[v], deflection[v], variant.load_case(case))
            except InputError as exc:
                raise NumericalError(f"{_variant(plan, start, v, values)}: {exc.message}") from None
        for m, mount in enumerate(names):
            for a, axis in enumerate(AXES):
                columns[f"static[{case}].{mount}.{axis}"] = np.ascontiguousarray(deflection[:, m, a])
    return columns
