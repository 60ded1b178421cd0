"""Load cases: the static loads under which a mounting system is analysed at an operating point."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation
from mountlab.model.limits import MAX_BASE_ACCELERATION, MAX_FORCE, MAX_TORQUE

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
    body : str or None
        The body that ``force`` and ``torque`` act on, at its CG (None: the first body). With several
        bodies the weight and the base acceleration act on every body.
    location : SourceLocation or None
        Where the case stands in its file, for messages.
    """

    name: str
    force: FloatArray = field(default_factory=_zeros)
    torque: FloatArray = field(default_factory=_zeros)
    acceleration: FloatArray = field(default_factory=_zeros)
    gravity: bool = False
    location: SourceLocation | None = None
    body: str | None = None

    def __post_init__(self) -> None:
        for name, bound, unit in (
            ("force", MAX_FORCE, "N"),
            ("torque", MAX_TORQUE, "N m"),
            ("acceleration", MAX_BASE_ACCELERATION, "m/s^2"),
        ):
            value = np.array(getattr(self, name), dtype=float)
            if value.shape not in ((3,), (3, 1), (1, 3)):
                raise InputError(
                    f"load case {self.name!r}: {name} needs three components [x, y, z], got shape {value.shape}",
                    self.location,
                )
            value = value.reshape(3)
            if not np.all(np.abs(value) <= bound):  # NaN and inf are out of bounds too
                raise InputError(
                    f"load case {self.name!r}: {name} {value.tolist()} {unit} is not finite or beyond the bound "
                    f"of {bound:g} {unit} in magnitude; check the value and its unit",
                    self.location,
                )
            object.__setattr__(self, name, value)

    def load(self, mass: float, gravity: FloatArray | None) -> FloatArray:
        """The generalised load [F; T], shape (6,) [N, N m] at the CG: F = force + m g − m a, T = torque."""
        force = self.force - mass * self.acceleration + mass * self._gravity(gravity)
        return np.concatenate([force, self.torque])

    def _gravity(self, gravity: FloatArray | None) -> FloatArray:
        """The gravity vector the case adds (zero without ``gravity``) [m/s²]."""
        if not self.gravity:
            return np.zeros(3)
        if gravity is None:
            raise InputError(
                f"load case {self.name!r} asks for gravity but the system has no gravity vector; add "
                "'gravity: [0 m/s^2, 0 m/s^2, -9.80665 m/s^2]' at the top of the file",
                self.location,
            )
        return np.asarray(gravity, dtype=float)

    def body_loads(
        self, masses: FloatArray, names: tuple[str, ...], gravity: FloatArray | None
    ) -> FloatArray:
        """The generalised loads [F_i; T_i] of every body, shape (n_bodies, 6) [N, N m] at the CGs: each body
        its weight m_i g (when ``gravity``) and −m_i a; the case's force and torque on :attr:`body`."""
        masses = np.asarray(masses, dtype=float)
        if self.body is not None and self.body not in names:
            raise InputError(
                f"load case {self.name!r}: no body {self.body!r}; the bodies are: {', '.join(names)}",
                self.location,
            )
        out = np.zeros((masses.size, 6))
        out[:, :3] = masses[:, None] * (self._gravity(gravity) - self.acceleration)
        i = 0 if self.body is None else names.index(self.body)
        out[i] += np.concatenate([self.force, self.torque])
        return out
