"""The bodies of a system file: ``body:`` (one body named "body") or ``bodies:`` (several, named).

Called by :mod:`mountlab.io.system_file`. Positions in the file are in one frame; the model's frame has
its origin at the first body's CG (a single body's mount positions stay CG-relative, as before), and
each body keeps its CG in that frame.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Protocol

import numpy as np

from mountlab._units import short_repr
from mountlab.errors import InputError
from mountlab.io._schema import BodySpec, ExcitationSpec, NamedBodySpec, SystemSpec
from mountlab.model.base_motion import BaseMotion
from mountlab.model.body import Body
from mountlab.model.limits import MAX_BASE_ACCELERATION, MAX_BASE_ANGULAR_ACCELERATION
from mountlab.model.system import DOF_NAMES, GROUND

__all__ = ["base_motion", "body_dofs", "check_connections", "excitation_cg", "kept_dofs", "system_bodies"]


class _Builder(Protocol):
    def error(self, message: str, *loc: str | int) -> InputError: ...

    def within(
        self, value: float, low: float, high: float, what: str, unit: str, *loc: str | int
    ) -> None: ...

    def lengths(self, values: list[float], *loc: str | int) -> None: ...

    def body(self, spec: BodySpec, *at: str | int) -> Body: ...


def _cg(spec: BodySpec) -> np.ndarray:
    return np.zeros(3) if spec.cg is None else np.array(spec.cg, dtype=float)


def system_bodies(builder: _Builder, spec: SystemSpec) -> tuple[list[Body], np.ndarray]:
    """The bodies (CGs relative to the first body's CG) and the first body's CG in the file's frame."""
    if spec.bodies is None:
        assert spec.body is not None  # the schema requires one of the two
        return [builder.body(spec.body)], _cg(spec.body)
    if not isinstance(spec.bodies[0], NamedBodySpec):
        raise builder.error(
            "the first entry of 'bodies' must be a rigid body (mass, inertia, cg); move the receiver after it",
            "bodies",
            0,
        )
    origin = _cg(spec.bodies[0])
    bodies: list[Body] = []
    seen: dict[str, int] = {}
    for i, item in enumerate(spec.bodies):
        name = item.name
        if not name.strip() or name == GROUND or "." in name:
            why = (
                "is empty"
                if not name.strip()
                else f"{GROUND!r} is the name of the base"
                if name == GROUND
                else f"{short_repr(name)} holds a '.', which a mount's connects reads as RECEIVER.NODE"
            )
            raise builder.error(
                f"the body name {why}; give each body a name such as 'powertrain'", "bodies", i, "name"
            )
        if name in seen:
            raise builder.error(
                f"body name {short_repr(name)} is already used by bodies[{seen[name]}]; names must be unique",
                "bodies",
                i,
                "name",
            )
        seen[name] = i
        if not isinstance(item, NamedBodySpec):
            continue  # a flexible receiver: io/_receiver_file.py
        body = builder.body(item, "bodies", i)
        bodies.append(dataclasses.replace(body, name=name, cg=_cg(item) - origin))
    return bodies, origin


def check_connections(
    builder: _Builder, spec: SystemSpec, bodies: list[Body], nodes: Sequence[str] = ()
) -> None:
    """Every ``connects`` names two different bodies or receiver ``nodes`` (``"RECEIVER.NODE"``; the
    second may be the ground); the excitation's ``body`` names a body."""
    names = [b.name for b in bodies]
    for i, mount in enumerate(spec.mounts):
        if mount.connects is None:
            continue
        a, b = mount.connects
        for j, name in enumerate((a, b)):
            allowed = names + list(nodes) + ([GROUND] if j == 1 else [])
            if name not in allowed:
                raise builder.error(
                    f"no body {short_repr(name)}; connects names [A, B] among: {', '.join(allowed)}"
                    + (" (the ground is always the second)" if name == GROUND else ""),
                    "mounts",
                    i,
                    "connects",
                    j,
                )
        if a == b:
            raise builder.error(
                f"the mount connects {short_repr(a)} to itself; name two different bodies",
                "mounts",
                i,
                "connects",
            )
    if spec.excitation is not None and spec.excitation.body is not None and spec.excitation.body not in names:
        raise builder.error(
            f"no body {short_repr(spec.excitation.body)}; the bodies are: {', '.join(names)}",
            "excitation",
            "body",
        )


def excitation_cg(spec: SystemSpec, bodies: list[Body], origin: np.ndarray) -> np.ndarray:
    """The loaded body's CG in the file's frame (the excitation point is relative to it)."""
    name = None if spec.excitation is None else spec.excitation.body
    for body in bodies:
        if body.name == name:
            return np.asarray(body.cg + origin, dtype=float)
    return np.asarray(bodies[0].cg + origin, dtype=float)


def base_motion(builder: _Builder, spec: ExcitationSpec, origin: np.ndarray) -> BaseMotion | None:
    """The excitation's ``base`` (its point ``at`` moved into the model's frame), or None."""
    base = spec.base
    if base is None:
        return None
    if spec.torque is not None or spec.force is not None or spec.point is not None or spec.body is not None:
        raise builder.error(
            "a base excitation replaces the loads: give either 'base' or torque/force/point/body, not both",
            "excitation",
            "base",
        )
    for key, bound, unit in (
        ("acceleration", MAX_BASE_ACCELERATION, "m/s^2"),
        ("angular_acceleration", MAX_BASE_ANGULAR_ACCELERATION, "rad/s^2"),
    ):
        for j, value in enumerate(getattr(base, key) or ()):
            builder.within(value, 0.0, bound, key, unit, "excitation", "base", key, j)
    if base.at is not None:
        builder.lengths(base.at, "excitation", "base", "at")
    motion = BaseMotion(
        acceleration=np.zeros(3) if base.acceleration is None else np.array(base.acceleration),
        angular_acceleration=np.zeros(3)
        if base.angular_acceleration is None
        else np.array(base.angular_acceleration),
        at=(np.zeros(3) if base.at is None else np.array(base.at)) - origin,
    )
    if motion.is_zero:
        raise builder.error(
            "the base motion is zero; give e.g. 'acceleration: [0 m/s^2, 0 m/s^2, 1 m/s^2]'",
            "excitation",
            "base",
        )
    return motion


def body_dofs(
    builder: _Builder, dofs: Mapping[str, Sequence[str]], bodies: list[Body], rods: Sequence[str] = ()
) -> tuple[list[Body], tuple[str, ...]]:
    """``dofs: {BODY: [...]}``: the bodies with their kept dofs, and the first body's (the system's);
    ``rods``: the torque rods' names (a rod's rx, its spin, is no coordinate)."""
    names = [b.name for b in bodies]
    for name, kept in dofs.items():
        if name not in names:
            raise builder.error(
                f"no body {short_repr(name)}; the bodies are: {', '.join(names)}", "dofs", name
            )
        if not kept or len(set(kept)) != len(kept):
            raise builder.error(f"dofs of {name}: give each kept dof once, e.g. [y, z, rx]", "dofs", name)
        if name in rods and "rx" in kept:
            raise builder.error(
                f"{name} is a torque rod: its spin about its own axis (rx) is no coordinate; keep among x, y, z, "
                "ry, rz",
                "dofs",
                name,
                list(kept).index("rx"),
            )
    out = [
        dataclasses.replace(b, dofs=tuple(dofs[b.name])) if b.name in dofs and i else b
        for i, b in enumerate(bodies)
    ]
    first = tuple(dofs.get(names[0], DOF_NAMES))
    return out, first


def kept_dofs(
    builder: _Builder,
    dofs: Mapping[str, Sequence[str]] | Sequence[str] | None,
    bodies: list[Body],
    rods: Sequence[str] = (),
) -> tuple[list[Body], tuple[str, ...]]:
    """The bodies with their kept dofs and the first body's (the system's ``dofs``), from ``dofs:``: none
    (all six), a mapping per body (:func:`body_dofs`), or a list, the kept dofs of a one-body system. With
    several bodies (torque rods included) a list would restrict the first body alone, so it is refused
    with the per-body form to write instead."""
    if dofs is None:
        return bodies, DOF_NAMES
    if isinstance(dofs, Mapping):
        return body_dofs(builder, dofs, bodies, rods)
    if not dofs or len(set(dofs)) != len(dofs):
        raise builder.error(
            f"dofs {list(dofs)}: give each kept dof once, e.g. [y, z, rx] for a plane model", "dofs"
        )
    if len(bodies) > 1:
        kept = ", ".join(dofs)
        example = ", ".join(
            f"{b.name}: [{', '.join(d for d in dofs if d != 'rx') if b.name in rods else kept}]"
            for b in bodies
        )
        raise builder.error(
            f"a dofs list keeps the dofs of one body, but the file has {len(bodies)} bodies "
            f"({', '.join(b.name for b in bodies)}); give the kept dofs of each body, e.g. "
            f"'dofs: {{{example}}}' (a body left out keeps all six)",
            "dofs",
        )
    return bodies, tuple(dofs)
