"""Torque rods: a light rigid link with a bushing at each end, a body of five coordinates.

A rod joins body A at its first end to body B (or the ground) at its second. Its bushing axes are u along
the rod from the first end to the second, v = ẑ × u normalised (ŷ when the rod is vertical) and w = u × v.
The rod's rotation coordinates are taken about (u, v, w); its spin about u is no coordinate (no
translational bushing resists it), so the rod keeps x, y, z, ry, rz: five. Its inertia is the slender
rod's m L²/12 about v and w unless given.

:meth:`TorqueRod.parts` gives the rod as a :class:`~mountlab.model.body.Body` and two
:class:`~mountlab.model.system.Mount` bushings, so the assembly and the analyses need nothing new.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError
from mountlab.model.body import Body
from mountlab.model.elements import Element

__all__ = ["VERTICAL_TOLERANCE", "TorqueRod", "rod_axes"]

FloatArray = NDArray[np.float64]

# |ẑ × u| below this makes the rod vertical (v = ŷ): 1e-9 rad from the vertical.
VERTICAL_TOLERANCE = 1e-9

Bushing = tuple[Element, Element, Element]


def rod_axes(first: FloatArray, second: FloatArray) -> FloatArray:
    """Columns u, v, w of a rod from ``first`` to ``second`` (global), right-handed and orthonormal."""
    u = np.asarray(second, dtype=float) - np.asarray(first, dtype=float)
    length = float(np.linalg.norm(u))
    if length == 0:
        raise InputError("a torque rod's two ends coincide; give two different points")
    u = u / length
    v = np.cross([0.0, 0.0, 1.0], u)
    norm = float(np.linalg.norm(v))
    v = np.array([0.0, 1.0, 0.0]) if norm < VERTICAL_TOLERANCE else v / norm
    return np.column_stack([u, v, np.cross(u, v)])


@dataclass(frozen=True, eq=False)
class TorqueRod:
    """A torque rod.

    Parameters
    ----------
    name : str
    connects : tuple of 2 str
        (A, B): the first end on body A, the second on body B (B may be ``"ground"``).
    ends : ndarray, shape (2, 3) [m]
        The two bushing centres in the system's frame.
    mass : float [kg]
    bushings : tuple of 2 (Element, Element, Element)
        The elements along u, v, w of the bushing at the first and at the second end.
    inertia : float or None [kg m²]
        About the transverse axes v, w through the rod's centre; None: m L²/12.
    """

    name: str
    connects: tuple[str, str]
    ends: FloatArray
    mass: float
    bushings: tuple[Bushing, Bushing]
    inertia: float | None = None

    def __post_init__(self) -> None:
        ends = np.array(self.ends, dtype=float)
        if ends.shape != (2, 3) or not np.all(np.isfinite(ends)):
            raise InputError(
                f"torque rod {self.name!r}: ends needs two finite points, shape (2, 3) [m], got {ends.shape}"
            )
        object.__setattr__(self, "ends", ends)
        if len(self.connects) != 2 or self.connects[0] == self.connects[1]:
            raise InputError(
                f"torque rod {self.name!r}: connects names two different bodies [A, B], got {list(self.connects)}"
            )
        object.__setattr__(self, "connects", (str(self.connects[0]), str(self.connects[1])))
        if len(self.bushings) != 2 or any(len(b) != 3 for b in self.bushings):
            raise InputError(
                f"torque rod {self.name!r}: give two bushings, one at each end, each of three elements (u, v, w)"
            )
        if not 0 < self.mass < np.inf:
            raise InputError(
                f"torque rod {self.name!r}: the mass must be positive and finite, got {self.mass}"
            )
        if self.inertia is not None and not 0 < self.inertia < np.inf:
            raise InputError(
                f"torque rod {self.name!r}: the inertia must be positive and finite, got {self.inertia}"
            )
        rod_axes(self.ends[0], self.ends[1])

    @property
    def length(self) -> float:
        return float(np.linalg.norm(self.ends[1] - self.ends[0]))

    @property
    def axes(self) -> FloatArray:
        """Columns u, v, w (see :func:`rod_axes`)."""
        return rod_axes(self.ends[0], self.ends[1])

    @property
    def transverse_inertia(self) -> float:
        """About v and w through the centre [kg m²]: the given value, or the slender rod's m L²/12."""
        return self.mass * self.length**2 / 12.0 if self.inertia is None else float(self.inertia)

    def body(self) -> Body:
        """The rod as a body of five coordinates (spin about u dropped; its inertia entry is a stand-in
        equal to the transverse one so that M stays regular, and never enters a result)."""
        j = self.transverse_inertia
        return Body(
            mass=self.mass,
            inertia=np.diag([j, j, j]),
            name=self.name,
            cg=0.5 * (self.ends[0] + self.ends[1]),
            axes=self.axes,
            dofs=("x", "y", "z", "ry", "rz"),
        )

    def mount_names(self) -> tuple[str, str]:
        """The bushings' names as mounts: ``NAME.1`` and ``NAME.2``."""
        return f"{self.name}.1", f"{self.name}.2"
