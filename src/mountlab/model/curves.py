"""Static force-deflection curves of mount axes (frozen inputs).

A curve f(δ) [N] gives the static force an axis transmits to the base at the deflection δ [m] along the
axis (the sign convention of the elements: F = k d, positive when the body moves along the axis). Two
forms share one small protocol:

* :class:`TableCurve`: measured points through (0, 0), interpolated by ``scipy.interpolate.
  PchipInterpolator`` (monotone, no overshoot) and extrapolated linearly with the end slopes;
* :class:`StopCurve`: a linear rate with optional bump and rebound stops,
  f(δ) = k δ + k₊ (δ − c₊)₊ − k₋ (−δ − c₋)₊.

Curves are evaluated many times per equilibrium solve, one axis at a time: the table's PCHIP pieces are
taken from scipy once and evaluated in plain Python (bisection and Horner), which gives the same numbers
as the interpolator at a fraction of the per-call cost.
"""

from __future__ import annotations

from bisect import bisect_right
from dataclasses import dataclass, field
from typing import ClassVar, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from mountlab.model.elements import TableRowError
from mountlab.model.limits import MAX_STIFFNESS

__all__ = ["MAX_CURVE_POINTS", "Curve", "Stop", "StopCurve", "TableCurve", "check_curve_points"]

FloatArray = NDArray[np.float64]

# Most points of one table curve (a supplier's curve has tens to hundreds).
MAX_CURVE_POINTS = 10_000


@runtime_checkable
class Curve(Protocol):
    """What every static curve provides."""

    kind: ClassVar[str]

    def evaluate(self, deflection: float) -> tuple[float, float]:
        """(f(δ) [N], tangent rate f'(δ) [N/m]) at the deflection δ [m]."""
        ...

    def evaluate_array(self, deflection: FloatArray) -> tuple[FloatArray, FloatArray]:
        """:meth:`evaluate` at every element of ``deflection`` (the same arithmetic, elementwise)."""
        ...

    def travel(self, deflection: float) -> tuple[float | None, float | None]:
        """Remaining travel [m] to the negative and to the positive stop (negative: the stop is engaged by
        that much); None where the curve has no such stop."""
        ...

    @property
    def has_stops(self) -> bool:
        """True when the curve defines at least one stop (then :meth:`travel` is meaningful)."""
        ...

    def scaled(self, factor: float) -> Curve:
        """The curve with its forces multiplied by ``factor`` (a design variable on the axis's rate)."""
        ...

    def describe(self) -> str:
        """Short human description."""
        ...


@dataclass(frozen=True)
class Stop:
    """A bump or rebound stop: contact after ``clearance`` [m] of travel, then ``rate`` [N/m] more."""

    clearance: float
    rate: float

    def __post_init__(self) -> None:
        if not (np.isfinite(self.clearance) and self.clearance >= 0):
            raise ValueError(f"a stop's clearance must be a length >= 0, got {self.clearance:g} m")
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f"a stop's rate must be positive, got {self.rate:g} N/m")


@dataclass(frozen=True)
class StopCurve:
    """Linear rate with optional stops: f(δ) = k δ + k₊ (δ − c₊)₊ − k₋ (−δ − c₋)₊.

    Parameters
    ----------
    rate : float [N/m]
        k, the rate between the stops.
    positive, negative : Stop or None
        The stop met at δ = +c₊ and the one met at δ = −c₋.
    """

    rate: float
    positive: Stop | None = None
    negative: Stop | None = None
    kind: ClassVar[str] = "stops"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.rate) and self.rate > 0):
            raise ValueError(f"the curve's rate must be positive, got {self.rate:g} N/m")

    def evaluate(self, deflection: float) -> tuple[float, float]:
        d = deflection
        force, rate = self.rate * d, self.rate
        if self.positive is not None and d > self.positive.clearance:
            force += self.positive.rate * (d - self.positive.clearance)
            rate += self.positive.rate
        if self.negative is not None and -d > self.negative.clearance:
            force -= self.negative.rate * (-d - self.negative.clearance)
            rate += self.negative.rate
        return force, rate

    def evaluate_array(self, deflection: FloatArray) -> tuple[FloatArray, FloatArray]:
        d = np.asarray(deflection, dtype=float)
        force = self.rate * d
        rate = np.full(d.shape, self.rate)
        if self.positive is not None:
            on = d > self.positive.clearance
            force = np.where(on, force + self.positive.rate * (d - self.positive.clearance), force)
            rate = np.where(on, rate + self.positive.rate, rate)
        if self.negative is not None:
            on = -d > self.negative.clearance
            force = np.where(on, force - self.negative.rate * (-d - self.negative.clearance), force)
            rate = np.where(on, rate + self.negative.rate, rate)
        return force, rate

    def travel(self, deflection: float) -> tuple[float | None, float | None]:
        neg = None if self.negative is None else deflection + self.negative.clearance
        pos = None if self.positive is None else self.positive.clearance - deflection
        return neg, pos

    @property
    def has_stops(self) -> bool:
        return self.positive is not None or self.negative is not None

    def scaled(self, factor: float) -> StopCurve:
        def stop(s: Stop | None) -> Stop | None:
            return None if s is None else Stop(s.clearance, s.rate * factor)

        return StopCurve(self.rate * factor, stop(self.positive), stop(self.negative))

    def describe(self) -> str:
        parts = [f"rate {self.rate:.6g} N/m"]
        for name, s in (("positive", self.positive), ("negative", self.negative)):
            if s is not None:
                parts.append(f"{name} stop at {s.clearance * 1e3:.6g} mm, +{s.rate:.6g} N/m")
        return "stop curve: " + ", ".join(parts)


def check_curve_points(deflection: FloatArray, force: FloatArray) -> None:
    """Raise :class:`~mountlab.model.elements.TableRowError` (0-based row, column) for an unusable curve.

    At least two points, deflection and force strictly increasing, and a point at (0, 0): the file's
    geometry is the unloaded state, where every mount is at zero deflection and carries no force.
    """
    d = np.asarray(deflection, dtype=float)
    f = np.asarray(force, dtype=float)
    if d.ndim != 1 or d.shape != f.shape:
        raise ValueError(f"deflection and force must be lists of the same length (got {d.size}, {f.size})")
    if d.size < 2:
        raise ValueError(
            f"the curve has {d.size} point(s); give at least two, one of them (0, 0), e.g. "
            "[[0 mm, 0 N], [5 mm, 1.2 kN]]"
        )
    if d.size > MAX_CURVE_POINTS:
        raise ValueError(f"the curve has {d.size} points, more than the limit of {MAX_CURVE_POINTS}")
    for name, values in (("deflection", d), ("force", f)):
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise TableRowError(int(bad[0]), f"{name} is not a finite number", name)
    for name, values, unit in (("deflection", d, "m"), ("force", f, "N")):
        steps = np.flatnonzero(np.diff(values) <= 0)
        if steps.size:
            i = int(steps[0]) + 1
            raise TableRowError(
                i,
                f"{name} {values[i]:.6g} {unit} is not above the previous point's {values[i - 1]:.6g} {unit}; "
                f"a load-deflection curve needs {name} strictly increasing",
                name,
            )
    zero = np.flatnonzero(d == 0.0)
    if zero.size == 0:
        raise ValueError(
            "the curve does not pass through (0, 0): it has no point at zero deflection; add the point "
            "[0 mm, 0 N] (the file's geometry is the unloaded state)"
        )
    if f[zero[0]] != 0.0:
        raise TableRowError(
            int(zero[0]),
            f"the curve does not pass through (0, 0): the force at zero deflection is {f[zero[0]]:.6g} N; "
            "it must be 0 (the file's geometry is the unloaded state)",
            "force",
        )
    slopes = np.diff(f) / np.diff(d)
    steep = np.flatnonzero(slopes > MAX_STIFFNESS)
    if steep.size:
        i = int(steep[0]) + 1
        raise TableRowError(
            i,
            f"the slope from the previous point is {slopes[i - 1]:.3g} N/m, more than the stiffness bound "
            f"{MAX_STIFFNESS:g} N/m; check the units of the deflection and force columns",
            "force",
        )


@dataclass(frozen=True, eq=False)
class TableCurve:
    """Measured force-deflection points, PCHIP between them and linear beyond them with the end slopes.

    Parameters
    ----------
    deflection : ndarray, shape (n,) [m]
        Strictly increasing, with a 0 among them.
    force : ndarray, shape (n,) [N]
        Strictly increasing, 0 at zero deflection.
    source : str
        Where the points came from, for messages.
    """

    deflection: FloatArray
    force: FloatArray
    source: str = "inline curve"
    kind: ClassVar[str] = "table"
    _pieces: tuple[tuple[float, ...], tuple[tuple[float, float, float, float], ...], float, float] = field(
        init=False, repr=False
    )

    def __post_init__(self) -> None:
        d = np.array(self.deflection, dtype=float).reshape(-1)
        f = np.array(self.force, dtype=float).reshape(-1)
        check_curve_points(d, f)
        d.flags.writeable = False
        f.flags.writeable = False
        object.__setattr__(self, "deflection", d)
        object.__setattr__(self, "force", f)
        from scipy.interpolate import PchipInterpolator

        pchip = PchipInterpolator(d, f, extrapolate=False)
        c = np.asarray(pchip.c, dtype=float)  # (4, n - 1), descending powers of (δ - x_i)
        h = float(d[-1] - d[-2])
        slope_low = float(c[2, 0])
        slope_high = float(3.0 * c[0, -1] * h * h + 2.0 * c[1, -1] * h + c[2, -1])
        coefficients = tuple((float(a), float(b), float(e), float(g)) for a, b, e, g in c.T)
        object.__setattr__(self, "_pieces", (tuple(map(float, d)), coefficients, slope_low, slope_high))
        if not self.evaluate(0.0)[1] > 0:
            raise ValueError(
                "the curve's tangent rate at zero deflection is 0 (PCHIP flattens an end point where the "
                "slope changes sharply); add points on both sides of zero"
            )

    def evaluate(self, deflection: float) -> tuple[float, float]:
        x, coefficients, slope_low, slope_high = self._pieces
        d = deflection
        if d <= x[0]:
            return float(self.force[0]) + slope_low * (d - x[0]), slope_low
        if d >= x[-1]:
            return float(self.force[-1]) + slope_high * (d - x[-1]), slope_high
        i = bisect_right(x, d) - 1
        a, b, c, e = coefficients[i]
        t = d - x[i]
        return ((a * t + b) * t + c) * t + e, (3.0 * a * t + 2.0 * b) * t + c

    def evaluate_array(self, deflection: FloatArray) -> tuple[FloatArray, FloatArray]:
        x, coefficients, slope_low, slope_high = self._pieces
        d = np.asarray(deflection, dtype=float)
        knots = np.asarray(x)
        table = np.asarray(coefficients)  # (n - 1, 4)
        i = np.clip(np.searchsorted(knots, d, side="right") - 1, 0, table.shape[0] - 1)
        a, b, c, e = table[i].T if d.ndim else table[i]
        t = d - knots[i]
        force = ((a * t + b) * t + c) * t + e
        rate = (3.0 * a * t + 2.0 * b) * t + c
        low, high = d <= x[0], d >= x[-1]
        force = np.where(low, float(self.force[0]) + slope_low * (d - x[0]), force)
        rate = np.where(low, slope_low, rate)
        force = np.where(high, float(self.force[-1]) + slope_high * (d - x[-1]), force)
        rate = np.where(high, slope_high, rate)
        return np.asarray(force, dtype=float), np.asarray(rate, dtype=float)

    def travel(self, deflection: float) -> tuple[float | None, float | None]:
        return None, None

    @property
    def has_stops(self) -> bool:
        return False

    def scaled(self, factor: float) -> TableCurve:
        return TableCurve(self.deflection, self.force * factor, self.source)

    def describe(self) -> str:
        return (
            f"table curve from {self.source}, {self.deflection.size} points, "
            f"{self.deflection[0] * 1e3:.4g} to {self.deflection[-1] * 1e3:.4g} mm"
        )
