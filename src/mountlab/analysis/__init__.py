"""Analyses: modes, static response, frequency and time responses (design/ builds on these).

The names are imported on first use (PEP 562), so that importing one analysis module (e.g. the
free-motion check that ``mountlab validate`` runs) does not import scipy through the others.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "torque_roll_axis": "mountlab.analysis._axes",
    "elastic_centre": "mountlab.analysis._axes",
    "TorqueRollAxis": "mountlab.analysis._axes",
    "ElasticCentre": "mountlab.analysis._axes",
    "UNRESTRAINED_EIGENVALUE_RATIO": "mountlab.assembly._checks",
    "free_motions": "mountlab.assembly._checks",
    "FrequencyResponse": "mountlab.analysis._frf",
    "frequency_grid": "mountlab.analysis._frf",
    "frf": "mountlab.analysis._frf",
    "RealModes": "mountlab.analysis._real",
    "real_modes": "mountlab.analysis._real",
    "StaticResponse": "mountlab.analysis._static",
    "static": "mountlab.analysis._static",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(_EXPORTS[name]), name)
    raise AttributeError(f"module 'mountlab.analysis' has no attribute {name!r}")
