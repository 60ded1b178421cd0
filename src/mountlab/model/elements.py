"""Mount element models: one class per constitutive law, one small shared protocol.

Every element gives its complex dynamic stiffness K(jω) = k(ω) + jω c(ω) [N/m] (Method I; paper notes,
item 5). Where one exists it also gives a rational transfer function K(s) (Method II) and an analogous
mechanical model with internal degrees of freedom (Method III). A new element type is one new class here.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field
from functools import cached_property
from typing import ClassVar, Literal, Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import ExtrapolationWarning, InputError
from mountlab.model._rational import RationalStiffness

__all__ = [
    "Element",
    "Hydraulic",
    "Hysteretic",
    "KelvinVoigt",
    "Maxwell",
    "MechanicalModel",
    "RationalStiffness",
    "Table",
    "TransferFunction",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True, eq=False)
class MechanicalModel:
    """Analogous mechanical model of an element (Method III, Sec. 4 of the paper).

    The matrices act on ``[x, z_1, ..., z_n]`` where ``x`` [m] is the deflection of the element along its
    axis (the attachment point on the body; the base is fixed) and ``z`` are internal coordinates [m].
    The force the element exerts on the body, along the axis, is ``-(C[0] @ v + K[0] @ d)``.
    ``mass[0, :]`` and ``mass[:, 0]`` must be zero: the body carries all the attachment-point inertia.

    Attributes
    ----------
    mass, damping, stiffness : ndarray, shape (n + 1, n + 1) [kg, N s/m, N/m]
        Symmetric matrices.
    internal_names : tuple of str
        One label per internal coordinate (e.g. ``"x_M"`` for the inertia-track mass).
    """

    mass: FloatArray
    damping: FloatArray
    stiffness: FloatArray
    internal_names: tuple[str, ...]

    @property
    def n_internal(self) -> int:
        return len(self.internal_names)


@runtime_checkable
class Element(Protocol):
    """What every mount element provides."""

    kind: ClassVar[str]

    @property
    def causal(self) -> bool:
        """False for models that are only meaningful in the frequency domain."""
        ...

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        """Complex dynamic stiffness K(jω) [N/m] at angular frequencies ``omega`` [rad/s]."""
        ...

    def transfer_function(self) -> RationalStiffness | None:
        """K(s) as a rational function, or None if the element has none (Method II)."""
        ...

    def mechanical_model(self) -> MechanicalModel | None:
        """Analogous mechanical model, or None if the element has none (Method III)."""
        ...

    def reference_stiffness(self) -> float:
        """A representative real stiffness [N/m] for checks: K(0), or a table's lowest-frequency k."""
        ...

    def scaled(self, factor: float) -> Element:
        """The same element with its dynamic stiffness K(jω) multiplied by ``factor`` (design studies)."""
        ...

    def describe(self) -> str:
        """Short human description, e.g. ``'Kelvin-Voigt k=280000 N/m, c=30 N s/m'``."""
        ...


def _omega(omega: FloatArray | float) -> FloatArray:
    return np.asarray(omega, dtype=float)


@dataclass(frozen=True)
class KelvinVoigt:
    """Spring and viscous damper in parallel: K(s) = k + c s.

    Parameters
    ----------
    k : float [N/m]
    c : float [N s/m]
    """

    k: float
    c: float = 0.0
    kind: ClassVar[str] = "kelvin-voigt"

    @property
    def causal(self) -> bool:
        return True

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        w = _omega(omega)
        return np.asarray(self.k + 1j * w * self.c, dtype=complex)

    def transfer_function(self) -> RationalStiffness:
        return self._rational

    @cached_property
    def _rational(self) -> RationalStiffness:  # built once: elements are immutable
        return RationalStiffness(np.array([self.c, self.k]), np.array([1.0]))

    def mechanical_model(self) -> MechanicalModel:
        return MechanicalModel(
            mass=np.zeros((1, 1)),
            damping=np.array([[self.c]]),
            stiffness=np.array([[self.k]]),
            internal_names=(),
        )

    def reference_stiffness(self) -> float:
        return self.k

    def scaled(self, factor: float) -> KelvinVoigt:
        return KelvinVoigt(k=self.k * factor, c=self.c * factor)

    def describe(self) -> str:
        return f"Kelvin-Voigt k={self.k:.6g} N/m, c={self.c:.6g} N s/m"


@dataclass(frozen=True)
class Hysteretic:
    """Structural (hysteretic) damping: K(jω) = k (1 + jη). Frequency domain only: not causal.

    Parameters
    ----------
    k : float [N/m]
    loss_factor : float [-]
    """

    k: float
    loss_factor: float
    kind: ClassVar[str] = "hysteretic"

    @property
    def causal(self) -> bool:
        return False

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        w = _omega(omega)
        value = self.k * (1.0 + 1j * self.loss_factor * np.sign(w))
        return np.asarray(np.broadcast_to(value, w.shape), dtype=complex).copy()

    def transfer_function(self) -> None:
        return None

    def mechanical_model(self) -> None:
        return None

    def reference_stiffness(self) -> float:
        return self.k

    def scaled(self, factor: float) -> Hysteretic:
        return Hysteretic(k=self.k * factor, loss_factor=self.loss_factor)

    def describe(self) -> str:
        return f"hysteretic k={self.k:.6g} N/m, loss factor {self.loss_factor:.4g} (not causal)"


@dataclass(frozen=True, eq=False)
class Table:
    """Measured stiffness k(f) and damping c(f), interpolated by PCHIP on log f.

    PCHIP is monotone between points (no overshoot) and smooth; on log f it treats decades evenly, as
    mount data are measured. Outside the band the element either refuses or holds the end value with an
    :class:`~mountlab.errors.ExtrapolationWarning`.

    Parameters
    ----------
    f_hz : ndarray, shape (n,) [Hz]
        Strictly increasing, positive.
    k : ndarray, shape (n,) [N/m]
        Storage stiffness Re K, positive.
    c : ndarray, shape (n,) [N s/m]
        Equivalent viscous damping Im K / ω.
    extrapolate : {"error", "hold"}
    source : str
        Where the data came from, for messages.
    """

    f_hz: FloatArray
    k: FloatArray
    c: FloatArray
    extrapolate: Literal["error", "hold"] = "error"
    source: str = "inline table"
    kind: ClassVar[str] = "table"
    _interp: tuple[object, object] | None = field(default=None, init=False, repr=False)

    def __post_init__(self) -> None:
        f = np.asarray(self.f_hz, dtype=float)
        k = np.asarray(self.k, dtype=float)
        c = np.asarray(self.c, dtype=float)
        object.__setattr__(self, "f_hz", f)
        object.__setattr__(self, "k", k)
        object.__setattr__(self, "c", c)
        check_table(f, k, c)

    @property
    def causal(self) -> bool:
        return False

    def _interpolants(self) -> tuple[object, object]:
        if self._interp is None:
            from scipy.interpolate import PchipInterpolator

            logf = np.log(self.f_hz)
            if self.f_hz.size == 1:
                pair: tuple[object, object] = (None, None)
            else:
                pair = (PchipInterpolator(logf, self.k), PchipInterpolator(logf, self.c))
            object.__setattr__(self, "_interp", pair)
        assert self._interp is not None
        return self._interp

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        w = np.abs(_omega(omega))
        f = w / (2.0 * np.pi)
        lo, hi = self.f_hz[0], self.f_hz[-1]
        # Relative slack so that a band edge given in other units still counts as inside.
        slack = 1e-9
        outside = (f < lo * (1 - slack)) | (f > hi * (1 + slack))
        if np.any(outside):
            bad = f[outside]
            if self.extrapolate == "error":
                raise InputError(
                    f"{self.source}: frequency {bad.min() if bad.min() < lo else bad.max():.6g} Hz is outside "
                    f"the measured band {lo:.6g}-{hi:.6g} Hz; set 'extrapolate: hold' in the table to hold the "
                    "end values, or stay inside the band (frequency range, or --reference-frequency for "
                    "real modes; static analysis needs the stiffness at 0 Hz)"
                )
            warnings.warn(
                f"{self.source}: holding end values outside the measured band {lo:.6g}-{hi:.6g} Hz",
                ExtrapolationWarning,
                stacklevel=2,
            )
        fc = np.clip(f, lo, hi)
        ki, ci = self._interpolants()
        if ki is None:
            kv = np.full(fc.shape, self.k[0])
            cv = np.full(fc.shape, self.c[0])
        else:
            logf = np.log(fc)
            kv = ki(logf)  # type: ignore[operator]
            cv = ci(logf)  # type: ignore[operator]
        return np.asarray(kv + 1j * _omega(omega) * cv, dtype=complex)

    def transfer_function(self) -> None:
        return None

    def mechanical_model(self) -> None:
        return None

    def reference_stiffness(self) -> float:
        return float(self.k[0])

    def scaled(self, factor: float) -> Table:
        return Table(self.f_hz, self.k * factor, self.c * factor, self.extrapolate, self.source)

    def describe(self) -> str:
        return (
            f"table from {self.source}, {self.f_hz.size} points, "
            f"{self.f_hz[0]:.4g}-{self.f_hz[-1]:.4g} Hz (extrapolate: {self.extrapolate})"
        )


def check_table(f: FloatArray, k: FloatArray, c: FloatArray) -> None:
    """Raise ValueError (with the 0-based index of the first bad row) for an unusable table."""
    if not (f.ndim == k.ndim == c.ndim == 1) or not (f.size == k.size == c.size):
        raise ValueError(f"f, k and c must be lists of the same length (got {f.size}, {k.size}, {c.size})")
    if f.size == 0:
        raise ValueError("the table is empty; give at least one row of f, k, c")
    for name, arr in (("f", f), ("k", k), ("c", c)):
        bad = np.flatnonzero(~np.isfinite(arr))
        if bad.size:
            raise TableRowError(int(bad[0]), f"{name} is not a finite number", name)
    bad = np.flatnonzero(f <= 0)
    if bad.size:
        raise TableRowError(int(bad[0]), f"frequency {f[bad[0]]:.6g} Hz must be positive")
    steps = np.flatnonzero(np.diff(f) <= 0)
    if steps.size:
        i = int(steps[0]) + 1
        what = "duplicates" if f[i] == f[i - 1] else "is below"
        raise TableRowError(
            i,
            f"frequency {f[i]:.6g} Hz {what} the previous row's {f[i - 1]:.6g} Hz; frequencies must increase",
        )
    bad = np.flatnonzero(k <= 0)
    if bad.size:
        raise TableRowError(int(bad[0]), f"stiffness {k[bad[0]]:.6g} N/m must be positive", "k")
    bad = np.flatnonzero(c < 0)
    if bad.size:
        raise TableRowError(int(bad[0]), f"damping {c[bad[0]]:.6g} N s/m must not be negative", "c")


class TableRowError(ValueError):
    """A table row is bad; ``row`` is its 0-based index among the data rows, ``column`` f, k or c."""

    def __init__(self, row: int, message: str, column: str = "f") -> None:
        self.row = row
        self.column = column
        super().__init__(message)


# Poles with real part above -STABILITY_MARGIN * |pole| (or exactly 0) count as unstable.
STABILITY_MARGIN = 1e-12


@dataclass(frozen=True, eq=False)
class TransferFunction:
    """Rational dynamic stiffness K(s) = num(s) / den(s) (Eq. 2), SI coefficients, descending powers.

    The numerator order may exceed the denominator order by at most 2 (a mass-like s² term), so that the
    element has a second-order realisation (paper Eq. 15 allows b <= 4 over a = 2).
    """

    rational: RationalStiffness
    kind: ClassVar[str] = "tf"

    def __post_init__(self) -> None:
        check_transfer_function(self.rational)

    @classmethod
    def from_coefficients(cls, num: FloatArray, den: FloatArray) -> TransferFunction:
        return cls(RationalStiffness(np.asarray(num, dtype=float), np.asarray(den, dtype=float)))

    @property
    def causal(self) -> bool:
        return True

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        return self.rational(1j * _omega(omega))

    def transfer_function(self) -> RationalStiffness:
        return self.rational

    def mechanical_model(self) -> None:
        return None

    def reference_stiffness(self) -> float:
        return float(np.real(self.rational(0.0)))

    def scaled(self, factor: float) -> TransferFunction:
        return TransferFunction(RationalStiffness(self.rational.num * factor, self.rational.den))

    def describe(self) -> str:
        return (
            f"transfer function, numerator order {self.rational.numerator_order}, "
            f"denominator order {self.rational.denominator_order}"
        )


def check_transfer_function(rational: RationalStiffness) -> None:
    """Raise ValueError for a transfer function mountlab cannot use."""
    if rational.numerator_order > rational.denominator_order + 2:
        raise ValueError(
            f"numerator order {rational.numerator_order} exceeds denominator order "
            f"{rational.denominator_order} by more than 2; a mount's K(s) may grow at most like s^2"
        )
    poles = rational.poles()
    unstable = poles[poles.real >= -STABILITY_MARGIN * np.maximum(np.abs(poles), 1.0)]
    if unstable.size:
        shown = ", ".join(f"{p.real:.6g}{p.imag:+.6g}j" for p in unstable)
        raise ValueError(
            f"the denominator has poles in the closed right half plane ({shown} rad/s); a causal, stable "
            "mount needs every root of den to have a negative real part"
        )
    k0 = float(np.real(rational(0.0)))
    if not k0 > 0:
        raise ValueError(f"the static stiffness K(0) = {k0:.6g} N/m must be positive")


@dataclass(frozen=True)
class Hydraulic:
    """Hydraulic mount, analogous mechanical model of Eq. 3 / Fig. 3b.

    K(s) = k_r + c_r s + k_M - k_M² / (m_M s² + c_M s + k_M): rubber spring k_r and damper c_r in parallel
    with the inertia-track mass m_M (damping c_M to ground) coupled through k_M.

    Parameters
    ----------
    k_r : float [N/m]
    c_r : float [N s/m]
    m_M : float [kg]
    c_M : float [N s/m]
    k_M : float [N/m]
    """

    k_r: float
    c_r: float
    m_M: float
    c_M: float
    k_M: float
    kind: ClassVar[str] = "hydraulic"

    @property
    def causal(self) -> bool:
        return True

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        s = 1j * _omega(omega)
        # On an undamped inner pole the value is infinite; callers check for non-finite results.
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.asarray(
                self.k_r
                + self.c_r * s
                + self.k_M
                - self.k_M**2 / (self.m_M * s**2 + self.c_M * s + self.k_M),
                dtype=complex,
            )

    def transfer_function(self) -> RationalStiffness:
        return self._rational

    @cached_property
    def _rational(self) -> RationalStiffness:  # built once: elements are immutable
        den = np.array([self.m_M, self.c_M, self.k_M])
        outer = np.polymul([self.c_r, self.k_r + self.k_M], den)
        num = np.polysub(outer, [self.k_M**2])
        return RationalStiffness(np.asarray(num, dtype=float), den)

    def mechanical_model(self) -> MechanicalModel:
        return MechanicalModel(
            mass=np.array([[0.0, 0.0], [0.0, self.m_M]]),
            damping=np.array([[self.c_r, 0.0], [0.0, self.c_M]]),
            stiffness=np.array([[self.k_r + self.k_M, -self.k_M], [-self.k_M, self.k_M]]),
            internal_names=("x_M",),
        )

    def reference_stiffness(self) -> float:
        return self.k_r

    def scaled(self, factor: float) -> Hydraulic:
        """All five parameters times ``factor``: K(s) scales exactly and the notch frequency stays."""
        f = factor
        return Hydraulic(
            k_r=self.k_r * f, c_r=self.c_r * f, m_M=self.m_M * f, c_M=self.c_M * f, k_M=self.k_M * f
        )

    def describe(self) -> str:
        return (
            f"hydraulic k_r={self.k_r:.6g} N/m, c_r={self.c_r:.6g} N s/m, m_M={self.m_M:.6g} kg, "
            f"c_M={self.c_M:.6g} N s/m, k_M={self.k_M:.6g} N/m"
        )


@dataclass(frozen=True)
class Maxwell:
    """Generalised Maxwell (Zener chain) model of a rubber element.

    A spring k0 in parallel with branches, each a spring k_i in series with a dashpot c_i:
    K(s) = k0 + Σ_i k_i c_i s / (k_i + c_i s). Relaxation times τ_i = c_i/k_i. Causal and passive for
    positive parameters. Each branch has one massless internal node (first-order in Method III).

    Parameters
    ----------
    k0 : float [N/m]
        Static (equilibrium) stiffness.
    branches : tuple of (k_i [N/m], c_i [N s/m])
    """

    k0: float
    branches: tuple[tuple[float, float], ...]
    kind: ClassVar[str] = "maxwell"

    def __post_init__(self) -> None:
        object.__setattr__(self, "branches", tuple((float(k), float(c)) for k, c in self.branches))

    @property
    def causal(self) -> bool:
        return True

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        s = 1j * _omega(omega)
        value = np.full(s.shape, self.k0, dtype=complex)
        for k, c in self.branches:
            value = value + k * c * s / (k + c * s)
        return np.asarray(value, dtype=complex)

    def transfer_function(self) -> RationalStiffness:
        return self._rational

    @cached_property
    def _rational(self) -> RationalStiffness:
        num = np.array([self.k0])
        den = np.array([1.0])
        for k, c in self.branches:
            branch_den = np.array([c / k, 1.0])  # (1 + τ s)
            num = np.polyadd(np.polymul(num, branch_den), np.polymul([c, 0.0], den))
            den = np.polymul(den, branch_den)
        return RationalStiffness(np.asarray(num, dtype=float), np.asarray(den, dtype=float))

    def mechanical_model(self) -> MechanicalModel:
        n = len(self.branches)
        stiffness = np.zeros((n + 1, n + 1))
        damping = np.zeros((n + 1, n + 1))
        stiffness[0, 0] = self.k0
        for i, (k, c) in enumerate(self.branches, start=1):
            stiffness[0, 0] += k
            stiffness[0, i] = stiffness[i, 0] = -k
            stiffness[i, i] = k
            damping[i, i] = c
        return MechanicalModel(
            mass=np.zeros((n + 1, n + 1)),
            damping=damping,
            stiffness=stiffness,
            internal_names=tuple(f"z{i}" for i in range(1, n + 1)),
        )

    def reference_stiffness(self) -> float:
        return self.k0

    def scaled(self, factor: float) -> Maxwell:
        """Every stiffness and damping times ``factor``: K(s) scales exactly, relaxation times stay."""
        return Maxwell(self.k0 * factor, tuple((k * factor, c * factor) for k, c in self.branches))

    def describe(self) -> str:
        parts = ", ".join(f"(k={k:.6g} N/m, c={c:.6g} N s/m)" for k, c in self.branches)
        return f"Maxwell chain k0={self.k0:.6g} N/m, branches {parts}"
