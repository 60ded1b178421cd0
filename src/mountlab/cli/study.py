"""The study command: Monte-Carlo, design of experiments and sensitivities over variants of a system."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Any

import typer

from mountlab.cli._app import AllowOutsideOpt, JsonOpt, _emit_json, app
from mountlab.cli._util import console as _console
from mountlab.cli._util import guard as _guard


class ExecutorChoice(str, Enum):
    serial = "serial"
    processes = "processes"
    dask = "dask"


@app.command("study")
@_guard
def study_command(
    file: Annotated[Path, typer.Argument(help="Study file (.yaml).", show_default=False)],
    out_dir: Annotated[
        Path, typer.Option("--out", help="Folder for the results (one Parquet file per chunk, a manifest).")
    ],
    executor: Annotated[
        ExecutorChoice, typer.Option(help="Where chunks run: this process, worker processes, or Dask.")
    ] = ExecutorChoice.serial,
    workers: Annotated[
        int | None, typer.Option(help="Worker processes (processes; the embedded Dask cluster). Default 2.")
    ] = None,
    scheduler: Annotated[
        str | None, typer.Option(help="Address of a running Dask scheduler, e.g. tcp://HOST:8786.")
    ] = None,
    chunk: Annotated[int, typer.Option(help="Variants per chunk (1 to 65536).")] = 4096,
    samples: Annotated[
        int | None, typer.Option(help="Replace the sampler's sample count (e.g. a quick run).")
    ] = None,
    resume: Annotated[
        bool, typer.Option("--resume", help="Keep the chunks an earlier run of this study wrote.")
    ] = False,
    allow_outside: AllowOutsideOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Evaluate the variants of a study file in batches and report statistics, probabilities of meeting
    each requirement and sensitivities."""
    import sys

    from mountlab.design._executors import check_executor
    from mountlab.design._sampling import variant_count
    from mountlab.design._study import MAX_CHUNK, prepare, study
    from mountlab.errors import InputError, SourceLocation
    from mountlab.io.study_file import load_study
    from mountlab.io.study_output import ParquetStore

    if not 1 <= chunk <= MAX_CHUNK:  # before the folder is made
        raise InputError(f"--chunk must be 1 to {MAX_CHUNK}, got {chunk}", SourceLocation(field="--chunk"))
    spec = load_study(file, samples=samples, allow_outside=allow_outside)
    total = variant_count(spec.sampler, spec.parameters)
    prepare(spec)  # requirements against the output columns, before anything is written
    check_executor(executor.value, workers, scheduler)  # and the scheduler answers
    store = ParquetStore(out_dir, spec.identity, total, chunk, resume=resume)
    progress_bar: Any = None
    task: Any = None
    if not json_out and sys.stderr.isatty():
        from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

        progress_bar = Progress(
            TextColumn("study"),
            BarColumn(),
            TextColumn("{task.completed:,}/{task.total:,} variants"),
            TextColumn("{task.fields[rate]}"),
            TimeRemainingColumn(),
            console=_console(stderr=True),
            transient=True,
        )
    import time

    start = time.perf_counter()

    def progress(done: int, n: int) -> None:
        nonlocal task
        if progress_bar is None:
            return
        if task is None:
            task = progress_bar.add_task("study", total=n, rate="")
            progress_bar.start()
        elapsed = max(time.perf_counter() - start, 1e-9)
        progress_bar.update(task, completed=done, rate=f"{done / elapsed:,.0f} designs/s")

    try:
        result = study(
            spec,
            executor=executor.value,
            workers=workers,
            scheduler=scheduler,
            chunk=chunk,
            sink=store,
            progress=progress,
        )
    except BaseException:
        store.discard()  # failed before its first chunk: no folder that would refuse a corrected rerun
        raise
    finally:
        if progress_bar is not None:
            progress_bar.stop()
    elapsed = time.perf_counter() - start
    data = result.to_dict()
    data["elapsed_s"] = elapsed
    data["out"] = str(out_dir)
    store.write_summary(data)
    if json_out:
        _emit_json(data)
        return
    _print_summary(result, out_dir, elapsed)


def _print_summary(result: Any, out_dir: Path, elapsed: float) -> None:
    from rich.markup import escape
    from rich.table import Table

    console = _console()
    summary = result.summary
    console.print(
        f"{summary.n_variants:,} variants, method {result.method}, {result.chunks} chunks "
        f"({result.chunks_skipped} kept from an earlier run), {elapsed:.3g} s",
        markup=False,
    )
    table = Table("output", "mean", "std", "5 %", "50 %", "95 %")
    for s in summary.statistics:
        if s.output.endswith((".mac", ".ke_fraction")) or ".ke_" in s.output:
            continue
        table.add_row(escape(s.output), *(f"{v:.5g}" for v in (s.mean, s.std, s.q05, s.q50, s.q95)))
    console.print(table)
    for r in (*summary.requirements, *([summary.all_requirements] if summary.all_requirements else [])):
        console.print(
            f"P({r.requirement}) = {r.probability:.4f}  (95 % Wilson interval {r.ci_low:.4f}-{r.ci_high:.4f}, "
            f"{r.met:,} of {r.n:,})",
            markup=False,
        )
    if summary.sensitivities:
        kind = (
            "Sobol first-order / total"
            if summary.sensitivity_method == "sobol"
            else "Spearman rank correlation"
        )
        console.print(f"sensitivities ({kind}) of the requirement outputs:", markup=False)
        wanted = {r.output for r in summary.requirements} or {s.output for s in summary.sensitivities}
        for s in summary.sensitivities:
            if s.output in wanted:
                value = f"{s.first:.3f} / {s.total:.3f}" if s.method == "sobol" else f"{s.first:+.3f}"
                console.print(f"  {s.output} <- {s.parameter}: {value}", markup=False)
    for note in summary.notes:
        console.print(f"note: {note}", markup=False)
    console.print(f"wrote {out_dir}", markup=False)
