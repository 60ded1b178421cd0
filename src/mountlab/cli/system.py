"""Commands on one system file: validate, schema, modes, static."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from mountlab.cli._app import (
    AllowOutsideOpt,
    DeckUnitsOpt,
    FileArg,
    JsonOpt,
    ModesMethodChoice,
    _emit_json,
    app,
)
from mountlab.cli._util import console as _console
from mountlab.cli._util import guard as _guard


@app.command()
@_guard
def validate(
    file: FileArg,
    json_out: JsonOpt = False,
    allow_outside: AllowOutsideOpt = False,
    units: DeckUnitsOpt = None,
) -> None:
    """Check a system file: units, ranges, restraint. Exit code 2 on the first problem."""
    from mountlab.io.system_file import load

    system = load(file, allow_outside=allow_outside, units=units)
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
    units: DeckUnitsOpt = None,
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
    system = load(file, allow_outside=allow_outside, units=units)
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
    units: DeckUnitsOpt = None,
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

    system = load(file, allow_outside=allow_outside, units=units)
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
