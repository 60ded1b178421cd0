"""The ``sampler:`` block of a study file: its seed and sample count checked, as a
:class:`~mountlab.model.study_spec.Sampler`.

The file's own ``samples`` is checked even when ``--samples`` replaces it, so that a file that would be
refused alone is not run silently with the option's count.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from mountlab.errors import InputError, SourceLocation
from mountlab.io._study_schema import SamplerSpec
from mountlab.model.study_spec import MAX_VARIANTS, Parameter, Sampler

__all__ = ["study_sampler"]

# ``error(message, *loc)``: an InputError at a field of the study file (``_Builder.error``).
ErrorAt = Callable[..., InputError]
# Bytes of results per variant and output column, for the cap's message (60 columns of float64).
BYTES_PER_VARIANT = 60 * 8


def _too_many(total: int) -> str:
    return (
        f"the study would have {total:,} variants, more than the cap of {MAX_VARIANTS:,} "
        f"(about {total * BYTES_PER_VARIANT / 1e9:.3g} GB of results); use fewer samples or levels"
    )


def _check_count(kind: str, count: int, n_param: int, option: bool, error: ErrorAt) -> None:
    """Refuse the file's ``samples`` (or ``--samples``, when ``option``): below 1, not a power of 2 for a
    Sobol sequence, or more variants than the cap."""
    lower = 1 << max(count.bit_length() - 1, 0)
    total = count * (n_param + 2) if kind == "saltelli" else count
    if count < 1:
        problem = f"samples must be at least 1, got {count}"
    elif kind in ("sobol", "saltelli") and count != lower:
        problem = (
            f"a Sobol sequence needs a power of 2 samples for its balance, got {count}; use "
            f"{lower} or {2 * lower}"
        )
    elif total > MAX_VARIANTS:
        problem = _too_many(total)
    else:
        return
    if option:
        raise InputError(problem, SourceLocation(field="--samples"))
    raise error(problem, "sampler", "samples")


def study_sampler(
    spec: SamplerSpec, parameters: list[Parameter], samples: int | None, error: ErrorAt
) -> Sampler:
    """The sampler of ``spec``, its count replaced by ``samples`` (``--samples``) when given.

    Raises
    ------
    InputError
        A seed outside 0 to 2**63 - 1, a missing or invalid sample count (the file's or the option's),
        or more variants than :data:`~mountlab.model.study_spec.MAX_VARIANTS`.
    """
    at = ("sampler",)
    if not 0 <= spec.seed < 2**63:
        raise error(f"seed must be 0 to 2**63 - 1, got {spec.seed}", *at, "seed")
    n_param = len(parameters)
    count = spec.samples if samples is None else samples
    if spec.kind in ("grid", "corners"):
        # Their count follows from the parameters: a sample count would be ignored without a word.
        made = "the product of the levels" if spec.kind == "grid" else "the 2^n corners"
        if samples is not None:
            raise InputError(
                f"--samples does not apply to the {spec.kind} sampler, whose variants are {made}; "
                "leave --samples out"
                + (" or change the levels in the study file" if spec.kind == "grid" else ""),
                SourceLocation(field="--samples"),
            )
        if spec.samples is not None:
            raise error(
                f"the {spec.kind} sampler takes no 'samples': its variants are {made}; remove 'samples'",
                *at,
                "samples",
            )
    if spec.kind == "grid":
        total = math.prod(p.levels for p in parameters)
    elif spec.kind == "corners":
        total = 2**n_param if n_param < 64 else MAX_VARIANTS + 1
    elif count is None:
        raise error(f"the {spec.kind} sampler needs 'samples'", *at)
    else:
        for value, option in ((spec.samples, False), (samples, True)):
            if value is not None:
                _check_count(spec.kind, value, n_param, option, error)
        total = count * (n_param + 2) if spec.kind == "saltelli" else count
    if total > MAX_VARIANTS:
        raise error(_too_many(total), *at)
    return Sampler(kind=spec.kind, samples=int(total if count is None else count), seed=spec.seed)
