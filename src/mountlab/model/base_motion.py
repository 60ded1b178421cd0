"""A prescribed rigid motion of the ground (base excitation): harmonic per unit amplitude
(:class:`BaseMotion`, for ``frf``) or a sampled history (:class:`BaseHistory`, for ``transient``)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from mountlab.errors import InputError
from mountlab.model.body import skew_L
from mountlab.model.limits import MAX_BASE_ACCELERATION, MAX_BASE_ANGULAR_ACCELERATION
from mountlab.signals import checked_samples

__all__ = ["BaseHistory", "BaseMotion"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class BaseMotion:
    """The ground's rigid harmonic motion, given by its acceleration amplitudes about a point.

    The ground's acceleration field is a(x) = acceleration + angular_acceleration × (x − at); its
    displacement amplitude at angular frequency ω is −a(x)/ω² (harmonic, e^{jωt}).

    Parameters
    ----------
    acceleration : ndarray, shape (3,) [m/s²]
        At the point ``at``.
    angular_acceleration : ndarray, shape (3,) [rad/s²]
    at : ndarray, shape (3,) [m]
        In the system's frame (the frame of the mount positions).
    """

    acceleration: FloatArray = field(default_factory=lambda: np.zeros(3))
    angular_acceleration: FloatArray = field(default_factory=lambda: np.zeros(3))
    at: FloatArray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        for name in ("acceleration", "angular_acceleration", "at"):
            object.__setattr__(self, name, np.array(getattr(self, name), dtype=float).reshape(3))

    @property
    def generalized(self) -> FloatArray:
        """a_g, shape (6,): the ground's acceleration at the system's origin and its angular acceleration,
        [a + α × (0 − at); α] = [a + L(−at) α; α] (the lever L of Eq. 9)."""
        return np.asarray(_at_origin(self.acceleration, self.angular_acceleration, self.at), dtype=float)

    @property
    def is_zero(self) -> bool:
        return not np.any(self.generalized)


def _at_origin(acceleration: FloatArray, angular: FloatArray, at: FloatArray) -> FloatArray:
    """[a + α × (0 − at); α] along the last axis (shape (..., 6) from (..., 3) each): the lever L(−at)."""
    lever = skew_L(-np.asarray(at, dtype=float))  # α × (0 − at) = L(−at) α
    return np.concatenate([acceleration + angular @ lever.T, angular], axis=-1)


@dataclass(frozen=True, eq=False)
class BaseHistory:
    """The ground's rigid acceleration sampled in time, linear between samples (first-order hold).

    The ground is at rest (no displacement, no velocity) at the first sample and before it; its
    acceleration starts there (a step at ``time_s[0]`` is allowed: the history jumps from zero to its
    first value). Build one from components about a point (:meth:`from_components`), from a scalar signal
    along a :class:`BaseMotion` (:meth:`along`) or from a CSV (:func:`mountlab.io.base_csv.read_base_history`).

    Attributes
    ----------
    time_s : ndarray, shape (n,) [s]
        Strictly increasing, n >= 2.
    acceleration : ndarray, shape (n, 6) [m/s², rad/s²]
        a_g(t) = [a + α × (0 − at); α]: the ground's acceleration at the system's origin and its angular
        acceleration (as :attr:`BaseMotion.generalized`).
    """

    time_s: FloatArray
    acceleration: FloatArray

    def __post_init__(self) -> None:
        t, a = checked_samples(self.time_s, self.acceleration, "base")
        object.__setattr__(self, "time_s", t)
        object.__setattr__(self, "acceleration", a)

    @classmethod
    def from_components(
        cls,
        time_s: ArrayLike,
        acceleration: ArrayLike,
        angular_acceleration: ArrayLike | None = None,
        at: ArrayLike = (0.0, 0.0, 0.0),
    ) -> BaseHistory:
        """The history of the ground's acceleration at point ``at`` and its angular acceleration.

        Parameters
        ----------
        time_s : array_like, shape (n,) [s]
        acceleration : array_like, shape (n, 3) [m/s²]
            At ``at``; each component at most ``MAX_BASE_ACCELERATION`` (1e3 m/s²) in magnitude.
        angular_acceleration : array_like, shape (n, 3) [rad/s²], optional
            Zero if omitted; at most ``MAX_BASE_ANGULAR_ACCELERATION`` (1e4 rad/s²).
        at : array_like, shape (3,) [m]
            In the system's frame.
        """
        t = np.asarray(time_s, dtype=float).reshape(-1)
        a = np.asarray(acceleration, dtype=float)
        alpha = np.zeros_like(a) if angular_acceleration is None else np.asarray(angular_acceleration, float)
        for values, name, bound, unit in (
            (a, "acceleration", MAX_BASE_ACCELERATION, "m/s^2"),
            (alpha, "angular acceleration", MAX_BASE_ANGULAR_ACCELERATION, "rad/s^2"),
        ):
            if values.shape != (t.size, 3):
                raise InputError(f"the base {name} needs shape ({t.size}, 3), got {values.shape}")
            bad = ~(np.abs(values) <= bound)  # NaN and inf are out of bounds too
            if np.any(bad):
                i, j = (int(v[0]) for v in np.nonzero(bad))
                raise InputError(
                    f"the base {name} {'xyz'[j]} at t = {t[i]:.6g} s is {values[i, j]:.6g} {unit}, beyond the "
                    f"bound of {bound:g} {unit} in magnitude; check the value and its unit"
                )
        return cls(t, _at_origin(a, alpha, np.asarray(at, dtype=float).reshape(3)))

    @classmethod
    def along(cls, time_s: ArrayLike, signal: ArrayLike, motion: BaseMotion) -> BaseHistory:
        """a(t) = s(t) · the amplitudes of ``motion`` (its acceleration and angular acceleration about its
        point): a scalar signal s [-] (a generator of :mod:`mountlab.signals`) along a base direction."""
        s = np.asarray(signal, dtype=float).reshape(-1, 1)
        if motion.is_zero:
            raise InputError("the base motion is zero; give it an acceleration or an angular acceleration")
        return cls.from_components(
            time_s, s * motion.acceleration, s * motion.angular_acceleration, motion.at
        )

    def ground_motion(self) -> tuple[FloatArray, FloatArray]:
        """(velocity, displacement), each shape (n, 6) [m/s, rad/s; m, rad]: the ground's at the origin,
        integrated exactly for the linear-between-samples acceleration from rest at ``time_s[0]``.

        On a step h from a_k to a_{k+1}: v_{k+1} = v_k + h (a_k + a_{k+1})/2 and
        d_{k+1} = d_k + h v_k + h² (2 a_k + a_{k+1})/6 (the acceleration's integrals, a cubic in t).
        """
        a = self.acceleration
        h = np.diff(self.time_s)[:, None]
        velocity = np.zeros_like(a)
        velocity[1:] = np.cumsum(h * (a[:-1] + a[1:]) / 2.0, axis=0)
        displacement = np.zeros_like(a)
        displacement[1:] = np.cumsum(h * velocity[:-1] + h**2 * (2.0 * a[:-1] + a[1:]) / 6.0, axis=0)
        return velocity, displacement
