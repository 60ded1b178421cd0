"""Mounts, excitation and the whole mounting system (frozen inputs)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation
from mountlab.model.base_motion import BaseMotion
from mountlab.model.body import Body, skew_L
from mountlab.model.curves import Curve
from mountlab.model.elements import Element
from mountlab.model.load_cases import LoadCase
from mountlab.model.measured_receiver import MeasuredReceiver
from mountlab.model.receiver import NODE_POSITION_TOLERANCE, ModalReceiver, Target
from mountlab.model.torque_rod import TorqueRod

__all__ = ["AXES", "DOF_NAMES", "GROUND", "Excitation", "Mount", "Side", "System", "rod_mounts"]

FloatArray = NDArray[np.float64]

DOF_NAMES: tuple[str, ...] = ("x", "y", "z", "rx", "ry", "rz")
AXES: tuple[str, ...] = ("u", "v", "w")
# The name of the ground (the base) as the second side of a mount; no body may be called so.
GROUND = "ground"


@dataclass(frozen=True)
class Side:
    """One side of a mount: a rigid body (``index`` into :attr:`System.bodies`), a receiver's node
    (``index`` into :attr:`System.receivers`, ``node`` into its nodes) or the ground."""

    kind: Literal["body", "receiver", "measured", "ground"]
    index: int = -1
    node: int = -1


@dataclass(frozen=True, eq=False)
class Mount:
    """A tri-axial mount.

    Parameters
    ----------
    name : str
    position : ndarray, shape (3,) [m]
        Elastic-centre position of the mount in the system's frame (global axes): relative to the body CG
        for a single body (whose ``cg`` is the origin), and in general where both sides attach.
    rotation : ndarray, shape (3, 3)
        Columns are the mount's local axes u, v, w in global coordinates (orthonormal, right-handed).
    elements : tuple of 3 Element
        The element along u, v and w.
    curves : tuple of 3 (Curve or None)
        The static force-deflection curve of each axis; None: linear with the element's static rate.
    scale_dynamic : tuple of 3 bool
        Whether an operating point scales the axis's element by k_t(δ₀)/k_t(0) (default True).
    connects : tuple of 2 str, or None
        The bodies the mount joins, ``(A, B)``: it acts on δ = Eᵀ(u_A − u_B) at its position, −E K δ on A
        and +E K δ on B; B may be :data:`GROUND`. None (default): the system's first body to ground.
        Either side may be a receiver's node, ``"RECEIVER.NODE"``: that side moves with the node's
        translation (the mount must then sit at the node).
    position_second : ndarray, shape (3,) [m], or None
        Where the mount holds its second body B, when that differs from ``position`` (set by an operating
        point of several bodies: the two sides' points have moved apart by the static deflection).
        None (default): ``position``.
    """

    name: str
    position: FloatArray
    rotation: FloatArray
    elements: tuple[Element, Element, Element]
    curves: tuple[Curve | None, Curve | None, Curve | None] = (None, None, None)
    scale_dynamic: tuple[bool, bool, bool] = (True, True, True)
    connects: tuple[str, str] | None = None
    position_second: FloatArray | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", np.array(self.position, dtype=float).reshape(3))
        if self.position_second is not None:
            object.__setattr__(
                self, "position_second", np.array(self.position_second, dtype=float).reshape(3)
            )
        object.__setattr__(self, "rotation", np.array(self.rotation, dtype=float).reshape(3, 3))
        if len(self.elements) != 3:
            raise ValueError("a mount has exactly three elements (u, v, w)")
        if len(self.curves) != 3 or len(self.scale_dynamic) != 3:
            raise ValueError("a mount has exactly three curves and scale_dynamic flags (u, v, w)")
        object.__setattr__(self, "curves", tuple(self.curves))
        object.__setattr__(self, "scale_dynamic", tuple(bool(b) for b in self.scale_dynamic))
        if self.connects is not None:
            pair = tuple(str(b) for b in self.connects)
            if len(pair) != 2 or pair[0] == pair[1] or pair[0] == GROUND:
                raise ValueError(
                    f"mount {self.name!r}: connects names two different bodies [A, B] (B may be "
                    f"{GROUND!r}), got {list(pair)}"
                )
            object.__setattr__(self, "connects", pair)

    @property
    def transformation(self) -> FloatArray:
        """T = [I, L], shape (3, 6): mount-point displacement in global axes from q (Eq. 8)."""
        return np.hstack([np.eye(3), skew_L(self.position)])

    @property
    def axis_vectors(self) -> FloatArray:
        """Shape (3, 6): row a is t_a with deflection along local axis a equal to t_a · q (Eqs. 10, 14)."""
        return np.asarray(self.rotation.T @ self.transformation, dtype=float)


@dataclass(frozen=True, eq=False)
class Excitation:
    """External load on the body: a torque about the CG plus a force at a point.

    Parameters
    ----------
    torque : ndarray, shape (3,) [N m]
    force : ndarray, shape (3,) [N]
    point : ndarray, shape (3,) [m]
        Where the force acts, relative to the CG of the loaded body.
    body : str or None
        The loaded body's name; None (default): the system's first body.
    base : BaseMotion or None
        A prescribed harmonic rigid motion of the ground instead of a load (torque and force zero).
    """

    torque: FloatArray = field(default_factory=lambda: np.zeros(3))
    force: FloatArray = field(default_factory=lambda: np.zeros(3))
    point: FloatArray = field(default_factory=lambda: np.zeros(3))
    body: str | None = None
    base: BaseMotion | None = None

    def __post_init__(self) -> None:
        for name in ("torque", "force", "point"):
            object.__setattr__(self, name, np.array(getattr(self, name), dtype=float).reshape(3))
        if self.base is not None and (np.any(self.torque) or np.any(self.force)):
            raise ValueError(
                "a base excitation replaces the load: give either base or torque/force, not both"
            )

    @property
    def generalized(self) -> FloatArray:
        """f, shape (6,): [F; T + r × F] = [F; T + Lᵀ F] (Eq. 11)."""
        return np.concatenate([self.force, self.torque + skew_L(self.point).T @ self.force])

    @property
    def is_zero(self) -> bool:
        return not np.any(self.generalized) and (self.base is None or self.base.is_zero)


@dataclass(frozen=True, eq=False)
class System:
    """Rigid bodies on mounts, with their excitation. Make variants with ``dataclasses.replace``.

    Parameters
    ----------
    body : Body
        The first (or only) body; single-body results (``ke_fraction``, ``response``) are its.
    mounts : tuple of Mount
    excitation : Excitation
    name : str
    source : str or None
        The file it was loaded from, for messages.
    dofs : tuple of str
        The body dofs kept (default all six); a plane model such as the paper's Fig. 10 keeps
        ``("y", "z", "rx")``. The others are held at zero; results keep six columns with zeros there.
    active_elements : tuple of str
        Elements that are not passive and were allowed with ``allow_active: true``, as ``"MOUNT.AXIS"``;
        every analysis warns (:class:`~mountlab.errors.ActiveElementWarning`) while it is not empty.
    input_files : tuple of str
        Resolved absolute paths of the system file and of every data file it read (tables, fits).
    gravity : ndarray, shape (3,) [m/s²] or None
        The gravity vector in global axes, used by load cases with ``gravity`` set.
    load_cases : tuple of LoadCase
        Static load cases (see :func:`mountlab.operating_point`); names are unique.
    geometric_stiffness : ndarray, shape (6, 6) or None
        A preload (geometric) stiffness added to the body's stiffness, in general asymmetric; set only by
        :func:`mountlab.operating_point` with ``geometric_stiffness=True``. Accepted by Method I and the
        complex-mode methods (mechanical, tf, tf-paper) and everything built on them; refused by real
        modes, the linear static response, the torque roll axis and elastic centre, and the design tools.
    other_bodies : tuple of Body
        The bodies after the first (default none); names are unique over all bodies and not ``"ground"``.
        The coordinates are q = [q_1; …; q_n], six per body at its CG (:attr:`bodies` order).
    torque_rods : tuple of TorqueRod
        The torque rods, each also present as a body of ``other_bodies`` (:meth:`TorqueRod.body`) and
        two bushings in ``mounts`` (:func:`rod_mounts`); kept to name and write them.
    receivers : tuple of ModalReceiver
        Flexible receivers from modal data; their coordinates follow the bodies' in q (see
        :attr:`n_coordinates`), and mounts attach at their nodes (``connects: [BODY, RECEIVER.NODE]``).
    targets : tuple of Target
        Named receiver responses (a node's translation along a global axis), reported by the responses.
    measured_receivers : tuple of MeasuredReceiver
        Receivers given by measured FRFs: no coordinates in q; coupled by FBS in Method I only
        (:mod:`mountlab.analysis._receiver_fbs`), mounts attach at their nodes as at a modal receiver's
        (side kind ``"measured"``).
    """

    body: Body
    mounts: tuple[Mount, ...]
    excitation: Excitation = field(default_factory=Excitation)
    name: str = ""
    source: str | None = None
    dofs: tuple[str, ...] = DOF_NAMES
    active_elements: tuple[str, ...] = ()
    input_files: tuple[str, ...] = ()
    gravity: FloatArray | None = None
    load_cases: tuple[LoadCase, ...] = ()
    geometric_stiffness: FloatArray | None = None
    other_bodies: tuple[Body, ...] = ()
    torque_rods: tuple[TorqueRod, ...] = ()
    receivers: tuple[ModalReceiver, ...] = ()
    targets: tuple[Target, ...] = ()
    measured_receivers: tuple[MeasuredReceiver, ...] = ()

    def __post_init__(self) -> None:
        object.__setattr__(self, "measured_receivers", tuple(self.measured_receivers))
        object.__setattr__(self, "mounts", tuple(self.mounts))
        object.__setattr__(self, "receivers", tuple(self.receivers))
        object.__setattr__(self, "targets", tuple(self.targets))
        object.__setattr__(self, "other_bodies", tuple(self.other_bodies))
        object.__setattr__(self, "torque_rods", tuple(self.torque_rods))
        _check_bodies(self)
        object.__setattr__(self, "load_cases", tuple(self.load_cases))
        if self.gravity is not None:
            object.__setattr__(self, "gravity", np.array(self.gravity, dtype=float).reshape(3))
        if self.geometric_stiffness is not None and self.receivers:
            raise ValueError("a geometric (preload) stiffness is not supported with flexible receivers yet")
        if self.geometric_stiffness is not None:
            n = 6 * self.n_bodies
            object.__setattr__(
                self, "geometric_stiffness", np.array(self.geometric_stiffness, dtype=float).reshape(n, n)
            )
        names = [case.name for case in self.load_cases]
        if len(set(names)) != len(names):
            raise ValueError(f"load case names must be unique, got {names}")
        dofs = tuple(self.dofs)
        unknown = [d for d in dofs if d not in DOF_NAMES]
        if unknown or not dofs or len(set(dofs)) != len(dofs):
            raise ValueError(f"dofs must be distinct names among {', '.join(DOF_NAMES)}, got {list(dofs)}")
        object.__setattr__(self, "dofs", tuple(d for d in DOF_NAMES if d in dofs))

    @property
    def bodies(self) -> tuple[Body, ...]:
        """Every body, the first one first."""
        return (self.body, *self.other_bodies)

    @property
    def n_bodies(self) -> int:
        return 1 + len(self.other_bodies)

    @property
    def body_names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.bodies)

    def body_index(self, name: str | None) -> int:
        """Position of the body called ``name`` in :attr:`bodies` (None: the first body)."""
        if name is None:
            return 0
        names = self.body_names
        if name not in names:
            raise InputError(f"no body {name!r}; the bodies are: {', '.join(names)}")
        return names.index(name)

    def mount_bodies(self, mount: Mount) -> tuple[int, int | None]:
        """Indices (A, B) of the bodies a mount joins; B is None for the ground (ValueError for a mount
        at a receiver node: see :meth:`mount_sides`)."""
        if mount.connects is None:
            return 0, None
        a, b = mount.connects
        return self.body_index(a), None if b == GROUND else self.body_index(b)

    @property
    def receiver_names(self) -> tuple[str, ...]:
        return tuple(r.name for r in self.receivers)

    def receiver_index(self, name: str) -> int:
        """Position of the receiver called ``name`` in :attr:`receivers`."""
        names = self.receiver_names
        if name not in names:
            raise ValueError(f"no receiver {name!r}; the receivers are: {', '.join(names) or 'none'}")
        return names.index(name)

    def side(self, name: str) -> Side:
        """What a ``connects`` entry names: a body, ``"RECEIVER.NODE"`` or the ground."""
        if name == GROUND:
            return Side("ground")
        if name in self.body_names:
            return Side("body", self.body_names.index(name))
        if not self.receivers and not self.measured_receivers:
            return Side("body", self.body_index(name))  # raises, listing the bodies
        receiver, dot, node = name.partition(".")
        if dot and receiver in self.receiver_names:
            r = self.receiver_index(receiver)
            return Side("receiver", r, self.receivers[r].node_index(node))
        measured = [m.name for m in self.measured_receivers]
        if dot and receiver in measured:
            r = measured.index(receiver)
            return Side("measured", r, self.measured_receivers[r].node_index(node))
        nodes = [f"{r.name}.{n}" for r in self.receivers for n in r.node_names]
        nodes += [f"{r.name}.{n}" for r in self.measured_receivers for n in r.node_names]
        raise ValueError(
            f"no body or receiver node {name!r}; they are: {', '.join([*self.body_names, *nodes])}"
        )

    def mount_sides(self, mount: Mount) -> tuple[Side, Side]:
        """The sides (A, B) of a mount (default: the first body and the ground)."""
        if mount.connects is None:
            return Side("body", 0), Side("ground")
        return self.side(mount.connects[0]), self.side(mount.connects[1])

    @property
    def receiver_offsets(self) -> tuple[int, ...]:
        """Index in q of each receiver's first coordinate (after the bodies' 6 each)."""
        out, start = [], 6 * self.n_bodies
        for receiver in self.receivers:
            out.append(start)
            start += receiver.n_coordinates
        return tuple(out)

    @property
    def n_coordinates(self) -> int:
        """Length of q: 6 per body, then every receiver's coordinates."""
        return 6 * self.n_bodies + sum(r.n_coordinates for r in self.receivers)

    @property
    def dof_indices(self) -> NDArray[np.int_]:
        """Indices into q (6 per body: x, y, z, rx, ry, rz) of the kept dofs: the first body's are the
        system's ``dofs``, every other body's its own ``Body.dofs`` (a torque rod drops its spin)."""
        kept = [DOF_NAMES.index(d) for d in self.dofs]
        for i, body in enumerate(self.other_bodies, start=1):
            kept += [6 * i + DOF_NAMES.index(d) for d in body.dofs]
        kept += list(range(6 * self.n_bodies, self.n_coordinates))  # every receiver coordinate
        return np.array(kept, dtype=int)

    @property
    def body_basis(self) -> FloatArray:
        """S, shape (n_coordinates, n_kept): q = S q_kept (a selection of the identity's columns)."""
        return np.asarray(np.eye(self.n_coordinates)[:, self.dof_indices], dtype=float)

    def elements(self) -> list[tuple[Mount, str, Element]]:
        """Every (mount, axis name, element), in mount order then u, v, w."""
        return [(m, a, e) for m in self.mounts for a, e in zip(AXES, m.elements, strict=True)]

    def load_case(self, name: str) -> LoadCase:
        """The load case called ``name``; an :class:`~mountlab.errors.InputError` listing the cases if none is."""
        for case in self.load_cases:
            if case.name == name:
                return case
        where = SourceLocation(file=self.source, field="--case")
        if not self.load_cases:
            raise InputError(
                f"no load case {name!r}: the system has no load_cases; add e.g. 'load_cases: [{{name: curb}}]' "
                "with 'gravity: [0 m/s^2, 0 m/s^2, -9.80665 m/s^2]' at the top of the file",
                where,
            )
        raise InputError(
            f"no load case {name!r}; the load cases are: {', '.join(c.name for c in self.load_cases)}", where
        )

    @property
    def n_dof(self) -> int:
        """Number of kept coordinates (over all bodies and receivers)."""
        return (
            len(self.dofs)
            + sum(len(b.dofs) for b in self.other_bodies)
            + sum(r.n_coordinates for r in self.receivers)
        )


def rod_mounts(rod: TorqueRod) -> tuple[Mount, Mount]:
    """The rod's two bushings as mounts on the rod body, ``NAME.1`` to body A at the first end and
    ``NAME.2`` to B at the second, axes (u, v, w) of the rod: each applies its force to the body it holds."""
    first, second = rod.mount_names()
    axes = rod.axes
    a, b = rod.connects
    return (
        Mount(first, rod.ends[0], axes, rod.bushings[0], connects=(rod.name, a)),
        Mount(second, rod.ends[1], axes, rod.bushings[1], connects=(rod.name, b)),
    )


def _check_bodies(system: System) -> None:
    """Unique body names, not the ground's; mounts and the excitation name existing bodies."""
    names = system.body_names
    if len(set(names)) != len(names) or GROUND in names:
        raise InputError(f"body names must be unique and not {GROUND!r}, got {list(names)}")
    receivers = (*system.receiver_names, *(m.name for m in system.measured_receivers))
    if len(set(receivers)) != len(receivers) or set(receivers) & {GROUND, *names}:
        raise ValueError(
            f"receiver names must be unique and name no body nor the ground, got {list(receivers)}"
        )
    for mount in system.mounts:
        for side in system.mount_sides(mount):
            if side.kind not in ("receiver", "measured"):
                continue
            owner = system.receivers if side.kind == "receiver" else system.measured_receivers
            node = owner[side.index].node_positions[side.node]
            if np.linalg.norm(mount.position - node) > NODE_POSITION_TOLERANCE:
                raise ValueError(
                    f"mount {mount.name!r} at {np.round(mount.position * 1e3, 3).tolist()} mm is not at its receiver "
                    f"node ({np.round(node * 1e3, 3).tolist()} mm): a node carries translations only, so a mount "
                    "there must sit at the node (an offset would be a lever on the node's rotation)"
                )
    system.body_index(system.excitation.body)
    if system.excitation.body in {rod.name for rod in system.torque_rods}:
        raise InputError(
            f"the excitation acts on the torque rod {system.excitation.body!r}, a link whose spin is no "
            "coordinate; load a body the rod joins instead"
        )
    targets = [t.name for t in system.targets]
    if len(set(targets)) != len(targets):
        raise ValueError(f"target names must be unique, got {targets}")
    measured = {m.name: m for m in system.measured_receivers}
    for target in system.targets:
        if target.receiver in measured:
            measured[target.receiver].node_index(target.node)
            continue
        system.receivers[system.receiver_index(target.receiver)].node_index(target.node)
