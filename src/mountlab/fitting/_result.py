"""The result of a fit: the element, its parameters with units, the errors, and the element as YAML."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import NumericalError, SourceLocation
from mountlab.fitting._causality import DataCheck
from mountlab.model.elements import Hydraulic, Maxwell, TransferFunction

__all__ = ["FitResult", "Model", "NonPassiveFitError"]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

Model = Literal["rational", "hydraulic", "maxwell"]

# Display units of the system file (value_SI / factor = value in the unit).
_UNITS: dict[str, tuple[str, float]] = {
    "stiffness": ("N/mm", 1e3),
    "damping": ("N*s/m", 1.0),
    "mass": ("kg", 1.0),
}
#: Significant digits of the physical parameters in :meth:`FitResult.element_yaml` (far below fit errors).
YAML_DIGITS = 7


class NonPassiveFitError(NumericalError):
    """The fit that was asked for is not passive (Im K < 0 somewhere, or its K(jω) overflows).

    Attributes
    ----------
    fallback : FitResult or None
        The best passive fit of the same model with the order chosen by the criterion, when the order (or
        branch count) was given and such a fit exists; the CLI reports it and exits with code 1.
    """

    def __init__(self, message: str, fallback: FitResult | None = None, source: str | None = None) -> None:
        self.fallback = fallback
        self.location = SourceLocation(file=source)
        prefix = self.location.prefix()
        super().__init__(f"{prefix}: {message}" if prefix else message)


def _finite_or_none(value: float) -> float | None:
    """NaN (e.g. no noise estimate) -> None, so that the report is strict JSON."""
    return float(value) if np.isfinite(value) else None


def _quantity(value_si: float, kind: str) -> tuple[float, str]:
    unit, factor = _UNITS[kind]
    return value_si / factor, unit


def element_parameters(element: Hydraulic | Maxwell | TransferFunction) -> dict[str, tuple[float, str]]:
    """Parameters of ``element`` in the system file's units: name -> (value, unit)."""
    if isinstance(element, Hydraulic):
        return {
            "k_r": _quantity(element.k_r, "stiffness"),
            "c_r": _quantity(element.c_r, "damping"),
            "m_M": _quantity(element.m_M, "mass"),
            "c_M": _quantity(element.c_M, "damping"),
            "k_M": _quantity(element.k_M, "stiffness"),
        }
    if isinstance(element, Maxwell):
        out = {"k0": _quantity(element.k0, "stiffness")}
        for i, (k, c) in enumerate(element.branches, start=1):
            out[f"k_{i}"] = _quantity(k, "stiffness")
            out[f"c_{i}"] = _quantity(c, "damping")
        return out
    rational = element.rational
    n = rational.denominator_order
    out = {}
    # num(s)/den(s) with den monic: the coefficient of s^k in num is in N/m s^(k-n), in den s^(k-n).
    for name, coefficients, base in (("num", rational.num, "N/m"), ("den", rational.den, "")):
        order = coefficients.size - 1
        for j, value in enumerate(coefficients):
            power = order - j - n
            unit = base if power == 0 else f"{base}*s^{power}" if base else f"s^{power}"
            out[f"{name}_s{order - j}"] = (float(value), unit or "1")
    return out


def _number(value: float) -> str:
    return f"{value:.{YAML_DIGITS}g}"


@dataclass(frozen=True, eq=False)
class FitResult:
    """A model fitted to measured dynamic stiffness.

    Attributes
    ----------
    model : {"rational", "hydraulic", "maxwell"}
    element : TransferFunction, Hydraulic or Maxwell
        A normal mountlab element (Methods I, II and III, time responses).
    parameters : mapping of str to (float, str)
        Parameters in the system file's units, e.g. ``{"k_r": (512.95, "N/mm"), ...}``; for a rational fit
        the coefficients ``num_s3`` ... ``den_s0`` of K(s) (den monic), SI.
    relative_std : mapping of str to float [-]
        Relative standard error of each mechanical parameter (from the Jacobian); empty for rational fits.
    f_hz : ndarray, shape (n,) [Hz]
    K_data, K_fit : ndarray of complex, shape (n,) [N/m]
    error : ndarray, shape (n,) [-]
        |K_fit − K_data| / |K_data| per frequency.
    rms_error, max_error : float [-]
        RMS and largest of ``error``.
    order : int
        Number of poles of K(s) (rational: chosen or given; Maxwell: branches; hydraulic: 2).
    poles : ndarray of complex [rad/s]
    passivity_margin : float [-]
        min Im K(jω)/|K(jω)| over the passivity grid ``passivity_band_hz`` (>= 0: passive).
    passivity_band_hz : tuple of float [Hz]
    check : DataCheck
        Data checks and the Kramers-Kronig verdict of the measured data.
    criterion : mapping of int to float
        Information criterion per order (or branch count) tried; empty if the order was given.
    source : str
    notes : tuple of str
    preload : float or None [N]
    amplitude : float or None [m]
    """

    model: Model
    element: TransferFunction | Hydraulic | Maxwell
    parameters: Mapping[str, tuple[float, str]]
    relative_std: Mapping[str, float]
    f_hz: FloatArray
    K_data: ComplexArray
    K_fit: ComplexArray
    error: FloatArray
    rms_error: float
    max_error: float
    order: int
    poles: ComplexArray
    passivity_margin: float
    passivity_band_hz: tuple[float, float]
    check: DataCheck
    criterion: Mapping[int, float]
    source: str
    notes: tuple[str, ...]
    preload: float | None = None
    amplitude: float | None = None

    @property
    def passive(self) -> bool:
        return self.passivity_margin >= 0.0

    @property
    def stable(self) -> bool:
        return bool(np.all(self.poles.real < 0))

    def element_spec(self) -> str:
        """The element as one YAML flow mapping, as it stands under ``u``, ``v`` or ``w`` in a system file."""
        e = self.element
        if isinstance(e, Hydraulic):
            p = self.parameters
            inner = ", ".join(f"{name}: {_number(v)} {unit}" for name, (v, unit) in p.items())
            return f"hydraulic: {{{inner}}}"
        if isinstance(e, Maxwell):
            branches = ", ".join(
                f"{{k: {_number(k / 1e3)} N/mm, c: {_number(c)} N*s/m}}" for k, c in e.branches
            )
            return f"maxwell: {{k0: {_number(e.k0 / 1e3)} N/mm, branches: [{branches}]}}"
        num = ", ".join(repr(float(v)) for v in e.rational.num)
        den = ", ".join(repr(float(v)) for v in e.rational.den)
        return f"tf: {{num: [{num}], den: [{den}]}}"

    def comments(self) -> list[str]:
        """Lines (without '#') on what was fitted and how well."""
        f = self.f_hz
        what = {
            "rational": f"rational K(s), {self.order} poles, by vector fitting",
            "hydraulic": "hydraulic mount, Eq. 3 (k_r, c_r, m_M, c_M, k_M)",
            "maxwell": f"generalised Maxwell chain, {self.order} branch(es)",
        }[self.model]
        lines = [
            f"fitted by mountlab: {what}",
            f"data: {self.source}, {f.size} points, {f.min():.4g}-{f.max():.4g} Hz",
            f"|K_fit - K|/|K|: rms {100 * self.rms_error:.3g} %, max {100 * self.max_error:.3g} % "
            f"(at {f[int(np.argmax(self.error))]:.4g} Hz)",
        ]
        if np.isfinite(self.check.noise):
            lines.append(f"noise estimate of the data: {100 * self.check.noise:.2g} % of |K|")
        if self.relative_std:
            lines.append(
                "standard errors: " + ", ".join(f"{n} {100 * v:.2g} %" for n, v in self.relative_std.items())
            )
        lo, hi = self.passivity_band_hz
        verdict = "passive" if self.passive else "NOT passive"
        lines.append(
            f"{verdict}: min Im K/|K| = {self.passivity_margin:.3g} on {lo:.3g}-{hi:.4g} Hz; poles "
            + ", ".join(_pole(p) for p in self.poles[self.poles.imag >= 0])
            + " rad/s"
        )
        if self.check.kk is not None:
            lines.append(self.check.kk.summary())
        for issue in self.check.issues:
            lines.append(f"data {issue.severity} at point {issue.index}: {issue.message}")
        if self.preload is not None:
            lines.append(f"preload {self.preload:.6g} N")
        if self.amplitude is not None:
            lines.append(f"amplitude {self.amplitude * 1e3:.6g} mm")
        lines += list(self.notes)
        return lines

    def element_yaml(self) -> str:
        """Comment lines on the fit quality, then the element exactly as under ``u``/``v``/``w``."""
        return "".join(f"# {line}\n" for line in self.comments()) + self.element_spec() + "\n"

    def to_dict(self) -> dict[str, Any]:
        return {
            "model": self.model,
            "element": self.element_spec(),
            "parameters": {k: {"value": v, "unit": u} for k, (v, u) in self.parameters.items()},
            "relative_std": dict(self.relative_std),
            "order": self.order,
            "poles": {"re": self.poles.real.tolist(), "im": self.poles.imag.tolist()},
            "rms_error": self.rms_error,
            "max_error": self.max_error,
            "passivity_margin": self.passivity_margin,
            "passivity_band_hz": list(self.passivity_band_hz),
            "noise": _finite_or_none(self.check.noise),
            "kramers_kronig": None
            if self.check.kk is None
            else {
                "residual": _finite_or_none(self.check.kk.residual),
                "threshold": _finite_or_none(self.check.kk.threshold),
                "causal": self.check.kk.causal,
                "conclusive": self.check.kk.conclusive,
            },
            "frequency_hz": self.f_hz.tolist(),
            "error": self.error.tolist(),
            "source": self.source,
            "notes": list(self.notes),
        }


def _pole(p: complex) -> str:
    if p.imag == 0:
        return f"{p.real:.4g}"
    return f"{p.real:.4g}±{p.imag:.4g}j"
