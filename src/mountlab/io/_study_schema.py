"""The schema of the study file (pydantic models; the builder in ``study_file`` checks units and bounds)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, BeforeValidator, Field, WithJsonSchema

from mountlab.io._validation import FrozenSpec

__all__ = ["MODELS", "ParameterSpec", "PeakOutput", "PeakSpec", "RequirementSpec", "SamplerSpec", "StudyFile"]

Quantity = Annotated[
    Any,
    WithJsonSchema(
        {
            "anyOf": [{"type": "string"}, {"type": "number"}],
            "description": "a quantity with its unit, e.g. '3 mm', '18 Hz'; scale factors are bare numbers",
        }
    ),
]
Pair = Annotated[list[Quantity], Field(min_length=2, max_length=2)]


def _whole_number(value: Any) -> Any:
    """Refuse ``true``/``false`` where a count or seed stands (pydantic reads them as 1 and 0)."""
    if isinstance(value, bool):
        raise ValueError(f"a whole number is needed here, not {str(value).lower()}")
    return value


Count = Annotated[int, BeforeValidator(_whole_number)]

_Frozen = FrozenSpec


class SamplerSpec(_Frozen):
    kind: Literal["random", "lhs", "sobol", "halton", "grid", "corners", "saltelli"]
    samples: Count | None = Field(default=None, description="sample count (saltelli: base samples)")
    seed: Count = 0
    levels: Count = Field(default=3, description="grid levels of every parameter without its own (grid only)")


class ParameterSpec(_Frozen):
    field: str
    kind: Literal["scale", "offset"]
    distribution: Literal["uniform", "normal"]
    low: Quantity = None
    high: Quantity = None
    mean: Quantity = None
    sigma: Quantity = None
    levels: Count | None = Field(default=None, description="grid levels of this parameter (grid only)")
    common: bool = False


class PeakSpec(_Frozen):
    dof: str
    band: Pair
    points: Count = 400
    name: str | None = None


class PeakOutput(_Frozen):
    frf_peak: PeakSpec


class RequirementSpec(_Frozen):
    output: str
    within: Pair | None = None
    above: Quantity = None
    below: Quantity = None


def _default_outputs() -> list[Literal["modes", "ke_fractions", "roll_purity", "static"] | PeakOutput]:
    return ["modes"]


class StudyFile(_Frozen):
    """A study for ``mountlab study``."""

    units: Literal["SI"] | None = None
    system: str
    case: str | None = Field(
        default=None,
        description="load case: the variants are taken about the nominal design's operating point in it",
    )
    method: Literal["auto", "real", "mechanical", "tf", "tf-paper", "III", "II", "II-paper"] = "auto"
    reference_frequency: Quantity = 0.0
    sampler: SamplerSpec
    parameters: Annotated[list[ParameterSpec], Field(min_length=1)]
    outputs: list[Literal["modes", "ke_fractions", "roll_purity", "static"] | PeakOutput] = Field(
        default_factory=_default_outputs
    )
    requirements: list[RequirementSpec] = Field(default_factory=list)


MODELS: dict[str, type[BaseModel]] = {
    "sampler": SamplerSpec,
    "parameters": ParameterSpec,
    "requirements": RequirementSpec,
}
