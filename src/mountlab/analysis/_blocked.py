"""One body of a set on its own mounts, its neighbours held fixed (blocked): the per-body system.

The torque roll axis, the elastic centre and the coupling indices are properties of one rigid body on its
mounts. For a body of several, mountlab takes the body on every mount that touches it with the body on
the mount's other side held fixed. A torque rod is a body of its own, so the rod is held too and the body
sees the rod's near bushing. The stiffness of that system is exactly the body's diagonal block K_ii of
the assembled stiffness: an element between bodies i and j adds k t tᵀ with t = ±Eᵀ[I, L(p − c_i)] in
i's block whatever its side, the same term as a mount from i to the ground at p. :func:`blocked_system`
builds that system as an ordinary one-body :class:`~mountlab.model.system.System` (the body's CG at the
origin, mount positions taken from it). The elements are kept as they are, frequency dependence and
internal coordinates included, so every one-body analysis runs on it unchanged.

A torque rod is a link, not a body with a torque roll axis: the per-body analyses refuse it by name.
"""

from __future__ import annotations

import numpy as np

from mountlab.analysis._common import refuse_receivers
from mountlab.errors import InputError, SourceLocation
from mountlab.model.body import Body
from mountlab.model.system import Excitation, Mount, System

__all__ = ["analysed_bodies", "blocked_system", "body_system"]


def _kept(system: System, i: int) -> tuple[str, ...]:
    return system.dofs if i == 0 else system.bodies[i].dofs


def analysed_bodies(system: System) -> tuple[str, ...]:
    """The bodies the per-body analyses cover: every body but the torque rods and the bodies that keep no
    rotation (``dofs: {subframe: [z]}``: no torque roll axis), in system order."""
    rods = {rod.name for rod in system.torque_rods}
    return tuple(
        name
        for i, name in enumerate(system.body_names)
        if name not in rods and any(d.startswith("r") for d in _kept(system, i))
    )


def _index(system: System, body: str | None) -> int:
    """The index of ``body`` (None: the first body); an :class:`InputError` for an unknown name or a rod,
    a :class:`~mountlab.errors.MethodError` for a system with a flexible receiver."""
    refuse_receivers(system, "the torque roll axis, elastic centre and coupling of a body")
    if body is None:
        return 0
    names = system.body_names
    where = SourceLocation(file=system.source, field="--body")
    if body not in names:
        raise InputError(f"no body {body!r}; the bodies are: {', '.join(analysed_bodies(system))}", where)
    if body not in analysed_bodies(system) and body not in {rod.name for rod in system.torque_rods}:
        raise InputError(
            f"{body!r} keeps no rotation (dofs: [{', '.join(_kept(system, names.index(body)))}]), so it has no "
            f"torque roll axis or coupling of its own; give one of the bodies: "
            f"{', '.join(analysed_bodies(system))}",
            where,
        )
    if body not in analysed_bodies(system):
        raise InputError(
            f"{body!r} is a torque rod, a link with no torque roll axis, elastic centre or coupling of its "
            f"own; give one of the bodies: {', '.join(analysed_bodies(system))}",
            where,
        )
    return names.index(body)


def blocked_system(system: System, body: str | None = None) -> System:
    """``body`` (default the first) on the mounts that touch it, every other body held fixed.

    Parameters
    ----------
    system : System
    body : str, optional
        A body's name; not a torque rod.

    Returns
    -------
    System
        One body (CG at the origin, global axes, ``dofs`` its kept coordinates), each mount touching it
        turned into a mount to the ground at its position relative to the body's CG. The excitation is the
        system's load when it loads this body, otherwise the system's torque alone (it defines the torque
        roll axis), and none for a base excitation. Load cases are dropped (they load the whole set).

    Raises
    ------
    InputError
        An unknown body name, or a torque rod.
    """
    i = _index(system, body)
    own = system.bodies[i]
    mounts = tuple(
        Mount(
            m.name,
            m.position - own.cg,
            m.rotation,
            m.elements,
            curves=m.curves,
            scale_dynamic=m.scale_dynamic,
        )
        for m in system.mounts
        if i in system.mount_bodies(m)
    )
    excitation = system.excitation
    if excitation.base is not None:
        load = Excitation()
    elif system.body_index(excitation.body) == i:
        load = Excitation(torque=excitation.torque, force=excitation.force, point=excitation.point)
    else:
        load = Excitation(torque=excitation.torque)
    names = {m.name for m in mounts}
    geometric = system.geometric_stiffness
    block = slice(6 * i, 6 * i + 6)
    return System(
        body=Body(mass=own.mass, inertia=own.inertia, name=own.name),
        mounts=mounts,
        excitation=load,
        name=f"{system.name or 'system'}: {own.name} on its own mounts, the other bodies held fixed",
        source=system.source,
        dofs=system.dofs if i == 0 else own.dofs,
        active_elements=tuple(e for e in system.active_elements if e.rsplit(".", 1)[0] in names),
        input_files=system.input_files,
        gravity=system.gravity,
        geometric_stiffness=None if geometric is None else np.asarray(geometric[block, block], dtype=float),
    )


def body_system(system: System, body: str | None) -> System:
    """The system a per-body analysis runs on: ``system`` itself for one body (``body`` None or its
    name), otherwise :func:`blocked_system`."""
    if system.n_bodies == 1:
        _index(system, body)
        return system
    return blocked_system(system, body)
