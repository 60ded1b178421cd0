"""Checks a system must pass before any analysis (numpy only: ``mountlab validate`` imports no scipy)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from mountlab.assembly._bodies import dof_labels
from mountlab.assembly._matrices import mass_matrix, reference_stiffness_matrix
from mountlab.model.system import DOF_NAMES, System

__all__ = ["UNRESTRAINED_EIGENVALUE_RATIO", "describe_motion", "free_motions"]

FloatArray = NDArray[np.float64]

# A generalised eigenvalue ω² of (K, M) below this fraction of the largest counts as a free (rigid-body)
# motion: 1e-6 in ω² is 1e-3 in frequency (0.04 Hz against a 40 Hz top mode), far below any real mounting.
UNRESTRAINED_EIGENVALUE_RATIO = 1e-6


def free_motions(system: System, ratio: float = UNRESTRAINED_EIGENVALUE_RATIO) -> list[str]:
    """Descriptions of the motions the mounts leave free or nearly free (empty list if none)."""
    keep = system.dof_indices
    m = mass_matrix(system)[np.ix_(keep, keep)]
    k = reference_stiffness_matrix(system)[np.ix_(keep, keep)]
    values, reduced = _generalized_eigh(k, m)
    vectors = system.body_basis @ reduced
    m = mass_matrix(system)
    top = max(float(values.max()), 0.0)
    if top <= 0:
        return ["every direction (the mounts carry no stiffness)"]
    free = np.flatnonzero(values < ratio * top)
    labels = DOF_NAMES if system.n_coordinates == 6 else dof_labels(system)
    return [describe_motion(vectors[:, i], np.diag(m), labels=labels) for i in free]


def _generalized_eigh(k: np.ndarray, m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Eigenvalues (ascending) and M-orthonormal vectors of K v = λ M v for symmetric K and SPD M.

    By Cholesky M = L Lᵀ: λ are the eigenvalues of L⁻¹ K L⁻ᵀ, v = L⁻ᵀ w (what scipy's eigh does).
    """
    lower = np.linalg.cholesky(m)
    inv = np.linalg.inv(lower)
    values, w = np.linalg.eigh(inv @ k @ inv.T)
    return values, inv.T @ w


def describe_motion(
    shape: FloatArray,
    weights: FloatArray | None = None,
    threshold: float = 0.3,
    labels: tuple[str, ...] = DOF_NAMES,
) -> str:
    """Human description of a motion, e.g. ``'0.98 rx + 0.20 y'`` (components >= threshold x max);
    ``labels`` name the components (``"subframe.z"`` for several bodies)."""
    v = np.asarray(shape, dtype=float)
    w = np.abs(v) if weights is None else np.abs(v) * np.sqrt(np.abs(weights))
    if not np.any(w):
        return "no motion"
    scale = v / np.max(np.abs(v))
    order = np.argsort(-w)
    parts = [f"{scale[i]:+.2f} {labels[i]}" for i in order if w[i] >= threshold * w.max()]
    return " ".join(parts).lstrip("+")
