"""``study(spec)``: evaluate every variant of a study in chunks on an executor, then summarise.

The samples are drawn up front (:mod:`mountlab.design._sampling`); chunk ``i`` is the variants
``[i·chunk, (i+1)·chunk)``. Each chunk is assembled and solved as a stack (:mod:`._batched`), its modes
tracked to the nominal modes (:mod:`._tracking`) and returned as columns; a ``sink`` (e.g.
:class:`mountlab.io.study_output.ParquetStore`) stores each chunk as it finishes, and chunks it already
holds are skipped (resume).
"""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Callable, Mapping
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass
from types import MappingProxyType
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
from numpy.typing import NDArray

from mountlab.design._batched import AssemblyPlan, assemble, assembly_plan, solve
from mountlab.design._batched_static import StaticPlan, static_columns, static_output_names, static_plan
from mountlab.design._executors import ExecutorKind, open_executor, release_workers
from mountlab.design._sampling import sample_values
from mountlab.design._statistics import StudySummary, summarize
from mountlab.design._tracking import NominalModes, chunk_columns, needs_adjoint, nominal_modes
from mountlab.errors import InputError, MountlabError, NumericalError, SourceLocation
from mountlab.model.study_spec import FrfPeakOutput, Requirement, StudySpec

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["DEFAULT_CHUNK", "MAX_CHUNK", "ChunkSink", "StudyKernel", "StudyResult", "evaluate_chunk", "study"]

Columns = dict[str, NDArray[Any]]
DEFAULT_CHUNK = 4096
# Largest chunk: the stacked pencils of 65,536 Method III variants take about 0.5 GB.
MAX_CHUNK = 65_536
# Chunks in flight per worker: enough to keep the workers busy, few enough to bound memory.
IN_FLIGHT_PER_WORKER = 4


class ChunkSink(Protocol):
    """Where finished chunks go (``mountlab.io.study_output.ParquetStore`` writes Parquet)."""

    def completed(self) -> set[int]:
        """Indices of the chunks already stored (skipped)."""
        ...

    def write(self, index: int, columns: Columns) -> None:
        """Store chunk ``index``."""
        ...

    def read(self) -> Columns:
        """All stored chunks, concatenated in chunk order."""
        ...


@dataclass(frozen=True, eq=False)
class StudyKernel:
    """Everything a worker needs to evaluate a chunk (sent with each task; picklable)."""

    plan: AssemblyPlan
    nominal: NominalModes
    outputs: tuple[str, ...]
    peaks: tuple[FrfPeakOutput, ...]
    parameter_names: tuple[str, ...]
    static: StaticPlan | None = None

    @property
    def modal(self) -> bool:
        """Whether any output needs the variants' modes (a study of static deflections alone does not)."""
        return bool(set(self.outputs) - {"static"}) or bool(self.peaks)


def evaluate_chunk(kernel: StudyKernel, start: int, values: NDArray[np.float64]) -> Columns:
    """The rows of variants ``start, start + 1, ...`` with parameter values ``values`` (n, n_parameters).

    Raises
    ------
    NumericalError
        A variant whose modes cannot be computed or give non-finite outputs (its index and values named).
    """
    try:
        if kernel.modal:
            stack = assemble(kernel.plan, values)
            solution = solve(kernel.plan, stack, left=needs_adjoint(kernel.outputs, kernel.peaks))
            outputs = chunk_columns(
                kernel.plan, kernel.nominal, stack, solution, outputs=kernel.outputs, peaks=kernel.peaks
            )
        else:
            outputs = {"tracking_ambiguous": np.zeros(values.shape[0], dtype=bool)}
    except NumericalError as exc:
        raise NumericalError(f"variants {start}-{start + values.shape[0] - 1}: {exc}") from None
    if kernel.static is not None:
        outputs.update(static_columns(kernel.static, values, start))  # its errors name the variant
    for name, column in outputs.items():
        if column.dtype.kind == "f" and not np.all(np.isfinite(column)):
            i = int(np.flatnonzero(~np.isfinite(column))[0])
            shown = ", ".join(f"{p}={v:.6g}" for p, v in zip(kernel.parameter_names, values[i], strict=True))
            raise NumericalError(f"variant {start + i} ({shown}): {name} is not finite")
    columns: Columns = {"variant": np.arange(start, start + values.shape[0], dtype=np.int64)}
    for j, name in enumerate(kernel.parameter_names):
        columns[name] = np.ascontiguousarray(values[:, j])
    columns.update(outputs)
    return columns


@dataclass(frozen=True, eq=False)
class StudyResult:
    """A finished study.

    Attributes
    ----------
    columns : mapping of str to ndarray
        The variants' table as numpy columns (read-only view): ``variant``, the parameter columns, the
        output columns, ``tracking_ambiguous``.
    variants : pandas.DataFrame
        The same table as a DataFrame (built, and pandas imported, on first access: the CLI never needs
        it, and importing pandas while the workers run took a 2-core machine's CPU from them).
    summary : StudySummary
    mode_names : tuple of str
        The tracked modes (``mode[NAME]...`` columns).
    parameter_names, output_names : tuple of str
    method : str
    chunks : int
        Number of chunks; ``chunks_skipped`` of them were already stored (resume).
    chunks_skipped : int
    requirements : tuple of Requirement
        The study's requirements (bounds in SI, Hz for frequencies).
    """

    columns: Mapping[str, NDArray[Any]]
    summary: StudySummary
    mode_names: tuple[str, ...]
    parameter_names: tuple[str, ...]
    output_names: tuple[str, ...]
    method: str
    chunks: int
    chunks_skipped: int
    requirements: tuple[Requirement, ...] = ()

    @functools.cached_property
    def variants(self) -> pd.DataFrame:
        import pandas as pd

        return pd.DataFrame(dict(self.columns), copy=False)

    def to_dict(self) -> dict[str, Any]:
        return {
            "method": self.method,
            "modes": list(self.mode_names),
            "parameters": list(self.parameter_names),
            "chunks": self.chunks,
            "chunks_skipped": self.chunks_skipped,
            "summary": self.summary.to_dict(),
            # The requirements' bounds (SI, Hz for frequencies; null for an open side), for reports that
            # shade them on histograms of the stored variants.
            "requirement_bounds": [
                {
                    "requirement": r.text,
                    "output": r.output,
                    "low": r.low if np.isfinite(r.low) else None,
                    "high": r.high if np.isfinite(r.high) else None,
                }
                for r in self.requirements
            ],
        }


def output_names(
    kernel_outputs: tuple[str, ...],
    nominal: NominalModes,
    peaks: tuple[FrfPeakOutput, ...],
    static: StaticPlan | None = None,
) -> tuple[str, ...]:
    """The numeric output columns, in table order."""
    names: list[str] = []
    for mode in nominal.names:
        stem = f"mode[{mode}]"
        if "modes" in kernel_outputs:
            names += [f"{stem}.{q}" for q in ("frequency_hz", "damping_ratio", "ke_fraction", "mac")]
        if "ke_fractions" in kernel_outputs:
            names += [f"{stem}.ke_{d}" for d in ("x", "y", "z", "rx", "ry", "rz")]
    if "roll_purity" in kernel_outputs:
        names.append("roll_purity")
    for p in peaks:
        names += [f"frf_peak[{p.name}].frequency_hz", f"frf_peak[{p.name}].magnitude"]
    if static is not None:
        names += static_output_names(static.system, static.cases)
    return tuple(names)


def prepare(spec: StudySpec) -> tuple[StudyKernel, tuple[str, ...]]:
    """The kernel of a study and its output column names; requirements are checked against the columns."""
    system = spec.system
    from mountlab.analysis._common import refuse_bodies

    refuse_bodies(system, "a study (its batched kernels)")
    if spec.case is not None:
        from mountlab.analysis._operating import operating_point

        # The nominal design's operating point, solved once; every variant is that linearised system with
        # its parameters applied (the variants' own equilibria are not solved again).
        system = operating_point(system, spec.case).system
    plan = assembly_plan(system, spec.method, spec.parameters, spec.reference_frequency_hz)
    nominal = nominal_modes(system, spec.method, spec.reference_frequency_hz)
    outputs = spec.outputs
    if any(r.output.startswith("mode[") for r in spec.requirements) and "modes" not in outputs:
        outputs = ("modes", *outputs)
    if any(r.output == "roll_purity" for r in spec.requirements) and "roll_purity" not in outputs:
        outputs = (*outputs, "roll_purity")
    if "roll_purity" in outputs and spec.method == "tf-paper":
        raise InputError(
            "roll_purity needs the modes' body participation, which a study computes for methods mechanical, "
            "tf and real; use method tf (the same modes as tf-paper)",
            SourceLocation(file=spec.source, field="outputs"),
        )
    static = None
    if "static" in outputs:
        # Every load case's mount deflections, each variant's own equilibrium on the unloaded system.
        cases = tuple(c.name for c in spec.system.load_cases)
        static = static_plan(spec.system, spec.parameters, cases)
    names = output_names(outputs, nominal, spec.frf_peaks, static)
    for req in spec.requirements:
        if req.output not in names:
            import difflib

            close = difflib.get_close_matches(req.output, names, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            modes = ", ".join(nominal.names)
            raise InputError(
                f"no output column {req.output!r}; {hint}the tracked modes are {modes}",
                req.location or SourceLocation(file=spec.source, field="requirements"),
            )
    kernel = StudyKernel(
        plan=plan,
        nominal=nominal,
        outputs=outputs,
        peaks=spec.frf_peaks,
        parameter_names=tuple(p.field for p in spec.parameters),
        static=static,
    )
    return kernel, names


def _result(future: Future[Columns]) -> Columns:
    from concurrent.futures.process import BrokenProcessPool

    try:
        return future.result()
    except BrokenProcessPool:
        raise MountlabError(
            "a worker process stopped abruptly (killed, out of memory, or a script that starts a study "
            'without the `if __name__ == "__main__":` guard that the processes executor needs); the '
            "chunks already written are kept: run again with --resume"
        ) from None


def _preload_statistics(spec: StudySpec) -> None:
    """Import what the end of :func:`study` will import, so it can overlap the workers: SALib for the
    Sobol indices of a Saltelli study. Rank correlations need nothing beyond numpy (the summary's own
    ranks) and the result's DataFrame is built on first access, so other studies import nothing here:
    scipy.stats alone took 3 s of this process's CPU and pandas 0.8 s, which a 2-core machine takes from
    the workers."""
    if spec.sampler.kind == "saltelli":
        with contextlib.suppress(ImportError):
            import SALib.analyze.sobol  # noqa: F401


class _Table:
    """The variants' columns, filled chunk by chunk in place as the chunks arrive (in any order), so
    that no concatenation is left for after the last one."""

    def __init__(self, total: int) -> None:
        self.total = total
        self.columns: Columns = {}
        self.rows = 0

    def put(self, start: int, columns: Columns) -> None:
        if not self.columns:
            self.columns = {name: np.empty(self.total, dtype=c.dtype) for name, c in columns.items()}
        for name, column in columns.items():
            self.columns[name][start : start + column.size] = column
        self.rows += columns["variant"].size


def study(
    spec: StudySpec,
    *,
    executor: ExecutorKind | str = "serial",
    workers: int | None = None,
    scheduler: str | None = None,
    chunk: int = DEFAULT_CHUNK,
    sink: ChunkSink | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> StudyResult:
    """Run a study (see the module docstring).

    Parameters
    ----------
    spec : StudySpec
        From :func:`mountlab.load_study`.
    executor : {"serial", "processes", "dask"}
    workers : int, optional
        Worker processes (default 2); for ``dask`` without ``scheduler``, the workers of the embedded
        ``LocalCluster``.
    scheduler : str, optional
        ``tcp://HOST:8786`` of an existing Dask scheduler.
    chunk : int
        Variants per chunk (1 to ``MAX_CHUNK``).
    sink : ChunkSink, optional
        Stores chunks as they finish (and says which exist already); without one, results stay in memory.
    progress : callable(done, total), optional
        Called with the number of variants done after every chunk.
    """
    if not 1 <= chunk <= MAX_CHUNK:
        raise InputError(f"--chunk must be 1 to {MAX_CHUNK}, got {chunk}", SourceLocation(field="--chunk"))
    kernel, names = prepare(spec)
    skip = sink.completed() if sink is not None else set()
    kept: _Table | None = None
    with contextlib.ExitStack() as scope:
        # A new study: the workers start up (spawn, imports) while this process draws the samples. On
        # resume the executor is opened only if chunks are missing.
        pool = scope.enter_context(open_executor(executor, workers, scheduler)) if not skip else None
        values = sample_values(spec.sampler, spec.parameters)
        total = values.shape[0]
        starts = list(range(0, total, chunk))
        pending = [i for i in range(len(starts)) if i not in skip]
        done_rows = sum(min(chunk, total - starts[i]) for i in skip if i < len(starts))
        if progress is not None:
            progress(done_rows, total)
        if pending:
            if pool is None:
                pool = scope.enter_context(open_executor(executor, workers, scheduler))
            limit = IN_FLIGHT_PER_WORKER * max(1, getattr(pool, "mountlab_workers", workers or 2))
            queue = list(pending)
            running: dict[Future[Columns], int] = {}
            preload = executor != "serial"
            while queue or running:
                while queue and len(running) < limit:
                    i = queue.pop(0)
                    lo = starts[i]
                    running[pool.submit(evaluate_chunk, kernel, lo, values[lo : lo + chunk])] = i
                if preload:
                    # The summary's imports (SALib for Sobol indices) while the workers compute.
                    _preload_statistics(spec)
                    preload = False
                finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
                for future in finished:
                    i = running.pop(future)
                    columns = _result(future)
                    if sink is not None:
                        sink.write(i, columns)
                    if kept is None:
                        kept = _Table(total)
                    kept.put(starts[i], columns)  # the summary reads these, not the files back
                    done_rows += columns["variant"].size
                    if progress is not None:
                        progress(done_rows, total)
            # Every chunk is in: the worker processes exit while the summary is computed (in this scope,
            # whose exit joins them).
            release_workers(pool)
        # A resumed study reads its earlier chunks from the sink; a new one has every chunk in memory already
        # (re-reading 10^6 rows from Parquet and converting them cost several seconds after the last chunk).
        if sink is not None and skip:
            table = sink.read()
            held = table["variant"].size
        elif kept is not None:
            table, held = kept.columns, kept.rows
        else:
            table, held = {}, 0
        if held != total:
            raise NumericalError(f"the study holds {held} variants, expected {total}")
        summary = summarize(
            table,
            kernel.parameter_names,
            names,
            spec.requirements,
            saltelli_base=spec.sampler.samples if spec.sampler.kind == "saltelli" else None,
            seed=spec.sampler.seed,
        )
    return StudyResult(
        columns=MappingProxyType(table),
        summary=summary,
        mode_names=kernel.nominal.names,
        parameter_names=kernel.parameter_names,
        output_names=names,
        method=spec.method,
        chunks=len(starts),
        chunks_skipped=len(skip & set(range(len(starts)))),
        requirements=spec.requirements,
    )
