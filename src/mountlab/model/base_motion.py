"""A prescribed rigid motion of the ground (base excitation), harmonic per unit amplitude."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from mountlab.model.body import skew_L

__all__ = ["BaseMotion"]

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
        lever = skew_L(-self.at)  # α × (0 − at) = L(−at) α
        return np.concatenate(
            [self.acceleration + lever @ self.angular_acceleration, self.angular_acceleration]
        )

    @property
    def is_zero(self) -> bool:
        return not np.any(self.generalized)
