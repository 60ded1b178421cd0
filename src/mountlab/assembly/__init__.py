"""Assembly: one system to its matrices and extended state-space forms.

``_bodies``: the assembled geometry of n bodies (one :class:`Assembly` per system), the load vector.
``_matrices``: M, K, D(ω) = Σ K_e(jω) t tᵀ, the element map, mount forces and body-point displacements.
``_extended``: the extended systems of Methods II and III (internal dofs and transfer-function states).
"""

from __future__ import annotations

from mountlab.assembly._bodies import Assembly, assemble, body_blocks, dof_labels, load_vector
from mountlab.assembly._extended import (
    EXTENDED_METHODS,
    METHOD_ALIASES,
    ExtendedMethod,
    ExtendedSystem,
    extended_system,
    methods_supported,
    supported_methods,
)
from mountlab.assembly._matrices import (
    FREQUENCY_BLOCK,
    ElementMap,
    StiffnessSplit,
    axis_matrix,
    block_matmul,
    dynamic_stiffness_matrix,
    element_stiffnesses,
    general_stiffnesses,
    mass_matrix,
    mount_forces,
    point_displacements,
    reference_stiffness_matrix,
    stiffness_matrix,
    stiffness_split,
    transmitted_forces,
)

__all__ = [
    "EXTENDED_METHODS",
    "FREQUENCY_BLOCK",
    "METHOD_ALIASES",
    "Assembly",
    "ElementMap",
    "ExtendedMethod",
    "ExtendedSystem",
    "StiffnessSplit",
    "assemble",
    "axis_matrix",
    "block_matmul",
    "body_blocks",
    "dof_labels",
    "dynamic_stiffness_matrix",
    "element_stiffnesses",
    "extended_system",
    "general_stiffnesses",
    "load_vector",
    "mass_matrix",
    "methods_supported",
    "mount_forces",
    "point_displacements",
    "reference_stiffness_matrix",
    "stiffness_matrix",
    "stiffness_split",
    "supported_methods",
    "transmitted_forces",
]
