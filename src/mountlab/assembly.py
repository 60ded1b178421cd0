"""Pure functions from a :class:`~mountlab.model.System` to matrices.

Method I: M and the complex dynamic stiffness D(ω) = Σ K_e(jω) t tᵀ over all elements, vectorised over ω.
Paper notes items 2-3: t = Tᵀ R e_a with T = [I, L] is the map from q to the deflection along axis a.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.model.body import skew_L
from mountlab.model.system import System

__all__ = [
    "ElementMap",
    "axis_matrix",
    "dynamic_stiffness_matrix",
    "element_stiffnesses",
    "mass_matrix",
    "mount_forces",
    "point_displacements",
    "reference_stiffness_matrix",
    "stiffness_matrix",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True, eq=False)
class ElementMap:
    """All element axes of a system, stacked.

    Attributes
    ----------
    vectors : ndarray, shape (n_elements, 6)
        Row j maps q to the deflection of element j along its axis.
    directions : ndarray, shape (n_elements, 3)
        Unit axis of element j in global coordinates.
    mount_index : ndarray of int, shape (n_elements,)
    labels : tuple of str
        ``"<mount>.<axis>"`` per element.
    """

    vectors: FloatArray
    directions: FloatArray
    mount_index: NDArray[np.int_]
    labels: tuple[str, ...]


def axis_matrix(system: System) -> ElementMap:
    """Stack every element's axis vector (3 per mount)."""
    vectors = np.vstack([m.axis_vectors for m in system.mounts])
    directions = np.vstack([m.rotation.T for m in system.mounts])
    index = np.repeat(np.arange(len(system.mounts)), 3)
    labels = tuple(f"{m.name}.{a}" for m in system.mounts for a in ("u", "v", "w"))
    return ElementMap(vectors=vectors, directions=directions, mount_index=index, labels=labels)


def mass_matrix(system: System) -> FloatArray:
    """M, shape (6, 6)."""
    return system.body.mass_matrix


def element_stiffnesses(system: System, omega: FloatArray) -> ComplexArray:
    """K_j(jω) of every element, shape (n_omega, n_elements) [N/m]."""
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    columns = [element.dynamic_stiffness(w) for _, _, element in system.elements()]
    return np.stack(columns, axis=-1)


def dynamic_stiffness_matrix(
    system: System, omega: FloatArray, *, element_k: ComplexArray | None = None
) -> ComplexArray:
    """K(ω) + jω C(ω), shape (n_omega, 6, 6): Σ_j K_j(jω) t_j t_jᵀ (Eq. 1)."""
    t = axis_matrix(system).vectors
    kj = element_stiffnesses(system, omega) if element_k is None else element_k
    return np.einsum("ja,fj,jb->fab", t, kj, t, optimize=True)


def _real_sum(system: System, kj: FloatArray) -> FloatArray:
    """Σ_j k_j t_j t_jᵀ for real element stiffnesses, symmetrised."""
    t = axis_matrix(system).vectors
    k = np.einsum("ja,j,jb->ab", t, kj, t)
    return np.asarray(0.5 * (k + k.T), dtype=float)


def stiffness_matrix(system: System, omega_ref: float = 0.0) -> FloatArray:
    """K = Σ Re K_j(jω_ref) t_j t_jᵀ, shape (6, 6) [N/m, N, N m]: the stiffness at a reference ω [rad/s]."""
    return _real_sum(system, element_stiffnesses(system, np.array([float(omega_ref)]))[0].real)


def reference_stiffness_matrix(system: System) -> FloatArray:
    """K from each element's representative stiffness (static value, or a table's lowest point)."""
    return _real_sum(system, np.array([element.reference_stiffness() for _, _, element in system.elements()]))


def mount_forces(emap: ElementMap, element_forces: ComplexArray | FloatArray) -> ComplexArray:
    """Element forces along their axes, shape (..., n_elements), to each mount's global force (..., n_mounts, 3).

    A block-diagonal real map, applied to real and imaginary parts separately (a real matrix product
    is several times faster than a complex einsum over 100,000 frequencies).
    """
    n_el = emap.vectors.shape[0]
    n = n_el // 3
    to_global = np.zeros((n_el, 3 * n))
    for j in range(n_el):
        m = emap.mount_index[j]
        to_global[j, 3 * m : 3 * m + 3] = emap.directions[j]
    forces = np.asarray(element_forces)
    out = forces.real @ to_global
    if np.iscomplexobj(forces):
        out = out + 1j * (forces.imag @ to_global)
    return np.asarray(out.reshape(*forces.shape[:-1], n, 3))


def point_displacements(
    points: Mapping[str, ArrayLike] | None, q: NDArray[Any]
) -> tuple[tuple[str, ...], NDArray[Any]]:
    """Displacements [I, L(r_p)] q of named body points (positions relative to the CG [m]).

    ``q`` has shape (n, 6) (frequencies or times); the result has shape (n, n_points, 3).
    """
    if not points:
        return (), np.zeros((q.shape[0], 0, 3), dtype=q.dtype)
    names = tuple(points)
    maps = np.stack(
        [np.hstack([np.eye(3), skew_L(np.asarray(points[n], dtype=float).reshape(3))]) for n in names]
    )
    return names, np.einsum("pab,nb->npa", maps, q)
