"""Mount-system optimisation: frequency bands, idle-firing separation, decoupling and static deflection.

Split from :mod:`mountlab.design._decouple` (design variables and the decoupling solver), which it builds on.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._common import refuse_bodies
from mountlab.analysis._complex import ComplexModes
from mountlab.analysis._finite import checked
from mountlab.analysis._modes import modes
from mountlab.analysis._operating import operating_point
from mountlab.analysis._real import RealModes
from mountlab.analysis._static import static
from mountlab.design._decouple import (
    DIFF_STEP,
    PENALTY_WEIGHT,
    _Box,
    _candidates,
    _dof_index,
    _kept,
    apply,
    check_variables,
    current_values,
)
from mountlab.errors import InputError
from mountlab.model.design_spec import (
    BACKENDS,
    MAX_EVALUATIONS,
    MAX_MAXITER,
    MAX_POPSIZE,
    MAX_SEED,
    Backend,
    DesignSpec,
    FrequencyBand,
    IdleFiring,
    PurityTarget,
    StaticLimits,
    search_problem,
)
from mountlab.model.system import DOF_NAMES, System

__all__ = [
    "BACKENDS",
    "MAX_EVALUATIONS",
    "MAX_MAXITER",
    "MAX_POPSIZE",
    "MAX_SEED",
    "Backend",
    "DesignEvaluation",
    "DesignSpec",
    "FrequencyBand",
    "IdleFiring",
    "OptimizationResult",
    "PurityTarget",
    "StaticLimits",
    "evaluate_design",
    "optimize",
    "search_problem",
]

FloatArray = NDArray[np.float64]
# --- evaluation ----------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DesignEvaluation:
    """Everything the constraints of a spec look at, for one design.

    Attributes
    ----------
    frequency_hz, purity : dict of str -> float
        Natural frequency [Hz] and KE fraction in the dof, of the mode identified with each dof (NaN when
        no mode is left for it).
    body_frequencies_hz : ndarray [Hz]
        All body modes.
    deflection : dict of (case, mount) -> float [m]
    objective : float
        Mean coupling 1 - ξ over the purity dofs (over the band dofs when there are none; 0 when neither).
    constraints : ndarray
        Normalised inequality constraints, feasible where >= 0.
    """

    frequency_hz: dict[str, float]
    purity: dict[str, float]
    body_frequencies_hz: FloatArray
    deflection: dict[tuple[str, str], float]
    objective: float
    constraints: FloatArray


def _identify(result: RealModes | ComplexModes, kept: tuple[int, ...]) -> dict[int, int]:
    """dof -> mode: the assignment of kept dofs to distinct body modes that maximises the summed KE
    fractions (scipy's linear_sum_assignment); a dof left without a mode (fewer modes) is missing."""
    from scipy.optimize import linear_sum_assignment

    cand = _candidates(result, len(kept))
    fractions = result.ke_fractions[np.ix_(cand, np.array(kept, dtype=int))]
    rows, cols = linear_sum_assignment(-fractions)
    return {kept[int(c)]: int(cand[int(r)]) for r, c in zip(rows, cols, strict=True)}


def _static_deflections(system: System, limits: StaticLimits) -> list[tuple[str, FloatArray]]:
    """(case, deflection (n_mounts, 3) [m]) per static case: the file's load cases at their exact
    equilibrium on the static curves when it has any, else the linear weight and torque cases."""
    if system.load_cases:
        if limits.drive_torque or limits.reverse_torque:
            raise InputError(
                "static: the system file has load_cases, so the static limits are checked in them; drop "
                "drive_torque and reverse_torque from the spec (give them as load cases of the file)"
            )
        return [(c.name, operating_point(system, c).deflection) for c in system.load_cases]
    return [
        (case, static(dataclasses.replace(system, excitation=load)).deflection)
        for case, load in limits.cases(system.body.mass)
    ]


def evaluate_design(system: System, spec: DesignSpec) -> DesignEvaluation:
    """Modal and static quantities of ``system`` and the spec's normalised constraints.

    Modes are identified with dofs by an assignment that maximises the summed KE fractions over distinct
    body modes (so two modes cannot claim the same dof even when coupling makes both lean the same way).
    Constraints, each scaled to O(1) and feasible where >= 0:

    * band: (f - low)/(high - low) and (high - f)/(high - low);
    * idle: (min over body modes |f - f_fire| - margin) / margin;
    * purity: (ξ - minimum) / (1 - minimum);
    * static: 1 - deflection / limit, per load case and mount.

    With ``spec.case`` the modes are those of the operating point of that load case.
    """
    refuse_bodies(system, "a design evaluation")
    kept = _kept(system)
    for dof in [b.dof for b in spec.bands] + [p.dof for p in spec.purity]:
        _dof_index(system, dof)
    modal = system if spec.case is None else operating_point(system, spec.case).system
    result = modes(modal, spec.method)
    assignment = _identify(result, kept)
    freq: dict[str, float] = {}
    purity: dict[str, float] = {}
    for dof in {*(b.dof for b in spec.bands), *(p.dof for p in spec.purity)}:
        i = DOF_NAMES.index(dof)
        r = assignment.get(i)
        freq[dof] = float("nan") if r is None else float(result.natural_frequencies_hz[r])
        purity[dof] = float("nan") if r is None else float(result.ke_fractions[r, i])
    body = result.natural_frequencies_hz[_candidates(result, len(kept))]
    g: list[float] = []
    for band in spec.bands:
        f, width = freq[band.dof], band.high_hz - band.low_hz
        g += [(f - band.low_hz) / width, (band.high_hz - f) / width] if np.isfinite(f) else [-1.0, -1.0]
    if spec.idle is not None:
        gap = float(np.min(np.abs(body - spec.idle.firing_frequency_hz)))
        g.append((gap - spec.idle.margin_hz) / spec.idle.margin_hz)
    for target in spec.purity:
        xi = purity[target.dof]
        g.append((xi - target.minimum) / (1.0 - target.minimum) if np.isfinite(xi) else -1.0)
    deflection: dict[tuple[str, str], float] = {}
    if spec.static is not None:
        for case, d_case in _static_deflections(system, spec.static):
            for name, d in zip((m.name for m in system.mounts), d_case, strict=True):
                value = float(np.linalg.norm(d))
                deflection[(case, name)] = value
                g.append(1.0 - value / spec.static.limit_for(name))
    dofs = [p.dof for p in spec.purity] or [b.dof for b in spec.bands]
    coupling = [1.0 - purity[d] if np.isfinite(purity[d]) else 1.0 for d in dofs]
    objective = float(np.mean(coupling)) if coupling else 0.0
    return DesignEvaluation(
        frequency_hz=freq,
        purity=purity,
        body_frequencies_hz=np.asarray(body, dtype=float),
        deflection=deflection,
        objective=objective,
        constraints=np.asarray(g, dtype=float),
    )


# --- optimisation ------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class OptimizationResult:
    """Outcome of :func:`optimize`.

    Attributes
    ----------
    spec : DesignSpec
    values, initial_values : ndarray, shape (n_variables,) [SI]
    system : System
        The optimised system.
    table : tuple of dict
        Before/after rows ``{quantity, unit, before, after, limit, ok}``: each variable (mm, deg, factor),
        each band frequency [Hz], the idle gap [Hz], each purity (fraction 0..1) and each mount's static
        deflection per load case [mm]; ``ok`` judges ``after`` against ``limit``.
    objective_before, objective_after : float
        Mean coupling 1 - ξ (see :func:`evaluate_design`).
    success : bool
        Every row ok after.
    backend : str
    evaluations : int
        Designs evaluated (each one modal solution and the static cases).
    elapsed_s : float [s]
    message : str
        The optimiser's own message.
    """

    spec: DesignSpec
    values: FloatArray
    initial_values: FloatArray
    system: System
    table: tuple[dict[str, Any], ...]
    objective_before: float
    objective_after: float
    success: bool
    backend: str
    evaluations: int
    elapsed_s: float
    message: str

    def to_dict(self) -> dict[str, Any]:
        return {
            "success": self.success,
            "backend": self.backend,
            "method": self.spec.method,
            "objective": {"before": self.objective_before, "after": self.objective_after},
            "table": [{k: _finite_or_none(v) for k, v in row.items()} for row in self.table],
            "evaluations": self.evaluations,
            "elapsed_s": self.elapsed_s,
            "message": self.message,
        }


def _finite_or_none(value: Any) -> Any:
    """NaN (a dof left without a mode) -> None, so that the table is strict JSON."""
    return None if isinstance(value, float) and not np.isfinite(value) else value


def _rows(
    system_before: System,
    spec: DesignSpec,
    before: DesignEvaluation,
    after: DesignEvaluation,
    values_before: FloatArray,
    values_after: FloatArray,
) -> tuple[dict[str, Any], ...]:
    rows: list[dict[str, Any]] = []

    def row(quantity: str, unit: str, b: float, a: float, limit: str, ok: bool) -> None:
        rows.append({"quantity": quantity, "unit": unit, "before": b, "after": a, "limit": limit, "ok": ok})

    for v, b, a in zip(spec.variables, values_before, values_after, strict=True):
        name = v.label + (f" (mirror {v.mirror})" if v.mirror else "")
        lo, hi = v.to_display(v.lower), v.to_display(v.upper)
        row(name, v.display_unit, v.to_display(b), v.to_display(a), f"{lo:.6g} to {hi:.6g}", True)
    for band in spec.bands:
        a = after.frequency_hz[band.dof]
        ok = bool(np.isfinite(a) and band.low_hz <= a <= band.high_hz)
        limit = f"{band.low_hz:.6g} to {band.high_hz:.6g}"
        row(f"frequency {band.dof}", "Hz", before.frequency_hz[band.dof], a, limit, ok)
    if spec.idle is not None:
        f_fire, margin = spec.idle.firing_frequency_hz, spec.idle.margin_hz
        gap_b = float(np.min(np.abs(before.body_frequencies_hz - f_fire)))
        gap_a = float(np.min(np.abs(after.body_frequencies_hz - f_fire)))
        row(f"gap to idle firing {f_fire:.4g} Hz", "Hz", gap_b, gap_a, f">= {margin:.6g}", gap_a >= margin)
    for target in spec.purity:
        a = after.purity[target.dof]
        ok = bool(np.isfinite(a) and a >= target.minimum)
        row(f"purity {target.dof}", "-", before.purity[target.dof], a, f">= {target.minimum:.6g}", ok)
    if spec.static is not None:
        for (case, name), a in after.deflection.items():
            most = spec.static.limit_for(name)
            b = before.deflection[(case, name)]
            row(f"deflection {name}, {case}", "mm", b * 1e3, a * 1e3, f"<= {most * 1e3:.6g}", a <= most)
    return tuple(rows)


@checked("optimisation", skip=("table",))
def optimize(system: System, spec: DesignSpec) -> OptimizationResult:
    """Optimise the design variables of ``spec`` for ``system``.

    Minimise the mean coupling 1 - ξ of the purity dofs (see :func:`evaluate_design`) subject to the
    spec's band, idle, purity and static constraints, the variables within their bounds (mount-rate
    bounds are the bounds of rate variables). All variables are mapped to [0, 1].

    * ``backend="minimize"``: SLSQP (``scipy.optimize.minimize``) from the current design with explicit
      inequality constraints and finite-difference gradients (step :data:`DIFF_STEP`), ``spec.maxiter``
      iterations at most.
    * ``backend="differential_evolution"``: a global search (``scipy.optimize.differential_evolution``,
      seeded with ``spec.seed``, ``spec.popsize`` per variable, ``spec.maxiter`` generations, the current
      design in the initial population) on the objective plus :data:`PENALTY_WEIGHT` × the summed
      constraint violations (an exact L1 penalty: constraints cannot be handed to the population search
      as cheaply), then an SLSQP polish with explicit constraints from its best point, kept if it is not
      worse in the penalised measure.
    """
    refuse_bodies(system, "optimisation")
    from scipy.optimize import differential_evolution, minimize

    clock = time.perf_counter()
    variables = spec.variables
    check_variables(system, variables)
    initial = current_values(system, variables)
    box = _Box(variables)
    cache: dict[bytes, DesignEvaluation] = {}

    def evaluate(x: FloatArray) -> DesignEvaluation:
        key = np.asarray(x, dtype=float).tobytes()
        hit = cache.get(key)
        if hit is None:
            if len(cache) > 256:
                cache.clear()
            hit = evaluate_design(apply(system, variables, box.values(x)), spec)
            cache[key] = hit
            count[0] += 1
        return hit

    count = [0]

    def merit(x: FloatArray) -> float:
        ev = evaluate(x)
        return ev.objective + PENALTY_WEIGHT * float(np.sum(np.clip(-ev.constraints, 0.0, None)))

    def slsqp(x0: FloatArray, maxiter: int) -> tuple[FloatArray, str]:
        constraints = []
        if evaluate(x0).constraints.size:
            constraints = [{"type": "ineq", "fun": lambda x: evaluate(x).constraints}]
        sol = minimize(
            lambda x: evaluate(x).objective,
            x0,
            method="SLSQP",
            bounds=[(0.0, 1.0)] * len(variables),
            constraints=constraints,
            options={"maxiter": maxiter, "eps": DIFF_STEP, "ftol": 1e-9},
        )
        return np.clip(np.asarray(sol.x, dtype=float), 0.0, 1.0), str(sol.message)

    x0 = box.unit(initial)
    if spec.backend == "minimize":
        x_best, message = slsqp(x0, spec.maxiter)
        if merit(x_best) > merit(x0):
            x_best = x0
    else:
        rng = np.random.default_rng(spec.seed)
        n_pop = max(5, spec.popsize * len(variables))
        population = rng.uniform(0.0, 1.0, (n_pop, len(variables)))
        population[0] = x0
        de = differential_evolution(
            merit,
            bounds=[(0.0, 1.0)] * len(variables),
            init=population,
            maxiter=spec.maxiter,
            seed=spec.seed,
            polish=False,
            tol=1e-8,
            updating="immediate",
        )
        x_de = np.asarray(de.x, dtype=float)
        x_pol, message_pol = slsqp(x_de, spec.maxiter)
        if merit(x_pol) <= merit(x_de):
            x_best, message = x_pol, f"{de.message}; polish: {message_pol}"
        else:
            x_best, message = x_de, f"{de.message}; polish not kept: {message_pol}"
    values = box.values(x_best)
    new_system = apply(system, variables, values)
    before = evaluate_design(system, spec)
    after = evaluate(x_best)
    table = _rows(system, spec, before, after, initial, values)
    return OptimizationResult(
        spec=spec,
        values=values,
        initial_values=initial,
        system=new_system,
        table=table,
        objective_before=before.objective,
        objective_after=after.objective,
        success=all(r["ok"] for r in table),
        backend=spec.backend,
        evaluations=count[0],
        elapsed_s=time.perf_counter() - clock,
        message=message,
    )
