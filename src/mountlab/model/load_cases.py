"""Load cases: the static loads under which a mounting system is analysed at an operating point."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation

__all__ = ["LoadCase"]

FloatArray = NDArray[np.float64]


def _zeros() -> FloatArray:
    return np.zeros(3)


@dataclass(frozen=True, eq=False)
class LoadCase:
    """One static load case: dead loads at the CG, global axes.

    Parameters
    ----------
    name : str
    force : ndarray, shape (3,) [N]
        External force at the CG.
    torque : ndarray, shape (3,) [N m]
        External moment on the body about its CG (e.g. the drive-torque reaction).
    acceleration : ndarray, shape (3,) [m/s²]
        Acceleration of the base (the vehicle); in the base frame it adds the inertia force −m a at the CG.
    gravity : bool
        Add the weight m g with the system's gravity vector.
    location : SourceLocation or None
        Where the case stands in its file, for messages.
    """

    name: str
    force: FloatArray = field(default_factory=_zeros)
    torque: FloatArray = field(default_factory=_zeros)
    acceleration: FloatArray = field(default_factory=_zeros)
    gravity: bool = False
    location: SourceLocation | None = None

    def __post_init__(self) -> None:
        for name in ("force", "torque", "acceleration"):
            object.__setattr__(self, name, np.array(getattr(self, name), dtype=float).reshape(3))

    def load(self, mass: float, gravity: FloatArray | None) -> FloatArray:
        """The generalised load [F; T], shape (6,) [N, N m] at the CG: F = force + m g − m a, T = torque."""
        force = self.force - mass * self.acceleration
        if self.gravity:
            if gravity is None:
                raise InputError(
                    f"load case {self.name!r} asks for gravity but the system has no gravity vector; add "
                    "'gravity: [0 m/s^2, 0 m/s^2, -9.80665 m/s^2]' at the top of the file",
                    self.location,
                )
            force = force + mass * np.asarray(gravity, dtype=float)
        return np.concatenate([force, self.torque])
