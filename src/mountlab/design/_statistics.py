"""Statistics of a study: moments and quantiles, probabilities of meeting requirements, sensitivities.

* mean, standard deviation (ddof = 1), 5/50/95 % quantiles (numpy's default, linear interpolation), min
  and max of every output column, over the variants whose mode tracking is unambiguous;
* for each requirement the fraction of variants that meet it, with a Wilson score interval at 95 %
  (Wilson 1927; it stays inside [0, 1] and keeps its coverage near p = 0 or 1, where the normal
  approximation fails), and the same for meeting all requirements at once;
* sensitivities: Sobol first-order and total indices with 95 % bootstrap intervals (SALib, Saltelli 2010
  and Jansen estimators) when the sampler is ``saltelli`` with at least ``SOBOL_MIN_BASE_SAMPLES`` base
  samples, otherwise Spearman rank correlations between each parameter and each output.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.model.study_spec import Requirement

__all__ = [
    "CONFIDENCE",
    "SOBOL_MIN_BASE_SAMPLES",
    "OutputStatistics",
    "RequirementResult",
    "Sensitivity",
    "StudySummary",
    "summarize",
    "wilson_interval",
]

FloatArray = NDArray[np.float64]

# Confidence level of the requirement intervals and of SALib's bootstrap intervals.
CONFIDENCE = 0.95
_Z = 1.959963984540054  # the standard normal's 97.5 % quantile
# Fewest Saltelli base samples for which Sobol indices are reported (below: rank correlations). With
# N base samples the bootstrap interval of an index is roughly ±1/√N wide: 128 gives about ±0.1.
SOBOL_MIN_BASE_SAMPLES = 128
SOBOL_RESAMPLES = 100


def wilson_interval(met: int, n: int) -> tuple[float, float]:
    """Wilson score interval at ``CONFIDENCE`` for ``met`` successes of ``n`` trials."""
    if n == 0:
        return 0.0, 1.0
    p = met / n
    z2 = _Z * _Z
    denom = 1.0 + z2 / n
    centre = (p + z2 / (2 * n)) / denom
    half = _Z * math.sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n)) / denom
    low = 0.0 if met == 0 else max(0.0, centre - half)
    high = 1.0 if met == n else min(1.0, centre + half)  # exact at the ends (no round-off below p = 1)
    return low, high


@dataclass(frozen=True)
class OutputStatistics:
    """Moments and quantiles of one output column (SI; Hz for frequencies)."""

    output: str
    mean: float
    std: float
    q05: float
    q50: float
    q95: float
    minimum: float
    maximum: float


@dataclass(frozen=True)
class RequirementResult:
    """How many variants meet a requirement, with a Wilson 95 % interval of the probability."""

    requirement: str
    output: str
    met: int
    n: int
    probability: float
    ci_low: float
    ci_high: float


@dataclass(frozen=True)
class Sensitivity:
    """Sensitivity of one output to one parameter.

    ``method`` is ``"sobol"`` (``first``/``total`` indices with their 95 % half-widths ``first_conf``,
    ``total_conf``) or ``"spearman"`` (``first`` holds the rank correlation; the others are NaN-free zeros).
    """

    output: str
    parameter: str
    method: str
    first: float
    total: float = 0.0
    first_conf: float = 0.0
    total_conf: float = 0.0


@dataclass(frozen=True, eq=False)
class StudySummary:
    """Summary of a study (see the module docstring)."""

    n_variants: int
    n_ambiguous: int
    statistics: tuple[OutputStatistics, ...]
    requirements: tuple[RequirementResult, ...]
    all_requirements: RequirementResult | None
    sensitivity_method: str
    sensitivities: tuple[Sensitivity, ...]
    notes: tuple[str, ...] = field(default=())

    def to_dict(self) -> dict[str, Any]:
        return {
            "n_variants": self.n_variants,
            "n_ambiguous": self.n_ambiguous,
            "statistics": {
                s.output: {
                    k: getattr(s, k) for k in ("mean", "std", "q05", "q50", "q95", "minimum", "maximum")
                }
                for s in self.statistics
            },
            "requirements": [_requirement_dict(r) for r in self.requirements],
            "all_requirements": None
            if self.all_requirements is None
            else _requirement_dict(self.all_requirements),
            "confidence": CONFIDENCE,
            "interval": "wilson",
            "sensitivity_method": self.sensitivity_method,
            "sensitivities": [
                {
                    k: getattr(s, k)
                    for k in ("output", "parameter", "first", "total", "first_conf", "total_conf")
                }
                if s.method == "sobol"
                else {"output": s.output, "parameter": s.parameter, "spearman": s.first}
                for s in self.sensitivities
            ],
            "notes": list(self.notes),
        }


def _requirement_dict(r: RequirementResult) -> dict[str, Any]:
    return {
        "requirement": r.requirement,
        "output": r.output,
        "met": r.met,
        "n": r.n,
        "probability": r.probability,
        "ci_low": r.ci_low,
        "ci_high": r.ci_high,
    }


def _requirement(name: str, output: str, ok: NDArray[np.bool_]) -> RequirementResult:
    met, n = int(np.count_nonzero(ok)), int(ok.size)
    low, high = wilson_interval(met, n)
    return RequirementResult(name, output, met, n, met / n if n else 0.0, low, high)


def _ranks(x: FloatArray, order: NDArray[np.intp] | None = None) -> FloatArray:
    """Average ranks (1-based, ties share the mean of their positions), as ``scipy.stats.rankdata``.

    ``order``: ``argsort(x)`` if the caller has it. The order comes from numpy's unstable argsort: ties
    are averaged afterwards, so the order within a tie does not matter, and it is 2-3x faster than the
    stable sort rankdata uses (10^6 values: ~60 ms against ~200 ms), which dominated the summary of a
    million-variant study.
    """
    n = x.size
    ranks = np.empty(n)
    if n == 0:
        return ranks
    if order is None:
        order = np.argsort(x)
    xs = x[order]
    new_value = np.empty(n, dtype=bool)
    new_value[0] = True
    np.not_equal(xs[1:], xs[:-1], out=new_value[1:])
    starts = np.flatnonzero(new_value)
    if starts.size == n:  # no ties
        ranks[order] = np.arange(1.0, n + 1.0)
        return ranks
    bounds = np.append(starts, n)
    mean_rank = (bounds[:-1] + bounds[1:] + 1) / 2.0  # positions start..end-1, 1-based mean
    ranks[order] = mean_rank[np.cumsum(new_value) - 1]
    return ranks


def _statistics(name: str, x: FloatArray, ascending: FloatArray) -> OutputStatistics:
    """Mean, std, quantiles and range of ``x``; ``ascending`` is ``x`` sorted (the quantiles of a sorted
    array are numpy's own, found without another partition)."""
    q05, q50, q95 = np.quantile(ascending, [0.05, 0.5, 0.95])
    return OutputStatistics(
        name,
        float(x.mean()),
        float(x.std(ddof=1)) if x.size > 1 else 0.0,
        float(q05),
        float(q50),
        float(q95),
        float(ascending[0]),
        float(ascending[-1]),
    )


def _standardised(r: FloatArray) -> FloatArray | None:
    """(r − mean)/‖r − mean‖, or None for a constant column (no correlation is defined).

    The summary's reductions avoid BLAS (numpy's own sums and einsum): in a process whose BLAS runs
    several threads, each of these vector products cost ~10 ms of thread hand-over on a loaded machine,
    3x the whole summary of a 131,072-variant study.
    """
    centred = r - r.mean()
    norm = math.sqrt(float(np.einsum("i,i->", centred, centred)))
    return centred / norm if norm > 0 else None


def _column(columns: dict[str, NDArray[Any]], name: str, used: NDArray[np.bool_]) -> FloatArray:
    return np.asarray(columns[name], dtype=float)[used]


def summarize(
    columns: dict[str, NDArray[Any]],
    parameters: tuple[str, ...],
    outputs: tuple[str, ...],
    requirements: tuple[Requirement, ...],
    *,
    saltelli_base: int | None,
    seed: int = 0,
) -> StudySummary:
    """Statistics of the output columns ``outputs`` over the unambiguous variants.

    ``saltelli_base``: the base sample count when the rows are in Saltelli's order (then Sobol indices are
    computed on the base blocks whose variants are all unambiguous), else None.
    """
    ambiguous = np.asarray(columns["tracking_ambiguous"], dtype=bool)
    n_total = ambiguous.size
    used = ~ambiguous
    notes: list[str] = []
    if np.any(ambiguous):
        notes.append(
            f"{int(ambiguous.sum())} of {n_total} variants have ambiguous mode tracking and are left out of "
            "the statistics (see the tracking_ambiguous and mode[...].mac columns)"
        )
    # Each output column is sorted once: its quantiles and, for the rank correlations, its ranks.
    targets = [o for o in outputs if not o.endswith(".mac")]
    spearman = saltelli_base is None or saltelli_base < SOBOL_MIN_BASE_SAMPLES
    orders: dict[str, NDArray[np.intp]] = {}
    stats = []
    for name in outputs:
        x = _column(columns, name, used)
        if x.size == 0:
            continue
        if spearman and name in targets:
            orders[name] = np.argsort(x)
            ascending = x[orders[name]]
        else:
            ascending = np.sort(x)
        stats.append(_statistics(name, x, ascending))
    results = []
    every = np.ones(int(used.sum()), dtype=bool)
    for req in requirements:
        x = np.asarray(columns[req.output], dtype=float)[used]
        ok = (x >= req.low) & (x <= req.high)
        every &= ok
        results.append(_requirement(req.text, req.output, ok))
    combined = _requirement("all requirements", "", every) if requirements else None
    method = "spearman"
    sens: list[Sensitivity] = []
    d = len(parameters)
    if saltelli_base is not None and saltelli_base >= SOBOL_MIN_BASE_SAMPLES:
        blocks = np.asarray(used.reshape(saltelli_base, d + 2).all(axis=1), dtype=bool)
        if int(blocks.sum()) >= SOBOL_MIN_BASE_SAMPLES:
            method = "sobol"
            sens = _sobol(columns, parameters, targets, blocks, seed)
        else:
            notes.append("too few unambiguous Saltelli blocks for Sobol indices: rank correlations instead")
    elif saltelli_base is not None:
        notes.append(
            f"Sobol indices need at least {SOBOL_MIN_BASE_SAMPLES} Saltelli base samples (got {saltelli_base}): "
            "rank correlations instead"
        )
    if method == "spearman":
        # Spearman's rho = Pearson's correlation of the ranks: standardise each rank column once, then one
        # product per output gives its correlation with every parameter.
        standardised = [(p, _standardised(_ranks(_column(columns, p, used)))) for p in parameters]
        kept = [(p, z) for p, z in standardised if z is not None]
        z_p = np.stack([z for _, z in kept]) if kept else np.zeros((0, int(used.sum())))
        for name in targets:
            y = _column(columns, name, used)
            if y.size < 3 or np.ptp(y) == 0:
                continue
            z_y = _standardised(_ranks(y, orders.get(name)))
            if z_y is None:
                continue
            rho = np.clip(np.einsum("pn,n->p", z_p, z_y), -1.0, 1.0)
            sens.extend(
                Sensitivity(name, p, "spearman", float(r)) for (p, _), r in zip(kept, rho, strict=True)
            )
    return StudySummary(
        n_variants=n_total,
        n_ambiguous=int(ambiguous.sum()),
        statistics=tuple(stats),
        requirements=tuple(results),
        all_requirements=combined,
        sensitivity_method=method,
        sensitivities=tuple(sens),
        notes=tuple(notes),
    )


def _sobol(
    columns: dict[str, NDArray[Any]],
    parameters: tuple[str, ...],
    targets: list[str],
    blocks: NDArray[np.bool_],
    seed: int,
) -> list[Sensitivity]:
    from SALib.analyze import sobol

    d = len(parameters)
    problem = {"num_vars": d, "names": list(parameters), "bounds": [[0.0, 1.0]] * d}
    out = []
    for name in targets:
        y = np.asarray(columns[name], dtype=float).reshape(-1, d + 2)[blocks]
        if np.ptp(y) == 0:
            continue
        si = sobol.analyze(
            problem,
            y.reshape(-1),
            calc_second_order=False,
            num_resamples=SOBOL_RESAMPLES,
            conf_level=CONFIDENCE,
            print_to_console=False,
            seed=seed,
        )
        for i, p in enumerate(parameters):
            out.append(
                Sensitivity(
                    name,
                    p,
                    "sobol",
                    float(si["S1"][i]),
                    float(si["ST"][i]),
                    float(si["S1_conf"][i]),
                    float(si["ST_conf"][i]),
                )
            )
    return out
