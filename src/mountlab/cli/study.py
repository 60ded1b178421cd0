"""The study command: Monte-Carlo, design of experiments and sensitivities over variants of a system."""

from __future__ import annotations

import re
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


# The command's share of the 10 s within which an unreachable scheduler is an error (interpreter start-up
# and imports take the rest) [s], and the part of it left to distributed's own connect timeout (its
# retries overshoot it by about a second).
SCHEDULER_DEADLINE_S = 8.0
SCHEDULER_MARGIN_S = 1.5
# A scheduler address: tcp://HOST:PORT (or HOST:PORT); other protocols (tls needs a security context,
# ucx its own package) cannot be configured from the command line.
_ADDRESS = re.compile(r"^(?:tcp://)?(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.\-]+):(\d{1,5})$")


def _check_scheduler_address(scheduler: str) -> None:
    from mountlab.errors import InputError, SourceLocation

    match = _ADDRESS.match(scheduler.strip())
    if not match or not 1 <= int(match.group(2)) <= 65535:
        raise InputError(
            f"{scheduler!r} is not a scheduler address; give tcp://HOST:PORT with a port 1 to 65535, "
            "e.g. tcp://127.0.0.1:8786 (tls:// and ucx:// clusters need a security or transport "
            "configuration the command line does not take: use mountlab.study from Python)",
            SourceLocation(field="--scheduler"),
        )


def _check_executor_within(kind: str, workers: int | None, scheduler: str | None, deadline: float) -> None:
    """``check_executor`` (options, the dask extra, the scheduler answers), given up at ``deadline``
    (``time.monotonic()``): a peer that accepts the connection but never answers would otherwise hold
    the command for as long as it keeps the socket open."""
    import threading
    import time

    from mountlab.design._executors import check_executor
    from mountlab.errors import InputError, MountlabError, SourceLocation

    if scheduler is None or kind != "dask":  # nothing to reach (or refused for that)
        check_executor(kind, workers, scheduler)
        return
    _check_scheduler_address(scheduler)
    left = deadline - time.monotonic()
    outcome: list[BaseException | None] = []

    def attempt() -> None:
        try:
            check_executor(kind, workers, scheduler, timeout_s=max(1.0, left - SCHEDULER_MARGIN_S))
            outcome.append(None)
        except BaseException as exc:  # handed to the command's thread below
            outcome.append(exc)

    worker = threading.Thread(target=attempt, name="mountlab-scheduler-check", daemon=True)
    worker.start()
    worker.join(max(0.0, deadline - time.monotonic()))
    if not outcome:
        raise InputError(
            f"the Dask scheduler at {scheduler} did not answer within 10 s (the connection was not "
            "refused, but no scheduler replied); check the address (tcp://HOST:8786) and that the "
            "scheduler runs",
            SourceLocation(field="--scheduler"),
        )
    error = outcome[0]
    if isinstance(error, Exception) and not isinstance(error, MountlabError):
        # distributed's own failure to connect (a TypeError for a transport it cannot set up, ...)
        error = InputError(f"({type(error).__name__})", SourceLocation(field="--scheduler"))
    if isinstance(error, InputError) and error.location.field == "--scheduler":
        cause = re.search(r"\((\w+)\)", error.message)
        raise InputError(
            f"cannot reach the Dask scheduler at {scheduler} within 10 s"
            f"{f' ({cause.group(1)})' if cause else ''}; check the address (tcp://HOST:8786) and that the "
            "scheduler runs",
            SourceLocation(field="--scheduler"),
        ) from None
    if error is not None:
        raise error


@app.command("study")
@_guard
def study_command(
    file: Annotated[Path, typer.Argument(help="Study file (.yaml).", show_default=False)],
    out_dir: Annotated[
        str, typer.Option("--out", help="Folder for the results (one Parquet file per chunk, a manifest).")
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
    import time

    deadline = time.monotonic() + SCHEDULER_DEADLINE_S
    from mountlab.design._sampling import variant_count
    from mountlab.design._study import MAX_CHUNK, prepare, study
    from mountlab.errors import InputError, SourceLocation
    from mountlab.io.study_file import load_study
    from mountlab.io.study_output import ParquetStore

    if not 1 <= chunk <= MAX_CHUNK:  # before the folder is made
        raise InputError(f"--chunk must be 1 to {MAX_CHUNK}, got {chunk}", SourceLocation(field="--chunk"))
    if not out_dir.strip():  # typer would read '' as the current folder
        raise InputError(
            "the folder name is empty; give the folder for the results (--out . for this one)",
            SourceLocation(field="--out"),
        )
    if workers is not None and (executor is ExecutorChoice.serial or scheduler is not None):
        raise InputError(
            "--workers sets the worker processes of --executor processes and of the embedded Dask cluster; "
            + (
                "a --scheduler's cluster has its own workers"
                if scheduler is not None
                else "the serial executor runs in this process"
            )
            + ": leave --workers out",
            SourceLocation(field="--workers"),
        )
    # The options and the scheduler first: an unreachable scheduler is an error within 10 s.
    _check_executor_within(executor.value, workers, scheduler, deadline)
    spec = load_study(file, samples=samples, allow_outside=allow_outside)
    total = variant_count(spec.sampler, spec.parameters)
    prepare(spec)  # requirements against the output columns, before anything is written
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
    except BaseException as exc:
        store.discard()  # failed before its first chunk: no folder that would refuse a corrected rerun
        if isinstance(exc, KeyboardInterrupt) or (isinstance(exc, SystemExit) and exc.code == 143):
            _say_interrupted(store, out_dir)  # Ctrl-C (exit 130) or SIGTERM (143): what is kept
        raise
    finally:
        if progress_bar is not None:
            progress_bar.stop()
    elapsed = time.perf_counter() - start
    data = result.to_dict()
    data["elapsed_s"] = elapsed
    data["out"] = out_dir
    store.write_summary(data)
    if json_out:
        _emit_json(data)
        return
    _print_summary(result, out_dir, elapsed)


def _say_interrupted(store: Any, out_dir: str) -> None:
    """One line on stderr: how many chunks an interrupted study kept, and how to continue it."""
    kept = len(store.completed()) if store.folder.is_dir() else 0
    where = (
        f"{kept:,} of {store.n_chunks:,} chunks are kept in {out_dir}: continue with --resume"
        if kept
        else "no chunk was finished, nothing is kept"
    )
    _console(stderr=True).print(f"interrupted: {where}", markup=False)


def _print_summary(result: Any, out_dir: str, elapsed: float) -> None:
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
