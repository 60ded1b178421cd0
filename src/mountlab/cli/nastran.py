"""Nastran commands: convert (a deck to a system file) and export (a system as a deck)."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Literal

import typer

from mountlab.cli._app import AllowOutsideOpt, FileArg, ForceOpt, Spacing, _wrote, app
from mountlab.cli._util import MAX_FREQUENCIES, check_frequency_count, commit_outputs, note_inputs
from mountlab.cli._util import guard as _guard

if TYPE_CHECKING:
    from mountlab.model.system import System

IgnoreRotationalOpt = Annotated[
    bool,
    typer.Option(
        "--ignore-rotational",
        help="Drop CBUSH rotational rates (K4-K6, B4-B6, GE4-GE6) with a warning instead of refusing the deck.",
    ),
]


class ExportFormat(str, Enum):
    nastran = "nastran"


class Sol(str, Enum):
    modes = "103"
    frequency_response = "111"


@app.command()
@_guard
def convert(
    file: Annotated[Path, typer.Argument(help="Nastran deck (.bdf, .dat, .nas).", show_default=False)],
    units: Annotated[
        str | None,
        typer.Option(
            "--units",
            help="The deck's unit system (SI, mm-t-s, mm-kg-ms, mm-kg-s, mm-g-ms, m-t-s, cm-g-s, in-lbf-s, "
            "ft-lbf-s); required: Nastran has no units.",
        ),
    ] = None,
    output: Annotated[
        Path | None, typer.Option("--output", "-o", help="The system file to write (YAML).")
    ] = None,
    ignore_rotational: IgnoreRotationalOpt = False,
    allow_outside: AllowOutsideOpt = False,
    force: ForceOpt = False,
) -> None:
    """Read a Nastran deck into a system file (YAML with units)."""
    from mountlab.errors import InputError
    from mountlab.io.nastran import NASTRAN_SUFFIXES, read_bdf
    from mountlab.io.write_system import dump_system, write_system

    if file.suffix.lower() not in NASTRAN_SUFFIXES:
        raise InputError(f"{file}: convert reads Nastran decks ({', '.join(NASTRAN_SUFFIXES)})")
    system = read_bdf(file, units=units, allow_outside=allow_outside, ignore_rotational=ignore_rotational)
    note_inputs(system)
    if output is None:
        typer.echo(dump_system(system), nl=False)
        return
    write_system(system, output)
    commit_outputs()
    _wrote(output)


@app.command()
@_guard
def export(
    file: FileArg,
    file_format: Annotated[
        ExportFormat, typer.Option("--format", help="The file format.")
    ] = ExportFormat.nastran,
    output: Annotated[Path | None, typer.Option("--output", "-o", help="The deck to write.")] = None,
    units: Annotated[
        str | None,
        typer.Option(
            "--units",
            help="Unit system of the deck written, default mm-t-s (and of FILE if it is a deck: then required).",
        ),
    ] = None,
    sol: Annotated[Sol, typer.Option("--sol", help="103: modes; 111: modal frequency response.")] = Sol.modes,
    fmin: Annotated[
        float | None, typer.Option("--fmin", help="Lowest frequency [Hz] (SOL 111, sampled tables).")
    ] = None,
    fmax: Annotated[float | None, typer.Option("--fmax", help="Highest frequency [Hz].")] = None,
    points: Annotated[
        int | None, typer.Option("--points", help=f"Number of frequencies (at most {MAX_FREQUENCIES}).")
    ] = None,
    spacing: Annotated[Spacing, typer.Option("--spacing", help="lin or log spacing.")] = Spacing.lin,
    ignore_rotational: IgnoreRotationalOpt = False,
    allow_outside: AllowOutsideOpt = False,
    force: ForceOpt = False,
) -> None:
    """Write a system as a Nastran deck (SOL 103 or 111), with PBUSHT tables for frequency-dependent mounts."""
    from mountlab.errors import InputError
    from mountlab.io.nastran import NASTRAN_SUFFIXES, dump_bdf, read_bdf, unit_system, write_bdf
    from mountlab.io.system_file import load

    if file.suffix.lower() not in NASTRAN_SUFFIXES:
        units = units or "mm-t-s"
    unit_system(units)  # a deck's units are required: refused here, before any work
    assert units is not None
    band = (fmin, fmax, points)
    f_hz = None
    if any(v is not None for v in band):
        if any(v is None for v in band):
            raise InputError("give all of --fmin, --fmax and --points, or none")
        from mountlab.analysis import frequency_grid

        assert fmin is not None and fmax is not None and points is not None
        check_frequency_count(points)
        f_hz = frequency_grid(fmin, fmax, points, spacing.value)
    if file.suffix.lower() in NASTRAN_SUFFIXES:
        system = read_bdf(file, units=units, allow_outside=allow_outside, ignore_rotational=ignore_rotational)
    else:
        system = load(file, allow_outside=allow_outside)
    note_inputs(system)
    _warn_not_in_deck(system)
    solution: Literal[103, 111] = 111 if sol is Sol.frequency_response else 103
    if output is None:
        typer.echo(dump_bdf(system, units=units, sol=solution, f_hz=f_hz), nl=False)
        return
    write_bdf(system, output, units=units, sol=solution, f_hz=f_hz)
    commit_outputs()
    _wrote(output)


def _warn_not_in_deck(system: System) -> None:
    """One ``warning:`` line listing what of the system the deck leaves out (gravity, load cases, ...)."""
    import warnings

    from mountlab.io.nastran._write import not_in_deck

    lost = not_in_deck(system)
    if lost:
        warnings.warn(
            f"the Nastran deck cannot hold {'; '.join(lost)}: they are left out (the deck has the body, the "
            "linear mounts and the force/torque excitation)",
            UserWarning,
            stacklevel=2,
        )
