"""Command-line interface: a thin layer over the Python API.

Heavy imports (numpy, scipy, pint, matplotlib) happen inside the commands, so ``mountlab --help`` is
fast. Every :class:`~mountlab.errors.MountlabError` becomes one ``error: ...`` line and exit code 2.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import Annotated, Any

import typer

from mountlab._cliutil import (
    EXIT_INPUT,
    MAX_FREQUENCIES,
    MAX_TIME_SAMPLES,
    MountlabTyper,
    check_frequency_count,
    check_sample_count,
    check_sample_total,
    commit_outputs,
    note_inputs,
    parse_numbers,
    parse_points,
)
from mountlab._cliutil import console as _console
from mountlab._cliutil import guard as _guard

__all__ = ["EXIT_INPUT", "app", "main"]

app = MountlabTyper(
    name="mountlab",
    help="Rigid-body mounting systems with frequency-dependent mounts: modes, coupling, responses.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _emit_json(data: Any) -> None:
    sys.stdout.write(json.dumps(data, indent=2, allow_nan=False) + "\n")


FileArg = Annotated[Path, typer.Argument(help="System file (.yaml, .json or .toml).", show_default=False)]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print only JSON (SI units, fractions 0..1).")]
AllowOutsideOpt = Annotated[
    bool,
    typer.Option(
        "--allow-outside",
        help="Let the system file name data files (tables, fits) outside its own folder tree.",
    ),
]


class Spacing(str, Enum):
    lin = "lin"
    log = "log"


class ModesMethodChoice(str, Enum):
    auto = "auto"
    real = "real"
    mechanical = "mechanical"
    tf = "tf"
    tf_paper = "tf-paper"
    III = "III"
    II = "II"
    II_paper = "II-paper"


class PlotUnits(str, Enum):
    si = "si"
    mm = "mm"


class FrfMethodChoice(str, Enum):
    direct = "direct"
    mechanical = "mechanical"
    tf = "tf"
    tf_paper = "tf-paper"
    I = "I"
    II = "II"
    II_paper = "II-paper"
    III = "III"


@app.command()
@_guard
def validate(file: FileArg, json_out: JsonOpt = False, allow_outside: AllowOutsideOpt = False) -> None:
    """Check a system file: units, ranges, restraint. Exit code 2 on the first problem."""
    from mountlab.io.system_file import load

    system = load(file, allow_outside=allow_outside)
    noncausal = [f"{m.name}.{a}" for m, a, e in system.elements() if not e.causal]
    if json_out:
        _emit_json(
            {
                "valid": True,
                "name": system.name,
                "mounts": len(system.mounts),
                "non_causal_elements": noncausal,
            }
        )
        return
    console = _console()
    console.print(f"{file}: valid, {len(system.mounts)} mounts", markup=False)
    for mount, axis, element in system.elements():
        console.print(f"  {mount.name}.{axis}: {element.describe()}", markup=False)
    if noncausal:
        console.print(
            "note: frequency domain only (not causal): " + ", ".join(noncausal),
            markup=False,
        )


@app.command("schema")
def schema_command() -> None:
    """Print the JSON Schema of the system file."""
    from mountlab.io.system_file import schema

    _emit_json(schema())


@app.command()
@_guard
def modes(
    file: FileArg,
    allow_outside: AllowOutsideOpt = False,
    method: Annotated[
        ModesMethodChoice,
        typer.Option(
            help="real (undamped), mechanical (III), tf (II), tf-paper (II in the paper's form); "
            "auto: the richest method every element supports."
        ),
    ] = ModesMethodChoice.auto,
    adjoint: Annotated[
        bool, typer.Option("--adjoint", help="Show KE fractions of the adjoint vectors.")
    ] = False,
    reference_frequency: Annotated[
        float, typer.Option("--reference-frequency", help="Frequency [Hz] for mount stiffness (real modes).")
    ] = 0.0,
    json_out: JsonOpt = False,
) -> None:
    """Natural frequencies, damping ratios and kinetic-energy fractions of each mode."""
    from mountlab.analysis._modes import modes as modes_fn
    from mountlab.analysis._real import RealModes
    from mountlab.errors import InputError
    from mountlab.io.system_file import load

    if reference_frequency < 0:
        raise InputError(f"--reference-frequency is {reference_frequency:g} Hz; give a frequency >= 0 Hz")
    system = load(file, allow_outside=allow_outside)
    result = modes_fn(system, method.value, reference_frequency_hz=reference_frequency)
    if json_out:
        _emit_json(result.to_dict())
        return
    from rich.table import Table

    from mountlab.model.system import DOF_NAMES

    if isinstance(result, RealModes):
        title = f"{system.name or file}: real modes (mount stiffness at {reference_frequency:g} Hz)"
        fractions = result.ke_fractions
        kinds = ("body",) * len(result.dominant)
    else:
        which = "adjoint" if adjoint else "right"
        title = f"{system.name or file}: complex modes, method {result.method}, KE from {which} vectors"
        fractions = result.ke_fractions_adjoint if adjoint else result.ke_fractions
        # A growing mode (ζ < 0) says so in its kind cell: "body, unstable".
        kinds = tuple(
            k + (", unstable" if u else "") for k, u in zip(result.kinds, result.unstable, strict=True)
        )
    from rich.markup import escape

    table = Table(title=escape(title))
    for header in ("mode", "f [Hz]", "zeta [%]", "kind", "dominant"):
        table.add_column(escape(header), justify="left" if header in ("kind", "dominant") else "right")
    for name in DOF_NAMES:
        table.add_column(f"KE {name} %", justify="right")
    for r, f in enumerate(result.natural_frequencies_hz):
        table.add_row(
            str(r + 1),
            f"{f:.3f}",
            f"{100 * result.damping_ratios[r]:.2f}",
            kinds[r],
            result.dominant[r],
            *(f"{100 * v:.1f}" for v in fractions[r]),
        )
    console = _console()
    console.print(table)
    if not isinstance(result, RealModes):
        console.print(
            f"residuals: right {result.residual_right:.1e}, adjoint {result.residual_left:.1e}, "
            f"biorthonormality {result.biorthonormality:.1e}",
            markup=False,
        )


STANDARD_GRAVITY = 9.80665  # [m/s²], the conventional value (CGPM 1901)


def with_gravity(system: Any) -> Any:
    """A copy of ``system`` whose excitation also carries the body weight m g along -z at the CG."""
    import dataclasses

    import numpy as np

    from mountlab.model.system import Excitation

    load = system.excitation.generalized + np.array([0.0, 0.0, -system.body.mass * STANDARD_GRAVITY, 0, 0, 0])
    excitation = Excitation(torque=load[3:], force=load[:3], point=np.zeros(3))
    return dataclasses.replace(system, excitation=excitation)


@app.command()
@_guard
def static(
    file: FileArg,
    allow_outside: AllowOutsideOpt = False,
    gravity: Annotated[
        bool,
        typer.Option(
            "--gravity",
            help="Add the body weight, m g [N] with g = 9.80665 m/s², along -z of the file at the CG.",
        ),
    ] = False,
    json_out: JsonOpt = False,
) -> None:
    """Static deflection of the body and of each mount under the file's excitation (and, with --gravity,
    the body weight)."""
    from mountlab.analysis._static import static as static_fn
    from mountlab.io.system_file import load

    system = load(file, allow_outside=allow_outside)
    result = static_fn(with_gravity(system) if gravity else system)
    if json_out:
        _emit_json(result.to_dict())
        return
    from rich.markup import escape
    from rich.table import Table

    from mountlab.model.system import DOF_NAMES

    console = _console()
    body = Table(title="static body displacement at the CG")
    for name in DOF_NAMES:
        body.add_column(escape(f"{name} [{'mm' if name in 'xyz' else 'mrad'}]"), justify="right")
    body.add_row(*(f"{1e3 * v:.4g}" for v in result.displacement))
    console.print(body)
    mounts = Table(title="mount deflection and force along local u, v, w")
    mounts.add_column("mount")
    for axis in "uvw":
        mounts.add_column(escape(f"d_{axis} [mm]"), justify="right")
    for axis in "uvw":
        mounts.add_column(escape(f"F_{axis} [N]"), justify="right")
    for i, name in enumerate(result.mount_names):
        mounts.add_row(
            name, *(f"{1e3 * v:.4g}" for v in result.deflection[i]), *(f"{v:.4g}" for v in result.force[i])
        )
    console.print(mounts)


CsvOpt = Annotated[
    Path | None, typer.Option("--csv", help="Write the response to this CSV file (headers carry units).")
]
PlotOpt = Annotated[Path | None, typer.Option("--plot", help="Write a plot (PNG, PDF, SVG).")]
ForceOpt = Annotated[
    bool, typer.Option("--force", help="Write through a symbolic link (replaces the file it points to).")
]
ForcesOpt = Annotated[
    bool,
    typer.Option(
        "--forces", help="Also export the force each mount transmits to the base, global x, y, z [N]."
    ),
]
PointOpt = Annotated[
    list[str] | None,
    typer.Option(
        "--point",
        help="Also export a body point's displacement [m]: NAME=X,Y,Z relative to the CG, with units, "
        "e.g. 'front=400 mm,0 mm,300 mm'. Repeatable.",
    ),
]


def _excitation_unit(system: Any) -> str | None:
    """The unit of a unit excitation ("N·m" for a unit torque, "N" for a unit force), else None."""
    import numpy as np

    excitation = system.excitation
    torque, force = np.linalg.norm(excitation.torque), np.linalg.norm(excitation.force)
    if force == 0 and np.isclose(torque, 1.0, rtol=1e-12):
        return "N·m"
    if torque == 0 and np.isclose(force, 1.0, rtol=1e-12):
        return "N"
    return None


def _export_json(result: Any, data: dict[str, Any], forces: bool, points: bool, complex_values: bool) -> None:
    def series(values: Any) -> Any:
        if complex_values:
            return {"re": values.real.tolist(), "im": values.imag.tolist()}
        return values.tolist()

    if points:
        displacement = result.point_displacement
        data["points"] = {
            name: {axis: series(displacement[:, p, a]) for a, axis in enumerate("xyz")}
            for p, name in enumerate(result.point_names)
        }
    if forces:
        force = result.mount_force
        data["mount_force"] = {
            name: {axis: series(force[:, m, a]) for a, axis in enumerate("xyz")}
            for m, name in enumerate(result.mount_names)
        }
    _emit_json(data)


def _wrote(*targets: Path | None) -> None:
    console = _console()
    for target in targets:
        if target is not None:
            console.print(f"wrote {target}", markup=False)


@app.command()
@_guard
def frf(
    file: FileArg,
    allow_outside: AllowOutsideOpt = False,
    fmin: Annotated[float, typer.Option("--fmin", help="Lowest frequency [Hz].")] = 0.5,
    fmax: Annotated[float, typer.Option("--fmax", help="Highest frequency [Hz].")] = 100.0,
    points: Annotated[
        int, typer.Option("--points", help=f"Number of frequencies (at most {MAX_FREQUENCIES}).")
    ] = 400,
    spacing: Annotated[Spacing, typer.Option("--spacing", help="lin or log spacing.")] = Spacing.lin,
    method: Annotated[FrfMethodChoice, typer.Option(help="Response method.")] = FrfMethodChoice.direct,
    forces: ForcesOpt = False,
    point: PointOpt = None,
    csv: CsvOpt = None,
    plot: PlotOpt = None,
    force: ForceOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Frequency response of the CG to the file's excitation (direct inversion or modal superposition)."""
    from mountlab.analysis._frf import frequency_grid
    from mountlab.analysis._frf import frf as frf_fn
    from mountlab.io.system_file import load
    from mountlab.model.system import DOF_NAMES

    check_frequency_count(points)
    f_hz = frequency_grid(fmin, fmax, points, spacing.value)
    body_points = parse_points(point)
    system = load(file, allow_outside=allow_outside)
    note_inputs(system)
    result = frf_fn(system, f_hz, method.value, points=body_points)
    if csv is not None:
        from mountlab.io.results import frf_csv_text, write_atomic

        write_atomic(csv, frf_csv_text(result, forces=forces, points=body_points is not None))
    if plot is not None:
        from mountlab.plotting import plot_frf, save_figure

        axes = plot_frf(result, excitation_unit=_excitation_unit(system))
        figure = axes[0].get_figure(root=True)
        assert figure is not None
        figure.suptitle(f"{system.name or file}: response to the file's excitation")
        save_figure(figure, plot)
    commit_outputs()
    if json_out:
        data = {"method": result.method, "frequency_hz": result.f_hz.tolist()}
        data["response"] = {
            name: {"re": result.response[:, i].real.tolist(), "im": result.response[:, i].imag.tolist()}
            for i, name in enumerate(DOF_NAMES)
        }
        _export_json(result, data, forces, body_points is not None, complex_values=True)
        return
    import numpy as np

    console = _console()
    peaks = [
        f"{name}: {result.f_hz[int(np.argmax(np.abs(result.response[:, i])))]:.2f} Hz"
        for i, name in enumerate(DOF_NAMES)
    ]
    console.print(
        f"{len(result.f_hz)} frequencies {f_hz[0]:g}-{f_hz[-1]:g} Hz, method {result.method}", markup=False
    )
    console.print("peak of |response| per dof: " + ", ".join(peaks), markup=False)
    _wrote(csv, plot)


class TimeMethodChoice(str, Enum):
    """Time-domain methods only: Method I (direct) has no time-domain form and is not offered."""

    auto = "auto"
    mechanical = "mechanical"
    tf = "tf"
    tf_paper = "tf-paper"
    III = "III"
    II = "II"
    II_paper = "II-paper"


class Generator(str, Enum):
    step = "step"
    ramp = "ramp"
    harmonic = "harmonic"
    firing = "firing"
    sweep = "sweep"


TimeMethodOpt = Annotated[
    TimeMethodChoice,
    typer.Option(
        help="mechanical (III), tf (II) or tf-paper; auto: III if every element has a model, else II."
    ),
]
UnitsOpt = Annotated[
    PlotUnits, typer.Option("--plot-units", help="Plot lengths and angles in m and rad, or mm and mrad.")
]


def _time_outputs(
    result: Any,
    system: Any,
    file: Path,
    outputs: tuple[Path | None, Path | None],
    exports: tuple[bool, bool],
    plot_units: PlotUnits,
    json_out: bool,
) -> None:
    from mountlab.model.system import DOF_NAMES

    csv, plot = outputs
    forces, points = exports
    if csv is not None:
        from mountlab.io.results import time_csv_text, write_atomic

        write_atomic(csv, time_csv_text(result, forces=forces, points=points))
    if plot is not None:
        from mountlab.plotting import plot_time_response, save_figure

        axes = plot_time_response(result, length_unit="mm" if plot_units is PlotUnits.mm else "m")
        figure = axes[0].get_figure(root=True)
        assert figure is not None
        figure.suptitle(f"{system.name or file}: {result.kind} response, method {result.method}")
        save_figure(figure, plot)
    commit_outputs()
    if json_out:
        data = {
            "method": result.method,
            "time_s": result.time_s.tolist(),
            "response": {name: result.response[:, i].tolist() for i, name in enumerate(DOF_NAMES)},
        }
        _export_json(result, data, forces, points, complex_values=False)
        return
    import numpy as np

    console = _console()
    console.print(
        f"{result.kind} response, method {result.method}: {result.time_s.size} samples "
        f"{result.time_s[0]:g}-{result.time_s[-1]:g} s",
        markup=False,
    )
    peaks = [
        f"{name}: {np.max(np.abs(result.response[:, i])):.4g} at {result.time_s[int(np.argmax(np.abs(result.response[:, i])))]:.4g} s"
        for i, name in enumerate(DOF_NAMES)
    ]
    console.print("peak |response| [m, rad]: " + ", ".join(peaks), markup=False)
    _wrote(csv, plot)


def _check_targets(csv: Path | None, plot: Path | None) -> None:
    """Kept for the commands that call it: every target is checked by the command guard already."""
    del csv, plot


@app.command()
@_guard
def impulse(
    file: FileArg,
    allow_outside: AllowOutsideOpt = False,
    duration: Annotated[float, typer.Option("--duration", help="Length of the response [s].")] = 1.0,
    dt: Annotated[
        float, typer.Option("--dt", help=f"Time step [s] (at most {MAX_TIME_SAMPLES} samples in all).")
    ] = 1e-3,
    method: TimeMethodOpt = TimeMethodChoice.auto,
    forces: ForcesOpt = False,
    point: PointOpt = None,
    csv: CsvOpt = None,
    plot: PlotOpt = None,
    plot_units: UnitsOpt = PlotUnits.si,
    force: ForceOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Response to a unit impulse of the file's excitation, by modal superposition (Methods II, III)."""
    from mountlab.analysis._time import impulse as impulse_fn
    from mountlab.io.system_file import load

    check_sample_count(duration, dt)
    body_points = parse_points(point)
    system = load(file, allow_outside=allow_outside)
    note_inputs(system)
    result = impulse_fn(system, duration, dt, method.value, points=body_points)
    _time_outputs(result, system, file, (csv, plot), (forces, body_points is not None), plot_units, json_out)


def _input_history(input_csv: Path, system: Any, duration: float | None, dt: float | None) -> Any:
    """The load history of --input; --duration may shorten it but not extend it (no zero padding)."""
    from mountlab.errors import InputError
    from mountlab.io.load_csv import read_load_history
    from mountlab.signals import LoadHistory

    if dt is not None:
        raise InputError("--dt is for generators; with --input the CSV's own times are used, drop --dt")
    history = read_load_history(input_csv, force_point=system.excitation.point, shown=str(input_csv))
    check_sample_total(history.time_s.size, f"--input {input_csv}")
    if duration is None:
        return history
    t0, t1 = float(history.time_s[0]), float(history.time_s[-1])
    if duration <= 0:
        raise InputError(f"--duration is {duration:g} s; give a positive length")
    if t1 - t0 < duration * (1 - 1e-12):
        raise InputError(
            f"--input {input_csv} covers {t1 - t0:g} s ({t0:g}-{t1:g} s), shorter than --duration "
            f"{duration:g} s; the load is not extended with zeros: add samples (e.g. a final row of zeros "
            "at the end time) or drop --duration"
        )
    keep = history.time_s <= t0 + duration * (1 + 1e-12)
    return LoadHistory(time_s=history.time_s[keep], load=history.load[keep])


@app.command()
@_guard
def transient(
    file: FileArg,
    allow_outside: AllowOutsideOpt = False,
    input_csv: Annotated[
        Path | None, typer.Option("--input", help="CSV of t and any of fx, fy, fz [N], tx, ty, tz [N*m].")
    ] = None,
    generator: Annotated[
        Generator | None,
        typer.Option(
            help="Built-in history; its signal multiplies the file's excitation (make that a unit load)."
        ),
    ] = None,
    duration: Annotated[
        float | None,
        typer.Option(
            "--duration",
            help="Length [s]; a generator: default 1 s; --input: keeps that much of the CSV, which must "
            "be at least that long (it is never extended with zeros).",
        ),
    ] = None,
    dt: Annotated[
        float | None,
        typer.Option(
            "--dt", help=f"Time step of a generator [s], default 1e-4 (at most {MAX_TIME_SAMPLES} samples)."
        ),
    ] = None,
    amplitude: Annotated[float, typer.Option(help="step/harmonic amplitude; ramp: rate per second.")] = 1.0,
    t_start: Annotated[float, typer.Option("--t-start", help="step/ramp start time [s].")] = 0.0,
    rise_time: Annotated[float, typer.Option("--rise-time", help="step rise time [s] (tip-in).")] = 0.0,
    frequency: Annotated[float, typer.Option("--frequency", help="harmonic frequency [Hz].")] = 10.0,
    rpm: Annotated[
        float, typer.Option("--rpm", help="firing: engine speed; sweep: start speed [rpm].")
    ] = 800.0,
    rpm_end: Annotated[float, typer.Option("--rpm-end", help="sweep: end speed [rpm].")] = 3000.0,
    cylinders: Annotated[int, typer.Option("--cylinders", help="Number of cylinders (four-stroke).")] = 4,
    mean_torque: Annotated[float, typer.Option("--mean-torque", help="Mean engine torque [N m].")] = 100.0,
    harmonics: Annotated[
        str, typer.Option("--harmonics", help="Amplitudes [N m] of firing orders k n/2, comma separated.")
    ] = "150,40,10",
    method: TimeMethodOpt = TimeMethodChoice.auto,
    forces: ForcesOpt = False,
    point: PointOpt = None,
    csv: CsvOpt = None,
    plot: PlotOpt = None,
    plot_units: UnitsOpt = PlotUnits.si,
    force: ForceOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Response to a load history (CSV or a built-in generator), exact for linear-between-samples input."""
    from mountlab import signals
    from mountlab.analysis._time import transient as transient_fn
    from mountlab.errors import InputError
    from mountlab.io.system_file import load

    if (input_csv is None) == (generator is None):
        raise InputError("give exactly one of --input CSV and --generator NAME")
    if input_csv is None:
        duration = 1.0 if duration is None else duration
        dt = 1e-4 if dt is None else dt
        check_sample_count(duration, dt)
    amplitudes = parse_numbers(harmonics, "--harmonics", "150,40,10")
    body_points = parse_points(point)
    system = load(file, allow_outside=allow_outside)
    note_inputs(system)
    if input_csv is not None:
        history = _input_history(input_csv, system, duration, dt)
    else:
        assert generator is not None and duration is not None and dt is not None
        t = signals.time_grid(duration, dt)
        shape = {
            Generator.step: lambda: signals.step(t, amplitude, t_start, rise_time),
            Generator.ramp: lambda: signals.ramp(t, amplitude, t_start),
            Generator.harmonic: lambda: signals.harmonic(t, amplitude, frequency),
            Generator.firing: lambda: signals.firing_torque(t, rpm, cylinders, mean_torque, amplitudes),
            Generator.sweep: lambda: signals.speed_sweep_torque(
                t, rpm, rpm_end, cylinders, mean_torque, amplitudes
            ),
        }[generator]()
        history = signals.scaled(t, shape, system.excitation.generalized)
    progress_cb, finish = _progress(history.time_s.size)
    try:
        result = transient_fn(system, history, method.value, points=body_points, progress=progress_cb)
    finally:
        finish()
    _time_outputs(result, system, file, (csv, plot), (forces, body_points is not None), plot_units, json_out)


# A run with more samples than this shows a progress bar when stderr is a terminal.
PROGRESS_SAMPLES = 500_000


def _progress(samples: int) -> tuple[Callable[[float], None] | None, Callable[[], None]]:
    console = _console(stderr=True)
    if samples < PROGRESS_SAMPLES or not console.is_terminal:
        return None, lambda: None
    from rich.progress import Progress

    bar = Progress(console=console, transient=True)
    task = bar.add_task("time response", total=1.0)
    bar.start()

    def update(fraction: float) -> None:
        bar.update(task, completed=fraction)

    return update, bar.stop


RESPONSE_INDEX_OMITTED = (
    "response index: not computed, because it needs a frequency response over a band and no --fmin "
    "was given; add --fmin HZ (and --fmax, --points) to compute it"
)


@app.command("coupling")
@_guard
def coupling_command(
    file: FileArg,
    allow_outside: AllowOutsideOpt = False,
    method: Annotated[
        ModesMethodChoice, typer.Option(help="Modes method for the complex indices and the decoupling check.")
    ] = ModesMethodChoice.auto,
    fmin: Annotated[
        float | None, typer.Option("--fmin", help="Response index from this frequency [Hz].")
    ] = None,
    fmax: Annotated[float, typer.Option("--fmax", help="Response index up to this frequency [Hz].")] = 100.0,
    points: Annotated[
        int,
        typer.Option("--points", help=f"Frequencies of the response index (at most {MAX_FREQUENCIES})."),
    ] = 400,
    json_out: JsonOpt = False,
) -> None:
    """Torque roll axis, elastic centre, modal coupling indices and the TRA decoupling check; with
    --fmin also the response-based index."""
    import numpy as np
    from rich.markup import escape
    from rich.table import Table

    from mountlab.analysis._coupling import coupling
    from mountlab.analysis._frf import frequency_grid
    from mountlab.io.system_file import load
    from mountlab.model.system import DOF_NAMES

    check_frequency_count(points)
    f_hz = None if fmin is None else frequency_grid(fmin, fmax, points, "lin")
    system = load(file, allow_outside=allow_outside)
    report = coupling(system, method.value, f_hz=f_hz)
    if json_out:
        data = report.to_dict()
        if report.response is None:
            data["response_note"] = RESPONSE_INDEX_OMITTED
        _emit_json(data)
        return
    console = _console()
    tra, centre = report.tra, report.elastic_centre
    console.print(
        f"torque roll axis: direction {np.round(tra.direction, 4).tolist()}, "
        f"{np.degrees(tra.angle_to_x):.2f} deg from x",
        markup=False,
    )
    console.print(
        f"elastic centre: {np.round(1e3 * centre.position, 2).tolist()} mm from the CG "
        f"({'exact' if centre.exact else 'least-squares best point'}, coupling measure {centre.coupling:.3g}), "
        f"{1e3 * centre.distance_to_tra:.2f} mm from the TRA",
        markup=False,
    )
    for result in (report.real, report.modal) if report.modal is not report.real else (report.real,):
        table = Table(title=escape(f"{result.method} modes: kinetic-energy fractions and TRA alignment"))
        for header in ("mode", "f [Hz]", "kind"):
            table.add_column(escape(header))
        for name in DOF_NAMES:
            table.add_column(f"KE {name} %", justify="right")
        table.add_column("TRA align", justify="right")
        for r, f in enumerate(result.natural_frequencies_hz):
            table.add_row(
                str(r + 1),
                f"{f:.3f}",
                result.kinds[r],
                *(f"{100 * v:.1f}" for v in result.ke_fractions[r]),
                f"{result.tra_alignment[r]:.4f}",
            )
        console.print(table)
        console.print(
            f"roll mode {result.roll_mode + 1}: purity {100 * result.roll_purity:.2f} % (right), "
            f"{100 * result.roll_purity_adjoint:.2f} % (adjoint)",
            markup=False,
        )
    check = report.decoupling
    verdict = "decoupled" if check.decoupled else "not decoupled"
    console.print(
        f"TRA decoupling ({report.modal.method}): {verdict}; best-aligned mode {check.mode + 1} at "
        f"{check.frequency_hz:.3f} Hz, off-TRA energy {check.off_axis_energy:.3g} (right), "
        f"{check.off_axis_energy_adjoint:.3g} (adjoint)",
        markup=False,
    )
    if report.response is not None:
        console.print(
            f"response index (off-TRA / along-TRA response under the torque): peak {report.response.peak_index:.3g} "
            f"at {report.response.peak_f_hz:.2f} Hz",
            markup=False,
        )
    else:
        console.print(RESPONSE_INDEX_OMITTED, markup=False)


@app.command("focalize")
@_guard
def focalize_command(
    r_y: Annotated[str, typer.Option("--r-y", help="Half lateral spacing of the mount pair, e.g. '198 mm'.")],
    r_z: Annotated[
        str | None, typer.Option("--r-z", help="Mount height relative to the CG (negative below).")
    ] = None,
    phi: Annotated[
        str | None, typer.Option("--phi", help="Inclination of the compressive axes, e.g. '30 deg'.")
    ] = None,
    lk: Annotated[str | None, typer.Option("--lk", help="Stiffness ratio L_k = k_a / k_b.")] = None,
    json_out: JsonOpt = False,
) -> None:
    """Focalization of a symmetric inclined pair (Eqs. 35, 38): give all but one of --r-z, --phi, --lk."""
    from mountlab._units import QuantityError, parse_quantity
    from mountlab.analysis._focalize import focalize
    from mountlab.errors import InputError

    def quantity(option: str, value: str | None, kind: str) -> float | None:
        if value is None:
            return None
        try:
            return parse_quantity(value, kind)
        except QuantityError as exc:
            raise InputError(f"{option} {value!r}: {exc}") from None

    result = focalize(
        quantity("--r-y", r_y, "length") or 0.0,
        r_z=quantity("--r-z", r_z, "length"),
        phi=quantity("--phi", phi, "angle"),
        stiffness_ratio=quantity("--lk", lk, "dimensionless"),
    )
    if json_out:
        _emit_json(result.to_dict())
        return
    console = _console()
    console.print(f"solved for {result.solved_for}:", markup=False)
    for solution in result.solutions:
        console.print(
            f"  r_y = {1e3 * solution.r_y:.2f} mm, r_z = {1e3 * solution.r_z:.2f} mm, "
            f"phi = {solution.phi_deg:.3f} deg, L_k = {solution.stiffness_ratio:.4g}, "
            f"elastic centre height {1e3 * solution.elastic_centre_z:.3f} mm",
            markup=False,
        )


class DesignMethodChoice(str, Enum):
    mechanical = "mechanical"
    tf = "tf"
    tf_paper = "tf-paper"
    real = "real"


class BackendChoice(str, Enum):
    minimize = "minimize"
    differential_evolution = "differential_evolution"


OutputOpt = Annotated[Path | None, typer.Option("--output", help="Write the new system file here.")]


def _design_table(title: str, rows: list[tuple[str, ...]], headers: tuple[str, ...]) -> None:
    from rich.markup import escape
    from rich.table import Table

    table = Table(title=escape(title))
    for header in headers:
        table.add_column(escape(header))
    for row in rows:
        table.add_row(*(escape(cell) for cell in row))
    _console().print(table)


@app.command()
@_guard
def decouple(
    file: FileArg,
    vary: Annotated[
        list[str],
        typer.Option(
            "--vary",
            help="MOUNT.KIND.AXIS=LOWER,UPPER[,mirror=NAME][,part=rubber], KIND position|orientation|rate, "
            "e.g. '1.orientation.x=-45 deg,45 deg,mirror=2'. Repeat for several variables.",
        ),
    ],
    method: Annotated[DesignMethodChoice, typer.Option(help="Modes whose roll mode is decoupled.")] = (
        DesignMethodChoice.mechanical
    ),
    target: Annotated[str, typer.Option(help="Dof of the mode to decouple.")] = "rx",
    starts: Annotated[int, typer.Option(help="Starts of the least-squares solver.")] = 4,
    seed: Annotated[int, typer.Option(help="Seed of the random starts.")] = 0,
    goal: Annotated[float, typer.Option(help="Target KE fraction of the decoupled mode.")] = 0.999,
    output: OutputOpt = None,
    force: ForceOpt = False,
    json_out: JsonOpt = False,
    allow_outside: AllowOutsideOpt = False,
) -> None:
    """Find mount positions, orientations or rates that decouple the roll mode of the complex system."""
    from mountlab.analysis._design import decouple as decouple_fn
    from mountlab.errors import InputError
    from mountlab.io.spec_file import parse_vary
    from mountlab.io.system_file import load

    if not 0 < goal <= 1:
        raise InputError(
            f"--goal is {goal:g}; give a kinetic-energy fraction above 0 and at most 1, e.g. 0.999"
        )
    system = load(file, allow_outside=allow_outside)
    note_inputs(system)
    variables = [parse_vary(text, system) for text in vary]
    result = decouple_fn(system, variables, method.value, target, starts=starts, seed=seed, purity_goal=goal)
    if output is not None:
        from mountlab.io.write_system import write_system

        write_system(result.system, output)
        commit_outputs()
    if json_out:
        _emit_json(result.to_dict())
    else:
        rows: list[tuple[str, ...]] = [
            (
                f"{v.mount}.{v.kind}.{v.axis}" + (f" (mirror {v.mirror})" if v.mirror else ""),
                f"{v.to_display(b):.6g}",
                f"{v.to_display(a):.6g}",
                f"{v.to_display(v.lower):.6g} to {v.to_display(v.upper):.6g} {v.display_unit}",
            )
            for v, b, a in zip(result.variables, result.initial_values, result.values, strict=True)
        ]
        _design_table("design variables", rows, ("variable", "before", "after", "bounds"))
        console = _console()
        console.print(
            f"{target} purity ({result.method}): {100 * result.purity_before:.3f} % at "
            f"{result.frequency_before_hz:.3f} Hz -> {100 * result.purity_after:.3f} % at "
            f"{result.frequency_after_hz:.3f} Hz; {'goal met' if result.success else 'goal not met'} "
            f"({result.evaluations} evaluations, {result.elapsed_s:.2f} s)",
            markup=False,
        )
        if output is not None:
            console.print(f"wrote {output}", markup=False)
    if not result.success:
        raise typer.Exit(1)


@app.command()
@_guard
def optimize(
    file: FileArg,
    spec: Annotated[Path, typer.Option("--spec", help="Optimisation spec (YAML): variables, bands, limits.")],
    backend: Annotated[BackendChoice | None, typer.Option(help="Override the spec's back end.")] = None,
    seed: Annotated[int | None, typer.Option(help="Override the spec's seed.")] = None,
    maxiter: Annotated[int | None, typer.Option(help="Override the spec's iteration budget.")] = None,
    output: OutputOpt = None,
    force: ForceOpt = False,
    json_out: JsonOpt = False,
    allow_outside: AllowOutsideOpt = False,
) -> None:
    """Optimise mount positions, orientations and rates against a spec; prints a before/after table."""
    import dataclasses

    from mountlab.analysis._optimize import optimize as optimize_fn
    from mountlab.io.spec_file import load_spec
    from mountlab.io.system_file import load

    system = load(file, allow_outside=allow_outside)
    note_inputs(system)
    design = load_spec(spec, system)
    overrides: dict[str, Any] = {}
    if backend is not None:
        overrides["backend"] = backend.value
    if seed is not None:
        overrides["seed"] = seed
    if maxiter is not None:
        overrides["maxiter"] = maxiter
    if overrides:
        design = dataclasses.replace(design, **overrides)
    result = optimize_fn(system, design)
    if output is not None:
        from mountlab.io.write_system import write_system

        write_system(result.system, output)
        commit_outputs()
    if json_out:
        _emit_json(result.to_dict())
    else:

        def cell(value: Any) -> str:
            return "-" if value is None else (f"{value:.6g}" if isinstance(value, float) else str(value))

        rows: list[tuple[str, ...]] = [
            (
                str(row["quantity"]),
                str(row["unit"]),
                cell(row["before"]),
                cell(row["after"]),
                str(row["limit"]),
                "yes" if row["ok"] else "NO",
            )
            for row in result.table
        ]
        _design_table(
            "optimisation: before and after", rows, ("quantity", "unit", "before", "after", "limit", "ok")
        )
        console = _console()
        console.print(
            f"{'every requirement met' if result.success else 'requirements not met'} "
            f"({result.backend}, {result.evaluations} evaluations, {result.elapsed_s:.2f} s)",
            markup=False,
        )
        if output is not None:
            console.print(f"wrote {output}", markup=False)
    if not result.success:
        raise typer.Exit(1)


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

    _check_targets(out, plot)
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


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":
    main()
