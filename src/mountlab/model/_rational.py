"""Rational dynamic stiffness K(s) = num(s) / den(s), coefficients in descending powers of s (SI)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["RationalStiffness"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


def _trim(coefficients: FloatArray) -> FloatArray:
    nonzero = np.flatnonzero(coefficients != 0.0)
    if nonzero.size == 0:
        return np.zeros(1)
    return np.asarray(coefficients[nonzero[0] :], dtype=float)


@dataclass(frozen=True, eq=False)
class RationalStiffness:
    """A rational dynamic stiffness K(s) = num(s)/den(s).

    Parameters
    ----------
    num, den : ndarray [SI]
        Coefficients in descending powers of s, as scipy.signal and python-control write them.
        The denominator is normalised so that its leading coefficient is 1.
    """

    num: FloatArray
    den: FloatArray
    _split: tuple[FloatArray, FloatArray] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        num = _trim(np.atleast_1d(np.asarray(self.num, dtype=float)))
        den = _trim(np.atleast_1d(np.asarray(self.den, dtype=float)))
        if not np.any(den):
            raise ValueError("the denominator is zero")
        if not (np.all(np.isfinite(num)) and np.all(np.isfinite(den))):
            raise ValueError("every coefficient of num and den must be a finite number")
        lead = den[0]
        # Checked before use: dividing by a tiny leading coefficient can overflow to inf (then NaN).
        with np.errstate(over="ignore", under="ignore", invalid="ignore"):
            num, den = num / lead, den / lead
            if den.size > 1:
                quotient, remainder = np.polydiv(num, den)
            else:
                quotient, remainder = num / den[0], np.zeros(1)
        if not all(np.all(np.isfinite(a)) for a in (num, den, quotient, remainder)):
            raise ValueError(
                f"dividing the coefficients by den's leading coefficient {lead:.6g} overflows double "
                "precision (beyond 1.8e308); scale num and den together so that den's leading "
                "coefficient is near 1"
            )
        object.__setattr__(self, "num", num)
        object.__setattr__(self, "den", den)
        remainder = np.atleast_1d(remainder)
        # Keep exactly den_order - 1 remainder coefficients (descending), padding with leading zeros.
        n = self.den.size - 1
        rem = np.zeros(max(n, 1))
        if n > 0:
            tail = remainder[-n:] if remainder.size >= n else remainder
            rem[n - tail.size :] = tail
        object.__setattr__(self, "_split", (np.atleast_1d(quotient), rem))

    @property
    def numerator_order(self) -> int:
        return int(self.num.size - 1)

    @property
    def denominator_order(self) -> int:
        return int(self.den.size - 1)

    @property
    def polynomial_part(self) -> FloatArray:
        """Coefficients (descending) of the polynomial part P(s) of K(s) = P(s) + E(s)/D(s)."""
        return self._split[0]

    @property
    def remainder(self) -> FloatArray:
        """Coefficients (descending, length den order) of the strictly proper numerator E(s)."""
        return self._split[1]

    def poles(self) -> ComplexArray:
        if self.denominator_order == 0:
            return np.zeros(0, dtype=complex)
        return np.roots(self.den).astype(complex)

    def __call__(self, s: ArrayLike) -> ComplexArray:
        s_arr = np.asarray(s, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):  # a pole on the grid: callers check
            return np.asarray(np.polyval(self.num, s_arr) / np.polyval(self.den, s_arr), dtype=complex)
