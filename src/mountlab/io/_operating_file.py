"""The operating-point parts of a system file: axis curves, the gravity vector and the load cases.

Called by :mod:`mountlab.io.system_file` while it builds the mounts and the system; every problem is an
:class:`~mountlab.errors.InputError` naming the file, the line and the field.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Protocol

import numpy as np

from mountlab._units import short_repr
from mountlab.errors import InputError, SourceLocation
from mountlab.io._csv import ColumnSpec, read_columns
from mountlab.io._locate import Locator
from mountlab.io._schema import CurveSpec, LoadCaseSpec, MountSpec, SystemSpec
from mountlab.model import limits
from mountlab.model.curves import Curve, Stop, StopCurve, TableCurve, check_curve_points
from mountlab.model.elements import TableRowError
from mountlab.model.load_cases import LoadCase

__all__ = ["axis_curves", "load_cases"]

_CURVE_COLUMNS = {
    "deflection": ColumnSpec(("deflection", "d", "displacement", "travel"), "length"),
    "force": ColumnSpec(("force", "f", "load"), "force"),
}
# Largest |gravity| or base acceleration [m/s²] (100 g): beyond it a unit slip is far more likely.
MAX_ACCELERATION = 1.0e3


class _Builder(Protocol):
    si: bool
    locator: Locator

    def error(self, message: str, *loc: str | int) -> InputError: ...

    def within(
        self, value: float, low: float, high: float, what: str, unit: str, *loc: str | int
    ) -> None: ...

    def data_file(self, name: str, what: str, *loc: str | int) -> Path: ...


def axis_curves(
    builder: _Builder, spec: MountSpec, i: int
) -> tuple[tuple[Curve | None, Curve | None, Curve | None], tuple[bool, bool, bool]]:
    """The curve (or None) and the scale_dynamic flag of each axis u, v, w of mount ``i``."""
    curves: list[Curve | None] = []
    flags: list[bool] = []
    for axis in ("u", "v", "w"):
        element = getattr(spec, axis)
        data = element.curve
        curves.append(None if data is None else _curve(builder, data, ("mounts", i, axis, "curve")))
        flags.append(bool(element.scale_dynamic))
    return (curves[0], curves[1], curves[2]), (flags[0], flags[1], flags[2])


def _curve(builder: _Builder, data: CurveSpec, at: tuple[str | int, ...]) -> Curve:
    if data.rate is not None:
        return _stop_curve(builder, data, at)
    if data.file is not None:
        return _file_curve(builder, data.file, at)
    assert data.points is not None
    d = np.array([p[0] for p in data.points], dtype=float)
    f = np.array([p[1] for p in data.points], dtype=float)
    _bounds(builder, d, f, lambda column, row: builder.error("", *at, "points", row, column).location)
    try:
        check_curve_points(d, f)
    except TableRowError as exc:
        column = 0 if exc.column == "deflection" else 1
        raise builder.error(f"point {exc.row}: {exc}", *at, "points", exc.row, column) from None
    except ValueError as exc:
        raise builder.error(str(exc), *at, "points") from None
    where = builder.locator.locate((*at, "points"))
    try:
        return TableCurve(d, f, source=where.prefix() or "inline curve")
    except ValueError as exc:
        raise builder.error(str(exc), *at, "points") from None


def _bounds(builder: _Builder, d: np.ndarray, f: np.ndarray, where: Any) -> None:
    for values, column, bound, unit in (
        (d, 0, limits.MAX_POSITION, "m"),
        (f, 1, limits.MAX_FORCE, "N"),
    ):
        big = np.flatnonzero(np.abs(values) > bound)
        if big.size:
            row = int(big[0])
            raise InputError(
                f"point {row}: {values[row]:g} {unit} is more than {bound:g} {unit}, outside the physical "
                "range; check the unit",
                where(column, row),
            )


def _file_curve(builder: _Builder, name: str, at: tuple[str | int, ...]) -> TableCurve:
    path = builder.data_file(name, "curve file", *at, "file")
    cols = read_columns(
        path,
        _CURVE_COLUMNS,
        required=("deflection", "force"),
        example="deflection [mm],force [N]",
        shown=str(path),
        si=builder.si,
    )
    d, f = cols.values["deflection"], cols.values["force"]
    keys = ("deflection", "force")
    _bounds(builder, d, f, lambda column, row: SourceLocation(cols.path, cols.lines[row], keys[column]))
    try:
        check_curve_points(d, f)
        return TableCurve(d, f, source=cols.path)
    except TableRowError as exc:
        raise InputError(str(exc), SourceLocation(cols.path, cols.lines[exc.row], exc.column)) from None
    except ValueError as exc:
        raise InputError(str(exc), SourceLocation(cols.path, cols.header_line)) from None


def _stop_curve(builder: _Builder, data: CurveSpec, at: tuple[str | int, ...]) -> StopCurve:
    assert data.rate is not None
    if not data.rate > 0:
        raise builder.error(f"the rate must be positive, got {data.rate:g} N/m", *at, "rate")
    builder.within(data.rate, 0.0, limits.MAX_STIFFNESS, "stiffness", "N/m", *at, "rate")
    stops: dict[str, Stop | None] = {"positive": None, "negative": None}
    for side in stops:
        stop = None if data.stops is None else getattr(data.stops, side)
        if stop is None:
            continue
        loc = (*at, "stops", side)
        if not stop.clearance >= 0:
            raise builder.error(
                f"the clearance must not be negative, got {stop.clearance * 1e3:g} mm; give the travel from "
                f"zero deflection to the stop as a positive length (the side is set by '{side}')",
                *loc,
                "clearance",
            )
        builder.within(stop.clearance, 0.0, limits.MAX_POSITION, "clearance", "m", *loc, "clearance")
        if not stop.rate > 0:
            raise builder.error(f"a stop's rate must be positive, got {stop.rate:g} N/m", *loc, "rate")
        builder.within(stop.rate, 0.0, limits.MAX_STIFFNESS, "stiffness", "N/m", *loc, "rate")
        stops[side] = Stop(stop.clearance, stop.rate)
    return StopCurve(data.rate, positive=stops["positive"], negative=stops["negative"])


def load_cases(
    builder: _Builder, spec: SystemSpec, file: str | None, bodies: tuple[str, ...] = ("body",)
) -> tuple[Any, tuple[LoadCase, ...]]:
    """The gravity vector (or None) and the load cases of the file (``bodies``: every body's name, torque
    rods included, for a case's ``body:``)."""
    gravity = None
    if spec.gravity is not None:
        for j, value in enumerate(spec.gravity):
            builder.within(value, 0.0, MAX_ACCELERATION, "acceleration", "m/s^2", "gravity", j)
        gravity = np.array(spec.gravity, dtype=float)
    cases: list[LoadCase] = []
    seen: dict[str, int] = {}
    for i, case in enumerate(spec.load_cases or ()):
        cases.append(_case(builder, case, i, gravity is not None, seen, bodies))
    return gravity, tuple(cases)


def _case(
    builder: _Builder,
    case: LoadCaseSpec,
    i: int,
    has_gravity: bool,
    seen: dict[str, int],
    bodies: tuple[str, ...],
) -> LoadCase:
    at = ("load_cases", i)
    if case.body is not None and case.body not in bodies:
        raise builder.error(
            f"no body {short_repr(case.body)}; a load case's 'body:' names one of: {', '.join(bodies)}",
            *at,
            "body",
        )
    if not case.name.strip():
        raise builder.error("the load case name is empty; give each case a name such as 'curb'", *at, "name")
    if case.name in seen:
        raise builder.error(
            f"load case name {case.name!r} is already used by load_cases[{seen[case.name]}]; names must be unique",
            *at,
            "name",
        )
    seen[case.name] = i
    for key, bound, unit in (
        ("force", limits.MAX_FORCE, "N"),
        ("torque", limits.MAX_TORQUE, "N*m"),
        ("acceleration", MAX_ACCELERATION, "m/s^2"),
    ):
        for j, value in enumerate(getattr(case, key) or ()):
            builder.within(value, 0.0, bound, key, unit, *at, key, j)
    if case.gravity and not has_gravity:
        raise builder.error(
            "'gravity: true' but the file has no gravity vector; add 'gravity: [0 m/s^2, 0 m/s^2, "
            "-9.80665 m/s^2]' at the top of the file, or drop 'gravity: true' from the case",
            *at,
            "gravity",
        )
    gravity = has_gravity if case.gravity is None else case.gravity
    return LoadCase(
        name=case.name,
        force=np.zeros(3) if case.force is None else np.array(case.force),
        torque=np.zeros(3) if case.torque is None else np.array(case.torque),
        acceleration=np.zeros(3) if case.acceleration is None else np.array(case.acceleration),
        gravity=gravity,
        location=builder.locator.locate(at),
        body=case.body,
    )
