"""Real (undamped) modes with mount stiffness at a reference frequency."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.analysis._common import (
    dof_dict,
    mass_weighted_cosine,
    refuse_bodies,
    refuse_geometric,
    tra_direction,
    warn_if_active,
)
from mountlab.analysis._finite import checked
from mountlab.assembly import mass_matrix, stiffness_matrix
from mountlab.assembly._checks import _generalized_eigh
from mountlab.model.system import DOF_NAMES, System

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
    mode_shapes : ndarray, shape (6, n)
        Column r is mode r, mass-normalised (φᵀMφ = 1), largest component positive.
    ke_fractions : ndarray, shape (n, 6)
        ``ke_fractions[r, i]`` = φ_ir (Mφ_r)_i: kinetic-energy fraction of dof i in mode r; rows sum to 1.
    dominant : tuple of str
        Dof with the largest fraction in each mode.
    tra_direction : ndarray, shape (6,)
        Torque roll axis M⁻¹[0; T] for the file's torque (zeros if it has none).
    tra_alignment : ndarray, shape (n,)
        Mass-weighted cosine between each mode and the TRA (1 = the mode is a pure TRA rotation).
    residual : float
        max_r ‖Kφ_r − ω_r² M φ_r‖ / (‖K‖ ‖φ_r‖).
    """

    reference_frequency_hz: float
    natural_frequencies_hz: FloatArray
    mode_shapes: FloatArray
    ke_fractions: FloatArray
    dominant: tuple[str, ...]
    tra_direction: FloatArray
    tra_alignment: FloatArray
    residual: float
    method: str = "real"

    @property
    def damping_ratios(self) -> FloatArray:
        """Zero: real modes carry no damping."""
        return np.zeros_like(self.natural_frequencies_hz)

    def to_dict(self) -> dict[str, Any]:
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
                    "shape": dof_dict(self.mode_shapes[:, r]),
                }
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
    refuse_bodies(system, "real modes")
    refuse_geometric(system, "real modes")
    m = mass_matrix(system)
    k = stiffness_matrix(system, 2.0 * np.pi * reference_frequency_hz)
    keep = system.dof_indices
    values, reduced = _generalized_eigh(k[np.ix_(keep, keep)], m[np.ix_(keep, keep)])
    vectors = system.body_basis @ reduced  # (6, n_kept): dropped dofs are zero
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
    fractions = ke_fraction_matrix(m, vectors)
    dominant = tuple(DOF_NAMES[int(i)] for i in np.argmax(fractions, axis=1))
    tra = tra_direction(m, system.excitation.torque)
    if np.any(tra):
        alignment = np.array([mass_weighted_cosine(m, vectors[:, r], tra) for r in range(vectors.shape[1])])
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
    )
