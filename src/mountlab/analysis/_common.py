"""Small helpers shared by the analyses."""

from __future__ import annotations

import sys
import warnings
from types import FrameType

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import ActiveElementWarning, MethodError, SourceLocation
from mountlab.model.system import DOF_NAMES, System

FloatArray = NDArray[np.float64]


# The public analyses that call warn_if_active (a call from one to another warns once).
_ENTRIES = frozenset(
    {"modes", "real_modes", "complex_modes", "frf", "static", "impulse", "transient", "coupling"}
)


def warn_if_active(system: System) -> None:
    """Warn (:class:`~mountlab.errors.ActiveElementWarning`) if ``system`` has non-passive elements.

    Called at the top of every public analysis; the warning points at the caller of that analysis, and
    is given once when one analysis calls another (``modes`` calls ``complex_modes``).
    """
    if not system.active_elements:
        return
    # Walk out of mountlab's own frames (the analysis, decorators such as ``checked``), so that the
    # warning points at the user's line; an outer analysis entry on the way has warned already.
    frame: FrameType | None = sys._getframe(1)  # the analysis that called us
    level = 2  # warnings' stacklevel of that frame
    while frame is not None and frame.f_globals.get("__name__", "").startswith("mountlab."):
        outer = level > 2 and frame.f_code.co_name in _ENTRIES
        if outer and frame.f_globals["__name__"].startswith(("mountlab.analysis.", "mountlab.design.")):
            return
        frame = frame.f_back
        level += 1
    warnings.warn(
        f"{system.source or 'the system'}: element(s) {', '.join(system.active_elements)} are not "
        "passive (allow_active: true); modes may have negative damping and responses may grow",
        ActiveElementWarning,
        stacklevel=level,
    )


def refuse_geometric(system: System, what: str) -> None:
    """Raise :class:`~mountlab.errors.MethodError` if ``system`` carries a geometric (preload) stiffness.

    For the analyses that need a symmetric stiffness (real modes, the linear static response, the
    elastic centre) or that change the design (the operating point would have to be solved again).
    """
    if system.geometric_stiffness is not None:
        raise MethodError(
            f"{what} cannot use the geometric (preload) stiffness of an operating point (it is asymmetric); "
            "it is accepted by Method I (direct) and the complex-mode methods mechanical, tf and tf-paper "
            "(modes, frf, impulse, transient): leave out --geometric-stiffness (geometric_stiffness=False)"
        )


def dof_dict(values: FloatArray) -> dict[str, float]:
    return {name: float(v) for name, v in zip(DOF_NAMES, values, strict=True)}


def tra_direction(mass: FloatArray, torque: FloatArray) -> FloatArray:
    """Torque roll axis as a 6-vector d = M⁻¹ [0; T], unit length in its rotational part."""
    load = np.concatenate([np.zeros(3), np.asarray(torque, dtype=float)])
    d = np.linalg.solve(mass, load)
    norm = np.linalg.norm(d[3:])
    if norm == 0:
        return np.zeros(6)
    return np.asarray(d / norm, dtype=float)


def mass_weighted_cosine(mass: FloatArray, a: FloatArray, b: FloatArray) -> float:
    """|aᴴ M b| / sqrt(aᴴ M a · bᴴ M b); 1 when the motions are parallel."""
    num = abs(np.vdot(a, mass @ b))
    den = np.sqrt(abs(np.vdot(a, mass @ a)) * abs(np.vdot(b, mass @ b)))
    return float(num / den) if den > 0 else 0.0


def refuse_receivers(system: System, what: str) -> None:
    """Raise :class:`~mountlab.errors.MethodError` if ``system`` has a flexible receiver and ``what``
    handles rigid bodies only (the per-body analyses, operating points, the report)."""
    if system.receivers or system.measured_receivers:
        names = (*system.receiver_names, *(m.name for m in system.measured_receivers))
        handled = (
            "frf by Method I and paths handle measured ones"
            if system.measured_receivers
            else "modes, frf, impulse, transient, static and paths handle them"
        )
        raise MethodError(
            f"{what}: only rigid bodies so far; the system has the flexible receiver(s) "
            f"{', '.join(names)} ({handled})"
        )


def refuse_bodies(system: System, what: str) -> None:
    """Raise :class:`~mountlab.errors.MethodError` if ``system`` has more than one body and ``what``
    does not handle several bodies yet (it would silently analyse the first body alone)."""
    if system.n_bodies > 1:
        raise MethodError(
            f"{what} works on a single body so far; the system has {system.n_bodies} bodies "
            f"({', '.join(system.body_names)}); its assembled matrices are in mountlab.assembly"
        )
    if system.receivers:
        raise MethodError(
            f"{what} works on a single rigid body so far; the system has the flexible receiver(s) "
            f"{', '.join(system.receiver_names)} (modes, frf, impulse, transient and static handle them)"
        )


def split_fractions(fractions: FloatArray, n_bodies: int) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Kinetic-energy fractions over every coordinate of q, shape (n_modes, n_q) summing to 1 per mode (6 per
    body, then the receivers' coordinates), as (the first body's, normalised within it (n_modes, 6); every
    body's (n_modes, n_bodies, 6), as they are; each body's share (n_modes, n_bodies)). A mode without
    first-body energy has zeros there."""
    per_body = fractions[:, : 6 * n_bodies].reshape(fractions.shape[0], n_bodies, 6)
    share = per_body.sum(axis=2)
    if fractions.shape[1] == 6:  # already normalised within the one body
        return np.asarray(fractions, dtype=float), np.asarray(per_body, dtype=float), np.ones_like(share)
    first_share = share[:, :1]
    first = np.divide(per_body[:, 0], first_share, out=np.zeros_like(per_body[:, 0]), where=first_share > 0)
    return np.asarray(first, dtype=float), np.asarray(per_body, dtype=float), np.asarray(share, dtype=float)


def bodies_dict(values: FloatArray, names: tuple[str, ...]) -> dict[str, dict[str, float]]:
    """``{BODY: {x, y, z, rx, ry, rz}}`` from values of shape (n_bodies, 6)."""
    return {name: dof_dict(row) for name, row in zip(names, values, strict=True)}


def dominant_labels(
    fractions: FloatArray, names: tuple[str, ...], receiver_labels: tuple[str, ...] = ()
) -> tuple[str, ...]:
    """The coordinate with the largest fraction in each mode: a dof name for one body, ``"BODY.DOF"`` for
    several or with receivers, whose coordinates ``receiver_labels`` follow (fractions of shape
    (n_modes, 6 n_bodies + n_receiver_coordinates))."""
    index = np.argmax(fractions, axis=1)
    if len(names) == 1 and not receiver_labels:
        return tuple(DOF_NAMES[int(i)] for i in index)
    labels = tuple(f"{name}.{dof}" for name in names for dof in DOF_NAMES) + receiver_labels
    return tuple(labels[int(i)] for i in index)


def receiver_shares(fractions: FloatArray, system: System) -> FloatArray:
    """Each receiver's share of the modes' kinetic energy (its rigid and modal coordinates), shape
    (n_modes, n_receivers), from fractions over every coordinate of q (n_modes, n_q)."""
    blocks = [
        fractions[:, start : start + r.n_coordinates].sum(axis=1)
        for r, start in zip(system.receivers, system.receiver_offsets, strict=True)
    ]
    return np.asarray(np.stack(blocks, axis=1) if blocks else np.zeros((fractions.shape[0], 0)), dtype=float)


def receiver_labels(system: System) -> tuple[str, ...]:
    """The labels of every receiver coordinate (``"vehicle.m1"``, …), in q's order."""
    return tuple(label for r in system.receivers for label in r.coordinate_labels)


def refuse_base(system: System, what: str, instead: str = "") -> None:
    """Raise :class:`~mountlab.errors.MethodError` if the excitation is a base motion and ``what`` takes
    loads only (``instead``: what to do for a base motion, besides frf). The message names the system's
    file and the field ``excitation.base``."""
    if system.excitation.base is not None:
        where = SourceLocation(file=system.source, field="excitation.base").prefix()
        raise MethodError(
            f"{where}: {what} takes loads (torque, force), but the excitation is a base motion, which "
            "the frequency response (frf) handles: use frf"
            + (f" or {instead}" if instead else "")
            + ", or give the excitation as a torque or force"
        )
