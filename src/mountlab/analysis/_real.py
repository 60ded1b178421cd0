"""Real (undamped) modes with mount stiffness at a reference frequency."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._common import (
    bodies_dict,
    dof_dict,
    dominant_labels,
    mass_weighted_cosine,
    receiver_labels,
    receiver_shares,
    refuse_geometric,
    split_fractions,
    tra_direction,
    warn_if_active,
)
from mountlab.analysis._finite import checked
from mountlab.assembly import mass_matrix, stiffness_matrix
from mountlab.assembly._checks import _generalized_eigh
from mountlab.model.system import System

__all__ = ["RealModes", "real_modes"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class RealModes:
    """Undamped modes of (K(ω_ref), M).

    Attributes
    ----------
    reference_frequency_hz : float
        Frequency at which the mount stiffness was taken [Hz].
    natural_frequencies_hz : ndarray, shape (n,) [Hz]
        Ascending; n = number of kept dofs (6 unless the file restricts ``dofs``).
    mode_shapes : ndarray, shape (n_q, n)
        Column r is mode r over every body's coordinates, mass-normalised (φᵀMφ = 1), largest component
        positive.
    ke_fractions : ndarray, shape (n, 6)
        ``ke_fractions[r, i]`` = φ_ir (Mφ_r)_i: kinetic-energy fraction of dof i of the first body in mode
        r, normalised within that body; rows sum to 1.
    dominant : tuple of str
        Dof with the largest fraction in each mode (``"BODY.DOF"`` for several bodies).
    tra_direction : ndarray, shape (6,)
        Torque roll axis M⁻¹[0; T] for the file's torque (zeros if it has none).
    tra_alignment : ndarray, shape (n,)
        Mass-weighted cosine between each mode and the TRA (1 = the mode is a pure TRA rotation).
    residual : float
        max_r ‖Kφ_r − ω_r² M φ_r‖ / (‖K‖ ‖φ_r‖).
    body_names : tuple of str
    ke_fractions_bodies : ndarray, shape (n, n_bodies, 6)
        The fractions over every body's dofs, as fractions of the mode's total kinetic energy (sum 1).
    receiver_names : tuple of str
    receiver_share : ndarray, shape (n, n_receivers)
        Each flexible receiver's share of the mode's kinetic energy (its rigid and modal coordinates:
        the modal kinetic energy η̇ᵀη̇/2 of mass-normalised modes); with ``body_share`` it sums to 1.
    body_share : ndarray, shape (n, n_bodies)
        Each body's share of the mode's kinetic energy.
    """

    reference_frequency_hz: float
    natural_frequencies_hz: FloatArray
    mode_shapes: FloatArray
    ke_fractions: FloatArray
    dominant: tuple[str, ...]
    tra_direction: FloatArray
    tra_alignment: FloatArray
    residual: float
    body_names: tuple[str, ...]
    ke_fractions_bodies: FloatArray
    body_share: FloatArray
    receiver_names: tuple[str, ...] = ()
    receiver_share: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    method: str = "real"

    @property
    def damping_ratios(self) -> FloatArray:
        """Zero: real modes carry no damping."""
        return np.zeros_like(self.natural_frequencies_hz)

    def to_dict(self) -> dict[str, Any]:
        several = len(self.body_names) > 1 or bool(self.receiver_names)
        return {
            "method": self.method,
            "reference_frequency_hz": self.reference_frequency_hz,
            "modes": [
                {
                    "frequency_hz": float(f),
                    "damping_ratio": 0.0,
                    "ke_fraction": dof_dict(self.ke_fractions[r]),
                    # Real modes are self-adjoint: the adjoint fractions are the right ones.
                    "ke_fraction_adjoint": dof_dict(self.ke_fractions[r]),
                    "dominant": self.dominant[r],
                    "kind": "body",
                    "unstable": False,
                    "tra_alignment": float(self.tra_alignment[r]),
                    "shape": dof_dict(self.mode_shapes[:6, r]),
                }
                | (
                    {
                        "ke_fraction_bodies": bodies_dict(self.ke_fractions_bodies[r], self.body_names),
                        "body_share": dict(zip(self.body_names, self.body_share[r].tolist(), strict=True)),
                        "receiver_share": dict(
                            zip(self.receiver_names, self.receiver_share[r].tolist(), strict=True)
                        ),
                        "shape_bodies": bodies_dict(
                            self.mode_shapes[: 6 * len(self.body_names), r].reshape(-1, 6), self.body_names
                        ),
                    }
                    if several
                    else {}
                )
                for r, f in enumerate(self.natural_frequencies_hz)
            ],
            "tra_direction": dof_dict(self.tra_direction),
            "residual": self.residual,
        }


def ke_fraction_matrix(mass: FloatArray, shapes: FloatArray) -> FloatArray:
    """Classical modal KE fractions ξ_ij = φ_ij (Mφ_j)_i / (φ_jᵀMφ_j) (paper notes, item 7), shape (modes, dofs)."""
    weighted = shapes * (mass @ shapes)
    return np.asarray((weighted / weighted.sum(axis=0, keepdims=True)).T, dtype=float)


@checked("real modes")
def real_modes(system: System, reference_frequency_hz: float = 0.0) -> RealModes:
    """Undamped natural frequencies and modes with each element's Re K(jω) at the reference frequency.

    Parameters
    ----------
    system : System
    reference_frequency_hz : float [Hz]
        0 (default) takes static stiffness.
    """
    warn_if_active(system)
    refuse_geometric(system, "real modes")
    m = mass_matrix(system)
    k = stiffness_matrix(system, 2.0 * np.pi * reference_frequency_hz)
    keep = system.dof_indices
    values, reduced = _generalized_eigh(k[np.ix_(keep, keep)], m[np.ix_(keep, keep)])
    vectors = system.body_basis @ reduced  # (n_q, n_kept): dropped dofs are zero
    values = np.clip(values, 0.0, None)
    order = np.argsort(values)
    values, vectors = values[order], vectors[:, order]
    # Deterministic sign: largest-magnitude component positive.
    idx = np.argmax(np.abs(vectors), axis=0)
    vectors = vectors * np.sign(vectors[idx, np.arange(vectors.shape[1])])
    omega = np.sqrt(values)
    residual = float(
        np.max(np.linalg.norm(k @ vectors - m @ vectors * values, axis=0) / np.linalg.norm(vectors, axis=0))
        / max(np.linalg.norm(k, 2), 1e-300)
    )
    all_fractions = ke_fraction_matrix(m, vectors)
    fractions, per_body, share = split_fractions(all_fractions, system.n_bodies)
    dominant = dominant_labels(all_fractions, system.body_names, receiver_labels(system))
    # The torque roll axis is the first body's own (its inertia, the excitation's torque).
    m1 = m[:6, :6]
    tra = tra_direction(m1, system.excitation.torque)
    if np.any(tra):
        alignment = np.array([mass_weighted_cosine(m1, vectors[:6, r], tra) for r in range(vectors.shape[1])])
    else:
        alignment = np.zeros(vectors.shape[1])
    return RealModes(
        reference_frequency_hz=float(reference_frequency_hz),
        natural_frequencies_hz=omega / (2.0 * np.pi),
        mode_shapes=vectors,
        ke_fractions=fractions,
        dominant=dominant,
        tra_direction=tra,
        tra_alignment=alignment,
        residual=residual,
        body_names=system.body_names,
        ke_fractions_bodies=per_body,
        body_share=share,
        receiver_names=system.receiver_names,
        receiver_share=receiver_shares(all_fractions, system),
    )
