"""Assembly: one system to its matrices and extended state-space forms.

``_bodies``: the assembled geometry of n bodies (one :class:`Assembly` per system), the load vector.
``_matrices``: M, K, D(ω) = Σ K_e(jω) t tᵀ, the element map, mount forces and body-point displacements.
``_extended``: the extended systems of Methods II and III (internal dofs and transfer-function states).
``_checks``: the free-motion check run when a system is loaded.

The names are imported on first use (PEP 562), so that the free-motion check of ``mountlab validate``
does not import the extended systems.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

_EXPORTS: dict[str, str] = {
    "Assembly": "mountlab.assembly._bodies",
    "assemble": "mountlab.assembly._bodies",
    "body_blocks": "mountlab.assembly._bodies",
    "dof_labels": "mountlab.assembly._bodies",
    "load_vector": "mountlab.assembly._bodies",
    "target_map": "mountlab.assembly._bodies",
    "EXTENDED_METHODS": "mountlab.assembly._extended",
    "METHOD_ALIASES": "mountlab.assembly._extended",
    "ExtendedMethod": "mountlab.assembly._extended",
    "ExtendedSystem": "mountlab.assembly._extended",
    "extended_system": "mountlab.assembly._extended",
    "methods_supported": "mountlab.assembly._extended",
    "supported_methods": "mountlab.assembly._extended",
    "FREQUENCY_BLOCK": "mountlab.assembly._matrices",
    "ElementMap": "mountlab.assembly._matrices",
    "ForceKernel": "mountlab.assembly._matrices",
    "ForceMaps": "mountlab.assembly._matrices",
    "StiffnessSplit": "mountlab.assembly._matrices",
    "axis_matrix": "mountlab.assembly._matrices",
    "block_matmul": "mountlab.assembly._matrices",
    "block_matmul_columns": "mountlab.assembly._matrices",
    "dynamic_stiffness_matrix": "mountlab.assembly._matrices",
    "element_stiffnesses": "mountlab.assembly._matrices",
    "force_maps": "mountlab.assembly._matrices",
    "general_stiffness_evaluator": "mountlab.assembly._matrices",
    "general_stiffnesses": "mountlab.assembly._matrices",
    "mass_matrix": "mountlab.assembly._matrices",
    "mount_forces": "mountlab.assembly._matrices",
    "point_displacements": "mountlab.assembly._matrices",
    "reference_stiffness_matrix": "mountlab.assembly._matrices",
    "stiffness_matrix": "mountlab.assembly._matrices",
    "stiffness_split": "mountlab.assembly._matrices",
    "transmitted_forces": "mountlab.assembly._matrices",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'mountlab.assembly' has no attribute {name!r}")


if TYPE_CHECKING:
    from mountlab.assembly._bodies import Assembly, assemble, body_blocks, dof_labels, load_vector, target_map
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
