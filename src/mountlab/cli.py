"""Command-line interface: a thin layer over the Python API.

Heavy imports (numpy, scipy, pint, matplotlib) happen inside the commands, so ``mountlab --help`` is
fast. Every :class:`~mountlab.errors.MountlabError` becomes one ``error: ...`` line and exit code 2.
"""

from __future__ import annotations

import functools
import json
import sys
from collections.abc import Callable
from enum import Enum
from pathlib import Path
from typing import Annotated, Any, TypeVar

import typer

__all__ = ["app", "main"]

app = typer.Typer(
    name="mountlab",
    help="Rigid-body mounting systems with frequency-dependent mounts: modes, coupling, responses.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)

EXIT_INPUT = 2
F = TypeVar("F", bound=Callable[..., Any])


def _console(stderr: bool = False) -> Any:
    from rich.console import Console

    console = Console(stderr=stderr, soft_wrap=True, highlight=False)
    if not console.is_terminal:
        console.width = 160  # files and pipes: do not squeeze tables into 80 columns
    return console


def _fail(message: str) -> typer.Exit:
    _console(stderr=True).print(f"error: {message}", markup=False)
    return typer.Exit(EXIT_INPUT)


def _guard(func: F) -> F:
    """Turn mountlab's own errors into a clean message and exit code 2 (no traceback)."""

    @functools.wraps(func)
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        from mountlab.errors import MountlabError

        try:
            return func(*args, **kwargs)
        except MountlabError as exc:
            raise _fail(str(exc)) from None

    return wrapper  # type: ignore[return-value]


def _emit_json(data: Any) -> None:
    sys.stdout.write(json.dumps(data, indent=2, allow_nan=False) + "\n")


FileArg = Annotated[Path, typer.Argument(help="System file (.yaml, .json or .toml).", show_default=False)]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print only JSON (SI units, fractions 0..1).")]


class Spacing(str, Enum):
    lin = "lin"
    log = "log"


class ModesMethodChoice(str, Enum):
    real = "real"


class FrfMethodChoice(str, Enum):
    direct = "direct"
    I = "I"  # noqa: E741 - the paper's name of the method


@app.command()
@_guard
def validate(file: FileArg, json_out: JsonOpt = False) -> None:
    """Check a system file: units, ranges, restraint. Exit code 2 on the first problem."""
    from mountlab.io.system_file import load

    system = load(file)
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
    method: Annotated[ModesMethodChoice, typer.Option(help="Eigensolution method.")] = ModesMethodChoice.real,
    reference_frequency: Annotated[
        float, typer.Option("--reference-frequency", help="Frequency [Hz] at which mount stiffness is taken.")
    ] = 0.0,
    json_out: JsonOpt = False,
) -> None:
    """Natural frequencies, kinetic-energy fractions and TRA alignment of each mode."""
    from mountlab.analysis._modes import modes as modes_fn
    from mountlab.errors import InputError
    from mountlab.io.system_file import load

    if reference_frequency < 0:
        raise InputError(f"--reference-frequency is {reference_frequency:g} Hz; give a frequency >= 0 Hz")
    system = load(file)
    result = modes_fn(system, method.value, reference_frequency_hz=reference_frequency)
    if json_out:
        _emit_json(result.to_dict())
        return
    from rich.table import Table

    from mountlab.model.system import DOF_NAMES

    table = Table(title=f"{system.name or file}: {result.method} modes (mount stiffness at {reference_frequency:g} Hz)")
    table.add_column("mode", justify="right")
    table.add_column("f [Hz]", justify="right")
    table.add_column("dominant")
    for name in DOF_NAMES:
        table.add_column(f"KE {name} %", justify="right")
    table.add_column("TRA align", justify="right")
    for r, f in enumerate(result.natural_frequencies_hz):
        table.add_row(
            str(r + 1),
            f"{f:.3f}",
            result.dominant[r],
            *(f"{100 * v:.1f}" for v in result.ke_fractions[r]),
            f"{result.tra_alignment[r]:.3f}",
        )
    _console().print(table)


@app.command()
@_guard
def static(file: FileArg, json_out: JsonOpt = False) -> None:
    """Static deflection of the body and of each mount under the file's excitation."""
    from mountlab.analysis._static import static as static_fn
    from mountlab.io.system_file import load

    result = static_fn(load(file))
    if json_out:
        _emit_json(result.to_dict())
        return
    from rich.table import Table

    from mountlab.model.system import DOF_NAMES

    console = _console()
    body = Table(title="static body displacement at the CG")
    for name in DOF_NAMES:
        body.add_column(f"{name} [{'mm' if name in 'xyz' else 'mrad'}]", justify="right")
    body.add_row(*(f"{1e3 * v:.4g}" for v in result.displacement))
    console.print(body)
    mounts = Table(title="mount deflection and force along local u, v, w")
    mounts.add_column("mount")
    for axis in "uvw":
        mounts.add_column(f"d_{axis} [mm]", justify="right")
    for axis in "uvw":
        mounts.add_column(f"F_{axis} [N]", justify="right")
    for i, name in enumerate(result.mount_names):
        mounts.add_row(
            name, *(f"{1e3 * v:.4g}" for v in result.deflection[i]), *(f"{v:.4g}" for v in result.force[i])
        )
    console.print(mounts)


@app.command()
@_guard
def frf(
    file: FileArg,
    fmin: Annotated[float, typer.Option("--fmin", help="Lowest frequency [Hz].")] = 0.5,
    fmax: Annotated[float, typer.Option("--fmax", help="Highest frequency [Hz].")] = 100.0,
    points: Annotated[int, typer.Option("--points", help="Number of frequencies.")] = 400,
    spacing: Annotated[Spacing, typer.Option("--spacing", help="lin or log spacing.")] = Spacing.lin,
    method: Annotated[FrfMethodChoice, typer.Option(help="Response method.")] = FrfMethodChoice.direct,
    csv: Annotated[Path | None, typer.Option("--csv", help="Write the CG response to this CSV file.")] = None,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write a plot (PNG, PDF, SVG).")] = None,
    json_out: JsonOpt = False,
) -> None:
    """Frequency response of the CG to the file's excitation (Method I, direct inversion)."""
    from mountlab.analysis._frf import frequency_grid
    from mountlab.analysis._frf import frf as frf_fn
    from mountlab.io.system_file import load

    f_hz = frequency_grid(fmin, fmax, points, spacing.value)
    system = load(file)
    result = frf_fn(system, f_hz, method.value)
    if plot is not None:
        _check_plot_target(plot)
    if csv is not None:
        from mountlab.io.results import write_frf_csv

        write_frf_csv(result, csv)
    if plot is not None:
        from mountlab.plotting import plot_frf, save_figure

        axes = plot_frf(result)
        figure = axes[0].get_figure()
        figure.suptitle(f"{system.name or file}: response to the file's excitation")
        save_figure(figure, plot)
    if json_out:
        data = result.to_dict()
        _emit_json({"method": data["method"], "frequency_hz": data["frequency_hz"], "response": data["response"]})
        return
    import numpy as np

    from mountlab.model.system import DOF_NAMES

    console = _console()
    peaks = [
        f"{name}: {result.f_hz[int(np.argmax(np.abs(result.response[:, i])))]:.2f} Hz"
        for i, name in enumerate(DOF_NAMES)
    ]
    console.print(f"{len(result.f_hz)} frequencies {f_hz[0]:g}-{f_hz[-1]:g} Hz, method {result.method}", markup=False)
    console.print("peak of |response| per dof: " + ", ".join(peaks), markup=False)
    for target in (csv, plot):
        if target is not None:
            console.print(f"wrote {target}", markup=False)


def _check_plot_target(path: Path) -> None:
    from mountlab.errors import InputError

    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise InputError(
            "--plot needs matplotlib; install mountlab with the plot extra: pip install 'mountlab[plot]'"
        ) from None
    if path.suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError(f"--plot {path}: give a .png, .pdf or .svg file name")


def main() -> None:
    """Console-script entry point."""
    app()


if __name__ == "__main__":
    main()
