"""One pydantic validation error of an input file as the one-line message mountlab prints.

Shared by the system, spec and study file readers; each adds what only its own format needs (the fields
allowed at a place, a hint for vectors or bounds).
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from typing import Annotated, Any, get_args, get_origin

from pydantic import BaseModel, ConfigDict, ValidationInfo, field_validator

from mountlab._units import short_repr, underscore_fix

__all__ = ["FrozenSpec", "first_error", "validation_message"]


def _numeric(annotation: Any) -> bool:
    """True when ``annotation`` (``int``, ``float | None``, ``Annotated[int, ...]``) admits a number."""
    if annotation in (int, float):
        return True
    if get_origin(annotation) is Annotated:
        return _numeric(get_args(annotation)[0])
    return (
        get_origin(annotation) is not None
        and get_origin(annotation) is not list
        and any(_numeric(a) for a in get_args(annotation))
    )


class FrozenSpec(BaseModel):
    """A frozen section of an input file; unknown keys are errors, and a quoted number with a '_' in a
    number field (``order: "1_0"``) is refused: pydantic, like Python's ``int()``, reads it as 10."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    @field_validator("*", mode="before")
    @classmethod
    def _digits_only(cls, value: Any, info: ValidationInfo) -> Any:
        if isinstance(value, str) and info.field_name is not None:
            field = cls.model_fields.get(info.field_name)
            fix = underscore_fix(value) if field is not None and _numeric(field.annotation) else None
            if fix is not None:
                raise ValueError(fix)
        return value


def first_error(exc: Any) -> tuple[Any, tuple[Any, ...]]:
    """The error to report and its location: an unknown key first (it explains a "missing" one, a
    misspelling), else the first."""
    errors = exc.errors(include_url=False)
    error = next((e for e in errors if e["type"] == "extra_forbidden"), errors[0])
    return error, tuple(error["loc"])


def validation_message(error: Any, loc: tuple[Any, ...], allowed: Iterable[str]) -> str:
    """An unknown key (with the closest allowed one), a missing key, or pydantic's message without its
    "Value error, " prefix. ``allowed``: the keys allowed where the error is."""
    kind = error["type"]
    if kind == "extra_forbidden":
        key = str(loc[-1])
        names = sorted(allowed)
        close = difflib.get_close_matches(key, names, n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        return f"unknown key {short_repr(key)}; {hint}allowed here: {', '.join(names)}"
    if kind == "missing":
        return f"missing required key {str(loc[-1])!r}"
    message = str(error["msg"])
    for prefix in ("Value error, ", "Assertion failed, "):
        message = message.removeprefix(prefix)
    return message
