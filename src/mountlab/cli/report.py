"""The report command: one self-contained HTML page with every analysis of a system file."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from mountlab.cli._app import AllowOutsideOpt, FileArg, ForceOpt, PointOpt, app
from mountlab.cli._util import (
    MAX_FREQUENCIES,
    check_frequency_count,
    check_sample_count,
    commit_outputs,
    note_inputs,
    parse_points,
)
from mountlab.cli._util import console as _console
from mountlab.cli._util import guard as _guard


@app.command("report")
@_guard
def report_command(
    file: FileArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="The HTML page to write.")] = Path(
        "out/report.html"
    ),
    allow_outside: AllowOutsideOpt = False,
    fmin: Annotated[float, typer.Option("--fmin", help="Lowest frequency of the responses [Hz].")] = 0.5,
    fmax: Annotated[float, typer.Option("--fmax", help="Highest frequency of the responses [Hz].")] = 100.0,
    points: Annotated[
        int, typer.Option("--points", help=f"Log-spaced frequencies (at most {MAX_FREQUENCIES}).")
    ] = 400,
    duration: Annotated[float, typer.Option("--duration", help="Length of the impulse response [s].")] = 1.0,
    dt: Annotated[float, typer.Option("--dt", help="Time step of the time responses [s].")] = 1e-3,
    point: PointOpt = None,
    input_csv: Annotated[
        Path | None,
        typer.Option(
            "--input", help="Also show the transient response to this load history (CSV, as for transient)."
        ),
    ] = None,
    study_dir: Annotated[
        Path | None,
        typer.Option(
            "--study",
            help="Also show a finished study: the --out folder of mountlab study (needs the study extra).",
        ),
    ] = None,
    force: ForceOpt = False,
) -> None:
    """Write one self-contained HTML page (works offline) with the system, its modes, static, frequency
    and time responses, load cases, coupling, fitted elements and a study; needs the report extra."""
    try:
        import jinja2  # noqa: F401
        import plotly  # noqa: F401
    except ImportError:
        from mountlab.errors import InputError

        raise InputError(
            "report needs plotly and jinja2; install mountlab with the report extra: pip install 'mountlab[report]'"
        ) from None
    from mountlab.analysis._frf import frequency_grid
    from mountlab.cli.responses import _input_history
    from mountlab.io.study_folder import read_study_folder
    from mountlab.io.system_file import fit_results, load
    from mountlab.report import ReportOptions, build, collect

    check_frequency_count(points)
    frequency_grid(fmin, fmax, points, "log")  # the checks of the frf command, before any work
    check_sample_count(duration, dt)
    body_points = parse_points(point)
    study = None if study_dir is None else read_study_folder(study_dir)  # before any analysis
    system = load(file, allow_outside=allow_outside)
    note_inputs(system)
    history = None if input_csv is None else _input_history(input_csv, system, None, None)
    options = ReportOptions(
        fmin_hz=fmin, fmax_hz=fmax, points=points, duration_s=duration, dt_s=dt, points_on_body=body_points
    )
    inputs = collect(
        system, file=file, options=options, history=history, fits=fit_results(system), study=study
    )
    _warn_missing_cases(inputs)
    point_args = tuple(a for p in point or () for a in ("--point", p))
    argv: tuple[str, ...] = ("mountlab", "report", str(file), "-o", str(output))
    if study_dir is not None:
        argv += ("--study", str(study_dir))
    page = build(
        inputs, argv=argv, point_args=point_args, input_csv=None if input_csv is None else str(input_csv)
    )
    page.write(output)
    commit_outputs()
    size = output.stat().st_size
    _console().print(f"wrote {output} ({size / 1e6:.2f} MB, {len(page.figures)} figures)", markup=False)


def _warn_missing_cases(inputs: Any) -> None:
    """A ``warning:`` line per load case that reached no equilibrium (the page names it only among its notes)."""
    import warnings

    shown = {p.case for p in inputs.operating_points}
    for case in inputs.system.load_cases:
        if case.name in shown:
            continue
        prefix = f"load case {case.name} not shown: "
        reason = next((n[len(prefix) :] for n in inputs.notes if n.startswith(prefix)), "no equilibrium")
        warnings.warn(
            f"load case {case.name!r} has no equilibrium, so the report leaves it out: {reason}",
            UserWarning,
            stacklevel=2,
        )
