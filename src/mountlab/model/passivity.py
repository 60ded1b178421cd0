"""Passivity of an element: Im K(jω) >= 0 for every ω > 0 (the element dissipates, never feeds, energy).

A non-passive element (e.g. a ``tf`` whose numerator and denominator make Im K < 0 in some band) gives
modes with negative damping and growing time responses. The system loader checks every element written
in a file with :func:`passivity_violation`; elements fitted to measured data are made passive by the fit
on its own grid (:mod:`mountlab.fitting`) and are not checked again. numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mountlab.model.elements import Element, Table, TransferFunction

__all__ = [
    "PASSIVITY_F_MAX_HZ",
    "PASSIVITY_F_MIN_HZ",
    "PASSIVITY_POINTS_PER_DECADE",
    "PASSIVITY_TOLERANCE",
    "PassivityViolation",
    "element_passivity_grid_hz",
    "passivity_violation",
]

FloatArray = NDArray[np.float64]

#: The check grid spans at least PASSIVITY_F_MIN_HZ to PASSIVITY_F_MAX_HZ [Hz], and a decade beyond the
#: lowest and highest pole and zero of a rational element.
PASSIVITY_F_MIN_HZ = 1e-3
PASSIVITY_F_MAX_HZ = 1e5
#: Log-grid density; each pole and zero frequency is added to the grid too.
PASSIVITY_POINTS_PER_DECADE = 100
#: Im K may fall below zero by this fraction of |K| (round-off of the evaluation).
PASSIVITY_TOLERANCE = 1e-9


@dataclass(frozen=True)
class PassivityViolation:
    """The worst point of the grid where Im K < 0: frequency [Hz] and Im K [N/m]."""

    f_hz: float
    imag: float

    def describe(self) -> str:
        return (
            f"the element is not passive: Im K = {self.imag:.4g} N/m < 0 at {self.f_hz:.4g} Hz, so it feeds "
            "energy into the system (negative damping, growing responses)"
        )


def element_passivity_grid_hz(element: Element) -> FloatArray:
    """Log grid [Hz] on which ``element`` is checked (with its pole and zero frequencies added)."""
    lo, hi = PASSIVITY_F_MIN_HZ, PASSIVITY_F_MAX_HZ
    features = np.zeros(0)
    if isinstance(element, TransferFunction):
        rational = element.rational
        zeros = np.roots(rational.num) if rational.num.size > 1 else np.zeros(0, dtype=complex)
        roots = np.concatenate([zeros, rational.poles()])
        features = np.abs(np.asarray(roots, dtype=complex)) / (2 * np.pi)
        features = features[np.isfinite(features) & (features > 0)]
        if features.size:
            lo = min(lo, float(features.min()) / 10)
            hi = max(hi, float(features.max()) * 10)
    n = int(np.ceil(np.log10(hi / lo) * PASSIVITY_POINTS_PER_DECADE)) + 1
    grid = np.concatenate([np.logspace(np.log10(lo), np.log10(hi), n), features])
    return np.unique(grid)


def passivity_violation(element: Element) -> PassivityViolation | None:
    """The worst violation of Im K(jω) >= 0 on the check grid, or None if the element is passive there.

    A :class:`~mountlab.model.Table` is passive when its damping column is non-negative (its PCHIP
    interpolant does not overshoot), which :func:`~mountlab.model.elements.check_table` ensures.
    """
    if isinstance(element, Table):
        bad = np.flatnonzero(element.c < 0)
        if bad.size:
            i = int(bad[0])
            return PassivityViolation(
                float(element.f_hz[i]), float(2 * np.pi * element.f_hz[i] * element.c[i])
            )
        return None
    f = element_passivity_grid_hz(element)
    with np.errstate(all="ignore"):
        K = element.dynamic_stiffness(2 * np.pi * f)
    margin = K.imag + PASSIVITY_TOLERANCE * np.abs(K)
    bad = np.flatnonzero(~(margin >= 0))
    if not bad.size:
        return None
    worst = int(bad[np.argmin(margin[bad])]) if np.all(np.isfinite(margin[bad])) else int(bad[0])
    return PassivityViolation(float(f[worst]), float(K.imag[worst]))
