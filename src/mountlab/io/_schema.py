"""The system file schema (frozen pydantic models at the file boundary).

Quantities are strings with units (``"280 N/mm"``); a bare number is an error except zero, unless the
file says ``units: SI`` at the top (validation context ``{"si": True}``). Each field is converted to an SI
float by its validator, so that the JSON Schema documents the units and pydantic's error locations point
at the offending field. The models are then turned into :mod:`mountlab.model` objects by ``_build``.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import (
    BaseModel,
    BeforeValidator,
    Discriminator,
    Field,
    Tag,
    ValidationInfo,
    WithJsonSchema,
    model_validator,
)

from mountlab._units import DIMENSIONS, FILE_OPT_IN_HINT, QuantityError, parse_quantity
from mountlab.io._validation import FrozenSpec

__all__ = ["SystemSpec"]


def si_context(info: ValidationInfo) -> bool:
    """True when the document opted in to bare SI numbers (``units: SI``)."""
    context = info.context
    return bool(context.get("si")) if isinstance(context, dict) else False


def _converter(kind: str) -> Any:
    def convert(value: object, info: ValidationInfo) -> float:
        try:
            return parse_quantity(value, kind, si=si_context(info), hint=FILE_OPT_IN_HINT)
        except QuantityError as exc:
            raise ValueError(str(exc)) from None

    return convert


def _quantity(kind: str, description: str) -> Any:
    example = DIMENSIONS[kind][1]
    if kind == "dimensionless":
        text = f"{description}: a bare number, e.g. '{example}' (or a percentage such as '10 %')"
    else:
        text = (
            f"{description}: a {kind} with its unit, e.g. '{example}'; a bare number is an error "
            "(zero excepted) unless the file says 'units: SI' at the top, then it is SI"
        )
    return Annotated[
        float,
        BeforeValidator(_converter(kind)),
        WithJsonSchema({"anyOf": [{"type": "string"}, {"type": "number"}], "description": text}),
    ]


Mass = _quantity("mass", "mass")
Inertia = _quantity("inertia", "moment or product of inertia")
Length = _quantity("length", "length")
Angle = _quantity("angle", "angle")
Stiffness = _quantity("stiffness", "stiffness")
Damping = _quantity("damping", "viscous damping")
Force = _quantity("force", "force")
Torque = _quantity("torque", "torque")
Frequency = _quantity("frequency", "frequency")
Acceleration = _quantity("acceleration", "acceleration")
AngularAcceleration = _quantity("angular_acceleration", "angular acceleration")
Ratio = _quantity("dimensionless", "dimensionless number")

Vector3Length = Annotated[list[Length], Field(min_length=3, max_length=3)]
Vector3Force = Annotated[list[Force], Field(min_length=3, max_length=3)]
Vector3Torque = Annotated[list[Torque], Field(min_length=3, max_length=3)]
Vector3Angle = Annotated[list[Angle], Field(min_length=3, max_length=3)]
Vector3Acceleration = Annotated[list[Acceleration], Field(min_length=3, max_length=3)]
Vector3AngularAcceleration = Annotated[list[AngularAcceleration], Field(min_length=3, max_length=3)]
UnitVector = Annotated[list[Ratio], Field(min_length=3, max_length=3)]


_Frozen = FrozenSpec


class StopSpec(_Frozen):
    """A bump or rebound stop: contact after ``clearance`` of travel, then ``rate`` more."""

    clearance: Length
    rate: Stiffness


class StopsSpec(_Frozen):
    positive: StopSpec | None = Field(default=None, description="the stop met at deflection +clearance")
    negative: StopSpec | None = Field(default=None, description="the stop met at deflection -clearance")


# Most load cases in one file.
MAX_LOAD_CASES = 1000
# Bodies in one system file: 6 dofs each, so 100 bodies are 600 dofs, far beyond a mounting layout.
MAX_BODIES = 100


class CurveSpec(_Frozen):
    """Static force-deflection curve of the axis: a CSV file (deflection, force columns with units), inline
    points, or a rate with stops; it must pass through (0, 0) with deflection and force increasing."""

    file: str | None = None
    points: Annotated[list[tuple[Length, Force]], Field(max_length=10_000)] | None = Field(
        default=None, description="[[deflection, force], ...], e.g. [[-10 mm, -4 kN], [0 mm, 0 N], ...]"
    )
    rate: Stiffness | None = Field(default=None, description="rate between the stops")
    stops: StopsSpec | None = None

    @model_validator(mode="after")
    def _one_form(self) -> CurveSpec:
        given = [key for key in ("file", "points", "rate") if getattr(self, key) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one of 'file: curve.csv', 'points: [[d, f], ...]' and 'rate' (with 'stops')"
            )
        if self.stops is not None and self.rate is None:
            raise ValueError("'stops' belong to the 'rate' form: write 'rate: 120 N/mm' next to them")
        return self


class AmplitudeLawSpec(_Frozen):
    """Amplitude softening of the element: K(jw, a) = K(jw) r(a), r(a) = k_ratio_inf + (1 - k_ratio_inf) /
    (1 + (a/a_c)^2) (Kraus 1984, Payne effect)."""

    model: Literal["payne"] = Field(description="the scaling law; 'payne' (Kraus-type, exponent 2)")
    k_ratio_inf: Ratio = Field(description="K(a -> infinity) / K(0), in (0, 1]")
    a_c: Length = Field(description="amplitude of half the softening, e.g. '0.3 mm'")


class _ElementSpec(_Frozen):
    amplitude: AmplitudeLawSpec | None = Field(
        default=None, description="amplitude dependence: {model: payne, k_ratio_inf: 0.65, a_c: 0.3 mm}"
    )
    reference_amplitude: Length | None = Field(
        default=None,
        description="displacement amplitude that linear analyses use for an amplitude-dependent element "
        "(a table with an amplitude column, or 'amplitude:'); --amplitude overrides it",
    )
    allow_active: bool = Field(
        default=False,
        description="true: accept an element that is not passive (Im K(jw) < 0 somewhere); every analysis "
        "then warns (ActiveElementWarning). false (default): a non-passive element is an error",
    )
    curve: CurveSpec | None = Field(
        default=None, description="static force-deflection curve; omitted: linear with the element's K(0)"
    )
    scale_dynamic: bool = Field(
        default=True,
        description="true (default): at an operating point the element is scaled by k_t(d0)/k_t(0) of the "
        "curve; false: kept as written",
    )


class InertiaSpec(_Frozen):
    """Inertia tensor about the CG in global axes; off-diagonals as they enter M (tensor components)."""

    xx: Inertia
    yy: Inertia
    zz: Inertia
    xy: Inertia = 0.0
    xz: Inertia = 0.0
    yz: Inertia = 0.0


class BodySpec(_Frozen):
    mass: Mass
    inertia: InertiaSpec
    cg: Vector3Length | None = Field(
        default=None, description="CG in the frame of the mount positions; omitted: positions are CG-relative"
    )


class NamedBodySpec(BodySpec):
    """One of several bodies (``bodies:``); ``cg`` in the frame of the mount positions."""

    name: str


# Nodes of one modal receiver, and targets in one file.
MAX_RECEIVER_NODES = 1000
MAX_TARGETS = 1000


class ModalSpec(_Frozen):
    """A flexible receiver from modal data: a CSV of modes and the nodes its columns name."""

    file: str = Field(
        description="CSV, one row per mode: 'frequency [Hz],damping [1],NODE.x [kg^-0.5],NODE.y [kg^-0.5],...' "
        "(mass-normalised translations in global axes)"
    )
    nodes: Annotated[dict[str, Vector3Length], Field(min_length=1, max_length=MAX_RECEIVER_NODES)] = Field(
        description="node positions in the frame of the mount positions, e.g. {fl: [310 mm, -420 mm, 80 mm]}"
    )
    rigid_body: BodySpec | None = Field(
        default=None, description="mass, inertia and cg of the receiver: adds its six rigid-body modes"
    )


class ReceiverBodySpec(_Frozen):
    """A flexible receiver among ``bodies:`` (mounts attach at its nodes: ``connects: [A, NAME.NODE]``)."""

    name: str
    modal: ModalSpec


class FrfSpec(_Frozen):
    """A receiver from measured FRFs (receptances, mobilities or accelerances) between its node dofs."""

    file: str = Field(
        description="CSV 'frequency [Hz],RESPONSE/REFERENCE.re [m/N],RESPONSE/REFERENCE.im [m/N],...' (NODE.AXIS "
        "dofs, global axes; m/N, m/s/N or m/s^2/N) or UFF 58 (.uff, .unv)"
    )
    nodes: Annotated[dict[str, Vector3Length], Field(min_length=1, max_length=MAX_RECEIVER_NODES)] = Field(
        description="node positions in the frame of the mount positions, e.g. {fl: [310 mm, -420 mm, 80 mm]}"
    )
    uff_nodes: (
        Annotated[dict[str, Annotated[int, Field(ge=1, le=99_999_999)]], Field(max_length=MAX_RECEIVER_NODES)]
        | None
    ) = Field(default=None, description="a UFF file's node number of each node, e.g. {fl: 101}")
    reciprocity: Ratio | None = Field(
        default=None, description="tolerance of |H_ij - H_ji| / max |H| over the grid (default 5 %)"
    )


class MeasuredBodySpec(_Frozen):
    """A receiver from measured FRFs among ``bodies:`` (coupled by FBS, Method I only)."""

    name: str
    frf: FrfSpec


def _body_tag(value: Any) -> str:
    if isinstance(value, dict):
        return (
            "modal-receiver" if "modal" in value else "measured-receiver" if "frf" in value else "rigid-body"
        )
    if isinstance(value, MeasuredBodySpec):
        return "measured-receiver"
    return "modal-receiver" if isinstance(value, ReceiverBodySpec) else "rigid-body"


BodyEntry = Annotated[
    Annotated[NamedBodySpec, Tag("rigid-body")]
    | Annotated[ReceiverBodySpec, Tag("modal-receiver")]
    | Annotated[MeasuredBodySpec, Tag("measured-receiver")],
    Discriminator(_body_tag),
]


_Dof = Literal["x", "y", "z", "rx", "ry", "rz"]
# A list (one body) or a mapping per body, told apart by the value's type so that a wrong dof name is
# reported at its entry (dofs.subframe[1]) rather than as the other branch's "should be a valid list".
DofsEntry = Annotated[
    Annotated[list[_Dof], Tag("dof-list")] | Annotated[dict[str, list[_Dof]], Tag("dofs-per-body")],
    Discriminator(lambda value: "dofs-per-body" if isinstance(value, dict) else "dof-list"),
]


class BaseSpec(_Frozen):
    """A harmonic rigid motion of the ground, per unit amplitude: accelerations about a point."""

    acceleration: Vector3Acceleration | None = Field(default=None, description="at the point 'at'")
    angular_acceleration: Vector3AngularAcceleration | None = None
    at: Vector3Length | None = Field(default=None, description="in the frame of the mount positions")


class ExcitationSpec(_Frozen):
    torque: Vector3Torque | None = Field(default=None, description="torque about the CG [N m]")
    force: Vector3Force | None = Field(default=None, description="force [N]")
    point: Vector3Length | None = Field(default=None, description="where the force acts (default: the CG)")
    body: str | None = Field(default=None, description="the loaded body (default: the first body)")
    base: BaseSpec | None = Field(
        default=None, description="a prescribed motion of the ground instead of loads"
    )


class KelvinVoigtSpec(_ElementSpec):
    """Spring and dashpot in parallel: K(s) = k + c s."""

    k: Stiffness
    c: Damping = 0.0


class HystereticSpec(_ElementSpec):
    """K = k (1 + j loss_factor); frequency domain only, not causal."""

    k: Stiffness
    loss_factor: Ratio


class TableData(_Frozen):
    """Measured k(f), c(f): inline lists or a CSV file (relative to the system file)."""

    file: str | None = None
    f: list[Frequency] | None = None
    k: list[Stiffness] | None = None
    c: list[Damping] | None = None
    extrapolate: Literal["error", "hold"] = "error"

    @model_validator(mode="after")
    def _one_source(self) -> TableData:
        inline = [self.f is not None, self.k is not None, self.c is not None]
        if self.file is not None and any(inline):
            raise ValueError("give either 'file' or the inline lists 'f', 'k', 'c', not both")
        if self.file is None and not all(inline):
            raise ValueError("give 'file: data.csv' or all three inline lists 'f', 'k' and 'c'")
        return self


class TableSpec(_ElementSpec):
    table: TableData


class TfData(_Frozen):
    """K(s) = num(s)/den(s), SI coefficients in descending powers of s."""

    num: Annotated[list[Ratio], Field(min_length=1)]
    den: Annotated[list[Ratio], Field(min_length=1)]


class TfSpec(_ElementSpec):
    tf: TfData


class HydraulicData(_Frozen):
    """Analogous mechanical model of a hydraulic mount (Eq. 3, Fig. 3b)."""

    k_r: Stiffness
    c_r: Damping
    m_M: Mass
    c_M: Damping
    k_M: Stiffness


class HydraulicSpec(_ElementSpec):
    hydraulic: HydraulicData


class MaxwellBranch(_Frozen):
    k: Stiffness
    c: Damping


class MaxwellData(_Frozen):
    """Generalised Maxwell chain: K(s) = k0 + Σ k_i c_i s / (k_i + c_i s)."""

    k0: Stiffness
    branches: Annotated[list[MaxwellBranch], Field(min_length=1)]


class MaxwellSpec(_ElementSpec):
    maxwell: MaxwellData


class FitData(_Frozen):
    """Measured data fitted at load time (file relative to the system file; cached by content hash)."""

    file: str
    model: Literal["rational", "hydraulic", "maxwell"] = "rational"
    order: Annotated[int, Field(ge=1, le=20)] | None = None
    branches: Annotated[int, Field(ge=1, le=10)] | None = None
    terms: Literal["de", "d"] = "de"
    band: Annotated[list[Frequency], Field(min_length=2, max_length=2)] | None = Field(
        default=None, description="fit only the data in [f_low, f_high]"
    )
    sheet: str | None = None


class FitSpec(_ElementSpec):
    fit: FitData


def _element_tag(value: Any) -> str:
    if isinstance(value, dict):
        for key in ("table", "tf", "hydraulic", "maxwell", "fit"):
            if key in value:
                return key
        if "loss_factor" in value:
            return "hysteretic"
        return "kelvin-voigt"
    if isinstance(value, BaseModel):
        return {
            KelvinVoigtSpec: "kelvin-voigt",
            HystereticSpec: "hysteretic",
            TableSpec: "table",
            TfSpec: "tf",
            HydraulicSpec: "hydraulic",
            MaxwellSpec: "maxwell",
            FitSpec: "fit",
        }[type(value)]
    return "kelvin-voigt"


ElementSpec = Annotated[
    Annotated[KelvinVoigtSpec, Tag("kelvin-voigt")]
    | Annotated[HystereticSpec, Tag("hysteretic")]
    | Annotated[TableSpec, Tag("table")]
    | Annotated[TfSpec, Tag("tf")]
    | Annotated[HydraulicSpec, Tag("hydraulic")]
    | Annotated[MaxwellSpec, Tag("maxwell")]
    | Annotated[FitSpec, Tag("fit")],
    Discriminator(_element_tag),
]


class AxesSpec(_Frozen):
    """Explicit unit vectors of the mount's local axes in global coordinates (orthonormal, right-handed)."""

    u: UnitVector
    v: UnitVector
    w: UnitVector


class MountSpec(_Frozen):
    name: str
    position: Vector3Length
    orientation: Vector3Angle | None = Field(
        default=None, description="angles about global X, then Y, then Z: R = Rz Ry Rx; columns = u, v, w"
    )
    axes: AxesSpec | None = None
    u: ElementSpec
    v: ElementSpec
    w: ElementSpec
    connects: Annotated[list[str], Field(min_length=2, max_length=2)] | None = Field(
        default=None,
        description="the two bodies joined, [A, B]; B may be 'ground' (default: [first body, ground])",
    )

    @model_validator(mode="after")
    def _one_orientation(self) -> MountSpec:
        if self.orientation is not None and self.axes is not None:
            raise ValueError("give either 'orientation' or 'axes', not both")
        return self


class BushingSpec(_Frozen):
    """A torque rod's bushing: the elements along the rod (u) and across it (v = ẑ × u, w = u × v)."""

    u: ElementSpec
    v: ElementSpec
    w: ElementSpec


class TorqueRodSpec(_Frozen):
    """A light rigid link with a bushing at each end (five coordinates: its spin is free)."""

    name: str
    connects: Annotated[list[str], Field(min_length=2, max_length=2)] = Field(
        description="[A, B]: the first end on A, the second on B (B may be 'ground')"
    )
    ends: Annotated[list[Vector3Length], Field(min_length=2, max_length=2)] = Field(
        description="the two bushing centres, in the frame of the mount positions"
    )
    mass: Mass
    inertia: Inertia | None = Field(default=None, description="about the transverse axes; default m L^2/12")
    bushings: Annotated[list[BushingSpec], Field(min_length=2, max_length=2)]


class LoadCaseSpec(_Frozen):
    """A static load case: dead loads at the CG in global axes."""

    name: str
    force: Vector3Force | None = Field(default=None, description="external force at the CG")
    torque: Vector3Torque | None = Field(default=None, description="external moment about the CG")
    acceleration: Vector3Acceleration | None = Field(
        default=None, description="acceleration of the base (vehicle): adds -m a at the CG"
    )
    gravity: bool | None = Field(
        default=None, description="add the weight; default: true when 'gravity:' is given"
    )
    body: str | None = Field(
        default=None, description="the body that force and torque act on, at its CG (default: the first body)"
    )


class SystemSpec(_Frozen):
    """Rigid bodies on tri-axial mounts: one ``body``, or several ``bodies``."""

    units: Literal["SI"] | None = Field(
        default=None,
        description="'SI': bare numbers are SI values; omitted: every dimensional quantity needs its unit",
    )
    name: str = ""
    dofs: DofsEntry | None = Field(
        default=None,
        description="body dofs kept (default all six), e.g. [y, z, rx] for a plane model; the others are "
        "held; with several bodies a mapping per body, e.g. {powertrain: [y, z, rx], subframe: [z]}",
    )
    body: BodySpec | None = None
    bodies: Annotated[list[BodyEntry], Field(min_length=1, max_length=MAX_BODIES)] | None = Field(
        default=None,
        description="several rigid bodies, each with a name (instead of 'body'); an entry with 'modal' is a "
        "flexible receiver",
    )
    excitation: ExcitationSpec | None = None
    gravity: Vector3Acceleration | None = Field(default=None, description="gravity vector in global axes")
    load_cases: Annotated[list[LoadCaseSpec], Field(max_length=MAX_LOAD_CASES)] | None = None
    mounts: list[MountSpec]
    torque_rods: Annotated[list[TorqueRodSpec], Field(max_length=MAX_BODIES)] | None = None
    targets: Annotated[dict[str, str], Field(max_length=MAX_TARGETS)] | None = Field(
        default=None,
        description="named receiver responses, e.g. {seat_z: vehicle.seat.z} (RECEIVER.NODE.AXIS)",
    )

    @model_validator(mode="after")
    def _one_body_key(self) -> SystemSpec:
        if (self.body is None) == (self.bodies is None):
            raise ValueError(
                "give either 'body' (one rigid body) or 'bodies' (a list of named bodies), "
                + ("not both" if self.body is not None else "one of them is required")
            )
        return self
