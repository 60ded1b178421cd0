"""Excitation histories: sampled loads and the generators an engine engineer expects.

A :class:`LoadHistory` holds the generalised load f(t) at the CG (shape (n, 6): forces [N] and moments
[N m]) on a time grid. Generators return a scalar history s(t) [-] or [N m]; :func:`scaled` turns it
into a load along the system file's excitation (the file's torque and force vectors are the pattern,
s(t) the time variation), which is how ``mountlab transient --generator`` uses them.

Four-stroke engine torque (``firing_torque``, ``speed_sweep_torque``): the firing frequency of an
n-cylinder four-stroke engine is n/2 times the crankshaft speed; the gas and inertia torque about the
crankshaft is modelled as a mean value plus harmonics at orders k·n/2 (k = 1, 2, ...), which is what
reaches the mounts. The harmonic amplitudes are inputs: they depend on load and engine design.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.errors import InputError

__all__ = [
    "LoadHistory",
    "checked_samples",
    "chirp",
    "firing_torque",
    "harmonic",
    "ramp",
    "scaled",
    "speed_sweep_torque",
    "step",
    "time_grid",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class LoadHistory:
    """Generalised load samples at the CG.

    Attributes
    ----------
    time_s : ndarray, shape (n,) [s]
        Strictly increasing.
    load : ndarray, shape (n, 6) [N, N m]
        [Fx, Fy, Fz, Tx, Ty, Tz] about the CG; linear between samples (first-order hold).
    """

    time_s: FloatArray
    load: FloatArray

    def __post_init__(self) -> None:
        t, f = checked_samples(self.time_s, self.load, "load")
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "load", f)


def checked_samples(time_s: ArrayLike, values: ArrayLike, what: str) -> tuple[FloatArray, FloatArray]:
    """The times (n,) and values (n, 6) of a ``what`` history ("load", "base") as float arrays, checked:
    the shapes agree, n >= 2, every number finite, the times strictly increasing."""
    t = np.asarray(time_s, dtype=float).reshape(-1)
    v = np.asarray(values, dtype=float)
    if v.ndim != 2 or v.shape != (t.size, 6):
        raise InputError(f"a {what} history needs shape (n, 6) for n = {t.size} times, got {v.shape}")
    if t.size < 2:
        raise InputError(f"a {what} history needs at least two samples")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise InputError(f"a {what} history holds a value that is not a finite number")
    if np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
        raise InputError(f"time sample {i} ({t[i]:.6g} s) does not increase; times must increase")
    return t, v


def time_grid(duration_s: float, dt_s: float) -> FloatArray:
    """0, dt, 2 dt, ... up to ``duration_s`` [s] (inclusive when it falls on the grid)."""
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise InputError(f"the duration must be a positive number of seconds, got {duration_s!r}")
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise InputError(f"the time step must be a positive number of seconds, got {dt_s!r}")
    n = int(np.floor(duration_s / dt_s + 1e-9)) + 1
    if n < 2:
        raise InputError(f"the time step {dt_s:g} s is longer than the duration {duration_s:g} s")
    return np.asarray(np.arange(n) * dt_s, dtype=float)


def scaled(time_s: ArrayLike, signal: ArrayLike, pattern: ArrayLike) -> LoadHistory:
    """A load f(t) = s(t) · pattern, with ``pattern`` a generalised load shape (6,)."""
    t = np.asarray(time_s, dtype=float)
    s = np.asarray(signal, dtype=float).reshape(-1)
    p = np.asarray(pattern, dtype=float).reshape(6)
    if not np.any(p):
        raise InputError("the excitation pattern is zero; give the system file an excitation torque or force")
    return LoadHistory(time_s=t, load=s[:, None] * p[None, :])


def step(
    time_s: ArrayLike, amplitude: float = 1.0, t_start_s: float = 0.0, rise_s: float = 0.0
) -> FloatArray:
    """A step of ``amplitude`` at ``t_start_s``; with ``rise_s`` > 0 a linear rise over that time (tip-in)."""
    t = np.asarray(time_s, dtype=float)
    if rise_s < 0:
        raise InputError(f"the rise time must not be negative, got {rise_s:g} s")
    if rise_s == 0:
        return np.asarray(np.where(t >= t_start_s, float(amplitude), 0.0), dtype=float)
    return float(amplitude) * np.clip((t - t_start_s) / rise_s, 0.0, 1.0)


def ramp(
    time_s: ArrayLike, rate_per_s: float, t_start_s: float = 0.0, t_end_s: float | None = None
) -> FloatArray:
    """A ramp s = rate (t − t_start) from ``t_start_s``, held from ``t_end_s`` on."""
    t = np.asarray(time_s, dtype=float)
    stop = np.inf if t_end_s is None else t_end_s
    return float(rate_per_s) * (np.clip(t, t_start_s, stop) - t_start_s)


def harmonic(time_s: ArrayLike, amplitude: float, frequency_hz: float, phase_rad: float = 0.0) -> FloatArray:
    """s = amplitude · sin(2π f t + phase)."""
    if not frequency_hz > 0:
        raise InputError(f"the frequency must be positive, got {frequency_hz:g} Hz")
    t = np.asarray(time_s, dtype=float)
    return float(amplitude) * np.sin(2.0 * np.pi * frequency_hz * t + phase_rad)


def chirp(time_s: ArrayLike, amplitude: float, f_start_hz: float, f_end_hz: float) -> FloatArray:
    """A linear swept sine over the time grid: s = amplitude · sin θ(t), with the phase
    θ = 2π (f_start τ + (f_end − f_start) τ²/(2T)), τ = t − t₀ and T the grid's span, so that the
    instantaneous frequency dθ/dt / 2π goes linearly from ``f_start_hz`` to ``f_end_hz`` (a shaker or road
    sweep through the resonances)."""
    if not (f_start_hz > 0 and f_end_hz > 0):
        raise InputError(f"chirp frequencies must be positive, got {f_start_hz:g} and {f_end_hz:g} Hz")
    t = np.asarray(time_s, dtype=float)
    tau = t - t[0]
    span = t[-1] - t[0]
    theta = 2.0 * np.pi * (f_start_hz * tau + (f_end_hz - f_start_hz) * tau**2 / (2.0 * span))
    return float(amplitude) * np.sin(theta)


def _engine_torque(
    crank_angle_rad: FloatArray, cylinders: int, mean_torque: float, harmonic_amplitudes: Sequence[float]
) -> FloatArray:
    if cylinders < 1:
        raise InputError(f"the number of cylinders must be at least 1, got {cylinders}")
    order = cylinders / 2.0  # four-stroke: one firing per cylinder every two revolutions
    torque = np.full(crank_angle_rad.shape, float(mean_torque))
    for k, amplitude in enumerate(harmonic_amplitudes, start=1):
        torque += float(amplitude) * np.sin(k * order * crank_angle_rad)
    return torque


def firing_torque(
    time_s: ArrayLike,
    rpm: float,
    cylinders: int = 4,
    mean_torque: float = 100.0,
    harmonic_amplitudes: Sequence[float] = (150.0, 40.0, 10.0),
) -> FloatArray:
    """Crankshaft torque [N m] of an n-cylinder four-stroke engine at constant speed.

    T(t) = T_mean + Σ_k a_k sin(k (n/2) θ(t)), θ = 2π rpm t / 60; the firing frequency is
    (n/2) rpm / 60 Hz (e.g. 26.7 Hz for a four-cylinder engine at 800 rpm idle).
    """
    if not rpm > 0:
        raise InputError(f"the engine speed must be positive, got {rpm:g} rpm")
    t = np.asarray(time_s, dtype=float)
    return _engine_torque(2.0 * np.pi * rpm / 60.0 * t, cylinders, mean_torque, harmonic_amplitudes)


def speed_sweep_torque(
    time_s: ArrayLike,
    rpm_start: float,
    rpm_end: float,
    cylinders: int = 4,
    mean_torque: float = 100.0,
    harmonic_amplitudes: Sequence[float] = (150.0, 40.0, 10.0),
) -> FloatArray:
    """Engine torque during a linear speed run-up or run-down over the time grid (start/stop, key-on/off).

    The crank angle is the integral of the speed, θ(t) = 2π/60 (rpm_start t + (rpm_end − rpm_start) t²/(2T)),
    so the firing harmonics sweep through the mount resonances continuously. The mean torque is scaled
    with the speed ratio rpm/max(rpm_start, rpm_end) so that a key-off run-down ends without load.
    """
    t = np.asarray(time_s, dtype=float)
    if rpm_start < 0 or rpm_end < 0 or max(rpm_start, rpm_end) == 0:
        raise InputError("engine speeds must be >= 0 rpm and not both zero")
    span = t[-1] - t[0]
    tau = t - t[0]
    theta = 2.0 * np.pi / 60.0 * (rpm_start * tau + (rpm_end - rpm_start) * tau**2 / (2.0 * span))
    rpm = rpm_start + (rpm_end - rpm_start) * tau / span
    torque = _engine_torque(theta, cylinders, 0.0, harmonic_amplitudes) * (rpm / max(rpm_start, rpm_end))
    return torque + float(mean_torque) * rpm / max(rpm_start, rpm_end)
