"""The mounting system coupled to its receivers by LM-FBS (Method I), for every frequency at once.

The source (:mod:`mountlab.assembly._source`: the bodies and the mount ends at the receiver nodes) has
the receptance Y_s(ω) = Z_s(ω)⁻¹, from one batched solve of Z_s against the load and the node unit
loads. Each receiver gives H(ω) from its attachment dofs (x, y, z of every attached node) to the same
dofs and to its targets: measured FRFs (:class:`~mountlab.model.measured_receiver.MeasuredReceiver`) or
the modal synthesis of a :class:`~mountlab.model.receiver.ModalReceiver`. Compatibility of each node
coordinate with the receiver's node dof is B u = 0, and :func:`~mountlab.analysis._fbs.lm_fbs` gives the
coupled responses and the interface forces g (the force the mounts put on each receiver node).

Outputs: the bodies' CG responses, the element forces F_j = ±K_j(jω) δ_j on the receiver, the mount
forces (global axes, on the mount's second side, as :class:`~mountlab.analysis.FrequencyResponse` gives
them), the target responses y_t = H_t,· g, and the target rows of H for path analysis.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.analysis._fbs import lm_fbs
from mountlab.assembly import element_stiffnesses, load_vector
from mountlab.assembly._source import SourceAssembly, source_assembly
from mountlab.errors import InputError, MethodError, NumericalError, SourceLocation
from mountlab.model.system import GROUND, System

__all__ = ["CoupledByFbs", "check_measured_receivers", "couple_by_fbs"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True, eq=False)
class CoupledByFbs:
    """The coupled steady-state response to the system's excitation, by LM-FBS.

    Attributes
    ----------
    f_hz : ndarray, shape (n_f,) [Hz]
    q : ndarray, shape (n_f, 6 n_bodies) complex
        The bodies' CG responses (zeros on dofs not kept) [m, rad per unit excitation].
    node_displacement : ndarray, shape (n_f, n_nodes, 3) complex [m]
        Each attached node's translation (global axes).
    interface_force : ndarray, shape (n_f, n_nodes, 3) complex [N]
        The force the mounts apply to each attached node (global axes): the Lagrange multipliers.
    element_force : ndarray, shape (n_f, n_elements) complex [N]
        Force each element applies to the receiver along its axis (zero for elements not attached).
    mount_force : ndarray, shape (n_f, n_mounts, 3) complex [N]
        Each mount's force on its second side, global axes.
    target_names : tuple of str
    targets : ndarray, shape (n_f, n_targets) complex [m]
    h_target_nodes : ndarray, shape (n_f, n_targets, 3 n_nodes) complex [m/N]
        Receptance from a force at each attached node to each target (zero across receivers).
    source : SourceAssembly
    """

    f_hz: FloatArray
    q: ComplexArray
    node_displacement: ComplexArray
    interface_force: ComplexArray
    element_force: ComplexArray
    mount_force: ComplexArray
    target_names: tuple[str, ...]
    targets: ComplexArray
    h_target_nodes: ComplexArray
    source: SourceAssembly


_NODE_AXES = ("x", "y", "z")


def _receptance(receiver: Any, omega: FloatArray, rows: Sequence[str], cols: Sequence[str]) -> ComplexArray:
    try:
        return np.asarray(receiver.receptance(omega, rows, cols), dtype=complex)
    except ValueError as exc:
        raise InputError(str(exc), SourceLocation(getattr(receiver, "source", None))) from None


def _receiver_block(
    source: SourceAssembly, targets: Sequence[Any], omega: FloatArray
) -> tuple[ComplexArray, ComplexArray]:
    """H at the attachments (n_f, 3N, 3N) and from the attachments to the targets (n_f, T, 3N), block-
    diagonal over the receivers (a force on one receiver moves no other)."""
    n3 = 3 * len(source.nodes)
    h_nn = np.zeros((omega.size, n3, n3), dtype=complex)
    h_tn = np.zeros((omega.size, len(targets), n3), dtype=complex)
    by_receiver: dict[str, list[int]] = {}
    for n, (name, _) in enumerate(source.nodes):
        by_receiver.setdefault(name, []).append(n)
    for name, nodes in by_receiver.items():
        receiver = source.receivers[nodes[0]]
        dofs = [f"{source.nodes[n][1]}.{a}" for n in nodes for a in _NODE_AXES]
        cols = np.array([3 * n + a for n in nodes for a in range(3)])
        rows_t = np.array([k for k, t in enumerate(targets) if t.receiver == name], dtype=int)
        tdofs = [f"{targets[k].node}.{targets[k].axis}" for k in rows_t]
        _check_measured(receiver, dofs, tdofs)
        h = _receptance(receiver, omega, [*dofs, *tdofs], dofs)
        h_nn[np.ix_(np.arange(omega.size), cols, cols)] = h[:, : len(dofs)]
        if rows_t.size:
            h_tn[np.ix_(np.arange(omega.size), rows_t, cols)] = h[:, len(dofs) :]
    return h_nn, h_tn


def _check_measured(receiver: Any, dofs: Sequence[str], tdofs: Sequence[str]) -> None:
    """Measured data: missing pairs and reciprocity among the attachment and target dofs, file named."""
    check = getattr(receiver, "check", None)
    if check is not None:
        try:
            check([*dofs, *tdofs], list(dofs))
        except ValueError as exc:
            raise InputError(str(exc), SourceLocation(getattr(receiver, "source", None))) from None


def check_measured_receivers(system: System) -> None:
    """Raise InputError as every analysis of ``system`` would: a measured receiver lacks an FRF pair that
    its mounts or targets need, or its FRFs are not reciprocal (what ``validate`` checks at load)."""
    if not system.measured_receivers:
        return
    source = source_assembly(system)
    by_receiver: dict[str, list[int]] = {}
    for n, (name, _) in enumerate(source.nodes):
        by_receiver.setdefault(name, []).append(n)
    for name, nodes in by_receiver.items():
        dofs = [f"{source.nodes[n][1]}.{a}" for n in nodes for a in _NODE_AXES]
        tdofs = [f"{t.node}.{t.axis}" for t in system.targets if t.receiver == name]
        _check_measured(source.receivers[nodes[0]], dofs, tdofs)


def couple_by_fbs(system: System, f_hz: ArrayLike, force: ArrayLike | None = None) -> CoupledByFbs:
    """Couple the system's bodies and mounts to its receivers by LM-FBS (see the module notes).

    Parameters
    ----------
    system : System
        With receivers (modal or measured) that mounts attach to; loaded by its excitation.
    f_hz : array_like, shape (n_f,) [Hz]
        Checked grid; above 0 Hz when the mounting system floats without the receivers.
    force : array_like, shape (6 n_bodies,), optional
        The generalised load on the bodies (default: the system's excitation).

    Raises
    ------
    InputError
        Missing FRF pairs, non-reciprocal data, frequencies outside a measurement, a node direction
        without stiffness, or 0 Hz on a floating source.
    NumericalError
        A singular source or interface matrix at some frequency.
    """
    f = np.asarray(f_hz, dtype=float)
    omega = 2.0 * np.pi * f
    src = source_assembly(system)
    nb = src.n_body_coordinates
    grounded = any(
        m.connects is None or GROUND in m.connects for m in system.mounts
    )  # a mount to the ground holds the source at 0 Hz
    if f.size and f[0] == 0.0 and not grounded:
        raise InputError(
            "coupling by FBS needs frequencies above 0 Hz: without its receivers the mounting system "
            "floats, so its receptance is unbounded at 0 Hz; give --fmin above 0"
        )
    load = np.asarray(load_vector(system)[:nb] if force is None else force, dtype=float).reshape(nb)
    kj = element_stiffnesses(system, omega)  # (n_f, n_el)
    t = src.vectors[:, src.kept]
    z = np.einsum("ja,fj,jb->fab", t, kj, t, optimize=True)
    z -= (omega**2)[:, None, None] * src.mass[np.ix_(src.kept, src.kept)][None]
    if system.geometric_stiffness is not None:
        body = src.kept[src.kept < nb]
        k = np.searchsorted(src.kept, body)
        z[:, k[:, None], k[None, :]] += np.asarray(system.geometric_stiffness)[np.ix_(body, body)]
    n_k = src.kept.size
    n_nodes3 = 3 * len(src.nodes)
    rhs = np.zeros((n_k, 1 + n_nodes3))
    rhs[: n_k - n_nodes3, 0] = load[src.kept[: n_k - n_nodes3]]
    rhs[n_k - n_nodes3 :, 1:] = np.eye(n_nodes3)
    try:
        y_s = np.linalg.solve(z, np.broadcast_to(rhs, (f.size, *rhs.shape)))
    except np.linalg.LinAlgError:
        bad = int(np.argmax(np.linalg.matrix_rank(z) < n_k))
        raise NumericalError(
            f"the mounting system without its receivers is singular at {f[bad]:.6g} Hz (an element "
            "without stiffness there, or an undamped resonance); leave that frequency out"
        ) from None
    h_nn, h_tn = _receiver_block(src, system.targets, omega)
    # LM-FBS on u = [source (n_k); receiver attachments (3N); targets (T)], B = [E_nodes, −I, 0].
    n_t = len(system.targets)
    n_all = n_k + n_nodes3 + n_t
    b = np.zeros((n_nodes3, n_all))
    b[:, n_k - n_nodes3 : n_k] = np.eye(n_nodes3)
    b[:, n_k : n_k + n_nodes3] = -np.eye(n_nodes3)
    y_b = np.concatenate([y_s[:, :, 1:], -h_nn, -h_tn], axis=1)  # Y Bᵀ
    y_f = np.zeros((f.size, n_all, 1), dtype=complex)
    y_f[:, :n_k] = y_s[:, :, :1]
    coupled = lm_fbs(y_b, y_f, b, f_hz=f)
    u = coupled.response[:, :, 0]
    lam = coupled.interface_forces[:, :, 0]
    # The source under the load and the interface forces, solved once more from Z_s (rather than as
    # Y_s f − Y_s,n λ): its node equilibrium then holds to rounding of Z_s u_s, so the element forces
    # sum to λ at each node, and the paths to the target response, to ~1e-15 instead of cond(Z_s) · 1e-16.
    loaded = np.zeros((f.size, n_k), dtype=complex)
    loaded[:, : n_k - n_nodes3] = rhs[: n_k - n_nodes3, 0]
    loaded[:, n_k - n_nodes3 :] = -lam
    u_s = np.zeros((f.size, src.n_coordinates), dtype=complex)
    u_s[:, src.kept] = np.linalg.solve(z, loaded[..., None])[..., 0]
    element = kj * (u_s @ src.vectors.T)  # K_j δ_j: the element force on the mount's second side
    on_receiver = element * src.receiver_sign[None, :]
    n_m = len(system.mounts)
    mount_force = np.einsum(
        "fmk,mkc->fmc", element.reshape(f.size, n_m, 3), src.directions.reshape(n_m, 3, 3)
    )
    return CoupledByFbs(
        f_hz=f,
        q=u_s[:, :nb],
        node_displacement=u_s[:, nb:].reshape(f.size, -1, 3),
        interface_force=coupled.interface_forces[:, :, 0].reshape(f.size, -1, 3),
        element_force=on_receiver,
        mount_force=mount_force,
        target_names=tuple(t.name for t in system.targets),
        targets=u[:, n_k + n_nodes3 :],
        h_target_nodes=h_tn,
        source=src,
    )


def fbs_frequency_response(
    system: System, f_hz: FloatArray, method: str, points: Mapping[str, ArrayLike] | None, relative: bool
) -> Any:
    """:func:`mountlab.frf` of a system with measured receivers: Method I by LM-FBS (the only method)."""
    from mountlab.analysis._frf import FrequencyResponse, _Outputs, _read_only
    from mountlab.assembly._bodies import MEASURED_ONLY

    if method != "direct":
        raise MethodError(MEASURED_ONLY)
    if system.excitation.base is not None or relative:
        raise InputError(
            "a system with a measured receiver takes a load excitation (torque/force), not a base motion"
        )
    if not np.any(system.excitation.generalized):
        raise InputError(
            "the system has no excitation; add 'excitation: {torque: [1 N*m, 0 N*m, 0 N*m]}' (or a force)"
        )
    coupled = couple_by_fbs(system, f_hz)
    positions = {str(key): np.array(value, dtype=float).reshape(3) for key, value in (points or {}).items()}
    q = np.ascontiguousarray(coupled.q)
    return FrequencyResponse(
        method="direct",
        f_hz=_read_only(np.array(f_hz, dtype=float)),
        response=_read_only(np.array(q[:, :6])),
        body_names=system.body_names,
        relative=False,
        point_names=tuple(positions),
        mount_names=tuple(m.name for m in system.mounts),
        _outputs=_Outputs(
            system=system,
            f_hz=np.array(f_hz, dtype=float),
            q=q,
            points=positions,
            mount_force=_read_only(np.ascontiguousarray(coupled.mount_force)),
            targets=_read_only(np.ascontiguousarray(coupled.targets)),
        ),
    )
