"""The operating point of several bodies: their joint equilibrium and the system posed there.

:func:`bodies_operating_point` (called by :func:`mountlab.operating_point` for a system of several
bodies) loads every body with its weight m_i g and the base acceleration's −m_i a, and the case's body
(``LoadCase.body``, default the first) with the case's force and torque, all at the CGs; solves the
equilibrium of the whole set with exact kinematics of every body
(:mod:`mountlab.analysis._equilibrium_bodies`), and poses the system there:

- each body's CG moves by its c_i; a body with global rotation axes keeps them and its inertia turns to
  R_i J_i R_iᵀ; a torque rod's rotation axes turn with it (R A), so its spin stays the coordinate it
  drops, and its inertia (about those axes) is unchanged;
- each mount sits at its first body's moved point x_A and holds its second body at x_B
  (``Mount.position_second``), so the linearisation's lever arms are the posed ones on both sides; its
  axes stay the file's (fixed to the base, as in the equilibrium);
- each axis's dynamic element is scaled by k_t(δ₀)/k_t(0) as for one body, and with
  ``geometric_stiffness`` the preload part of the exact tangent enters ``System.geometric_stiffness``
  (6 n_bodies square, in the posed bodies' coordinates).
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._equilibrium_bodies import BodiesEquilibrium, BodiesModel, solve_bodies_equilibrium
from mountlab.analysis._operating import OperatingPoint, axis_scales, check_plausible, travel_of
from mountlab.errors import InputError
from mountlab.model.body import Body
from mountlab.model.load_cases import LoadCase
from mountlab.model.system import System

__all__ = ["bodies_operating_point", "case_loads", "posed_bodies_system"]

FloatArray = NDArray[np.float64]


def case_loads(system: System, case: LoadCase) -> FloatArray:
    """Every body's dead load under ``case``, shape (n_bodies, 6) [N, N m] at the CGs (global axes).

    Raises
    ------
    InputError
        The case names no body of the system, asks for gravity the system has not got, or puts a torque
        on a torque rod (its spin is no coordinate: nothing would carry a torque about its axis).
    """
    names = system.body_names
    loads = case.body_loads(np.array([b.mass for b in system.bodies]), names, system.gravity)
    rods = {rod.name for rod in system.torque_rods}
    if case.body in rods and np.any(case.torque):
        raise InputError(
            f"load case {case.name!r}: a torque on the torque rod {case.body!r} is not carried (its spin "
            "about its own axis is no coordinate); load a body the rod joins instead",
            case.location,
        )
    return loads


def _posed_bodies(system: System, eq: BodiesEquilibrium) -> tuple[list[Body], FloatArray]:
    """The bodies at their poses, and the posed rotation axes of each (n_bodies, 3, 3)."""
    rods = {rod.name for rod in system.torque_rods}
    bodies: list[Body] = []
    for i, body in enumerate(system.bodies):
        rotation = eq.rotations[i]
        cg = body.cg + eq.pose[i, :3]
        if body.name in rods:  # coordinates about the rod's own (moved) axes: the spin stays dropped
            bodies.append(dataclasses.replace(body, cg=cg, axes=rotation @ body.axes))
        else:  # the inertia about the body's (fixed) axes A: Aᵀ R A J Aᵀ Rᵀ A
            turn = body.axes.T @ rotation @ body.axes
            bodies.append(dataclasses.replace(body, cg=cg, inertia=turn @ body.inertia @ turn.T))
    return bodies, np.array([b.axes for b in bodies])


def _coordinate_basis(axes: FloatArray) -> FloatArray:
    """S, shape (6 n, 6 n), with [dc_i; δφ_i] = S q: δφ_i = A'_i dθ_i about each posed body's rotation
    axes (n, 3, 3); a stiffness in [dc; δφ] is Sᵀ K S in q."""
    n = len(axes)
    basis = np.zeros((6 * n, 6 * n))
    for i in range(n):
        basis[6 * i : 6 * i + 3, 6 * i : 6 * i + 3] = np.eye(3)
        basis[6 * i + 3 : 6 * i + 6, 6 * i + 3 : 6 * i + 6] = axes[i]
    return basis


def posed_bodies_system(
    system: System,
    eq: BodiesEquilibrium,
    scale: FloatArray,
    *,
    geometric_stiffness: bool = False,
    model: BodiesModel | None = None,
) -> System:
    """``system`` at the poses of ``eq`` with its elements scaled by ``scale`` (n_mounts, 3)."""
    bodies, axes = _posed_bodies(system, eq)
    model = BodiesModel.of(system) if model is None else model
    mounts = []
    for m, mount in enumerate(system.mounts):
        u, v, w = (
            e if scale[m, a] == 1.0 else e.scaled(float(scale[m, a])) for a, e in enumerate(mount.elements)
        )
        a, b = int(model.first[m]), int(model.second[m])
        second = None if b < 0 else bodies[b].cg + eq.arms_second[m]
        mounts.append(
            dataclasses.replace(
                mount, position=bodies[a].cg + eq.arms_first[m], position_second=second, elements=(u, v, w)
            )
        )
    ex = system.excitation
    loaded = system.body_index(ex.body)
    excitation = dataclasses.replace(ex, point=eq.rotations[loaded] @ ex.point)
    preload = None
    if geometric_stiffness:
        basis = _coordinate_basis(axes)
        preload = basis.T @ eq.geometric_stiffness @ basis
    return dataclasses.replace(
        system,
        body=bodies[0],
        other_bodies=tuple(bodies[1:]),
        mounts=tuple(mounts),
        excitation=excitation,
        geometric_stiffness=preload,
    )


def bodies_operating_point(
    system: System, case: LoadCase, *, geometric_stiffness: bool = False
) -> OperatingPoint:
    """The operating point of a system of several bodies under ``case`` (see the module docstring)."""
    loads = case_loads(system, case)
    bodies_model = BodiesModel.of(system)
    eq = solve_bodies_equilibrium(system, loads, case.name, case.location, bodies_model)
    model = bodies_model.axes_model
    check_plausible(system, eq.pose, eq.deflection, case)
    scale = axis_scales(system, model, eq.rate)
    basis = _coordinate_basis(_posed_bodies(system, eq)[1])
    tangent = basis.T @ (eq.material_stiffness + eq.geometric_stiffness) @ basis
    return OperatingPoint(
        case=case.name,
        load=loads[0].copy(),
        displacement=eq.pose[0].copy(),
        rotation=eq.rotations[0],
        mount_names=tuple(m.name for m in system.mounts),
        deflection=eq.deflection,
        force=eq.force,
        force_global=np.einsum("nia,na->ni", model.axes, eq.force),
        rate=eq.rate,
        scale=scale,
        travel=travel_of(model, eq.deflection),
        iterations=eq.iterations,
        load_steps=eq.load_steps,
        residual=eq.residual,
        tangent_stiffness=tangent,
        geometric_stiffness=basis.T @ eq.geometric_stiffness @ basis,
        system=posed_bodies_system(
            system, eq, scale, geometric_stiffness=geometric_stiffness, model=bodies_model
        ),
        body_names=system.body_names,
        body_displacements=eq.coordinates.copy(),
        body_loads=loads,
    )
