"""Load a system file (YAML 1.2, JSON or TOML) into a frozen :class:`~mountlab.model.System`.

Every problem is reported as an :class:`~mountlab.errors.InputError` that names the file, the line and
the field, and says what would be right.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path
from typing import Any, get_args

import numpy as np

from mountlab._units import short_repr
from mountlab.errors import InputError, NumericalError, SourceLocation, UnrestrainedError
from mountlab.io._amplitude_file import amplitude_element
from mountlab.io._bodies_file import base_motion, check_connections, excitation_cg, kept_dofs, system_bodies
from mountlab.io._files import DATA_FILE_LIMIT, SYSTEM_FILE_LIMIT, check_input_file, read_input_text
from mountlab.io._fits import _FIT_CACHE, fit_results, fitted_element  # noqa: F401 (re-exported)
from mountlab.io._locate import Locator
from mountlab.io._operating_file import axis_curves, load_cases
from mountlab.io._receiver_file import receiver_nodes, receiver_parts
from mountlab.io._receiver_frf import grounded_at_measured, measured_receivers
from mountlab.io._rods_file import torque_rods
from mountlab.io._schema import (
    AxesSpec,
    BodySpec,
    ExcitationSpec,
    FitData,
    FitSpec,
    HydraulicData,
    HydraulicSpec,
    HystereticSpec,
    InertiaSpec,
    KelvinVoigtSpec,
    MaxwellData,
    MaxwellSpec,
    MeasuredBodySpec,
    MountSpec,
    NamedBodySpec,
    ReceiverBodySpec,
    SystemSpec,
    TableData,
    TableSpec,
    TfData,
    TfSpec,
    _element_tag,
)
from mountlab.io._validation import first_error, validation_message
from mountlab.io._yaml import parse_document, plain
from mountlab.io.table_csv import read_table_csv
from mountlab.model import limits
from mountlab.model.body import Body, rotation_xyz
from mountlab.model.elements import (
    Element,
    Hydraulic,
    Hysteretic,
    KelvinVoigt,
    Maxwell,
    RationalStiffness,
    Table,
    TableRowError,
    TransferFunction,
    check_table,
    check_transfer_function,
)
from mountlab.model.passivity import passivity_violation
from mountlab.model.system import Excitation, Mount, System, rod_mounts

__all__ = ["load", "loads", "schema"]

_TAGS: dict[str, type] = {
    "kelvin-voigt": KelvinVoigtSpec,
    "hysteretic": HystereticSpec,
    "table": TableSpec,
    "tf": TfSpec,
    "hydraulic": HydraulicSpec,
    "maxwell": MaxwellSpec,
    "fit": FitSpec,
    "rigid-body": NamedBodySpec,
    "modal-receiver": ReceiverBodySpec,
    "measured-receiver": MeasuredBodySpec,
}
_SKIP = frozenset(_TAGS) | {"dof-list", "dofs-per-body"}
# Relative tolerance of the orthonormality check of explicit axes and of the inertia triangle inequality.
AXES_TOLERANCE = 1e-6
TRIANGLE_TOLERANCE = 1e-9


def schema() -> dict[str, Any]:
    """JSON Schema of the system file."""
    return SystemSpec.model_json_schema()


def load(path: str | Path, *, allow_outside: bool = False, units: str | None = None) -> System:
    """Read, validate and build a system from a file (``.yaml``/``.yml``, ``.json`` or ``.toml``), or
    from a Nastran deck (``.bdf``, ``.dat``, ``.nas``; ``units`` names its unit system, see
    :func:`mountlab.io.nastran.read_bdf`).

    Data files it names (tables, fits) are read relative to it and must lie inside its folder tree
    unless ``allow_outside``. The file is refused before reading if it is not a regular file or is
    larger than :data:`~mountlab.io._files.SYSTEM_FILE_LIMIT`.

    Raises
    ------
    InputError
        With file, line and field of the first problem found.
    """
    p = Path(path)
    shown = str(path)
    if p.suffix.lower() in (".bdf", ".dat", ".nas"):
        from mountlab.io.nastran import read_bdf

        return read_bdf(p, units=units, allow_outside=allow_outside)
    if units is not None:
        raise InputError(
            f"--units {units} is for Nastran decks (.bdf, .dat, .nas); {shown} carries its own units"
        )
    text = read_input_text(p, SYSTEM_FILE_LIMIT, shown, what="system file")
    fmt = "toml" if p.suffix.lower() == ".toml" else "yaml"
    system = loads(text, fmt=fmt, file=shown, base_dir=p.parent, allow_outside=allow_outside)
    return dataclasses.replace(system, input_files=(str(p.resolve()), *system.input_files))


def loads(
    text: str,
    *,
    fmt: str = "yaml",
    file: str | None = None,
    base_dir: Path | None = None,
    allow_outside: bool = False,
) -> System:
    """Build a system from the text of a system file (``fmt``: ``"yaml"`` (also JSON) or ``"toml"``).

    Data files are read relative to ``base_dir`` (default: the working folder) and must lie inside it
    unless ``allow_outside``.
    """
    document = parse_document(text, fmt, file)
    locator = Locator(document, file)
    if not isinstance(document, dict):
        raise InputError(
            "the file must hold a mapping with 'body' and 'mounts' at the top level",
            SourceLocation(file=file, line=1),
        )
    spec = _validate(document, locator)
    return _build(spec, locator, base_dir or Path.cwd(), file, allow_outside=allow_outside)


def _validate(document: Any, locator: Locator) -> SystemSpec:
    from pydantic import ValidationError

    si = document.get("units") == "SI"
    try:
        return SystemSpec.model_validate(plain(document), context={"si": si})
    except ValidationError as exc:
        error, loc = first_error(exc)
        where = locator.locate(loc, skip=_SKIP)
        raise InputError(_message(error, loc), where) from None


def _message(error: Any, loc: tuple[Any, ...]) -> str:
    kind = error["type"]
    if loc == ("units",) and kind not in ("extra_forbidden", "missing"):
        return (
            f"{short_repr(error.get('input'))} is not understood; write 'units: SI' to read bare numbers as SI, "
            "or remove the key and write every quantity with its unit ('280 N/mm')"
        )
    message = validation_message(error, loc, getattr(_model_at(loc[:-1]), "model_fields", {}))
    vectors = ("position", "orientation", "torque", "force", "point", "cg", "u", "v", "w", "gravity")
    if kind in ("too_short", "too_long") and "List" in message and loc and loc[-1] in vectors:
        message += " (a vector has three components [x, y, z])"
    return message


def _model_at(loc: tuple[Any, ...]) -> type:
    model: type = SystemSpec
    for item in loc:
        if isinstance(item, int):
            continue
        if item in _TAGS and item not in getattr(model, "model_fields", {}):
            model = _TAGS[item]
            continue
        field = getattr(model, "model_fields", {}).get(item)
        if field is None:
            return model
        inner = _inner_model(field.annotation)
        if inner is not None:
            model = inner
    return model


def _inner_model(annotation: Any) -> type | None:
    if isinstance(annotation, type) and hasattr(annotation, "model_fields"):
        return annotation
    for arg in get_args(annotation):
        found = _inner_model(arg)
        if found is not None:
            return found
    return None


# --- building model objects -------------------------------------------------------------------------


class _Builder:
    def __init__(
        self,
        locator: Locator,
        base_dir: Path,
        file: str | None,
        *,
        si: bool = False,
        allow_outside: bool = False,
    ) -> None:
        self.si = si
        self.allow_outside = allow_outside
        self.inputs: list[str] = []
        self.active: list[str] = []
        self.locator = locator
        self.base_dir = base_dir
        self.file = file
        self.mount_name = ""

    def error(self, message: str, *loc: str | int) -> InputError:
        return InputError(message, self.locator.locate(loc, skip=_SKIP))

    def body(self, spec: BodySpec, *at: str | int) -> Body:
        """The body at ``at`` (default ``("body",)``), with its CG at the origin."""
        at = at or ("body",)
        if not spec.mass > 0:
            raise self.error(f"mass must be positive, got {spec.mass:g} kg", *at, "mass")
        self.mass(spec.mass, *at, "mass")
        if spec.cg is not None:
            self.lengths(spec.cg, *at, "cg")
        return Body(mass=spec.mass, inertia=self.inertia(spec.inertia, *at))

    def within(self, value: float, low: float, high: float, what: str, unit: str, *loc: str | int) -> None:
        """``low <= |value| <= high`` (``low`` 0: no lower bound), or an error naming the limit."""
        size = abs(value)
        if size > high or (0 < size < low):
            side = f"more than {high:g}" if size > high else f"less than {low:g}"
            raise self.error(
                f"{what} {value:g} {unit} is {side} {unit}, outside the physical range "
                f"[{low:g}, {high:g}] {unit}; check the unit",
                *loc,
            )

    def mass(self, value: float, *loc: str | int) -> None:
        self.within(value, limits.MIN_MASS, limits.MAX_MASS, "mass", "kg", *loc)

    def lengths(self, values: list[float], *loc: str | int) -> None:
        for j, value in enumerate(values):
            if value != 0:
                self.within(value, limits.MIN_POSITION, limits.MAX_POSITION, "coordinate", "m", *loc, j)

    def rate(self, value: float, kind: str, *loc: str | int) -> None:
        if kind == "stiffness":
            self.within(value, 0.0, limits.MAX_STIFFNESS, "stiffness", "N/m", *loc)
        else:
            self.within(value, 0.0, limits.MAX_DAMPING, "damping", "N*s/m", *loc)

    def inertia(self, spec: InertiaSpec, *at: str | int) -> np.ndarray:
        tensor = np.array(
            [[spec.xx, spec.xy, spec.xz], [spec.xy, spec.yy, spec.yz], [spec.xz, spec.yz, spec.zz]],
            dtype=float,
        )
        for key in ("xx", "yy", "zz", "xy", "xz", "yz"):
            value = getattr(spec, key)
            low = limits.MIN_INERTIA if key[0] == key[1] else 0.0
            self.within(value, low, limits.MAX_INERTIA, "moment of inertia", "kg*m^2", *at, "inertia", key)
        principal = np.linalg.eigvalsh(tensor)
        if not principal[0] > 0:
            raise self.error(
                f"the inertia tensor is not positive definite (principal moments {_fmt(principal)} kg m^2); "
                "every principal moment must be positive: check the signs and sizes of xy, xz, yz",
                *at,
                "inertia",
            )
        a, b, c = principal
        if c > (a + b) * (1 + TRIANGLE_TOLERANCE):
            raise self.error(
                f"the principal moments {_fmt(principal)} kg m^2 violate the triangle inequality "
                f"({c:.6g} > {a:.6g} + {b:.6g}); no rigid body has them: check xx, yy, zz",
                *at,
                "inertia",
            )
        return tensor

    def excitation(self, spec: ExcitationSpec | None, cg: np.ndarray) -> Excitation:
        if spec is None:
            return Excitation()
        for key, bound, unit in (("torque", limits.MAX_TORQUE, "N*m"), ("force", limits.MAX_FORCE, "N")):
            for j, value in enumerate(getattr(spec, key) or ()):
                self.within(value, 0.0, bound, key, unit, "excitation", key, j)
        if spec.point is not None:
            self.lengths(spec.point, "excitation", "point")
        torque = np.zeros(3) if spec.torque is None else np.array(spec.torque)
        force = np.zeros(3) if spec.force is None else np.array(spec.force)
        point = cg.copy() if spec.point is None else np.array(spec.point)
        return Excitation(torque=torque, force=force, point=point - cg, body=spec.body)

    def mounts(self, specs: list[MountSpec], cg: np.ndarray) -> tuple[Mount, ...]:
        if not specs:
            raise self.error(
                "no mounts; a mounting system needs at least one mount (usually 3 or 4)", "mounts"
            )
        seen: dict[str, int] = {}
        mounts = []
        for i, spec in enumerate(specs):
            if not spec.name.strip():
                raise self.error(
                    'the mount name is empty; give each mount a name such as "1" or "front left"',
                    "mounts",
                    i,
                    "name",
                )
            if spec.name in seen:
                raise self.error(
                    f"mount name {short_repr(spec.name)} is already used by mounts[{seen[spec.name]}]; names must be unique",
                    "mounts",
                    i,
                    "name",
                )
            seen[spec.name] = i
            self.lengths(spec.position, "mounts", i, "position")
            self.mount_name = spec.name
            rotation = self.rotation(spec, i)
            u, v, w = (
                amplitude_element(self, getattr(spec, axis), i, axis, spec.name, self.passive_element)
                for axis in ("u", "v", "w")
            )
            curves, flags = axis_curves(self, spec, i)
            connects = None if spec.connects is None else (spec.connects[0], spec.connects[1])
            position = np.array(spec.position) - cg
            mounts.append(Mount(spec.name, position, rotation, (u, v, w), curves, flags, connects))
        return tuple(mounts)

    def rotation(self, spec: MountSpec, i: int) -> np.ndarray:
        if spec.axes is not None:
            return self.axes(spec.axes, i)
        angles = np.zeros(3) if spec.orientation is None else np.array(spec.orientation)
        return rotation_xyz(angles)

    def axes(self, spec: AxesSpec, i: int) -> np.ndarray:
        r = np.column_stack([spec.u, spec.v, spec.w]).astype(float)
        norms = np.linalg.norm(r, axis=0)
        if np.any(norms == 0):
            raise self.error("an axis vector is zero; give unit vectors for u, v, w", "mounts", i, "axes")
        r = r / norms
        if not np.allclose(r.T @ r, np.eye(3), atol=AXES_TOLERANCE):
            raise self.error("the axes u, v, w are not mutually perpendicular", "mounts", i, "axes")
        if np.linalg.det(r) < 0:
            raise self.error("the axes u, v, w are left-handed; w must be u × v", "mounts", i, "axes")
        return r

    def passive_element(self, spec: Any, i: int, axis: str) -> Element:
        return self.passive(spec, self.element(spec, i, axis), self.mount_name, i, axis)

    def element(self, spec: Any, i: int, axis: str, where: tuple[str | int, ...] = ()) -> Element:
        at = (*(where or ("mounts", i)), axis)
        if isinstance(spec, KelvinVoigtSpec):
            self.nonnegative(spec.k, "stiffness", "N/m", *at, "k")
            self.nonnegative(spec.c, "damping", "N s/m", *at, "c")
            return KelvinVoigt(k=spec.k, c=spec.c)
        if isinstance(spec, HystereticSpec):
            self.nonnegative(spec.k, "stiffness", "N/m", *at, "k")
            self.nonnegative(spec.loss_factor, "loss factor", "", *at, "loss_factor")
            return Hysteretic(k=spec.k, loss_factor=spec.loss_factor)
        if isinstance(spec, HydraulicSpec):
            return self.hydraulic(spec.hydraulic, at)
        if isinstance(spec, MaxwellSpec):
            return self.maxwell(spec.maxwell, at)
        if isinstance(spec, FitSpec):
            return self.fitted(spec.fit, at)
        if isinstance(spec, TfSpec):
            return self.tf(spec.tf, at)
        if isinstance(spec, TableSpec):
            return self.table(spec.table, at)
        raise AssertionError(f"unhandled element spec {type(spec).__name__}")

    def data_file(self, name: str, what: str, *loc: str | int) -> Path:
        """The checked path of a data file named in the system file (relative to its folder)."""
        if not name.strip():
            raise self.error(f"the {what} name is empty; give the name of a file, e.g. 'table.csv'", *loc)
        path = Path(name)
        if not path.is_absolute():
            path = self.base_dir / path
        if not path.exists():
            raise self.error(f"{what} {name!r} not found (looked for {path})", *loc)
        resolved = path.resolve()
        root = self.base_dir.resolve()
        if not self.allow_outside and not resolved.is_relative_to(root):
            raise self.error(
                f"{what} {name!r} lies outside the system file's folder {root}; move it there, or allow "
                "it explicitly (mountlab.load(..., allow_outside=True), CLI --allow-outside)",
                *loc,
            )
        check_input_file(path, DATA_FILE_LIMIT, str(path))
        if str(resolved) not in self.inputs:  # the amplitude check opens a table file first
            self.inputs.append(str(resolved))
        return path

    def passive(
        self, spec: Any, element: Element, name: str, i: int, axis: str, where: tuple[str | int, ...] = ()
    ) -> Element:
        """``element``, if passive or allowed to be active (recorded); else an error at the element."""
        if isinstance(spec, FitSpec):
            return element  # made passive by the fit, on the fit's own grid
        violation = passivity_violation(element)
        if violation is None:
            return element
        if spec.allow_active:
            self.active.append(f"{name}.{axis}")
            return element
        tag = _element_tag(spec)
        head = (*(where or ("mounts", i)), axis)
        loc = head if tag in ("kelvin-voigt", "hysteretic") else (*head, tag)
        raise self.error(
            f"{violation.describe()}; correct it, or write 'allow_active: true' in the element to accept it",
            *loc,
        )

    def nonnegative(self, value: float, what: str, unit: str, *loc: str | int) -> None:
        if value < 0:
            raise self.error(f"{what} must not be negative, got {value:g} {unit}".rstrip(), *loc)
        if what in ("stiffness", "damping"):
            self.rate(value, what, *loc)

    def table_range(self, k: np.ndarray, c: np.ndarray, where: Callable[[str, int], SourceLocation]) -> None:
        for key, values, bound, unit in (
            ("k", k, limits.MAX_STIFFNESS, "N/m"),
            ("c", c, limits.MAX_DAMPING, "N*s/m"),
        ):
            big = np.flatnonzero(np.abs(values) > bound)
            if big.size:
                row = int(big[0])
                raise InputError(
                    f"row {row}: {values[row]:g} {unit} is more than {bound:g} {unit}, outside the physical "
                    "range; check the unit",
                    where(key, row),
                )

    def hydraulic(self, data: HydraulicData, at: tuple[str | int, ...]) -> Hydraulic:
        for key in ("k_r", "m_M", "k_M", "c_M"):
            value = getattr(data, key)
            if not value > 0:
                why = " (an undamped inertia track puts poles on the imaginary axis)" if key == "c_M" else ""
                raise self.error(f"{key} must be positive, got {value:g} (SI){why}", *at, "hydraulic", key)
        self.nonnegative(data.c_r, "c_r", "N s/m", *at, "hydraulic", "c_r")
        for key in ("k_r", "k_M"):
            self.rate(getattr(data, key), "stiffness", *at, "hydraulic", key)
        for key in ("c_r", "c_M"):
            self.rate(getattr(data, key), "damping", *at, "hydraulic", key)
        self.mass(data.m_M, *at, "hydraulic", "m_M")
        return Hydraulic(k_r=data.k_r, c_r=data.c_r, m_M=data.m_M, c_M=data.c_M, k_M=data.k_M)

    def fitted(self, data: FitData, at: tuple[str | int, ...]) -> Element:
        path = self.data_file(data.file, "data file", *at, "fit", "file")
        band = None if data.band is None else (float(data.band[0]), float(data.band[1]))
        try:
            return fitted_element(path, data.model, data.order, data.branches, data.terms, band, data.sheet)
        except InputError as exc:
            where = self.locator.locate((*at, "fit"), skip=_SKIP)
            field = where.field or "fit"
            raise InputError(f"{exc.message} (data of {field})", exc.location) from None
        except NumericalError as exc:
            raise self.error(f"the {data.model} fit failed: {exc}", *at, "fit") from None

    def maxwell(self, data: MaxwellData, at: tuple[str | int, ...]) -> Maxwell:
        self.nonnegative(data.k0, "k0", "N/m", *at, "maxwell", "k0")
        self.rate(data.k0, "stiffness", *at, "maxwell", "k0")
        for i, branch in enumerate(data.branches):
            for key in ("k", "c"):
                value = getattr(branch, key)
                if not value > 0:
                    raise self.error(
                        f"a Maxwell branch needs positive k and c, got {key} = {value:g} (SI)",
                        *at,
                        "maxwell",
                        "branches",
                        i,
                        key,
                    )
                self.rate(value, "stiffness" if key == "k" else "damping", *at, "maxwell", "branches", i, key)
        return Maxwell(k0=data.k0, branches=tuple((b.k, b.c) for b in data.branches))

    def tf(self, data: TfData, at: tuple[str | int, ...]) -> TransferFunction:
        try:
            rational = RationalStiffness(np.array(data.num), np.array(data.den))
        except ValueError as exc:
            raise self.error(str(exc), *at, "tf", "den") from None
        try:
            check_transfer_function(rational)
        except ValueError as exc:
            field = "num" if "numerator" in str(exc) or "static" in str(exc) else "den"
            raise self.error(str(exc), *at, "tf", field) from None
        element = TransferFunction(rational)
        self.within(
            element.reference_stiffness(),
            0.0,
            limits.MAX_STIFFNESS,
            "static stiffness",
            "N/m",
            *at,
            "tf",
            "num",
        )
        return element

    def table(self, data: TableData, at: tuple[str | int, ...]) -> Table:
        if data.file is not None:
            path = self.data_file(data.file, "table file", *at, "table", "file")
            columns = read_table_csv(path, shown=str(path), si=self.si)
            self.table_range(
                columns.k, columns.c, lambda key, row: SourceLocation(columns.path, columns.lines[row], key)
            )
            return Table(
                columns.f_hz, columns.k, columns.c, extrapolate=data.extrapolate, source=columns.path
            )
        assert data.f is not None and data.k is not None and data.c is not None
        f, k, c = (np.array(v, dtype=float) for v in (data.f, data.k, data.c))
        if not (f.size == k.size == c.size):
            raise self.error(
                f"f, k and c have {f.size}, {k.size} and {c.size} entries; give one k and one c per frequency",
                *at,
                "table",
            )
        try:
            check_table(f, k, c)
        except TableRowError as exc:
            raise self.error(f"row {exc.row}: {exc}", *at, "table", exc.column, exc.row) from None
        except ValueError as exc:
            raise self.error(str(exc), *at, "table") from None
        self.table_range(k, c, lambda key, row: self.error("", *at, "table", key, row).location)
        where = self.locator.locate((*at, "table"), skip=_SKIP)
        source = f"{where.prefix()}" if where.file else "inline table"
        return Table(f, k, c, extrapolate=data.extrapolate, source=source)


def _fmt(values: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.6g}" for v in values) + "]"


def _build(
    spec: SystemSpec, locator: Locator, base_dir: Path, file: str | None, *, allow_outside: bool = False
) -> System:
    builder = _Builder(locator, base_dir, file, si=spec.units == "SI", allow_outside=allow_outside)
    bodies, cg = system_bodies(builder, spec)
    measured = measured_receivers(builder, spec, cg)
    receivers, targets = receiver_parts(builder, spec, cg, measured)
    check_connections(builder, spec, bodies, receiver_nodes([*receivers, *measured]))
    mounts = builder.mounts(spec.mounts, cg)
    rods = torque_rods(builder, spec, bodies, cg)
    bodies += [rod.body() for rod in rods]
    mounts += tuple(m for rod in rods for m in rod_mounts(rod))
    excitation = builder.excitation(spec.excitation, excitation_cg(spec, bodies, cg))
    if spec.excitation is not None and spec.excitation.base is not None:
        excitation = Excitation(base=base_motion(builder, spec.excitation, cg))
    bodies, dofs = kept_dofs(builder, spec.dofs, bodies, [rod.name for rod in rods])
    gravity, cases = load_cases(builder, spec, file, tuple(b.name for b in bodies))
    system = System(
        body=bodies[0],
        other_bodies=tuple(bodies[1:]),
        mounts=mounts,
        excitation=excitation,
        name=spec.name,
        source=file,
        dofs=dofs,
        active_elements=tuple(builder.active),
        input_files=tuple(builder.inputs),
        gravity=gravity,
        load_cases=cases,
        torque_rods=tuple(rods),
        receivers=tuple(receivers),
        targets=tuple(targets),
        measured_receivers=tuple(measured),
    )
    from mountlab.assembly._checks import free_motions

    free = free_motions(grounded_at_measured(system))
    if free:
        where = locator.locate(("mounts",), skip=_SKIP)
        raise UnrestrainedError(
            "the mounts leave the body free or nearly free to move: "
            + "; ".join(f"motion {m}" for m in free)
            + ". Give the mounts stiffness in that direction (or add a mount)",
            where,
        )
    return system
