"""Operating points: the static equilibrium under a load case, and the system linearised there.

:func:`operating_point` solves the exact-kinematics equilibrium (:mod:`mountlab.analysis._equilibrium`)
under one of the system's load cases and returns an :class:`OperatingPoint` whose ``system`` is a new
frozen :class:`~mountlab.model.System` at the equilibrium pose: mount positions relative to the moved
CG (R r), the inertia rotated (R J Rᵀ), the excitation point moved with the body, and each axis's
dynamic element scaled by k_t(δ₀)/k_t(0), the ratio of its curve's tangent rates at the operating
deflection and at zero (axes without a curve, and axes with ``scale_dynamic: false``, keep their
element). Every analysis takes that system. Several bodies are solved together
(:mod:`mountlab.analysis._operating_bodies`): each body's weight, the case's loads on its body, each
body's own pose.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._common import bodies_dict, dof_dict, refuse_receivers
from mountlab.analysis._equilibrium import AxisModel, Equilibrium, solve_equilibrium
from mountlab.analysis._finite import checked
from mountlab.errors import InputError
from mountlab.model.body import Body
from mountlab.model.curves import TableCurve
from mountlab.model.limits import MAX_OPERATING_DEFLECTION, MAX_OPERATING_ROTATION
from mountlab.model.load_cases import LoadCase
from mountlab.model.system import AXES, Excitation, System

__all__ = ["OperatingPoint", "operating_point"]

FloatArray = NDArray[np.float64]
Travel = tuple[float | None, float | None] | None


@dataclass(frozen=True, eq=False)
class OperatingPoint:
    """The static equilibrium of a load case and the system linearised about it.

    Attributes
    ----------
    case : str
    load : ndarray, shape (6,) [N, N m]
        The case's dead load [F; T] at the CG (of the first body).
    displacement : ndarray, shape (6,) [m, rad]
        The pose: CG translation c and the rotation vector θ (rx, ry, rz), global axes (of the first
        body).
    rotation : ndarray, shape (3, 3)
        R(θ) (of the first body).
    mount_names : tuple of str
    deflection : ndarray, shape (n_mounts, 3) [m]
        Exact deflection δ = Eᵀ u along each mount's u, v, w.
    force : ndarray, shape (n_mounts, 3) [N]
        f(δ), the static force each axis transmits to the base (to its second body) along u, v, w.
    force_global : ndarray, shape (n_mounts, 3) [N]
        The same forces in global x, y, z.
    rate : ndarray, shape (n_mounts, 3) [N/m]
        Tangent rate f'(δ) of each axis.
    scale : ndarray, shape (n_mounts, 3)
        The factor applied to each axis's dynamic element (1 where not scaled).
    travel : tuple (per mount) of tuple (u, v, w) of (negative, positive) or None
        Remaining travel [m] to the negative and the positive stop (negative: the stop is engaged by
        that much); None for a side without a stop, and for an axis without stops.
    iterations : int
        Newton iterations over all load steps.
    load_steps : int
        Load steps used (1: the full load at once).
    residual : float
        ‖[g_F; g_M/ℓ]‖ / ‖[F_a; T_a/ℓ]‖ at the solution (ℓ the largest mount distance from the CG).
    tangent_stiffness : ndarray, shape (6 n_bodies, 6 n_bodies) [N/m, N, N m]
        Exact tangent −∂g/∂q of the equilibrium equations in q = [dc; δφ] per body (material plus
        geometric); δφ about the posed body's rotation axes (global but for a torque rod).
    geometric_stiffness : ndarray, shape (6 n_bodies, 6 n_bodies)
        Its preload (geometric) part, asymmetric in general.
    system : System
        The system at the operating point.
    body_names : tuple of str
    body_displacements : ndarray, shape (n_bodies, 6) [m, rad]
        Every body's pose [c; θ] (row 0 is ``displacement``); θ the rotation vector about the body's
        rotation axes: global, but a torque rod's u, v, w (its spin, about u, is zero).
    body_loads : ndarray, shape (n_bodies, 6) [N, N m]
        Every body's dead load at its CG (row 0 is ``load``).
    """

    case: str
    load: FloatArray
    displacement: FloatArray
    rotation: FloatArray
    mount_names: tuple[str, ...]
    deflection: FloatArray
    force: FloatArray
    force_global: FloatArray
    rate: FloatArray
    scale: FloatArray
    travel: tuple[tuple[Travel, Travel, Travel], ...]
    iterations: int
    load_steps: int
    residual: float
    tangent_stiffness: FloatArray
    geometric_stiffness: FloatArray
    system: System
    body_names: tuple[str, ...] = ("body",)
    body_displacements: FloatArray = field(default_factory=lambda: np.zeros((1, 6)))
    body_loads: FloatArray = field(default_factory=lambda: np.zeros((1, 6)))

    def nearest_stop(self) -> tuple[str, float] | None:
        """``("MOUNT.AXIS side", remaining travel [m])`` of the axis nearest one of its stops, or None."""
        best: tuple[str, float] | None = None
        for name, axes in zip(self.mount_names, self.travel, strict=True):
            for axis, pair in zip(AXES, axes, strict=True):
                for side, value in zip(("negative", "positive"), pair or (None, None), strict=True):
                    if value is not None and (best is None or value < best[1]):
                        best = (f"{name}.{axis} {side}", value)
        return best

    def to_dict(self) -> dict[str, Any]:
        """The static response's fields plus ``case``, ``iterations``, ``residual``, and per mount ``rate``
        and ``travel`` ({u, v, w: [to the negative stop, to the positive stop] or null}); with several
        bodies also ``bodies`` {BODY: {displacement, load}}."""
        several = (
            {
                "bodies": {
                    name: {"displacement": d, "load": f}
                    for (name, d), f in zip(
                        bodies_dict(self.body_displacements, self.body_names).items(),
                        bodies_dict(self.body_loads, self.body_names).values(),
                        strict=True,
                    )
                }
            }
            if len(self.body_names) > 1
            else {}
        )
        return several | {
            "case": self.case,
            "load": dof_dict(self.load),
            "displacement": dof_dict(self.displacement),
            "mounts": [
                {
                    "name": name,
                    "deflection": dict(zip(AXES, map(float, self.deflection[i]), strict=True)),
                    "force": dict(zip(AXES, map(float, self.force[i]), strict=True)),
                    "force_global": dict(zip(("x", "y", "z"), map(float, self.force_global[i]), strict=True)),
                    "rate": dict(zip(AXES, map(float, self.rate[i]), strict=True)),
                    "scale": dict(zip(AXES, map(float, self.scale[i]), strict=True)),
                    "travel": {
                        axis: None if pair is None else list(pair)
                        for axis, pair in zip(AXES, self.travel[i], strict=True)
                    },
                }
                for i, name in enumerate(self.mount_names)
            ],
            "iterations": self.iterations,
            "load_steps": self.load_steps,
            "residual": self.residual,
        }


def travel_of(model: AxisModel, deflection: FloatArray) -> tuple[tuple[Travel, Travel, Travel], ...]:
    out: list[tuple[Travel, Travel, Travel]] = []
    flat = deflection.ravel().tolist()
    for m in range(deflection.shape[0]):
        pairs: list[Travel] = []
        for a in range(3):
            curve = model.curves[3 * m + a]
            pairs.append(curve.travel(flat[3 * m + a]) if curve.has_stops else None)
        out.append((pairs[0], pairs[1], pairs[2]))
    return tuple(out)


def axis_scales(system: System, model: AxisModel, rate: FloatArray) -> FloatArray:
    scale = np.ones((len(system.mounts), 3))
    for m, mount in enumerate(system.mounts):
        for a in range(3):
            j = 3 * m + a
            if model.has_curve[j] and mount.scale_dynamic[a]:
                scale[m, a] = rate[m, a] / model.curves[j].evaluate(0.0)[1]
    return scale


def posed_system(
    system: System, eq: Equilibrium, scale: FloatArray, *, geometric_stiffness: bool = False
) -> System:
    """``system`` at the pose of ``eq`` with its elements scaled by ``scale`` (n_mounts, 3)."""
    rotation = eq.rotation
    mounts = []
    for m, mount in enumerate(system.mounts):
        u, v, w = (
            e if scale[m, a] == 1.0 else e.scaled(float(scale[m, a])) for a, e in enumerate(mount.elements)
        )
        elements = (u, v, w)
        mounts.append(dataclasses.replace(mount, position=eq.arms[m], elements=elements))
    body = Body(mass=system.body.mass, inertia=rotation @ system.body.inertia @ rotation.T)
    ex = system.excitation
    excitation = Excitation(torque=ex.torque, force=ex.force, point=rotation @ ex.point)
    return dataclasses.replace(
        system,
        body=body,
        mounts=tuple(mounts),
        excitation=excitation,
        geometric_stiffness=eq.geometric_stiffness.copy() if geometric_stiffness else None,
    )


@checked("operating point")
def operating_point(
    system: System, case: str | LoadCase, *, geometric_stiffness: bool = False
) -> OperatingPoint:
    """Static equilibrium of ``system`` under a load case, and the system linearised there.

    Parameters
    ----------
    system : System
        The unloaded system (its geometry is the unloaded state: every mount at zero deflection).
    case : str or LoadCase
        The name of one of ``system.load_cases``, or a load case.
    geometric_stiffness : bool
        Put the preload (geometric) part of the exact tangent into ``.system.geometric_stiffness``. It is
        asymmetric in general; Method I and the complex-mode methods (mechanical, tf, tf-paper) and the
        responses built on them accept it; real modes, the linear static response, the torque roll axis,
        the elastic centre, coupling, decoupling and optimisation refuse it.

    Returns
    -------
    OperatingPoint
        With the pose, deflections, forces, tangent rates, travel, Newton iterations and residual, and
        ``.system``, the frozen system at the operating point.

    Raises
    ------
    InputError
        An unknown case name (the message lists the cases), a case that needs gravity the system has
        not got, or no equilibrium (a curve that saturates below the load, a body left free), naming
        the case and the mount axis that ran away.
    """
    refuse_receivers(system, "the operating point")
    if system.geometric_stiffness is not None:
        raise InputError(
            "the system is already at an operating point with a geometric stiffness; start from the "
            "unloaded system (the file's)"
        )
    load_case = system.load_case(case) if isinstance(case, str) else case
    if system.n_bodies > 1:
        from mountlab.analysis._operating_bodies import bodies_operating_point

        return bodies_operating_point(system, load_case, geometric_stiffness=geometric_stiffness)
    load = load_case.load(system.body.mass, system.gravity)
    eq = solve_equilibrium(system, load, load_case.name, load_case.location)
    model = AxisModel.of(system)
    check_plausible(system, eq.pose, eq.deflection, load_case)
    scale = axis_scales(system, model, eq.rate)
    force_global = np.einsum("nia,na->ni", model.axes, eq.force)
    n = len(system.mounts)
    return OperatingPoint(
        case=load_case.name,
        load=load,
        displacement=eq.pose.copy(),
        rotation=eq.rotation,
        mount_names=tuple(m.name for m in system.mounts),
        deflection=eq.deflection.reshape(n, 3),
        force=eq.force.reshape(n, 3),
        force_global=force_global,
        rate=eq.rate.reshape(n, 3),
        scale=scale,
        travel=travel_of(model, eq.deflection),
        iterations=eq.iterations,
        load_steps=eq.load_steps,
        residual=eq.residual,
        tangent_stiffness=eq.material_stiffness + eq.geometric_stiffness,
        geometric_stiffness=eq.geometric_stiffness,
        system=posed_system(system, eq, scale, geometric_stiffness=geometric_stiffness),
        body_names=system.body_names,
        body_displacements=eq.pose.reshape(1, 6).copy(),
        body_loads=load.reshape(1, 6).copy(),
    )


def check_plausible(system: System, pose: FloatArray, deflection: FloatArray, case: LoadCase) -> None:
    """Refuse an equilibrium no mount can reach; warn where a table curve is extrapolated.

    Newton finds an equilibrium for any load on curves extrapolated linearly; one that deflects a mount by
    more than ``MAX_OPERATING_DEFLECTION`` or turns the body by more than ``MAX_OPERATING_ROTATION`` is a
    unit slip or a load far too large, not an operating point.
    """
    from mountlab.errors import ExtrapolationWarning

    poses = np.asarray(pose, dtype=float).reshape(-1, 6)
    for name, row in zip(system.body_names, poses, strict=True):
        angle = float(np.linalg.norm(row[3:]))
        if angle > MAX_OPERATING_ROTATION:
            which = "the body" if poses.shape[0] == 1 else f"body {name!r}"
            raise InputError(
                f"load case {case.name!r}: the equilibrium turns {which} by {np.degrees(angle):.4g} deg, "
                f"more than {np.degrees(MAX_OPERATING_ROTATION):.3g} deg; check the loads and their units",
                case.location,
            )
    d = np.asarray(deflection, dtype=float).reshape(-1, 3)
    worst = np.unravel_index(int(np.argmax(np.abs(d))), d.shape)
    if abs(float(d[worst])) > MAX_OPERATING_DEFLECTION:
        label = f"{system.mounts[worst[0]].name}.{AXES[worst[1]]}"
        raise InputError(
            f"load case {case.name!r}: the equilibrium deflects {label} by {1e3 * float(d[worst]):.4g} mm, "
            f"more than {1e3 * MAX_OPERATING_DEFLECTION:g} mm; check the loads, the curves and their units",
            case.location,
        )
    for i, mount in enumerate(system.mounts):
        for a, curve in enumerate(mount.curves):
            if isinstance(curve, TableCurve):
                lo, hi = float(curve.deflection[0]), float(curve.deflection[-1])
                if not lo <= d[i, a] <= hi:
                    warnings.warn(
                        f"load case {case.name!r}: {mount.name}.{AXES[a]} deflects {1e3 * d[i, a]:.4g} mm, "
                        f"outside its curve table ({1e3 * lo:.4g} to {1e3 * hi:.4g} mm): the curve is "
                        "extrapolated with its end slope there",
                        ExtrapolationWarning,
                        stacklevel=3,
                    )
