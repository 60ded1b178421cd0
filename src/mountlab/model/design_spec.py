"""The inputs of design studies: design variables and the optimisation specification.

Frozen input objects (read from spec files by ``mountlab.io.spec_file``, used by ``mountlab.design``):
:class:`DesignVariable` (what a design run may change, with bounds; see ``mountlab.design._decouple`` for
how a variable acts on a system) and :class:`DesignSpec` (bands, idle firing, purity targets, static
limits and the search settings of :func:`mountlab.optimize`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from mountlab.errors import InputError
from mountlab.model.limits import MAX_POSITION
from mountlab.model.system import AXES, DOF_NAMES, Excitation, System

__all__ = [
    "BACKENDS",
    "MAX_EVALUATIONS",
    "MAX_MAXITER",
    "MAX_POPSIZE",
    "MAX_SEED",
    "STANDARD_GRAVITY",
    "VARIABLE_AXES",
    "Backend",
    "DesignSpec",
    "DesignVariable",
    "FrequencyBand",
    "IdleFiring",
    "PurityTarget",
    "RatePart",
    "StaticLimits",
    "VariableKind",
    "check_variables",
    "search_problem",
]

# Standard gravity [m/s^2] (CGPM 1901) for the weight load case: m g along -z.
STANDARD_GRAVITY = 9.80665
VariableKind = Literal["position", "orientation", "rate"]
RatePart = Literal["element", "rubber"]
VARIABLE_AXES: dict[str, tuple[str, ...]] = {
    "position": ("x", "y", "z"),
    "orientation": ("x", "y", "z"),
    "rate": (*AXES, "all"),
}


@dataclass(frozen=True)
class DesignVariable:
    """One design variable with its bounds (SI: m, rad, or a dimensionless rate factor).

    Parameters
    ----------
    mount : str
        Name of the mount it acts on.
    kind : {"position", "orientation", "rate"}
    axis : str
        ``x``, ``y`` or ``z`` for position (global axis) and orientation (angle about global X, Y, Z);
        ``u``, ``v``, ``w`` or ``all`` for rate.
    lower, upper : float [m, rad or -]
        Bounds, ``lower < upper``; a rate's lower bound must be positive.
    mirror : str or None
        A mount that mirrors ``mount`` in y and gets the mirrored value (see the module docstring).
    part : {"element", "rubber"}
        For rate variables: scale the whole element, or only a hydraulic mount's k_r and c_r.
    """

    mount: str
    kind: VariableKind
    axis: str
    lower: float
    upper: float
    mirror: str | None = None
    part: RatePart = "element"

    def __post_init__(self) -> None:
        if self.kind not in VARIABLE_AXES:
            raise InputError(f"unknown variable kind {self.kind!r}; use position, orientation or rate")
        allowed = VARIABLE_AXES[self.kind]
        if self.axis not in allowed:
            raise InputError(f"a {self.kind} variable needs axis {' | '.join(allowed)}, got {self.axis!r}")
        lo, hi = float(self.lower), float(self.upper)
        if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
            raise InputError(
                f"bounds of {self.label} must be finite with lower < upper, got [{lo:g}, {hi:g}]"
            )
        if self.kind == "position" and max(abs(lo), abs(hi)) > MAX_POSITION:
            raise InputError(
                f"the bounds of {self.label} reach {max(abs(lo), abs(hi)):g} m; a position lies within "
                f"{MAX_POSITION:g} m of the CG (check the units)"
            )
        if self.kind == "orientation" and max(abs(lo), abs(hi)) > 2.0 * np.pi:
            raise InputError(f"the bounds of {self.label} must lie within one turn (±360 deg)")
        if self.kind == "rate" and not lo > 0:
            raise InputError(f"a rate factor must stay positive: the lower bound of {self.label} is {lo:g}")
        if self.mirror is not None and self.mirror == self.mount:
            raise InputError(f"mount {self.mount!r} cannot mirror itself; name the other mount of the pair")
        if self.part not in ("element", "rubber"):
            raise InputError(f"part must be 'element' or 'rubber', got {self.part!r}")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    @property
    def label(self) -> str:
        """E.g. ``'1.orientation.x'`` or ``'3.rate.w'``."""
        text = f"{self.mount}.{self.kind}.{self.axis}"
        if self.kind == "rate" and self.part == "rubber":
            text += "(rubber)"
        return text

    @property
    def display_unit(self) -> str:
        return {"position": "mm", "orientation": "deg", "rate": "-"}[self.kind]

    def to_display(self, value: float) -> float:
        """SI value -> mm, deg or factor."""
        if self.kind == "position":
            return float(value) * 1e3
        if self.kind == "orientation":
            return float(np.degrees(value))
        return float(value)

    def mirrored(self, value: float) -> float:
        """The value the mirror mount receives (reflection in the x-z plane)."""
        if self.kind == "position" and self.axis == "y":
            return -value
        if self.kind == "orientation" and self.axis in ("x", "z"):
            return -value
        return value


def mount_index(system: System) -> dict[str, int]:
    return {m.name: i for i, m in enumerate(system.mounts)}


def variable_targets(variable: DesignVariable, value: float) -> list[tuple[str, float]]:
    pairs = [(variable.mount, value)]
    if variable.mirror is not None:
        pairs.append((variable.mirror, variable.mirrored(value)))
    return pairs


def check_variables(system: System, variables: Sequence[DesignVariable]) -> None:
    """Raise :class:`InputError` for unknown mounts or two variables that set the same quantity."""
    index = mount_index(system)
    names = ", ".join(repr(n) for n in index)
    seen: dict[tuple[str, str, str], str] = {}
    for variable in variables:
        for name in (variable.mount, variable.mirror):
            if name is not None and name not in index:
                raise InputError(f"{variable.label}: no mount named {name!r}; the mounts are {names}")
        if variable.kind == "rate":
            continue  # rate factors multiply
        for name, _ in variable_targets(variable, 0.0):
            key = (name, variable.kind, variable.axis)
            if key in seen:
                raise InputError(
                    f"{variable.label} and {seen[key]} both set {variable.kind} {variable.axis} of mount "
                    f"{name!r}; give each quantity one variable"
                )
            seen[key] = variable.label


Backend = Literal["minimize", "differential_evolution"]
BACKENDS: tuple[str, ...] = ("minimize", "differential_evolution")

# Bounds of the search: generations (SLSQP iterations), population per variable, and the number of
# modal analyses one run may cost (DE: max(5, popsize * n_variables) * (maxiter + 1) plus the SLSQP
# polish; SLSQP: maxiter * (n_variables + 1), finite-difference gradients). 10^6 analyses of ~1 ms
# each are about a quarter of an hour.
MAX_MAXITER = 10_000
MAX_POPSIZE = 200
MAX_EVALUATIONS = 1_000_000
# Seeds as numpy's legacy RandomState takes them: 0 .. 2**32 - 1.
MAX_SEED = 2**32 - 1


def search_problem(
    backend: str, n_variables: int, seed: int, maxiter: int, popsize: int
) -> tuple[str, str] | None:
    """(field, message) for a seed, maxiter or popsize out of bounds or a run too costly, else None."""
    if not 0 <= seed <= MAX_SEED:
        return "seed", f"the seed must be an integer from 0 to {MAX_SEED} (2**32 - 1), got {seed}"
    if backend == "differential_evolution":
        cost = max(5, popsize * n_variables) * (maxiter + 1) + maxiter * (n_variables + 1)
        costly = "popsize"
    else:
        cost = maxiter * (n_variables + 1)
        costly = "maxiter"
    request = (
        f"maxiter {maxiter} with popsize {popsize} and {n_variables} variables ({backend}) would cost up "
        f"to {cost:,} modal analyses"
    )
    for field, value, bound in (("maxiter", maxiter, MAX_MAXITER), ("popsize", popsize, MAX_POPSIZE)):
        if not 1 <= value <= bound:
            return field, f"{field} is {value}; give an integer from 1 to {bound} ({request})"
    if cost > MAX_EVALUATIONS:
        return costly, f"{request}, more than the limit of {MAX_EVALUATIONS:,}; lower maxiter or popsize"
    return None


@dataclass(frozen=True)
class FrequencyBand:
    """The mode identified with ``dof`` (see :func:`evaluate_design`) must lie in [low_hz, high_hz]."""

    dof: str
    low_hz: float
    high_hz: float

    def __post_init__(self) -> None:
        if self.dof not in DOF_NAMES:
            raise InputError(f"unknown dof {self.dof!r} for a band; use one of {', '.join(DOF_NAMES)}")
        if not (0 <= self.low_hz < self.high_hz and np.isfinite(self.high_hz)):
            raise InputError(
                f"band {self.dof}: need 0 <= low < high, got [{self.low_hz:g}, {self.high_hz:g}] Hz"
            )


@dataclass(frozen=True)
class IdleFiring:
    """Every body mode must stay ``margin_hz`` away from the idle firing frequency (cylinders/2 × rpm/60)."""

    rpm: float
    cylinders: int
    margin_hz: float

    def __post_init__(self) -> None:
        if not self.rpm > 0 or self.cylinders < 1 or not self.margin_hz > 0:
            raise InputError(
                f"idle needs rpm > 0, cylinders >= 1 and margin > 0, got rpm {self.rpm:g}, "
                f"cylinders {self.cylinders}, margin {self.margin_hz:g} Hz"
            )

    @property
    def firing_frequency_hz(self) -> float:
        """Firing order of a four-stroke engine: cylinders/2 firings per revolution [Hz]."""
        return self.cylinders / 2.0 * self.rpm / 60.0


@dataclass(frozen=True)
class PurityTarget:
    """The mode identified with ``dof`` must have a KE fraction in ``dof`` of at least ``minimum``."""

    dof: str
    minimum: float

    def __post_init__(self) -> None:
        if self.dof not in DOF_NAMES:
            raise InputError(f"unknown dof {self.dof!r} for purity; use one of {', '.join(DOF_NAMES)}")
        if not 0 < self.minimum < 1:
            raise InputError(f"purity {self.dof}: the threshold must lie in (0, 1), got {self.minimum:g}")


@dataclass(frozen=True)
class StaticLimits:
    """Static deflection limits under weight and drive torque (stiffness at 0 Hz), or under the load cases.

    When the system file has ``load_cases``, the limits apply in each of them, at the exact-kinematics
    equilibrium on the axes' static curves (:func:`mountlab.operating_point`); ``drive_torque`` and
    ``reverse_torque`` must then be 0 (give them as load cases). Otherwise, linear at K(0): ``weight``
    (m g along -z at the CG); ``weight + drive`` (plus ``drive_torque`` about +x) when ``drive_torque`` is
    not 0; ``weight - reverse`` (minus ``reverse_torque`` about x) when ``reverse_torque`` is not 0. The
    deflection of a mount is the length of its elastic-centre displacement (the norm of its u, v, w
    deflections).

    Parameters
    ----------
    max_deflection : float [m]
        Limit for every mount not in ``per_mount``.
    drive_torque, reverse_torque : float [N m]
    per_mount : tuple of (str, float [m])
        Mount-specific limits.
    """

    max_deflection: float
    drive_torque: float = 0.0
    reverse_torque: float = 0.0
    per_mount: tuple[tuple[str, float], ...] = ()

    def __post_init__(self) -> None:
        limits = [self.max_deflection, *(v for _, v in self.per_mount)]
        if not all(np.isfinite(v) and v > 0 for v in limits):
            raise InputError("static deflection limits must be positive lengths")

    def limit_for(self, mount: str) -> float:
        return dict(self.per_mount).get(mount, self.max_deflection)

    def cases(self, mass: float) -> list[tuple[str, Excitation]]:
        weight = np.array([0.0, 0.0, -mass * STANDARD_GRAVITY])
        roll = np.array([1.0, 0.0, 0.0])
        out = [("weight", Excitation(force=weight))]
        if self.drive_torque:
            out.append(("weight + drive", Excitation(force=weight, torque=self.drive_torque * roll)))
        if self.reverse_torque:
            out.append(("weight - reverse", Excitation(force=weight, torque=-self.reverse_torque * roll)))
        return out


@dataclass(frozen=True)
class DesignSpec:
    """What :func:`optimize` varies, requires and how it searches.

    Parameters
    ----------
    variables : tuple of DesignVariable
    bands : tuple of FrequencyBand
    idle : IdleFiring or None
    purity : tuple of PurityTarget
    static : StaticLimits or None
    method : str
        Modes method: ``"mechanical"``, ``"tf"``, ``"tf-paper"`` or ``"real"``.
    backend : {"minimize", "differential_evolution"}
    seed : int
        Seed of differential evolution.
    maxiter : int
        SLSQP iterations, or differential-evolution generations (then also the SLSQP polish's).
    popsize : int
        Differential-evolution population per variable.
    case : str or None
        A load case of the system: the modal requirements (bands, idle, purity) are judged at its
        operating point, solved again for every design; None: at the unloaded system.
    source : str or None
        The spec file, for messages.
    """

    variables: tuple[DesignVariable, ...]
    bands: tuple[FrequencyBand, ...] = ()
    idle: IdleFiring | None = None
    purity: tuple[PurityTarget, ...] = ()
    static: StaticLimits | None = None
    method: str = "mechanical"
    backend: Backend = "minimize"
    seed: int = 0
    maxiter: int = 60
    popsize: int = 8
    source: str | None = None
    case: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "variables", tuple(self.variables))
        object.__setattr__(self, "bands", tuple(self.bands))
        object.__setattr__(self, "purity", tuple(self.purity))
        if not self.variables:
            raise InputError("no design variables; give at least one")
        if self.backend not in BACKENDS:
            raise InputError(f"unknown backend {self.backend!r}; use {' or '.join(BACKENDS)}")
        problem = search_problem(self.backend, len(self.variables), self.seed, self.maxiter, self.popsize)
        if problem is not None:
            raise InputError(f"{problem[0]}: {problem[1]}")
        for what, items in (("bands", self.bands), ("purity", self.purity)):
            dofs = [item.dof for item in items]
            if len(set(dofs)) != len(dofs):
                raise InputError(f"{what}: each dof may appear once")
