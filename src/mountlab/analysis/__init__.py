"""Analyses: modes, static response, frequency response."""

from mountlab.analysis._checks import UNRESTRAINED_EIGENVALUE_RATIO, free_motions
from mountlab.analysis._frf import FrequencyResponse, frequency_grid, frf
from mountlab.analysis._real import RealModes, real_modes
from mountlab.analysis._static import StaticResponse, static

__all__ = [
    "UNRESTRAINED_EIGENVALUE_RATIO",
    "FrequencyResponse",
    "RealModes",
    "StaticResponse",
    "free_motions",
    "frequency_grid",
    "frf",
    "real_modes",
    "static",
]
