"""Design: coupling indices, focalization, decoupling, optimisation and studies of a mounting system.

Downstream of ``mountlab.analysis``: these modules call the analyses, never the other way round. The names
are imported on first use (PEP 562), so that importing one design module does not import scipy through the
others.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "coupling": "mountlab.design._coupling",
    "modal_coupling": "mountlab.design._coupling",
    "decoupling_check": "mountlab.design._coupling",
    "response_coupling": "mountlab.design._coupling",
    "roll_purity": "mountlab.design._coupling",
    "CouplingReport": "mountlab.design._coupling",
    "ModalCoupling": "mountlab.design._coupling",
    "DecouplingCheck": "mountlab.design._coupling",
    "ResponseCoupling": "mountlab.design._coupling",
    "focalize": "mountlab.design._focalize",
    "decouple": "mountlab.design._decouple",
    "apply_design": "mountlab.design._decouple",
    "DesignVariable": "mountlab.design._decouple",
    "DecouplingResult": "mountlab.design._decouple",
    "optimize": "mountlab.design._optimize",
    "DesignSpec": "mountlab.design._optimize",
    "OptimizationResult": "mountlab.design._optimize",
    "elastic_centre_height": "mountlab.design._focalize",
    "Focalization": "mountlab.design._focalize",
    "FocalSolution": "mountlab.design._focalize",
    "study": "mountlab.design._study",
    "StudyResult": "mountlab.design._study",
    "StudySummary": "mountlab.design._statistics",
}
_RENAMED = {"apply_design": "apply"}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), _RENAMED.get(name, name))
    raise AttributeError(f"module 'mountlab.design' has no attribute {name!r}")
