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
import os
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


# A table of at least this many rows is summarised column by column on up to SUMMARY_THREADS threads.
THREADED_SUMMARY_ROWS = 65_536
SUMMARY_THREADS = 4


def _requirement(name: str, output: str, ok: NDArray[np.bool_]) -> RequirementResult:
    met, n = int(np.count_nonzero(ok)), int(ok.size)
    low, high = wilson_interval(met, n)
    return RequirementResult(name, output, met, n, met / n if n else 0.0, low, high)


def _ranks(
    x: FloatArray,
    order: NDArray[np.intp] | None = None,
    *,
    ascending: FloatArray | None = None,
    positions: FloatArray | None = None,
) -> FloatArray:
    """Average ranks (1-based, ties share the mean of their positions), as ``scipy.stats.rankdata``.

    ``order``, ``ascending``: ``argsort(x)`` and ``x[order]`` if the caller has them; ``positions``:
    ``1, 2, ... n`` (or longer) to share between columns. The order comes from numpy's unstable argsort:
    ties are averaged afterwards, so the order within a tie does not matter, and it is 2-3x faster than
    the stable sort rankdata uses (10^6 values: ~60 ms against ~200 ms). Every array spared counts: on
    this machine a fresh 8 MB array costs far more than its arithmetic (first-touch page faults).
    """
    n = x.size
    ranks = np.empty(n)
    if n == 0:
        return ranks
    if order is None:
        order = np.argsort(x)
    xs = x[order] if ascending is None else ascending
    new_value = np.empty(n, dtype=bool)
    new_value[0] = True
    np.not_equal(xs[1:], xs[:-1], out=new_value[1:])
    if new_value.all():  # no ties
        ranks[order] = np.arange(1.0, n + 1.0) if positions is None else positions[:n]
        return ranks
    starts = np.flatnonzero(new_value)
    bounds = np.append(starts, n)
    mean_rank = (bounds[:-1] + bounds[1:] + 1) / 2.0  # positions start..end-1, 1-based mean
    ranks[order] = mean_rank[np.cumsum(new_value) - 1]
    return ranks


def _statistics(name: str, x: FloatArray, ascending: FloatArray) -> OutputStatistics:
    """Mean, std, quantiles and range of ``x``; ``ascending`` is ``x`` sorted (the quantiles of a sorted
    array are numpy's own, found without another partition)."""
    q05, q50, q95 = (_sorted_quantile(ascending, q) for q in (0.05, 0.5, 0.95))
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


def _sorted_quantile(ascending: FloatArray, q: float) -> float:
    """``numpy.quantile(x, q)`` (its default, linear method) from ``x`` sorted: the order statistics at
    (n − 1) q and their interpolation, with numpy's own lerp; np.quantile would copy and partition the
    column again."""
    position = (ascending.size - 1) * q
    below = min(math.floor(position), ascending.size - 1)
    above = min(below + 1, ascending.size - 1)
    t = position - below
    a, b = float(ascending[below]), float(ascending[above])
    return b - (b - a) * (1.0 - t) if t >= 0.5 else a + (b - a) * t


def _column_summary(
    name: str, x: FloatArray, want_statistics: bool, want_ranks: bool, positions: FloatArray | None = None
) -> tuple[OutputStatistics | None, FloatArray | None]:
    """One column's statistics (``want_statistics``) and standardised average ranks (``want_ranks``;
    None for fewer than 3 values or a constant column, where no correlation is defined)."""
    if x.size == 0:
        return None, None
    order = np.argsort(x) if want_ranks else None
    ascending = x[order] if order is not None else np.sort(x)
    statistics = _statistics(name, x, ascending) if want_statistics else None
    z = None
    if order is not None and x.size >= 3 and ascending[-1] > ascending[0]:
        z = _standardised(_ranks(x, order, ascending=ascending, positions=positions))
    return statistics, z


def _standardised(r: FloatArray) -> FloatArray | None:
    """(r − mean)/‖r − mean‖ in place of ``r``, or None for a constant column (no correlation is defined).

    The summary's reductions avoid BLAS (numpy's own sums and einsum): in a process whose BLAS runs
    several threads, each of these vector products cost ~10 ms of thread hand-over on a loaded machine,
    3x the whole summary of a 131,072-variant study.
    """
    centred = r
    centred -= r.mean()  # in place: r is the caller's fresh ranks
    norm = math.sqrt(float(np.einsum("i,i->", centred, centred)))
    if not norm > 0:
        return None
    centred /= norm
    return centred


def _column(columns: dict[str, NDArray[Any]], name: str, used: NDArray[np.bool_] | None) -> FloatArray:
    """The column over the used rows (``used`` None: all rows, the column itself, read only)."""
    column = np.asarray(columns[name], dtype=float)
    return column if used is None else column[used]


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
    # Each column is sorted once, for its quantiles and (rank correlations) its standardised ranks; the
    # columns are independent, and numpy's sorts release the GIL, so a large table's run on threads.
    targets = [o for o in outputs if not o.endswith(".mac")]
    spearman = saltelli_base is None or saltelli_base < SOBOL_MIN_BASE_SAMPLES
    jobs = [(name, True, spearman and name in targets) for name in outputs]
    if spearman:
        jobs += [(name, False, True) for name in parameters]
    rows = int(used.sum())
    subset = None if rows == n_total else used  # no copies of the columns when every variant counts
    positions = np.arange(1.0, rows + 1.0)  # the ranks without ties, shared by every column

    def run(job: tuple[str, bool, bool]) -> tuple[OutputStatistics | None, FloatArray | None]:
        name, want_statistics, want_ranks = job
        return _column_summary(name, _column(columns, name, subset), want_statistics, want_ranks, positions)

    if rows >= THREADED_SUMMARY_ROWS and len(jobs) > 1:
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(min(len(jobs), os.cpu_count() or 1, SUMMARY_THREADS)) as pool:
            done = list(pool.map(run, jobs))
    else:
        done = [run(job) for job in jobs]
    stats = [st for st, _ in done[: len(outputs)] if st is not None]
    ranked = {job[0]: z for job, (_, z) in zip(jobs, done, strict=True) if job[2]}
    parameter_ranks = dict(zip(parameters, done[len(outputs) :], strict=False))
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
        if not parameter_ranks:  # a Saltelli study with too few blocks: ranked here
            parameter_ranks = {p: run((p, False, True)) for p in parameters}
            ranked = {name: run((name, False, True))[1] for name in targets}
        standardised = [(p, parameter_ranks[p][1]) for p in parameters]
        kept = [(p, z) for p, z in standardised if z is not None]
        z_p = np.stack([z for _, z in kept]) if kept else np.zeros((0, rows))
        for name in targets:
            z_y = ranked.get(name)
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
