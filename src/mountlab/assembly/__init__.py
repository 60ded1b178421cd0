"""Assembly: one system to its matrices and extended state-space forms.

``_matrices``: M, K, D(ω) = Σ K_e(jω) t tᵀ, the element map, mount forces and body-point displacements.
``_extended``: the extended systems of Methods II and III (internal dofs and transfer-function states).
"""

from __future__ import annotations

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
    ForceKernel,
    ForceMaps,
    StiffnessSplit,
    axis_matrix,
    block_matmul,
    block_matmul_columns,
    dynamic_stiffness_matrix,
    element_stiffnesses,
    force_maps,
    general_stiffness_evaluator,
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
    "ElementMap",
    "ExtendedMethod",
    "ExtendedSystem",
    "ForceKernel",
    "ForceMaps",
    "StiffnessSplit",
    "axis_matrix",
    "block_matmul",
    "block_matmul_columns",
    "dynamic_stiffness_matrix",
    "element_stiffnesses",
    "extended_system",
    "force_maps",
    "general_stiffness_evaluator",
    "general_stiffnesses",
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
