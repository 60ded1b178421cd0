"""Design of a mounting system: the roll-mode decoupling solver and mount-system optimisation.

Design variables (:class:`DesignVariable`) are chosen by the user, each with bounds:

* ``position`` of a mount along global ``x``, ``y`` or ``z`` [m, relative to the CG]: the value *replaces*
  that component of the mount's position;
* ``orientation`` of a mount about global ``X``, ``Y`` or ``Z`` [rad]: the value replaces that angle of the
  decomposition R = Rz·Ry·Rx of the mount's rotation (paper notes, item 3; :func:`orientation_angles`);
* ``rate`` of a mount's element on axis ``u``, ``v``, ``w`` or ``all`` three [-]: the value is a *factor*
  on the element as it stands in the system passed in. ``part="element"`` (default) scales the whole
  dynamic stiffness, K(s) -> f K(s): Kelvin-Voigt k and c, a hysteretic k (loss factor kept), a table's k
  and c columns, a transfer function's numerator, and all five parameters of a hydraulic mount (k_r, c_r,
  m_M, c_M, k_M, which scales Eq. 3 exactly: the notch and peak stay where they are, as for a mount made
  bigger). ``part="rubber"`` scales only a hydraulic mount's main rubber, k_r and c_r, leaving the fluid
  path (m_M, c_M, k_M) alone; for the other element types it is the same as ``"element"``. Factors of
  several rate variables on one element multiply.

A variable may carry ``mirror``: the name of a second mount that mirrors the first in y (reflection in the
x-z plane through the CG), which receives the mirrored value: the same x and z position, the opposite y;
the opposite angle about X and Z and the same about Y (S Rz(c) Ry(b) Rx(a) S = Rz(-c) Ry(b) Rx(-a) with
S = diag(1, -1, 1)); the same rate factor. This is how symmetric pairs (mounts 1 and 2 of the paper's
Fig. 4) stay symmetric while they move.

:func:`decouple` (Secs. 8.3 and 9) maximises the kinetic-energy fraction of the target dof (roll ``rx``) in
the mode where it is largest, for the complex modes of the frequency-dependent system (or real modes).
:func:`optimize` places natural frequencies in bands, away from the idle firing frequency, with purity
thresholds and static deflection limits, by SLSQP or by differential evolution.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._common import refuse_bodies, refuse_geometric
from mountlab.analysis._complex import BODY_KINDS, ComplexModes
from mountlab.analysis._finite import checked
from mountlab.analysis._modes import modes
from mountlab.analysis._real import RealModes
from mountlab.errors import InputError
from mountlab.model.body import orientation_angles, rotation_xyz
from mountlab.model.design_spec import (
    STANDARD_GRAVITY,
    DesignVariable,
    RatePart,
    check_variables,
    mount_index,
    variable_targets,
)
from mountlab.model.elements import (
    Element,
    Hydraulic,
)
from mountlab.model.system import AXES, DOF_NAMES, System

__all__ = [
    "DIFF_STEP",
    "PENALTY_WEIGHT",
    "PURITY_GOAL",
    "STANDARD_GRAVITY",
    "DecouplingResult",
    "DesignVariable",
    "apply",
    "check_variables",
    "current_values",
    "decouple",
    "orientation_angles",
    "roll_purity",
    "scale_element",
]

FloatArray = NDArray[np.float64]

# decouple() stops trying further starts once the target purity reaches this.
PURITY_GOAL = 0.999
# Finite-difference step in the optimisers' coordinates, where every variable runs over [0, 1]: far above
# the eigensolver's noise (~1e-13) and small enough that the truncation error is ~1e-7 of a gradient.
DIFF_STEP = 1e-7
# Weight of the summed normalised constraint violations added to the objective for differential_evolution
# (an exact L1 penalty: each violation is scaled to O(1), the objective lies in [0, 1]).
PENALTY_WEIGHT = 10.0


# --- design variables ---------------------------------------------------------------------------------


def scale_element(element: Element, factor: float, part: RatePart = "element") -> Element:
    """The element with its dynamic stiffness scaled by ``factor`` (see the module docstring for ``part``)."""
    f = float(factor)
    if part == "rubber":
        if not isinstance(element, Hydraulic):
            raise InputError(
                f"part 'rubber' applies to hydraulic mounts only, not to a {element.kind} element"
            )
        return dataclasses.replace(element, k_r=element.k_r * f, c_r=element.c_r * f)
    return element.scaled(f)


def current_values(system: System, variables: Sequence[DesignVariable]) -> FloatArray:
    """The values the variables have in ``system`` (rate factors are 1)."""
    index = mount_index(system)
    check_variables(system, variables)
    out = np.empty(len(variables))
    for j, variable in enumerate(variables):
        mount = system.mounts[index[variable.mount]]
        axis = "xyz".find(variable.axis)
        if variable.kind == "position":
            out[j] = mount.position[axis]
        elif variable.kind == "orientation":
            out[j] = orientation_angles(mount.rotation)[axis]
        else:
            out[j] = 1.0
    return out


def apply(system: System, variables: Sequence[DesignVariable], values: ArrayLike) -> System:
    """A new system with the design variables set to ``values`` (SI; rate factors relative to ``system``).

    Mounts untouched by any variable are the same objects; an orientation variable rebuilds its mount's
    rotation from the (modified) angles of :func:`orientation_angles`.
    """
    vals = np.asarray(values, dtype=float).reshape(-1)
    if vals.size != len(variables):
        raise InputError(f"{vals.size} values for {len(variables)} design variables")
    check_variables(system, variables)
    refuse_geometric(system, "a design change")
    index = mount_index(system)
    positions: dict[int, FloatArray] = {}
    angles: dict[int, FloatArray] = {}
    factors: dict[int, FloatArray] = {}
    parts: dict[tuple[int, int], RatePart] = {}
    for variable, value in zip(variables, vals, strict=True):
        for name, v in variable_targets(variable, float(value)):
            i = index[name]
            mount = system.mounts[i]
            if variable.kind == "position":
                positions.setdefault(i, mount.position.copy())["xyz".find(variable.axis)] = v
            elif variable.kind == "orientation":
                angles.setdefault(i, orientation_angles(mount.rotation))["xyz".find(variable.axis)] = v
            else:
                axes = range(3) if variable.axis == "all" else [AXES.index(variable.axis)]
                f = factors.setdefault(i, np.ones(3))
                for a in axes:
                    f[a] *= v
                    if variable.part == "rubber":
                        parts[(i, a)] = "rubber"
    mounts = list(system.mounts)
    for i in sorted(set(positions) | set(angles) | set(factors)):
        mount = mounts[i]
        changes: dict[str, Any] = {}
        if i in positions:
            changes["position"] = positions[i]
        if i in angles:
            changes["rotation"] = rotation_xyz(angles[i])
        if i in factors:
            changes["elements"] = tuple(
                e if factors[i][a] == 1.0 else scale_element(e, factors[i][a], parts.get((i, a), "element"))
                for a, e in enumerate(mount.elements)
            )
            # A static curve scales with its axis's rate (its forces times the factor).
            changes["curves"] = tuple(
                c if c is None or factors[i][a] == 1.0 else c.scaled(float(factors[i][a]))
                for a, c in enumerate(mount.curves)
            )
        mounts[i] = dataclasses.replace(mount, **changes)
    return dataclasses.replace(system, mounts=tuple(mounts))


def _kept(system: System) -> tuple[int, ...]:
    dofs = getattr(system, "dofs", DOF_NAMES)
    return tuple(DOF_NAMES.index(d) for d in dofs)


def _dof_index(system: System, dof: str) -> int:
    if dof not in DOF_NAMES:
        raise InputError(f"unknown dof {dof!r}; use one of {', '.join(DOF_NAMES)}")
    i = DOF_NAMES.index(dof)
    if i not in _kept(system):
        raise InputError(f"dof {dof!r} is not among the system's kept dofs {list(system.dofs)}")
    return i


# --- modal quantities ----------------------------------------------------------------------------------


def _candidates(result: RealModes | ComplexModes, n_kept: int) -> NDArray[np.int_]:
    """Body modes: all real modes; complex modes of kind ``body`` (all but overdamped if too few)."""
    n = result.natural_frequencies_hz.size
    if isinstance(result, RealModes):
        return np.arange(n)
    body = np.array([k in BODY_KINDS for k in result.kinds])
    if body.sum() < n_kept:
        body = np.array([k != "overdamped" for k in result.kinds])
    return np.flatnonzero(body)


def _mode_shapes(result: RealModes | ComplexModes) -> NDArray[np.complex128]:
    return np.asarray(result.mode_shapes, dtype=complex)


def roll_purity(system: System, method: str = "mechanical", target: str = "rx") -> tuple[float, float]:
    """(purity, frequency [Hz]) of the mode with the largest KE fraction in ``target`` among body modes.

    The purity is that mode's KE fraction of ``target`` (right vectors for complex modes, paper notes
    item 7); 1 for a mode that moves in ``target`` alone.
    """
    t = _dof_index(system, target)
    result = modes(system, method)
    cand = _candidates(result, len(_kept(system)))
    r = int(cand[np.argmax(result.ke_fractions[cand, t])])
    return float(result.ke_fractions[r, t]), float(result.natural_frequencies_hz[r])


# --- decoupling ------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class DecouplingResult:
    """Outcome of :func:`decouple`.

    Attributes
    ----------
    variables : tuple of DesignVariable
    values, initial_values : ndarray, shape (n_variables,) [SI]
        Found values and the values in the system passed in (rate factors 1).
    target : str
        The dof decoupled (``"rx"``: roll).
    method : str
        Modes method the purity was computed with.
    purity_before, purity_after : float
        KE fraction of ``target`` in the mode where it is largest, before and after.
    frequency_before_hz, frequency_after_hz : float [Hz]
        That mode's natural frequency.
    system : System
        The decoupled system (``apply(system, variables, values)``).
    success : bool
        ``purity_after >= purity_goal``.
    purity_goal : float
    iterations : int
        Optimiser iterations (residual evaluations of least_squares, summed over starts).
    evaluations : int
        Modal solutions, finite differences included.
    starts : int
        Starting points tried.
    elapsed_s : float [s]
    message : str
    """

    variables: tuple[DesignVariable, ...]
    values: FloatArray
    initial_values: FloatArray
    target: str
    method: str
    purity_before: float
    purity_after: float
    frequency_before_hz: float
    frequency_after_hz: float
    system: System
    success: bool
    purity_goal: float
    iterations: int
    evaluations: int
    starts: int
    elapsed_s: float
    message: str

    def to_dict(self) -> dict[str, Any]:
        return {
            "target": self.target,
            "method": self.method,
            "success": self.success,
            "purity_goal": self.purity_goal,
            "purity": {"before": self.purity_before, "after": self.purity_after},
            "frequency_hz": {"before": self.frequency_before_hz, "after": self.frequency_after_hz},
            "variables": [
                {
                    "name": v.label,
                    "mirror": v.mirror,
                    "lower": v.lower,
                    "upper": v.upper,
                    "before": float(b),
                    "after": float(a),
                }
                for v, b, a in zip(self.variables, self.initial_values, self.values, strict=True)
            ],
            "iterations": self.iterations,
            "evaluations": self.evaluations,
            "starts": self.starts,
            "elapsed_s": self.elapsed_s,
            "message": self.message,
        }


class _Box:
    """Maps the optimisers' unit box [0, 1]^n to the variables' bounds."""

    def __init__(self, variables: Sequence[DesignVariable]) -> None:
        self.lower = np.array([v.lower for v in variables])
        self.upper = np.array([v.upper for v in variables])

    def values(self, x: FloatArray) -> FloatArray:
        return np.asarray(self.lower + np.clip(x, 0.0, 1.0) * (self.upper - self.lower), dtype=float)

    def unit(self, values: FloatArray) -> FloatArray:
        return np.asarray(np.clip((values - self.lower) / (self.upper - self.lower), 0.0, 1.0), dtype=float)


def _purity_residuals(system: System, method: str, t: int) -> tuple[FloatArray, float, float]:
    """Smooth residuals that vanish for a pure ``t`` mode, with the purity and frequency of that mode.

    For the mode u with the largest KE fraction in dof t, r_i = sqrt(M_ii / M_tt) u_i / u_t (real and
    imaginary parts) over the other kept dofs: analytic in the design where the eigenvalue is simple,
    unlike the fraction itself, so Gauss-Newton converges fast; Σ|r_i|² = (1 - ξ_t)/ξ_t when M is diagonal.
    """
    result = modes(system, method)
    kept = _kept(system)
    cand = _candidates(result, len(kept))
    r = int(cand[np.argmax(result.ke_fractions[cand, t])])
    u = _mode_shapes(result)[:, r]
    weight = np.sqrt(np.abs(np.diag(system.body.mass_matrix)))
    z = weight * u / (weight[t] * u[t])
    others = [i for i in kept if i != t]
    res = np.concatenate([z[others].real, z[others].imag])
    return res, float(result.ke_fractions[r, t]), float(result.natural_frequencies_hz[r])


@checked("decoupling solver")
def decouple(
    system: System,
    variables: Sequence[DesignVariable],
    method: Literal["mechanical", "tf", "tf-paper", "real"] = "mechanical",
    target: str = "rx",
    *,
    starts: int = 4,
    seed: int = 0,
    purity_goal: float = PURITY_GOAL,
    max_evaluations: int = 200,
    case: str | None = None,
) -> DecouplingResult:
    """Find variable values that decouple the ``target`` (roll) mode: maximise its KE fraction.

    Bounded nonlinear least squares (``scipy.optimize.least_squares``, trust-region reflective) on the
    residuals of :func:`_purity_residuals` (the off-target components of the target-dominant mode,
    relative to its target component), from the current design and then from up to ``starts - 1`` seeded
    uniform random points in the bounds, until ``purity_goal`` is reached. The best start wins. A design
    that already meets ``purity_goal`` within the bounds is returned unchanged.

    Parameters
    ----------
    system : System
    variables : sequence of DesignVariable
    method : {"mechanical", "tf", "tf-paper", "real"}
        Modes the purity is measured on: the complex modes of the frequency-dependent system (Methods III
        and II) or real modes at static stiffness.
    target : str
        The dof whose mode should be pure (default roll, ``"rx"``).
    starts : int
        Most starting points to try.
    seed : int
        Seed of ``numpy.random.default_rng`` for the random starts.
    purity_goal : float
        Purity at which the search stops, and the success criterion.
    max_evaluations : int
        Residual evaluations per start (``max_nfev`` of least_squares).
    case : str or None
        A load case of the system: the purity is that of the operating point of the case, solved again
        for every candidate design (:func:`mountlab.operating_point`); the result's ``system`` is the
        unloaded design.
    """
    refuse_bodies(system, "decoupling")
    from scipy.optimize import least_squares

    from mountlab.analysis._operating import operating_point

    def at(candidate: System) -> System:
        return candidate if case is None else operating_point(candidate, case).system

    if not variables:
        raise InputError("no design variables; give at least one (e.g. a mount's orientation about x)")
    if starts < 1:
        raise InputError(f"starts must be at least 1, got {starts}")
    t = _dof_index(system, target)
    clock = time.perf_counter()
    variables = tuple(variables)
    initial = current_values(system, variables)
    box = _Box(variables)
    purity_before, f_before = roll_purity(at(system), method, target)
    count = [0]

    def fun(x: FloatArray) -> FloatArray:
        count[0] += 1
        res, _, _ = _purity_residuals(at(apply(system, variables, box.values(x))), method, t)
        return res

    inside = bool(np.all((initial >= box.lower) & (initial <= box.upper)))
    if purity_before >= purity_goal and inside:
        # Already decoupled (and inside the bounds): do not move mounts for a gain nobody asked for.
        return DecouplingResult(
            variables=variables,
            values=initial,
            initial_values=initial,
            target=target,
            method=method,
            purity_before=purity_before,
            purity_after=purity_before,
            frequency_before_hz=f_before,
            frequency_after_hz=f_before,
            system=system,
            success=True,
            purity_goal=purity_goal,
            iterations=0,
            evaluations=0,
            starts=0,
            elapsed_s=time.perf_counter() - clock,
            message="the design already meets the purity goal; nothing changed",
        )
    rng = np.random.default_rng(seed)
    x_starts = [box.unit(initial)] + [rng.uniform(0.0, 1.0, len(variables)) for _ in range(starts - 1)]
    best: tuple[float, FloatArray, float] | None = None
    iterations = 0
    tried = 0
    message = ""
    for x0 in x_starts:
        tried += 1
        sol = least_squares(
            fun,
            x0,
            bounds=(0.0, 1.0),
            method="trf",
            diff_step=DIFF_STEP,
            xtol=1e-12,
            ftol=1e-12,
            gtol=1e-12,
            max_nfev=max_evaluations,
        )
        iterations += int(sol.nfev)
        purity, freq = roll_purity(at(apply(system, variables, box.values(sol.x))), method, target)
        if best is None or purity > best[0]:
            best = (purity, np.asarray(sol.x, dtype=float), freq)
            message = str(sol.message)
        if best[0] >= purity_goal:
            break
    assert best is not None
    purity_after, x_best, f_after = best
    values = box.values(x_best)
    return DecouplingResult(
        variables=variables,
        values=values,
        initial_values=initial,
        target=target,
        method=method,
        purity_before=purity_before,
        purity_after=purity_after,
        frequency_before_hz=f_before,
        frequency_after_hz=f_after,
        system=apply(system, variables, values),
        success=purity_after >= purity_goal,
        purity_goal=purity_goal,
        iterations=iterations,
        evaluations=count[0],
        starts=tried,
        elapsed_s=time.perf_counter() - clock,
        message=message,
    )
