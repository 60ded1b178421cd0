"""``transient --nonlinear --case NAME``: run and report the nonlinear transient."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mountlab.cli._app import _emit_json, _wrote
from mountlab.cli._util import commit_outputs
from mountlab.cli._util import console as _console

__all__ = ["nonlinear_command"]


def nonlinear_command(
    system: Any,
    file: Path,
    case: str | None,
    history: Any,
    rtol: float,
    outputs: tuple[Path | None, Path | None],
    json_out: bool,
) -> None:
    from mountlab.analysis._nonlinear_time import nonlinear_transient
    from mountlab.errors import InputError

    if case is None:
        raise InputError("--nonlinear starts at a load case's equilibrium: give --case NAME")
    csv, plot = outputs
    result = nonlinear_transient(system, case, history, rtol=rtol)
    if csv is not None:
        from mountlab.io._nonlinear_csv import nonlinear_csv_text
        from mountlab.io.results import write_atomic

        write_atomic(csv, nonlinear_csv_text(result))
    if plot is not None:
        from mountlab.plotting import save_figure
        from mountlab.plotting._nonlinear import plot_stops

        axes = plot_stops(result, system)
        figure = axes[0].get_figure(root=True)
        assert figure is not None
        figure.suptitle(f"{system.name or file}: nonlinear transient from load case {case}")
        save_figure(figure, plot)
    commit_outputs()
    if json_out:
        _emit_json(result.to_dict())
        return
    from rich.markup import escape
    from rich.table import Table

    console = _console()
    console.print(
        f"nonlinear transient from load case {result.case}: {result.time_s.size} samples "
        f"{result.time_s[0]:g}-{result.time_s[-1]:g} s, Radau (rtol {rtol:g}), {result.steps} steps, "
        f"{result.evaluations} evaluations",
        markup=False,
    )
    table = Table(title="peak force and deflection per axis; stops: first touch and engaged time")
    for header in ("axis", "peak |F| [N]", "peak |d| [mm]", "stop", "first touch [ms]", "engaged [ms]"):
        table.add_column(escape(header), justify="left" if header in ("axis", "stop") else "right")
    touched = {(s.axis, s.side): s for s in result.stops if s.first_touch_s is not None}
    for m, name in enumerate(result.mount_names):
        for a, axis in enumerate("uvw"):
            label = f"{name}.{axis}"
            hits = [s for (lab, _), s in touched.items() if lab == label]
            stop = ", ".join(s.side for s in hits) or "-"
            first = (
                ", ".join(f"{1e3 * s.first_touch_s:.1f}" for s in hits if s.first_touch_s is not None) or "-"
            )
            engaged = ", ".join(f"{1e3 * s.engaged_s:.1f}" for s in hits) or "-"
            table.add_row(
                escape(label), f"{result.peak_force[m, a]:.4g}", f"{1e3 * result.peak_deflection[m, a]:.4g}",
                stop, first, engaged,
            )  # fmt: skip
    console.print(table)
    _wrote(csv, plot)
