"""Path-analysis inputs from the coupled Method I solution with modal receivers (their coordinates in q).

q(ω) comes from :func:`mountlab.analysis._frf.direct_response` on the whole system (bodies and every
modal receiver's coordinates); each element's force is K_j(jω) t_j q on the mount's second side; the
targets are G q (:func:`mountlab.assembly.target_map`); the receptance from each attached node to each
target is the receiver's modal synthesis (:meth:`ModalReceiver.receptance`), the same receiver the
coupled solution holds, so Σ paths = target response to rounding.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._frf import direct_response
from mountlab.assembly import axis_matrix, element_stiffnesses, load_vector, target_map
from mountlab.assembly._source import SourceAssembly, source_assembly
from mountlab.errors import InputError
from mountlab.model.system import System

__all__ = ["couple_modal"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def couple_modal(
    system: System, f_hz: FloatArray
) -> tuple[SourceAssembly, ComplexArray, ComplexArray, ComplexArray]:
    """(source assembly, H from nodes to targets (n_f, n_t, 3 n_nodes), element forces on the receiver
    (n_f, n_elements), target responses (n_f, n_t)) by the coupled Method I solution."""
    src = source_assembly(system)  # the attached nodes, the element signs and axes
    omega = 2.0 * np.pi * f_hz
    if any(r.rigid_body is not None for r in system.receivers) and f_hz.size and f_hz[0] == 0.0:
        raise InputError(
            "a receiver with a rigid body floats: its receptance is unbounded at 0 Hz; give --fmin above 0"
        )
    q, _ = direct_response(system, f_hz, load_vector(system))
    kj = element_stiffnesses(system, omega)
    element = kj * (q @ axis_matrix(system).vectors.T)
    total = q @ target_map(system).T
    h_tn = np.zeros((f_hz.size, len(system.targets), 3 * len(src.nodes)), dtype=complex)
    for t, target in enumerate(system.targets):
        receiver = system.receivers[system.receiver_index(target.receiver)]
        nodes = [n for n, (name, _) in enumerate(src.nodes) if name == receiver.name]
        if not nodes:
            continue
        dofs = [f"{src.nodes[n][1]}.{a}" for n in nodes for a in "xyz"]
        cols = np.array([3 * n + a for n in nodes for a in range(3)])
        h_tn[:, t, cols] = receiver.receptance(omega, [f"{target.node}.{target.axis}"], dofs)[:, 0, :]
    return src, h_tn, element * src.receiver_sign[None, :], np.asarray(total, dtype=complex)
