"""A variant of a system from one row of parameter values (``dataclasses.replace``, never a mutation)."""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from mountlab.model.body import Body, orientation_angles, rotation_xyz
from mountlab.model.elements import Element
from mountlab.model.study_spec import Parameter, Target
from mountlab.model.system import System

__all__ = ["apply_values", "changed"]

FloatArray = NDArray[np.float64]
_INERTIA = {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}


def changed(value: float, parameter: Parameter, x: float) -> float:
    """The nominal ``value`` under the parameter value ``x`` (a factor or an SI offset)."""
    return value * x if parameter.kind == "scale" else value + x


def _element(element: Element, target: Target, parameter: Parameter, x: float) -> Element:
    if target.kind == "element":
        return element.scaled(x)
    value = float(getattr(element, target.name))
    return dataclasses.replace(element, **{target.name: changed(value, parameter, x)})  # type: ignore[type-var]


def apply_values(system: System, parameters: tuple[Parameter, ...], values: FloatArray) -> System:
    """The variant of ``system`` with parameter values ``values``, shape (n_parameters,)."""
    mounts = list(system.mounts)
    elements = [list(m.elements) for m in mounts]
    # A scaled element scales its axis's static curve too (a design variable on the rate).
    curves = [list(m.curves) for m in mounts]
    positions = [m.position.copy() for m in mounts]
    angles: list[FloatArray | None] = [None] * len(mounts)
    mass = system.body.mass
    inertia = system.body.inertia.copy()
    for parameter, x in zip(parameters, np.asarray(values, dtype=float), strict=True):
        for t in parameter.targets:
            if t.kind in ("element", "element_field"):
                elements[t.mount][t.axis] = _element(elements[t.mount][t.axis], t, parameter, float(x))
                curve = curves[t.mount][t.axis]
                if t.kind == "element" and curve is not None:
                    curves[t.mount][t.axis] = curve.scaled(float(x))
            elif t.kind == "position":
                positions[t.mount][t.axis] = changed(positions[t.mount][t.axis], parameter, float(x))
            elif t.kind == "orientation":
                current = angles[t.mount]
                if current is None:
                    current = orientation_angles(mounts[t.mount].rotation)
                    angles[t.mount] = current
                current[t.axis] += float(x)
            elif t.kind == "mass":
                mass = changed(mass, parameter, float(x))
            else:
                i, j = _INERTIA[t.name]
                inertia[i, j] = changed(inertia[i, j], parameter, float(x))
                inertia[j, i] = inertia[i, j]
    new_mounts = []
    for i, mount in enumerate(mounts):
        a = angles[i]
        rotation = mount.rotation if a is None else rotation_xyz(a)
        new_mounts.append(
            dataclasses.replace(
                mount,
                position=positions[i],
                rotation=rotation,
                elements=(elements[i][0], elements[i][1], elements[i][2]),
                curves=(curves[i][0], curves[i][1], curves[i][2]),
            )
        )
    body = Body(mass=mass, inertia=inertia)
    return dataclasses.replace(system, body=body, mounts=tuple(new_mounts))
