"""The reach of a study's parameters, checked on the file before any sample is drawn.

Every sampled value lies in the parameter's ``[low, high]`` (a normal distribution is truncated at
mean ± ``NORMAL_TRUNCATION_SIGMA`` σ), and each target is affine in its parameter, so checking both ends
of the range covers every variant: no rate, mass or inertia may turn negative or zero, nor leave the
physical range that the system file itself enforces (``mountlab.model.limits``). The body's inertia
tensor is affine in the inertia parameters, and the tensors that are positive definite and meet the
triangle inequality form a convex set (``J`` and ``tr(J)/2 · 1 - J`` positive semi-definite), so the
corners of the inertia parameters' box cover every variant of it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence

import numpy as np

from mountlab.errors import InputError
from mountlab.io._study_schema import ParameterSpec
from mountlab.model import limits
from mountlab.model.study_spec import Parameter, Target
from mountlab.model.system import System

__all__ = ["ELEMENT_FIELDS", "MAX_OFFSET", "MAX_SCALE", "check_inertia_box", "check_reach", "check_targets"]

# ``error(message, *loc)``: an InputError at a field of the study file (``_Builder.error``).
ErrorAt = Callable[..., InputError]
# The reach of a sampled value: a scale up to 1000x (beyond it every rate or mass bound is left anyway),
# a position offset within the file's position bound (1 km), an orientation offset within half a turn.
MAX_SCALE = 1.0e3
MAX_OFFSET = {"length": limits.MAX_POSITION, "angle": math.pi}
# Physical dimension of each element parameter that a study can vary.
ELEMENT_FIELDS: dict[str, str] = {
    "k": "stiffness",
    "c": "damping",
    "loss_factor": "dimensionless",
    "k_r": "stiffness",
    "c_r": "damping",
    "m_M": "mass",
    "c_M": "damping",
    "k_M": "stiffness",
    "k0": "stiffness",
}
# Physical range of each varied quantity (as the system file checks it): (smallest, largest, unit).
_RANGE = {
    "stiffness": (0.0, limits.MAX_STIFFNESS, "N/m"),
    "damping": (0.0, limits.MAX_DAMPING, "N*s/m"),
    "mass": (limits.MIN_MASS, limits.MAX_MASS, "kg"),
    "inertia": (limits.MIN_INERTIA, limits.MAX_INERTIA, "kg*m^2"),
    "dimensionless": (0.0, math.inf, ""),
}
# Relative tolerance of the triangle inequality (as the system file's).
TRIANGLE_TOLERANCE = 1e-9


def _truncated(spec: ParameterSpec) -> str:
    return " (normal distributions reach mean ± 6 sigma)" if spec.distribution == "normal" else ""


def check_reach(
    spec: ParameterSpec, unit_kind: str, low: float, high: float, at: tuple[str | int, ...], error: ErrorAt
) -> None:
    """Scales up to MAX_SCALE; offsets within MAX_OFFSET of their dimension (both ends of the range)."""
    key = "high" if spec.distribution == "uniform" else "sigma"
    if spec.kind == "scale":
        if not high <= MAX_SCALE:
            raise error(
                f"the scale reaches {high:g}{_truncated(spec)}; keep every factor at or below {MAX_SCALE:g}",
                *at,
                key,
            )
        return
    bound = MAX_OFFSET.get(unit_kind)
    if bound is not None and not max(abs(low), abs(high)) <= bound:
        shown = "1 km" if unit_kind == "length" else "180 deg"
        raise error(
            f"the offset reaches {max(abs(low), abs(high)):g} (SI){_truncated(spec)}; keep it within {shown}",
            *at,
            key,
        )


def _nominal(system: System, target: Target) -> tuple[float, str] | None:
    """The nominal value of a rate, mass or principal inertia target and its dimension (else None)."""
    if target.kind == "mass":
        return system.body.mass, "mass"
    if target.kind == "inertia" and target.name in ("xx", "yy", "zz"):
        j = "xyz".index(target.name[0])
        return float(system.body.inertia[j, j]), "inertia"
    if target.kind == "element_field":
        element = system.mounts[target.mount].elements[target.axis]
        return float(getattr(element, target.name)), ELEMENT_FIELDS[target.name]
    return None


def check_targets(
    spec: ParameterSpec,
    pairs: Sequence[tuple[str, Target]],
    system: System,
    low: float,
    high: float,
    at: tuple[str | int, ...],
    error: ErrorAt,
) -> None:
    """A scale or offset whose range takes a rate, a mass or an inertia to zero or below, or beyond the
    physical range of the system file, is refused (naming the end of the range that does)."""
    lower = "low" if spec.distribution == "uniform" else "sigma"
    upper = "high" if spec.distribution == "uniform" else "sigma"
    if spec.kind == "scale" and not low > 0:
        if any(t.kind in ("element", "element_field", "mass", "inertia") for _, t in pairs):
            raise error(
                f"the scale reaches {low:g}{_truncated(spec)}, which makes a rate, mass or inertia negative "
                "or zero; keep every factor above 0",
                *at,
                lower,
            )
    for name, target in pairs:
        found = _nominal(system, target)
        if found is None:
            continue
        nominal, dimension = found
        if nominal < 0:
            continue  # not a rate the system file holds non-negative
        if spec.kind == "scale":
            ends = nominal * low, nominal * high
        else:
            ends = nominal + low, nominal + high
        smallest, largest, unit = _RANGE[dimension]
        if ends[0] < 0 or (nominal > 0 and not ends[0] > 0):
            raise error(
                f"{name}: the {spec.kind} reaches {low:g}{_truncated(spec)}, which takes the nominal "
                f"{nominal:g} {unit or '(dimensionless)'} to {ends[0]:g}, zero or below; narrow the "
                "distribution",
                *at,
                lower,
            )
        if 0 < ends[0] < smallest:
            raise error(
                f"{name}: the {spec.kind} reaches {low:g}{_truncated(spec)}, which takes the nominal "
                f"{nominal:g} {unit} to {ends[0]:g} {unit}, below the physical range's {smallest:g} {unit}; "
                "narrow the distribution",
                *at,
                lower,
            )
        if not ends[1] <= largest:
            raise error(
                f"{name}: the {spec.kind} reaches {high:g}{_truncated(spec)}, which takes the nominal "
                f"{nominal:g} {unit} to {ends[1]:g} {unit}, beyond the physical range's {largest:g} {unit} "
                "(check the unit); narrow the distribution",
                *at,
                upper,
            )


def _fmt(values: np.ndarray) -> str:
    return ", ".join(f"{v:.6g}" for v in values)


def check_inertia_box(
    system: System, parameters: Sequence[Parameter], where: Sequence[tuple[str | int, ...]], error: ErrorAt
) -> None:
    """Every inertia tensor the inertia parameters can reach is positive definite, meets the triangle
    inequality and keeps its products of inertia within the physical range (checked at the corners of
    their box; ``where[i]`` is the file location of ``parameters[i]``)."""
    chosen = [
        (p, t, at) for p, at in zip(parameters, where, strict=True) for t in p.targets if t.kind == "inertia"
    ]
    if not chosen:
        return
    nominal = np.array(system.body.inertia, dtype=float)
    for corner in itertools.product(*[(p.low, p.high) for p, _, _ in chosen]):
        tensor = nominal.copy()
        for (p, t, _), value in zip(chosen, corner, strict=True):
            i, j = "xyz".index(t.name[0]), "xyz".index(t.name[1])
            entry = nominal[i, j] * value if p.kind == "scale" else nominal[i, j] + value
            tensor[i, j] = tensor[j, i] = entry
        shown = ", ".join(f"{p.field} = {v:g}" for (p, _, _), v in zip(chosen, corner, strict=True))
        at = chosen[-1][2]
        offdiagonal = np.abs(tensor[np.triu_indices(3, 1)])
        if not np.all(offdiagonal <= limits.MAX_INERTIA):
            raise error(
                f"at {shown} a product of inertia exceeds {limits.MAX_INERTIA:g} kg*m^2 (check the unit); "
                "narrow the distribution",
                *at,
            )
        principal = np.linalg.eigvalsh(tensor)
        if not principal[0] > 0:
            raise error(
                f"at {shown} the inertia tensor is not positive definite (principal moments "
                f"{_fmt(principal)} kg*m^2); narrow the distributions of the inertia parameters",
                *at,
            )
        a, b, c = principal
        if c > (a + b) * (1 + TRIANGLE_TOLERANCE):
            raise error(
                f"at {shown} the principal moments {_fmt(principal)} kg*m^2 violate the triangle inequality "
                f"({c:.6g} > {a:.6g} + {b:.6g}), which no rigid body has; narrow the distributions of the "
                "inertia parameters",
                *at,
            )
