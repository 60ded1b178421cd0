"""The ``torque_rods:`` of a system file, read into :class:`~mountlab.model.torque_rod.TorqueRod`.

Called by :mod:`mountlab.io.system_file`; every problem names the file, the line and the field.
"""

from __future__ import annotations

from typing import Any, Protocol

import numpy as np

from mountlab._units import short_repr
from mountlab.errors import InputError
from mountlab.io._schema import SystemSpec
from mountlab.model import limits
from mountlab.model.body import Body
from mountlab.model.elements import Element
from mountlab.model.system import GROUND
from mountlab.model.torque_rod import TorqueRod

__all__ = ["torque_rods"]

AXES = ("u", "v", "w")


class _Builder(Protocol):
    def error(self, message: str, *loc: str | int) -> InputError: ...

    def mass(self, value: float, *loc: str | int) -> None: ...

    def lengths(self, values: list[float], *loc: str | int) -> None: ...

    def within(
        self, value: float, low: float, high: float, what: str, unit: str, *loc: str | int
    ) -> None: ...

    def element(self, spec: Any, i: int, axis: str, where: tuple[str | int, ...] = ()) -> Element: ...

    def passive(
        self, spec: Any, element: Element, name: str, i: int, axis: str, where: tuple[str | int, ...] = ()
    ) -> Element: ...


def torque_rods(
    builder: _Builder, spec: SystemSpec, bodies: list[Body], origin: np.ndarray
) -> list[TorqueRod]:
    """The rods (ends moved into the model's frame), with their names, bodies, masses and ends checked."""
    names = [b.name for b in bodies]
    mounts = {m.name for m in spec.mounts}
    rods: list[TorqueRod] = []
    for i, item in enumerate(spec.torque_rods or ()):
        at: tuple[str | int, ...] = ("torque_rods", i)
        taken = set(names) | {r.name for r in rods} | {GROUND}
        if not item.name.strip() or item.name in taken:
            raise builder.error(
                f"the torque rod name {short_repr(item.name)} is empty or already names a body, a rod or the "
                "ground; give each rod its own name such as 'lower_rod'",
                *at,
                "name",
            )
        if "." in item.name:
            raise builder.error(
                f"the torque rod name {short_repr(item.name)} holds a '.'; its bushings are named ROD.1 and "
                "ROD.2 and a mount's connects reads A.B as RECEIVER.NODE: give a name such as 'lower_rod'",
                *at,
                "name",
            )
        clash = {f"{item.name}.1", f"{item.name}.2"} & mounts
        if clash:
            raise builder.error(
                f"the rod's bushings are called {item.name}.1 and {item.name}.2, but a mount is already called "
                f"{sorted(clash)[0]}; rename the rod or the mount",
                *at,
                "name",
            )
        a, b = item.connects
        for j, name in enumerate((a, b)):
            allowed = names + ([GROUND] if j == 1 else [])
            if name not in allowed:
                raise builder.error(
                    f"no body {short_repr(name)}; connects names [A, B] among: {', '.join(allowed)}",
                    *at,
                    "connects",
                    j,
                )
        if a == b:
            raise builder.error(
                f"the rod connects {short_repr(a)} to itself; name two different bodies", *at, "connects"
            )
        if not item.mass > 0:
            raise builder.error(f"mass must be positive, got {item.mass:g} kg", *at, "mass")
        builder.mass(item.mass, *at, "mass")
        for j, end in enumerate(item.ends):
            builder.lengths(end, *at, "ends", j)
        ends = np.array(item.ends, dtype=float) - origin
        if np.linalg.norm(ends[1] - ends[0]) < limits.MIN_POSITION:
            raise builder.error("the rod's two ends coincide; give two different points", *at, "ends")
        if item.inertia is None:
            length = float(np.linalg.norm(ends[1] - ends[0]))
            inertia = item.mass * length**2 / 12.0
            if not limits.MIN_INERTIA <= inertia <= limits.MAX_INERTIA:
                raise builder.error(
                    f"the rod's length {length:.3g} m and mass {item.mass:g} kg give it the inertia m L^2/12 = "
                    f"{inertia:.3g} kg*m^2, outside [{limits.MIN_INERTIA:g}, {limits.MAX_INERTIA:g}] kg*m^2; "
                    "check the units of the ends, or give 'inertia'",
                    *at,
                    "ends",
                )
        else:
            if not item.inertia > 0:
                raise builder.error(f"inertia must be positive, got {item.inertia:g} kg*m^2", *at, "inertia")
            builder.within(
                item.inertia,
                limits.MIN_INERTIA,
                limits.MAX_INERTIA,
                "moment of inertia",
                "kg*m^2",
                *at,
                "inertia",
            )
        bushings = []
        for j, bushing in enumerate(item.bushings):
            where = (*at, "bushings", j)
            bushings.append(
                tuple(
                    builder.passive(
                        getattr(bushing, axis),
                        builder.element(getattr(bushing, axis), i, axis, where),
                        f"{item.name}.{j + 1}",
                        i,
                        axis,
                        where,
                    )
                    for axis in AXES
                )
            )
        rods.append(
            TorqueRod(
                name=item.name,
                connects=(a, b),
                ends=ends,
                mass=item.mass,
                bushings=(bushings[0], bushings[1]),  # type: ignore[arg-type]
                inertia=item.inertia,
            )
        )
    return rods
