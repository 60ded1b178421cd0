"""The fit command: measured dynamic stiffness to a causal, passive element."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated

import typer

from mountlab.cli._app import (
    ForceOpt,
    JsonOpt,
    PlotOpt,
    _emit_json,
    app,
)
from mountlab.cli._util import console as _console
from mountlab.cli._util import guard as _guard


class FitModel(str, Enum):
    rational = "rational"
    hydraulic = "hydraulic"
    maxwell = "maxwell"


@app.command()
@_guard
def fit(
    data: Annotated[Path, typer.Argument(help="Measured dynamic stiffness: CSV, Excel (.xlsx) or UFF 58.")],
    model: Annotated[
        FitModel, typer.Option(help="rational (vector fitting), hydraulic (Eq. 3) or maxwell.")
    ] = (FitModel.rational),
    order: Annotated[
        int | None, typer.Option(help="Rational model: number of poles (default: by BIC).")
    ] = None,
    branches: Annotated[
        int | None, typer.Option(help="Maxwell model: number of branches (default: by BIC).")
    ] = None,
    sheet: Annotated[str | None, typer.Option(help="Excel sheet name.")] = None,
    out: Annotated[
        Path | None, typer.Option("--out", help="Write the element (YAML, as under u/v/w).")
    ] = None,
    plot: PlotOpt = None,
    force: ForceOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Fit a causal, stable (and passive) mount model to measured dynamic stiffness."""
    from mountlab.fitting import NonPassiveFitError
    from mountlab.fitting import fit as fit_fn
    from mountlab.io.measured import read_measured

    measured = read_measured(data, sheet=sheet)
    try:
        result = fit_fn(measured, model.value, order=order, branches=branches)
    except NonPassiveFitError as exc:
        if exc.fallback is None:
            raise  # no fit could be made: exit 2
        # Exit 1: the report of the best passive fit on stdout, no files written, one error line.
        if json_out:
            _emit_json({"error": str(exc), "best_passive_fit": exc.fallback.to_dict()})
        else:
            for line in exc.fallback.comments():
                _console().print(f"# {line}", markup=False)
            _console().print(exc.fallback.element_spec(), markup=False)
        _console(stderr=True).print(f"error: {exc}", markup=False)
        raise typer.Exit(1) from None
    if out is not None:
        from mountlab.io.results import write_atomic

        write_atomic(out, result.element_yaml())
    if plot is not None:
        from mountlab.plotting import plot_fit, save_figure

        axes = plot_fit(result)
        figure = axes[0].get_figure(root=True)
        assert figure is not None
        figure.suptitle(f"{data.name}: {result.model} fit")
        save_figure(figure, plot)
    if json_out:
        _emit_json(result.to_dict())
        return
    console = _console()
    for line in result.comments():
        console.print(f"# {line}", markup=False)
    console.print(result.element_spec(), markup=False)
    for target in (out, plot):
        if target is not None:
            console.print(f"wrote {target}", markup=False)
