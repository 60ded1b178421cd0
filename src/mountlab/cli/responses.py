"""Response commands: frf, impulse, transient (exports of mount forces and body points)."""

from __future__ import annotations

from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import Annotated, Any

import typer

from mountlab.cli._app import (
    AllowOutsideOpt,
    CaseOpt,
    CsvOpt,
    DeckUnitsOpt,
    FileArg,
    ForceOpt,
    ForcesOpt,
    FrfMethodChoice,
    GeometricOpt,
    JsonOpt,
    PlotOpt,
    PlotUnits,
    PointOpt,
    Spacing,
    _excitation_unit,
    _export_json,
    _wrote,
    app,
    at_case,
)
from mountlab.cli._levels import AmplitudeOpt, LevelOpt, apply_amplitude, frf_levels
from mountlab.cli._util import (
    MAX_FREQUENCIES,
    MAX_TIME_SAMPLES,
    check_frequency_count,
    check_sample_count,
    check_sample_total,
    commit_outputs,
    note_inputs,
    parse_numbers,
    parse_points,
)
from mountlab.cli._util import console as _console
from mountlab.cli._util import guard as _guard


@app.command()
@_guard
def frf(
    file: FileArg,
    allow_outside: AllowOutsideOpt = False,
    units: DeckUnitsOpt = None,
    fmin: Annotated[float, typer.Option("--fmin", help="Lowest frequency [Hz].")] = 0.5,
    fmax: Annotated[float, typer.Option("--fmax", help="Highest frequency [Hz].")] = 100.0,
    points: Annotated[
        int, typer.Option("--points", help=f"Number of frequencies (at most {MAX_FREQUENCIES}).")
    ] = 400,
    spacing: Annotated[Spacing, typer.Option("--spacing", help="lin or log spacing.")] = Spacing.lin,
    method: Annotated[FrfMethodChoice, typer.Option(help="Response method.")] = FrfMethodChoice.direct,
    level: LevelOpt = None,
    amplitude: AmplitudeOpt = None,
    case: CaseOpt = None,
    geometric_stiffness: GeometricOpt = False,
    forces: ForcesOpt = False,
    point: PointOpt = None,
    csv: CsvOpt = None,
    plot: PlotOpt = None,
    uff: Annotated[
        Path | None,
        typer.Option(
            "--uff", help="Write the CG, point and mount-force responses as UFF 58 (binary) records."
        ),
    ] = None,
    force: ForceOpt = False,
    relative: Annotated[
        bool, typer.Option("--relative", help="Under base excitation: responses relative to the base motion.")
    ] = False,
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
    system = load(file, allow_outside=allow_outside, units=units)
    note_inputs(system)
    if level and amplitude is not None:
        from mountlab.errors import InputError

        raise InputError(
            "--amplitude fixes the amplitude of a linear analysis; --level computes it: drop one"
        )
    system = at_case(apply_amplitude(system, amplitude), case, geometric_stiffness)
    if level:
        frf_levels(system, file, f_hz, level, method.value, body_points, (csv, plot, uff), forces, json_out)
        return
    # The forces in the same kernel pass when they will be written (--forces, or --uff, which has them).
    result = frf_fn(
        system,
        f_hz,
        method.value,
        points=body_points,
        mount_forces=forces or uff is not None,
        relative=relative,
    )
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
    if uff is not None:
        from mountlab.io._uff_write import write_uff

        write_uff(uff, result, system)
    commit_outputs()
    if json_out:
        data = {"method": result.method, "frequency_hz": result.f_hz.tolist()}
        data["response"] = {
            name: {"re": result.response[:, i].real.tolist(), "im": result.response[:, i].imag.tolist()}
            for i, name in enumerate(DOF_NAMES)
        }
        if len(result.body_names) > 1:
            data["bodies"] = result.bodies_to_dict()
        if system.excitation.base is not None:
            data |= result.base_to_dict()
        if result.target_names:
            data["targets"] = result.targets_to_dict()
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
    if system.excitation.base is not None and not relative:
        # |q / q_base| of the first body where the base moves the dof: 1 at low frequency.
        base = result.base_responses[:, 0]
        moved = [i for i in range(6) if np.all(np.abs(base[:, i]) > 0)]
        ratio = np.abs(result.response[:, moved] / base[:, moved])
        parts = [
            f"{DOF_NAMES[i]}: {ratio[:, c].max():.3g} at {result.f_hz[int(np.argmax(ratio[:, c]))]:.2f} Hz"
            for c, i in enumerate(moved)
        ]
        console.print("peak transmissibility |q/q_base|: " + ", ".join(parts), markup=False)
    if result.target_names:
        size = np.abs(result.target_responses)
        parts = [
            f"{name}: {size[:, k].max():.4g} m at {result.f_hz[int(np.argmax(size[:, k]))]:.2f} Hz"
            for k, name in enumerate(result.target_names)
        ]
        console.print("peak |target|: " + ", ".join(parts), markup=False)
    _wrote(csv, plot, uff)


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
        if len(result.body_names) > 1:
            data["bodies"] = result.bodies_to_dict()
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


@app.command()
@_guard
def impulse(
    file: FileArg,
    allow_outside: AllowOutsideOpt = False,
    units: DeckUnitsOpt = None,
    duration: Annotated[float, typer.Option("--duration", help="Length of the response [s].")] = 1.0,
    dt: Annotated[
        float, typer.Option("--dt", help=f"Time step [s] (at most {MAX_TIME_SAMPLES} samples in all).")
    ] = 1e-3,
    method: TimeMethodOpt = TimeMethodChoice.auto,
    amplitude: AmplitudeOpt = None,
    case: CaseOpt = None,
    geometric_stiffness: GeometricOpt = False,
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
    system = load(file, allow_outside=allow_outside, units=units)
    note_inputs(system)
    system = at_case(apply_amplitude(system, amplitude), case, geometric_stiffness)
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
    units: DeckUnitsOpt = None,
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
    element_amplitude: Annotated[
        str | None,
        typer.Option(
            "--element-amplitude",
            help="Displacement amplitude for amplitude-dependent elements, with its unit (e.g. '0.1 mm'); "
            "the --amplitude of frf, impulse and modes (here --amplitude scales the generator).",
        ),
    ] = None,
    nonlinear: Annotated[
        bool,
        typer.Option(
            "--nonlinear",
            help="Integrate the nonlinear equations from the equilibrium of --case (static curves and stops "
            "nonlinear, the dynamic part linear; implicit Radau). The load adds to the case's.",
        ),
    ] = False,
    rtol: Annotated[
        float,
        typer.Option("--rtol", help="--nonlinear: relative tolerance of the integrator, 1e-12 to 1e-3."),
    ] = 1e-8,
    case: CaseOpt = None,
    geometric_stiffness: GeometricOpt = False,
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
    from mountlab.errors import InputError, SourceLocation
    from mountlab.io.system_file import load

    if (input_csv is None) == (generator is None):
        raise InputError("give exactly one of --input CSV and --generator NAME")
    if input_csv is None:
        duration = 1.0 if duration is None else duration
        dt = 1e-4 if dt is None else dt
        check_sample_count(duration, dt)
    amplitudes = parse_numbers(harmonics, "--harmonics", "150,40,10")
    body_points = parse_points(point)
    system = load(file, allow_outside=allow_outside, units=units)
    note_inputs(system)
    system = apply_amplitude(system, element_amplitude, "--element-amplitude")
    unloaded = system
    if nonlinear:
        if geometric_stiffness or point or method is not TimeMethodChoice.auto:
            raise InputError(
                "--nonlinear integrates with its own implicit method (Radau) and reports mount forces; it "
                "takes neither --method, --geometric-stiffness nor --point"
            )
    else:
        system = at_case(system, case, geometric_stiffness)
    if input_csv is not None:
        history = _input_history(input_csv, system, duration, dt)
    else:
        assert generator is not None and duration is not None and dt is not None
        highest = {
            Generator.harmonic: frequency,
            Generator.firing: len(amplitudes) * cylinders / 2 * rpm / 60.0,
            Generator.sweep: len(amplitudes) * cylinders / 2 * max(rpm, rpm_end) / 60.0,
        }.get(generator, 0.0)
        if highest > 0.5 / dt:  # the samples would alias the signal (a sine at 1/dt samples as zero)
            raise InputError(
                f"the {generator.value} signal reaches {highest:.6g} Hz, above the Nyquist frequency "
                f"1/(2 dt) = {0.5 / dt:.6g} Hz of --dt {dt:g} s; give --dt below {0.5 / highest:.3g} s "
                f"(at most {0.1 / highest:.3g} s, ten samples a period, for an accurate response)",
                SourceLocation(field="--dt"),
            )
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
    if nonlinear:
        from mountlab.cli._nonlinear import nonlinear_command

        nonlinear_command(unloaded, file, case, history, rtol, (csv, plot), json_out)
        return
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
