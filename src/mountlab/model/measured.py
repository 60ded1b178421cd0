"""Measured complex dynamic stiffness of one mount axis: the data a fit starts from.

Read from files by :func:`mountlab.io.measured.read_measured`; fitted by :mod:`mountlab.fitting`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.errors import SourceLocation

__all__ = ["MeasuredData"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True, eq=False)
class MeasuredData:
    """Measured complex dynamic stiffness of one mount axis, SI.

    Attributes
    ----------
    f_hz : ndarray, shape (n,) [Hz]
        Frequencies in file order (the checks in :mod:`mountlab.fitting` flag any that do not increase).
    K : ndarray of complex, shape (n,) [N/m]
        K(j 2π f) = k + jω c.
    source : str
        File (and sheet or dataset) the data came from, for messages.
    notes : tuple of str
        Comment lines and remarks made while reading (ignored columns, assumed units).
    preload : float or None [N]
    amplitude : float or None [m]
    lines : tuple of int, or None
        Line (CSV), row (Excel) of each point, for error messages.
    fields : tuple of str
        The two columns K was built from, e.g. ``("k", "c")``.
    """

    f_hz: FloatArray
    K: ComplexArray
    source: str = "arrays"
    notes: tuple[str, ...] = ()
    preload: float | None = None
    amplitude: float | None = None
    lines: tuple[int, ...] | None = None
    fields: tuple[str, str] = ("re", "im")

    def __post_init__(self) -> None:
        f = np.atleast_1d(np.asarray(self.f_hz, dtype=float))
        K = np.atleast_1d(np.asarray(self.K, dtype=complex))
        if f.ndim != 1 or f.shape != K.shape:
            raise ValueError(f"f_hz and K must be 1-d arrays of the same length (got {f.shape}, {K.shape})")
        if self.lines is not None and len(self.lines) != f.size:
            raise ValueError("lines must have one entry per point")
        object.__setattr__(self, "f_hz", f)
        object.__setattr__(self, "K", K)

    @classmethod
    def from_kc(cls, f_hz: ArrayLike, k: ArrayLike, c: ArrayLike, *, source: str = "arrays") -> MeasuredData:
        """From storage stiffness k [N/m] and damping c = Im K/ω [N s/m] at f_hz [Hz]."""
        f = np.asarray(f_hz, dtype=float)
        K = np.asarray(k, dtype=float) + 2j * np.pi * f * np.asarray(c, dtype=float)
        return cls(f, K, source=source, fields=("k", "c"))

    @property
    def omega(self) -> FloatArray:
        """Angular frequencies [rad/s]."""
        return np.asarray(2.0 * np.pi * self.f_hz, dtype=float)

    @property
    def k(self) -> FloatArray:
        """Storage stiffness Re K [N/m]."""
        return np.asarray(self.K.real, dtype=float)

    @property
    def c(self) -> FloatArray:
        """Equivalent viscous damping Im K / ω [N s/m]."""
        return np.asarray(self.K.imag / self.omega, dtype=float)

    @property
    def loss_angle_rad(self) -> FloatArray:
        """Loss angle δ = arg K [rad]."""
        return np.asarray(np.angle(self.K), dtype=float)

    @property
    def loss_factor(self) -> FloatArray:
        """Loss factor η = Im K / Re K [-]."""
        return np.asarray(self.K.imag / self.K.real, dtype=float)

    def location(self, index: int, field: str | None = None) -> SourceLocation:
        """Where point ``index`` (0-based) stands in the source file."""
        line = self.lines[index] if self.lines is not None else None
        if field is None:
            field = self.fields[0] if self.lines is not None else f"point {index}"
        return SourceLocation(self.source, line, field)
