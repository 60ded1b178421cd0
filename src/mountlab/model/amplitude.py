"""Amplitude-dependent mount elements: a measured table K(f, a) and a Payne/Kraus scaling law.

Filled elastomers soften with the displacement amplitude a of the motion (the Payne effect). Two forms:

* :class:`AmplitudeTable`: k(f, a) and c(f, a) measured on a grid of frequencies × amplitudes,
  interpolated bilinearly in (f, log a) and held at the grid's edges (with an
  :class:`~mountlab.errors.ExtrapolationWarning` naming the axis and the range);
* :class:`PayneScaled`: any element's K(jω) times the Kraus-type softening
  r(a) = r∞ + (1 − r∞) / (1 + (a / a_c)²). Source: G. Kraus, "Mechanical losses in carbon-black-filled
  rubbers", J. Appl. Polym. Sci.: Appl. Polym. Symp. 39 (1984) 75-92, the storage-modulus law
  G'(a) = G'∞ + (G'₀ − G'∞) / (1 + (a/a_c)^{2m}) with the exponent 2m = 2 (A. R. Payne, J. Appl.
  Polym. Sci. 6 (1962) 57-63, measured the effect); r∞ = G'∞/G'₀, a_c the amplitude of half softening.

Both are elements (the :class:`~mountlab.model.elements.Element` protocol) at their
``reference_amplitude``: every linear analysis uses K(jω, a_ref). Without a reference amplitude they
raise an :class:`~mountlab.errors.InputError` saying to give one (``--amplitude`` or
``reference_amplitude``). The equivalent linearisation (:func:`mountlab.frf_level`) evaluates them at
the amplitude of the response with :meth:`AmplitudeTable.evaluate`.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import ExtrapolationWarning, InputError
from mountlab.model._rational import RationalStiffness
from mountlab.model.elements import Element, MechanicalModel
from mountlab.model.system import System

__all__ = [
    "AmplitudeTable",
    "PayneScaled",
    "amplitude_elements",
    "at_amplitude",
    "is_amplitude_dependent",
    "payne_ratio",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Relative slack at the grid's edges: a value given in other units still counts as inside.
EDGE_SLACK = 1e-9


def _no_reference(label: str) -> InputError:
    return InputError(
        f"{label}: the element is amplitude-dependent and has no reference amplitude; give one with "
        "--amplitude (e.g. '--amplitude 0.1mm') or 'reference_amplitude: 0.1 mm' in the element, or use "
        "'frf --level' for the equivalent linearisation"
    )


def _check_amplitude(amplitude: float, label: str) -> float:
    a = float(amplitude)
    if not (np.isfinite(a) and a > 0):
        raise InputError(f"{label}: the amplitude must be a positive length, got {a:g} m")
    return a


def payne_ratio(amplitude: FloatArray | float, k_ratio_inf: float, a_c: float) -> FloatArray:
    """r(a) = r∞ + (1 − r∞) / (1 + (a / a_c)²) [-] at displacement amplitudes ``amplitude`` [m]."""
    a = np.asarray(amplitude, dtype=float)
    return np.asarray(k_ratio_inf + (1.0 - k_ratio_inf) / (1.0 + (a / a_c) ** 2), dtype=float)


@dataclass(frozen=True, eq=False)
class AmplitudeTable:
    """Measured k(f, a), c(f, a), bilinear in (f, log a), held at the edges with a warning.

    Parameters
    ----------
    f_hz : ndarray, shape (n_f,) [Hz]
        Strictly increasing, positive.
    amplitude : ndarray, shape (n_a,) [m]
        Displacement amplitudes along the axis, strictly increasing, positive, at least two.
    k : ndarray, shape (n_f, n_a) [N/m]
        Storage stiffness, positive.
    c : ndarray, shape (n_f, n_a) [N s/m]
        Equivalent viscous damping Im K / ω, non-negative.
    reference_amplitude : float or None [m]
        The amplitude linear analyses use.
    source : str
        File and axis, for messages (e.g. ``"mount_w.csv (mount engine, axis w)"``).
    """

    f_hz: FloatArray
    amplitude: FloatArray
    k: FloatArray
    c: FloatArray
    reference_amplitude: float | None = None
    source: str = "amplitude table"
    kind: ClassVar[str] = "amplitude-table"

    def __post_init__(self) -> None:
        f = np.asarray(self.f_hz, dtype=float)
        a = np.asarray(self.amplitude, dtype=float)
        k = np.asarray(self.k, dtype=float)
        c = np.asarray(self.c, dtype=float)
        if f.ndim != 1 or a.ndim != 1 or k.shape != (f.size, a.size) or c.shape != k.shape:
            raise ValueError("f_hz (n_f,), amplitude (n_a,), k and c (n_f, n_a) do not match")
        if f.size < 1 or a.size < 2:
            raise ValueError("an amplitude table needs at least one frequency and two amplitudes")
        if not (np.all(np.isfinite(f)) and np.all(f > 0) and np.all(np.diff(f) > 0)):
            raise ValueError("the frequencies must be positive and strictly increasing")
        if not (np.all(np.isfinite(a)) and np.all(a > 0) and np.all(np.diff(a) > 0)):
            raise ValueError("the amplitudes must be positive and strictly increasing")
        if not (np.all(np.isfinite(k)) and np.all(k > 0)):
            raise ValueError("every stiffness k must be positive")
        if not (np.all(np.isfinite(c)) and np.all(c >= 0)):
            raise ValueError("every damping c must be non-negative")
        for name, value in (("f_hz", f), ("amplitude", a), ("k", k), ("c", c)):
            value.flags.writeable = False
            object.__setattr__(self, name, value)
        if self.reference_amplitude is not None:
            object.__setattr__(
                self, "reference_amplitude", _check_amplitude(self.reference_amplitude, self.source)
            )

    @property
    def causal(self) -> bool:
        return False

    def outside(self, omega: FloatArray, amplitude: FloatArray) -> str | None:
        """A message if any (ω, a) lies outside the grid (it is then held at the edge), else None."""
        f = np.abs(np.asarray(omega, dtype=float)) / (2.0 * np.pi)
        a = np.asarray(amplitude, dtype=float)
        parts = []
        f0, f1 = self.f_hz[0], self.f_hz[-1]
        if np.any(f < f0 * (1 - EDGE_SLACK)) or np.any(f > f1 * (1 + EDGE_SLACK)):
            span = f"{f.min():.4g} Hz" if f.min() == f.max() else f"{f.min():.4g}-{f.max():.4g} Hz"
            parts.append(f"frequency {span} outside {f0:.4g}-{f1:.4g} Hz")
        a0, a1 = self.amplitude[0], self.amplitude[-1]
        if np.any(a < a0 * (1 - EDGE_SLACK)) or np.any(a > a1 * (1 + EDGE_SLACK)):
            parts.append(
                f"amplitude {1e3 * a.min():.4g}-{1e3 * a.max():.4g} mm outside "
                f"{1e3 * a0:.4g}-{1e3 * a1:.4g} mm"
            )
        if not parts:
            return None
        return f"{self.source}: holding the table's edge values ({'; '.join(parts)})"

    def evaluate(self, omega: FloatArray, amplitude: FloatArray) -> ComplexArray:
        """K(jω, a) = k + jω c, bilinear in (f, log a), held at the edges; no warning (see :meth:`outside`).

        ``omega`` [rad/s] and ``amplitude`` [m] broadcast against each other.
        """
        w = np.asarray(omega, dtype=float)
        a = np.asarray(amplitude, dtype=float)
        w, a = np.broadcast_arrays(w, a)
        f = np.clip(np.abs(w) / (2.0 * np.pi), self.f_hz[0], self.f_hz[-1])
        la = np.log(np.clip(a, self.amplitude[0], self.amplitude[-1]))
        grid_la = np.log(self.amplitude)
        if self.f_hz.size == 1:
            i = np.zeros(f.shape, dtype=int)
            tf = np.zeros(f.shape)
            i1 = i
        else:
            i = np.clip(np.searchsorted(self.f_hz, f, side="right") - 1, 0, self.f_hz.size - 2)
            i1 = i + 1
            tf = (f - self.f_hz[i]) / (self.f_hz[i1] - self.f_hz[i])
        j = np.clip(np.searchsorted(grid_la, la, side="right") - 1, 0, grid_la.size - 2)
        ta = (la - grid_la[j]) / (grid_la[j + 1] - grid_la[j])

        def blend(values: FloatArray) -> FloatArray:
            low = values[i, j] * (1 - ta) + values[i, j + 1] * ta
            high = values[i1, j] * (1 - ta) + values[i1, j + 1] * ta
            return np.asarray(low * (1 - tf) + high * tf, dtype=float)

        return np.asarray(blend(self.k) + 1j * w * blend(self.c), dtype=complex)

    def _reference(self) -> float:
        if self.reference_amplitude is None:
            raise _no_reference(self.source)
        return self.reference_amplitude

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        w = np.asarray(omega, dtype=float)
        a = np.full(w.shape, self._reference())
        message = self.outside(w, a)
        if message is not None:
            warnings.warn(message, ExtrapolationWarning, stacklevel=2)
        return self.evaluate(w, a)

    def transfer_function(self) -> None:
        return None

    def mechanical_model(self) -> None:
        return None

    def reference_stiffness(self) -> float:
        """k at the lowest frequency and the reference amplitude (the smallest amplitude without one)."""
        a = self.amplitude[0] if self.reference_amplitude is None else self.reference_amplitude
        return float(self.evaluate(np.array(2.0 * np.pi * self.f_hz[0]), np.array(a)).real)

    def scaled(self, factor: float) -> AmplitudeTable:
        return dataclasses.replace(self, k=self.k * factor, c=self.c * factor)

    def with_amplitude(self, amplitude: float) -> AmplitudeTable:
        return dataclasses.replace(self, reference_amplitude=_check_amplitude(amplitude, self.source))

    def describe(self) -> str:
        ref = "none" if self.reference_amplitude is None else f"{1e3 * self.reference_amplitude:.4g} mm"
        return (
            f"amplitude table from {self.source}, {self.f_hz.size} frequencies "
            f"{self.f_hz[0]:.4g}-{self.f_hz[-1]:.4g} Hz x {self.amplitude.size} amplitudes "
            f"{1e3 * self.amplitude[0]:.4g}-{1e3 * self.amplitude[-1]:.4g} mm, reference amplitude {ref}"
        )


@dataclass(frozen=True, eq=False)
class PayneScaled:
    """An element whose K(jω) is scaled by the Kraus-type law r(a) (module docstring for the source).

    Parameters
    ----------
    base : Element
        The element at vanishing amplitude (r(0) = 1).
    k_ratio_inf : float [-]
        r∞ = K(a → ∞) / K(0), in (0, 1].
    a_c : float [m]
        Amplitude at which half the softening has happened, positive.
    reference_amplitude : float or None [m]
    source : str
        Mount and axis, for messages.
    """

    base: Element
    k_ratio_inf: float
    a_c: float
    reference_amplitude: float | None = None
    source: str = "payne element"
    kind: ClassVar[str] = "payne"

    def __post_init__(self) -> None:
        if not (np.isfinite(self.k_ratio_inf) and 0 < self.k_ratio_inf <= 1):
            raise ValueError(f"k_ratio_inf must be in (0, 1], got {self.k_ratio_inf:g}")
        if not (np.isfinite(self.a_c) and self.a_c > 0):
            raise ValueError(f"a_c must be a positive length, got {self.a_c:g} m")
        if self.reference_amplitude is not None:
            object.__setattr__(
                self, "reference_amplitude", _check_amplitude(self.reference_amplitude, self.source)
            )

    def ratio(self, amplitude: FloatArray | float) -> FloatArray:
        """r(a) [-] at amplitudes [m]."""
        return payne_ratio(amplitude, self.k_ratio_inf, self.a_c)

    @property
    def causal(self) -> bool:
        return self.base.causal

    def outside(self, omega: FloatArray, amplitude: FloatArray) -> str | None:
        return None

    def evaluate(self, omega: FloatArray, amplitude: FloatArray) -> ComplexArray:
        """K₀(jω) r(a), ``omega`` [rad/s] and ``amplitude`` [m] broadcast."""
        w, a = np.broadcast_arrays(np.asarray(omega, dtype=float), np.asarray(amplitude, dtype=float))
        base = self.base.dynamic_stiffness(np.ascontiguousarray(w).ravel()).reshape(w.shape)
        return np.asarray(base * self.ratio(a), dtype=complex)

    def _at_reference(self) -> Element:
        if self.reference_amplitude is None:
            raise _no_reference(self.source)
        return self.base.scaled(float(self.ratio(self.reference_amplitude)))

    def dynamic_stiffness(self, omega: FloatArray) -> ComplexArray:
        return self._at_reference().dynamic_stiffness(omega)

    def transfer_function(self) -> RationalStiffness | None:
        return self._at_reference().transfer_function()

    def mechanical_model(self) -> MechanicalModel | None:
        return self._at_reference().mechanical_model()

    def reference_stiffness(self) -> float:
        """The base's representative stiffness times r(a_ref) (r = 1 without a reference amplitude)."""
        r = 1.0 if self.reference_amplitude is None else float(self.ratio(self.reference_amplitude))
        return self.base.reference_stiffness() * r

    def scaled(self, factor: float) -> PayneScaled:
        return dataclasses.replace(self, base=self.base.scaled(factor))

    def with_amplitude(self, amplitude: float) -> PayneScaled:
        return dataclasses.replace(self, reference_amplitude=_check_amplitude(amplitude, self.source))

    def describe(self) -> str:
        ref = "none" if self.reference_amplitude is None else f"{1e3 * self.reference_amplitude:.4g} mm"
        return (
            f"{self.base.describe()}, Payne/Kraus softening r_inf={self.k_ratio_inf:.4g}, "
            f"a_c={1e3 * self.a_c:.4g} mm, reference amplitude {ref}"
        )


AMPLITUDE_KINDS = (AmplitudeTable, PayneScaled)


def is_amplitude_dependent(element: object) -> bool:
    """True for an :class:`AmplitudeTable` or a :class:`PayneScaled` element."""
    return isinstance(element, AMPLITUDE_KINDS)


def amplitude_elements(system: System) -> list[int]:
    """Indices (in ``system.elements()`` order) of the amplitude-dependent elements."""
    return [j for j, (_, _, e) in enumerate(system.elements()) if is_amplitude_dependent(e)]


def at_amplitude(system: System, amplitude: float | None) -> System:
    """The system with every amplitude-dependent element at ``amplitude`` [m] (None: unchanged).

    Without ``amplitude`` an element with no reference amplitude raises an InputError as soon as an
    analysis evaluates it.
    """
    if amplitude is None:
        return system
    mounts = []
    for mount in system.mounts:
        u, v, w = (
            e.with_amplitude(amplitude) if isinstance(e, AMPLITUDE_KINDS) else e for e in mount.elements
        )
        elements: tuple[Element, Element, Element] = (u, v, w)
        mounts.append(dataclasses.replace(mount, elements=elements))
    return dataclasses.replace(system, mounts=tuple(mounts))
