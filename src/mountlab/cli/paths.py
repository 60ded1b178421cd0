"""The paths command: transfer path analysis of the receiver targets (mount paths ranked in bands)."""

from __future__ import annotations

from enum import Enum
from typing import Annotated, Any

import typer

from mountlab.cli._app import (
    AllowOutsideOpt,
    CsvOpt,
    FileArg,
    ForceOpt,
    JsonOpt,
    PlotOpt,
    Spacing,
    _emit_json,
    app,
)
from mountlab.cli._util import MAX_FREQUENCIES, check_frequency_count, commit_outputs, note_inputs
from mountlab.cli._util import console as _console
from mountlab.cli._util import guard as _guard

# Most --scale and --band options in one call.
MAX_SCALES = 100
MAX_BANDS = 100
# Default grid of a system with only modal receivers.
DEFAULT_FMIN_HZ, DEFAULT_FMAX_HZ, DEFAULT_POINTS = 0.5, 100.0, 400


class ViaChoice(str, Enum):
    auto = "auto"
    fbs = "fbs"
    modal = "modal"


def _parse_scale(texts: list[str]) -> dict[str, float]:
    from mountlab._units import plain_float, underscore_fix
    from mountlab.errors import InputError

    if len(texts) > MAX_SCALES:
        raise InputError(f"--scale is given {len(texts)} times; at most {MAX_SCALES}")
    out: dict[str, float] = {}
    for text in texts:
        label, eq, value = text.partition("=")
        if not eq or not label.strip():
            raise InputError(f"--scale {text!r}: write MOUNT.AXIS=FACTOR, e.g. 'front_left.w=2'")
        factor = plain_float(value)  # a NaN or inf is refused with the factor's bounds (scaled_system)
        if factor is None:
            problem = underscore_fix(value) or f"the factor {value.strip()!r} is not a number"
            raise InputError(f"--scale {text!r}: {problem}; write MOUNT.AXIS=FACTOR, e.g. 'front_left.w=2'")
        if label.strip() in out:
            raise InputError(f"--scale {label.strip()} is given twice")
        out[label.strip()] = factor
    return out


def _parse_bands(texts: list[str]) -> list[tuple[float, float]]:
    from mountlab._units import plain_float
    from mountlab.errors import InputError

    if len(texts) > MAX_BANDS:
        raise InputError(f"--band is given {len(texts)} times; at most {MAX_BANDS}")
    out = []
    for text in texts:
        lo, dash, hi = text.partition("-")
        low, high = plain_float(lo), plain_float(hi)
        pair = (float("nan"), float("nan")) if low is None or high is None else (low, high)
        if not dash or not all(v == v and abs(v) < float("inf") for v in pair) or not 0 <= pair[0] < pair[1]:
            raise InputError(f"--band {text!r}: write LOW-HIGH in Hz with 0 <= LOW < HIGH, e.g. '20-50'")
        out.append(pair)
    return out


def _grid(system: Any, fmin: float | None, fmax: float | None, points: int | None, spacing: Spacing) -> Any:
    """The analysis grid: the measured grid (within --fmin/--fmax) of a measured receiver when --points
    is not given, else --points frequencies from --fmin to --fmax (defaults 0.5-100 Hz, 400)."""
    import numpy as np

    from mountlab.analysis._frf import frequency_grid
    from mountlab.errors import InputError

    measured = getattr(system, "measured_receivers", ())
    if measured and points is None:
        f = measured[0].f_hz
        lo = f[0] if fmin is None else fmin
        hi = f[-1] if fmax is None else fmax
        for r in measured[1:]:
            f = f[np.isin(f, r.f_hz)]
        f = f[(f >= lo) & (f <= hi)]
        if f.size == 0:
            raise InputError(f"no measured frequency lies in {lo:g}-{hi:g} Hz; widen --fmin/--fmax")
        check_frequency_count(int(f.size))
        return np.array(f, dtype=float)
    n = DEFAULT_POINTS if points is None else points
    check_frequency_count(n)
    low = (measured[0].f_hz[0] if measured else DEFAULT_FMIN_HZ) if fmin is None else fmin
    high = (measured[0].f_hz[-1] if measured else DEFAULT_FMAX_HZ) if fmax is None else fmax
    return frequency_grid(low, high, n, spacing.value)


@app.command()
@_guard
def paths(
    file: FileArg,
    target: Annotated[
        list[str] | None,
        typer.Option("--target", help="A target of the file (repeatable; default all)."),
    ] = None,
    fmin: Annotated[float | None, typer.Option("--fmin", help="Lowest frequency [Hz].")] = None,
    fmax: Annotated[float | None, typer.Option("--fmax", help="Highest frequency [Hz].")] = None,
    points: Annotated[
        int | None,
        typer.Option(
            "--points",
            help=f"Number of frequencies (at most {MAX_FREQUENCIES}); default 400 from 0.5 to 100 Hz, or the "
            "measured grid of a measured receiver.",
        ),
    ] = None,
    spacing: Annotated[Spacing, typer.Option("--spacing", help="lin or log spacing.")] = Spacing.lin,
    scale: Annotated[
        list[str] | None,
        typer.Option(
            "--scale", help="What-if: MOUNT.AXIS=FACTOR scales that element, solved again (repeatable)."
        ),
    ] = None,
    band: Annotated[
        list[str] | None,
        typer.Option(
            "--band", help="A band LOW-HIGH [Hz] of the ranking (repeatable; default octave bands)."
        ),
    ] = None,
    top: Annotated[int, typer.Option("--top", help="Paths shown per band (1-100).")] = 5,
    via: Annotated[
        ViaChoice,
        typer.Option(
            help="Coupled solution: fbs (LM-FBS), modal (Method I with the modal coordinates), auto."
        ),
    ] = ViaChoice.auto,
    csv: CsvOpt = None,
    plot: PlotOpt = None,
    allow_outside: AllowOutsideOpt = False,
    force: ForceOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Transfer path analysis: each mount path's contribution to the receiver targets, ranked in bands."""
    from mountlab.analysis._tpa import paths as paths_fn
    from mountlab.errors import InputError
    from mountlab.io.system_file import load

    if not 1 <= top <= 100:
        raise InputError(f"--top is {top}; give 1 to 100")
    if points is not None:
        check_frequency_count(points)
    factors = _parse_scale(scale or [])
    bands = _parse_bands(band or []) or None
    system = load(file, allow_outside=allow_outside)
    note_inputs(system)
    f_hz = _grid(system, fmin, fmax, points, spacing)
    result = paths_fn(system, f_hz, targets=target, scale=factors, via=via.value)
    rankings = {name: result.ranking(name, bands) for name in result.target_names}
    if csv is not None:
        from mountlab.io._paths_csv import paths_csv_text
        from mountlab.io.results import write_atomic

        write_atomic(csv, paths_csv_text(result))
    if plot is not None:
        from mountlab.plotting import save_figure
        from mountlab.plotting.paths import plot_paths

        figure = plot_paths(result, result.target_names[0], bands_hz=bands)
        figure.suptitle(f"{system.name or file}: paths to {result.target_names[0]}")
        save_figure(figure, plot)
    commit_outputs()
    if json_out:
        _emit_json(result.to_dict())
        return
    _print_rankings(result, rankings, top, str(system.name or file))
    from mountlab.cli._app import _wrote

    _wrote(csv, plot)


def _print_rankings(result: Any, rankings: dict[str, Any], top: int, title: str) -> None:
    import numpy as np
    from rich.markup import escape
    from rich.table import Table

    console = _console()
    what = ", ".join(f"{k}={v:g}" for k, v in result.scale) or "as given"
    console.print(
        f"{title}: {len(result.paths)} paths, {result.f_hz.size} frequencies {result.f_hz[0]:g}-"
        f"{result.f_hz[-1]:g} Hz, coupled by {result.via}; elements {what}",
        markup=False,
    )
    gap = np.abs(result.path_sum() - result.total).max(axis=0) / np.maximum(
        np.abs(result.total).max(axis=0), 1e-300
    )
    for t, name in enumerate(result.target_names):
        ranking = rankings[name]
        table = Table(
            title=escape(
                f"{name}: paths ranked by RMS in each band (share: in-phase part of the total's energy)"
            )
        )
        for header in ("band [Hz]", "total RMS [m]", "rank", "path", "RMS [m]", "share [%]"):
            table.add_column(escape(header), justify="left" if header in ("path", "band [Hz]") else "right")
        for b, (lo, hi) in enumerate(ranking.bands_hz):
            for k, j in enumerate(ranking.order[b][:top]):
                table.add_row(
                    f"{lo:.4g}-{hi:.4g}" if k == 0 else "",
                    f"{ranking.total_rms[b]:.4g}" if k == 0 else "",
                    str(k + 1),
                    escape(ranking.paths[j]),
                    f"{ranking.rms[b, j]:.4g}",
                    f"{100 * ranking.share[b, j]:.1f}",
                )
        console.print(table)
        console.print(f"{name}: max |sum of paths - total| / max |total| = {gap[t]:.2e}", markup=False)
