"""Read an optimisation spec file (YAML) into a :class:`~mountlab.model.design_spec.DesignSpec`.

The file names the design variables with their bounds, the constraints and the search::

    method: mechanical            # modes: mechanical | tf | tf-paper | real
    backend: minimize             # minimize (SLSQP) | differential_evolution
    seed: 1                       # differential evolution (0 .. 2**32 - 1)
    maxiter: 60                   # SLSQP iterations / DE generations (at most 10,000)
    popsize: 8                    # DE population per variable (at most 200)
    variables:
      - {mount: "1", kind: orientation, axis: x, bounds: [-45 deg, 45 deg], mirror: "2"}
      - {mount: "1", kind: position, axis: z, bounds: [-120 mm, 0 mm], mirror: "2"}
      - {mount: "3", kind: rate, axis: w, bounds: [0.5, 2.0]}             # factors, or stiffnesses
      - {mount: "1", kind: rate, axis: w, part: rubber, bounds: [300 N/mm, 700 N/mm]}
    bands: {rx: [8 Hz, 14 Hz], z: [7 Hz, 12 Hz]}    # mode identified with each dof
    idle: {rpm: 800, cylinders: 4, margin: 2 Hz}    # f_fire = cylinders/2 * rpm/60
    purity: {rx: 0.95}                              # KE fraction (or "95 %")
    static: {max_deflection: 5 mm, drive_torque: 200 N*m, reverse_torque: 100 N*m, mounts: {"3": 6 mm}}

Quantities are strings with units, as in the system file: a bare number is an error where a dimensional
quantity is expected (zero excepted) unless the file says ``units: SI`` at the top; a bare ``rpm`` is in
rev/min, rate factors and purities are bare numbers.
A rate variable on one axis may give its bounds as stiffnesses: they are divided by the element's reference
(static) stiffness, so they become factors (for ``part: rubber`` on a hydraulic mount, by its k_r).
Every problem is an :class:`~mountlab.errors.InputError` naming the file, line and field.
"""

from __future__ import annotations

import difflib
import math
from pathlib import Path
from typing import Annotated, Any, Literal, get_args

from pydantic import BaseModel, Field, WithJsonSchema

from mountlab._units import FILE_OPT_IN_HINT, QuantityError, parse_quantity, plain_float, short_repr
from mountlab.errors import InputError, SourceLocation
from mountlab.io._files import SYSTEM_FILE_LIMIT, read_input_text
from mountlab.io._locate import LocatedReader, Locator
from mountlab.io._validation import FrozenSpec, first_error, validation_message
from mountlab.io._yaml import parse_document, plain
from mountlab.model.design_spec import (
    VARIABLE_AXES,
    DesignSpec,
    DesignVariable,
    FrequencyBand,
    IdleFiring,
    PurityTarget,
    StaticLimits,
    check_variables,
    search_problem,
)
from mountlab.model.elements import Hydraulic
from mountlab.model.system import AXES, DOF_NAMES, System

# Highest idle speed accepted [rev/min]: far above any engine's idle, low enough to be a real speed.
MAX_IDLE_RPM = 20_000.0

__all__ = ["load_spec", "loads_spec", "parse_vary", "spec_schema"]

# Quantities are taken as given and converted by the builder, which knows which dimension each needs
# (a variable's bounds depend on its kind) and reports the exact field.
Quantity = Annotated[
    Any,
    WithJsonSchema(
        {
            "anyOf": [{"type": "string"}, {"type": "number"}],
            "description": "a quantity with its unit, e.g. '30 deg', '120 mm', '8 Hz'; a bare number is an "
            "error (zero excepted) unless the file says 'units: SI', except rate factors and purities",
        }
    ),
]
Pair = Annotated[list[Quantity], Field(min_length=2, max_length=2)]


_Frozen = FrozenSpec


class VariableSpec(_Frozen):
    mount: str
    kind: Literal["position", "orientation", "rate"]
    axis: Literal["x", "y", "z", "u", "v", "w", "all"]
    bounds: Pair = Field(description="[lower, upper]: lengths, angles, or rate factors / stiffnesses")
    mirror: str | None = Field(default=None, description="mount mirrored in y that follows this one")
    part: Literal["element", "rubber"] = "element"


class IdleSpec(_Frozen):
    rpm: Quantity = Field(description="idle speed; a bare number is rev/min, or e.g. '800 rpm'")
    cylinders: int
    margin: Quantity


class StaticSpec(_Frozen):
    max_deflection: Quantity
    drive_torque: Quantity = 0.0
    reverse_torque: Quantity = 0.0
    mounts: dict[str, Quantity] = Field(default_factory=dict, description="per-mount deflection limits")


class SpecFile(_Frozen):
    """An optimisation spec for ``mountlab optimize``."""

    units: Literal["SI"] | None = Field(
        default=None, description="'SI': bare numbers are SI; omitted: every quantity needs its unit"
    )
    method: Literal["mechanical", "tf", "tf-paper", "real"] = "mechanical"
    backend: Literal["minimize", "differential_evolution"] = "minimize"
    seed: int = 0
    maxiter: int = Field(default=60, ge=1)
    popsize: int = Field(default=8, ge=1)
    variables: Annotated[list[VariableSpec], Field(min_length=1)]
    bands: dict[str, Pair] = Field(default_factory=dict)
    idle: IdleSpec | None = None
    purity: dict[str, Quantity] = Field(default_factory=dict)
    static: StaticSpec | None = None


_MODELS: dict[str, type[BaseModel]] = {
    "variables": VariableSpec,
    "idle": IdleSpec,
    "static": StaticSpec,
}


def spec_schema() -> dict[str, Any]:
    """JSON Schema of the spec file."""
    return SpecFile.model_json_schema()


def load_spec(path: str | Path, system: System | None = None) -> DesignSpec:
    """Read and validate a spec file; with ``system``, mount names and rate stiffnesses are checked too.

    Raises
    ------
    InputError
        With file, line and field of the first problem found.
    """
    shown = str(path)
    text = read_input_text(path, SYSTEM_FILE_LIMIT, shown, what="spec file")
    return loads_spec(text, file=shown, system=system)


def loads_spec(text: str, *, file: str | None = None, system: System | None = None) -> DesignSpec:
    """Build a :class:`DesignSpec` from the text of a spec file (YAML or JSON)."""
    document = parse_document(text, "yaml", file)
    locator = Locator(document, file)
    if not isinstance(document, dict):
        raise InputError(
            "the spec file must hold a mapping with 'variables' (and constraints) at the top level",
            SourceLocation(file=file, line=1),
        )
    spec = _validate(document, locator)
    return _Builder(locator, system, file).build(spec)


def _validate(document: Any, locator: Locator) -> SpecFile:
    from pydantic import ValidationError

    try:
        return SpecFile.model_validate(plain(document))
    except ValidationError as exc:
        error, loc = first_error(exc)
        raise InputError(_message(error, loc), locator.locate(loc)) from None


def _message(error: Any, loc: tuple[Any, ...]) -> str:
    model: type[BaseModel] = SpecFile
    if len(loc) > 1 and str(loc[0]) in _MODELS:
        model = _MODELS[str(loc[0])]
    message = validation_message(error, loc, model.model_fields)
    kind = error["type"]
    if kind in ("too_short", "too_long") and loc and loc[-1] in ("bounds", *DOF_NAMES):
        message += " (give [lower, upper])"
    return message


class _Builder(LocatedReader):
    def __init__(self, locator: Locator, system: System | None, file: str | None) -> None:
        self.si = False
        self.locator = locator
        self.system = system
        self.file = file

    def mount_name(self, name: str, *loc: str | int) -> None:
        if self.system is None:
            return
        names = [m.name for m in self.system.mounts]
        if name not in names:
            close = difflib.get_close_matches(name, names, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            shown = ", ".join(repr(n) for n in names)
            raise self.error(f"no mount named {short_repr(name)}; {hint}the mounts are {shown}", *loc)

    def dof(self, key: str, *loc: str | int) -> str:
        if key not in DOF_NAMES:
            close = difflib.get_close_matches(key, DOF_NAMES, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise self.error(f"unknown dof {key!r}; {hint}use one of {', '.join(DOF_NAMES)}", *loc)
        kept = getattr(self.system, "dofs", DOF_NAMES) if self.system is not None else DOF_NAMES
        if key not in kept:
            raise self.error(f"dof {key!r} is not among the system's kept dofs {list(kept)}", *loc)
        return key

    def variable(self, spec: VariableSpec, i: int) -> DesignVariable:
        at: tuple[str | int, ...] = ("variables", i)
        allowed = VARIABLE_AXES[spec.kind]
        if spec.axis not in allowed:
            raise self.error(f"a {spec.kind} variable needs axis {' | '.join(allowed)}", *at, "axis")
        self.mount_name(spec.mount, *at, "mount")
        if spec.mirror is not None:
            if spec.mirror == spec.mount:
                raise self.error(
                    "a mount cannot mirror itself; name the other mount of the pair", *at, "mirror"
                )
            self.mount_name(spec.mirror, *at, "mirror")
        if spec.part == "rubber" and spec.kind != "rate":
            raise self.error("'part' applies to rate variables only", *at, "part")
        bounds = [self.bound(spec, value, i, j) for j, value in enumerate(spec.bounds)]
        lo, hi = bounds
        if not lo < hi:
            raise self.error(f"bounds must have lower < upper, got [{lo:g}, {hi:g}] (SI)", *at, "bounds")
        if spec.kind == "rate" and not lo > 0:
            raise self.error(f"a rate factor must stay positive, got lower bound {lo:g}", *at, "bounds", 0)
        return DesignVariable(spec.mount, spec.kind, spec.axis, lo, hi, mirror=spec.mirror, part=spec.part)

    def bound(self, spec: VariableSpec, value: Any, i: int, j: int) -> float:
        at = ("variables", i, "bounds", j)
        if spec.kind == "position":
            return self.quantity(value, "length", *at)
        if spec.kind == "orientation":
            return self.quantity(value, "angle", *at)
        try:
            return parse_quantity(value, "dimensionless")
        except QuantityError:
            pass
        try:
            stiffness = parse_quantity(value, "stiffness", si=self.si, hint=FILE_OPT_IN_HINT)
        except QuantityError:
            raise self.error(
                f"a rate bound is a factor such as 0.5 or a stiffness such as '200 N/mm', got {short_repr(value)}",
                *at,
            ) from None
        if spec.axis == "all":
            raise self.error("stiffness bounds need one axis (u, v or w); for 'all' give factors", *at)
        if self.system is None:
            raise self.error("stiffness bounds need the system to convert them to factors; give factors", *at)
        mount = next(m for m in self.system.mounts if m.name == spec.mount)
        element = mount.elements[AXES.index(spec.axis)]
        reference = element.k_r if isinstance(element, Hydraulic) else element.reference_stiffness()
        if not reference > 0:
            raise self.error(f"mount {spec.mount!r} axis {spec.axis} has no stiffness to scale", *at)
        return stiffness / reference

    def search_limits(self, spec: SpecFile) -> None:
        """seed, maxiter and popsize within their bounds, and the run's cost within MAX_EVALUATIONS."""
        problem = search_problem(spec.backend, len(spec.variables), spec.seed, spec.maxiter, spec.popsize)
        if problem is not None:
            raise self.error(problem[1], problem[0])

    def build(self, spec: SpecFile) -> DesignSpec:
        self.si = spec.units == "SI"
        self.search_limits(spec)
        variables = tuple(self.variable(v, i) for i, v in enumerate(spec.variables))
        if self.system is not None:
            for i in range(len(variables)):
                try:
                    check_variables(self.system, variables[: i + 1])
                except InputError as exc:
                    raise self.error(exc.message, "variables", i) from None
        bands = []
        for key, pair in spec.bands.items():
            dof = self.dof(key, "bands", key)
            lo, hi = (self.quantity(v, "frequency", "bands", key, j) for j, v in enumerate(pair))
            if not 0 <= lo < hi:
                raise self.error(f"a band needs 0 <= low < high, got [{lo:g} Hz, {hi:g} Hz]", "bands", key)
            bands.append(FrequencyBand(dof, lo, hi))
        idle = None if spec.idle is None else self.idle(spec.idle)
        purity = []
        for key, value in spec.purity.items():
            dof = self.dof(key, "purity", key)
            minimum = self.quantity(value, "dimensionless", "purity", key)
            if not 0 < minimum < 1:
                raise self.error(
                    f"a purity threshold is a KE fraction in (0, 1) such as 0.95 or '95 %', got {minimum:g}",
                    "purity",
                    key,
                )
            purity.append(PurityTarget(dof, minimum))
        static = None if spec.static is None else self.static(spec.static)
        return DesignSpec(
            variables=variables,
            bands=tuple(bands),
            idle=idle,
            purity=tuple(purity),
            static=static,
            method=spec.method,
            backend=spec.backend,
            seed=spec.seed,
            maxiter=spec.maxiter,
            popsize=spec.popsize,
            source=self.file,
        )

    def idle(self, spec: IdleSpec) -> IdleFiring:
        rpm = self.rpm(spec.rpm)
        if spec.cylinders < 1:
            raise self.error(f"cylinders must be at least 1, got {spec.cylinders}", "idle", "cylinders")
        margin = self.quantity(spec.margin, "frequency", "idle", "margin")
        if not margin > 0:
            raise self.error(f"the margin must be positive, got {margin:g} Hz", "idle", "margin")
        return IdleFiring(rpm=rpm, cylinders=spec.cylinders, margin_hz=margin)

    def rpm(self, value: Any) -> float:
        at = ("idle", "rpm")
        number: float | None = None
        if isinstance(value, int | float) and not isinstance(value, bool):
            number = float(value)
        elif isinstance(value, str):
            number = plain_float(value)  # '8_00' is refused by the quantity reader, not read as 800
            if number is None:
                number = self.quantity(value, "frequency", *at) * 60.0
        if number is None:
            raise self.error(f"expected an idle speed such as 800 or '800 rpm', got {short_repr(value)}", *at)
        if not math.isfinite(number) or not 0 < number <= MAX_IDLE_RPM:
            raise self.error(
                f"the idle speed must be positive and at most {MAX_IDLE_RPM:g} rpm, got {number:g} rpm", *at
            )
        return number

    def static(self, spec: StaticSpec) -> StaticLimits:
        at = "static"
        limit = self.quantity(spec.max_deflection, "length", at, "max_deflection")
        if not limit > 0:
            raise self.error(f"max_deflection must be positive, got {limit:g} m", at, "max_deflection")
        drive = self.quantity(spec.drive_torque, "torque", at, "drive_torque")
        reverse = self.quantity(spec.reverse_torque, "torque", at, "reverse_torque")
        per_mount = []
        for name, value in spec.mounts.items():
            self.mount_name(name, at, "mounts", name)
            v = self.quantity(value, "length", at, "mounts", name)
            if not v > 0:
                raise self.error(f"a deflection limit must be positive, got {v:g} m", at, "mounts", name)
            per_mount.append((name, v))
        return StaticLimits(
            max_deflection=limit, drive_torque=drive, reverse_torque=reverse, per_mount=tuple(per_mount)
        )


_KINDS = get_args(VariableSpec.model_fields["kind"].annotation)


def parse_vary(text: str, system: System | None = None) -> DesignVariable:
    """A design variable from a CLI option ``MOUNT.KIND.AXIS=LOWER,UPPER[,mirror=NAME][,part=rubber]``.

    Examples: ``1.orientation.x=-45 deg,45 deg,mirror=2``, ``1.position.z=-120 mm,0 mm,mirror=2``,
    ``3.rate.w=0.5,2``. A mount name may contain dots (the last two dot-separated words are kind and axis).

    Raises
    ------
    InputError
        Located at the option (field ``--vary``), saying what the right form is.
    """
    form = "MOUNT.KIND.AXIS=LOWER,UPPER[,mirror=NAME][,part=rubber], e.g. '1.orientation.x=-45 deg,45 deg'"
    where = SourceLocation(field="--vary")
    name, sep, rest = text.partition("=")
    parts = name.strip().rsplit(".", 2)
    tokens = [t.strip() for t in rest.split(",")]
    if not sep or len(parts) != 3 or len(tokens) < 2:
        raise InputError(f"cannot read {text!r}; write {form}", where)
    mount, kind, axis = parts
    options: dict[str, Any] = {}
    for token in tokens[2:]:
        key, eq, value = token.partition("=")
        if not eq or key.strip() not in ("mirror", "part"):
            raise InputError(f"unknown option {token!r} in {text!r}; use mirror=NAME or part=rubber", where)
        options[key.strip()] = value.strip()
    if kind not in _KINDS:
        raise InputError(f"unknown kind {kind!r} in {text!r}; use {', '.join(_KINDS)}", where)
    record: dict[str, Any] = {"mount": mount, "kind": kind, "axis": axis, "bounds": tokens[:2], **options}
    document = {"variables": [record]}
    try:
        return _spec_from_document(document, system).variables[0]
    except InputError as exc:
        field = exc.location.field or ""
        detail = field.removeprefix("variables[0]").lstrip(".")
        raise InputError(f"{text!r}: {detail + ': ' if detail else ''}{exc.message}", where) from None


def _spec_from_document(document: dict[str, Any], system: System | None = None) -> DesignSpec:
    """Build a spec from an already parsed mapping (no line numbers in messages)."""
    locator = Locator(document, None)
    return _Builder(locator, system, None).build(_validate(document, locator))
