"""Commands on one system file: validate, schema, modes, static."""

from __future__ import annotations

from typing import Annotated, Any

import typer

from mountlab.cli._app import (
    AllowOutsideOpt,
    CaseOpt,
    DeckUnitsOpt,
    FileArg,
    GeometricOpt,
    JsonOpt,
    ModesMethodChoice,
    _emit_json,
    app,
    at_case,
)
from mountlab.cli._levels import AmplitudeOpt, apply_amplitude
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
    if system.measured_receivers:  # the FRF pairs the mounts and targets need, as every analysis checks
        from mountlab.analysis._receiver_fbs import check_measured_receivers

        check_measured_receivers(system)
    noncausal = [f"{m.name}.{a}" for m, a, e in system.elements() if not e.causal]
    if system.load_cases:  # every load case must have an equilibrium
        from mountlab.analysis._operating import operating_point

        for case in system.load_cases:
            operating_point(system, case)
    if json_out:
        _emit_json(
            {
                "valid": True,
                "name": system.name,
                "mounts": len(system.mounts),
                "load_cases": [c.name for c in system.load_cases],
                "non_causal_elements": noncausal,
            }
        )
        return
    console = _console()
    cases = f", {len(system.load_cases)} load cases in equilibrium" if system.load_cases else ""
    bodies = f"{system.n_bodies} bodies ({', '.join(system.body_names)}), " if system.n_bodies > 1 else ""
    for receiver in system.receivers:
        bodies += f"receiver {receiver.name} ({receiver.n_modes} modes{', rigid body' if receiver.rigid_body else ''}, {receiver.n_nodes} nodes), "
    console.print(f"{file}: valid, {bodies}{len(system.mounts)} mounts{cases}", markup=False)
    for mount, axis, element in system.elements():
        curve = mount.curves["uvw".index(axis)]
        static = "" if curve is None else f"; static {curve.describe()}"
        console.print(f"  {mount.name}.{axis}: {element.describe()}{static}", markup=False)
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
    amplitude: AmplitudeOpt = None,
    case: CaseOpt = None,
    geometric_stiffness: GeometricOpt = False,
    json_out: JsonOpt = False,
) -> None:
    """Natural frequencies, damping ratios and kinetic-energy fractions of each mode."""
    from mountlab.analysis._modes import modes as modes_fn
    from mountlab.analysis._real import RealModes
    from mountlab.errors import InputError
    from mountlab.io.system_file import load

    if reference_frequency < 0:
        raise InputError(f"--reference-frequency is {reference_frequency:g} Hz; give a frequency >= 0 Hz")
    system = apply_amplitude(load(file, allow_outside=allow_outside, units=units), amplitude)
    real = "real modes need a symmetric stiffness; use --method mechanical, tf or tf-paper"
    system = at_case(system, case, geometric_stiffness, real if method.value == "real" else None)
    result = modes_fn(system, method.value, reference_frequency_hz=reference_frequency)
    if json_out:
        _emit_json(result.to_dict() | ({"case": case} if case is not None else {}))
        return
    from rich.table import Table

    from mountlab.model.system import DOF_NAMES

    at = (
        ""
        if case is None
        else f" at load case {case}" + (" (with geometric stiffness)" if geometric_stiffness else "")
    )
    if isinstance(result, RealModes):
        title = f"{system.name or file}{at}: real modes (mount stiffness at {reference_frequency:g} Hz)"
        fractions = result.ke_fractions
        kinds = ("body",) * len(result.dominant)
    else:
        which = "adjoint" if adjoint else "right"
        title = f"{system.name or file}{at}: complex modes, method {result.method}, KE from {which} vectors"
        fractions = result.ke_fractions_adjoint if adjoint else result.ke_fractions
        # A growing mode (ζ < 0) says so in its kind cell: "body, unstable".
        kinds = tuple(
            k + (", unstable" if u else "") for k, u in zip(result.kinds, result.unstable, strict=True)
        )
    from rich.markup import escape

    several = len(result.body_names) > 1 or bool(result.receiver_names)
    shares: list[list[str]] = [[] for _ in kinds]
    if several:
        if adjoint:
            raise InputError("--adjoint shows one body's fractions; for several bodies use --json")
        # Each row: the KE of the body with the largest share, normalised within it, and every share
        # (the bodies', then each receiver's: its modal kinetic energy).
        import numpy as np

        top = np.argmax(result.body_share, axis=1)
        rows = np.arange(top.size)
        within = result.body_share[rows, top][:, None]
        picked = result.ke_fractions_bodies[rows, top]
        fractions = np.divide(picked, within, out=np.zeros_like(picked), where=within > 0)
        shares = [
            [f"{100 * v:.1f}" for v in row] for row in np.hstack([result.body_share, result.receiver_share])
        ]
        title += "; KE of the body with the largest share, within it"
    table = Table(title=escape(title))
    for header in ("mode", "f [Hz]", "zeta [%]", "kind", "dominant"):
        table.add_column(escape(header), justify="left" if header in ("kind", "dominant") else "right")
    for name in DOF_NAMES:
        table.add_column(f"KE {name} %", justify="right")
    for name in (*result.body_names, *result.receiver_names) if several else ():
        table.add_column(escape(f"{name} %"), justify="right")
    for r, f in enumerate(result.natural_frequencies_hz):
        table.add_row(
            str(r + 1),
            f"{f:.3f}",
            f"{100 * result.damping_ratios[r]:.2f}",
            kinds[r],
            result.dominant[r],
            *(f"{100 * v:.1f}" for v in fractions[r]),
            *shares[r],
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
            help="Add the body weight, m g [N] with g = 9.80665 m/s², along -z of the file at the CG (with "
            "several bodies, every body's weight at its CG).",
        ),
    ] = False,
    case: Annotated[
        str | None,
        typer.Option(
            "--case",
            help="The exact-kinematics equilibrium of this load case on the mounts' curves (instead of the "
            "linear response to the excitation), with tangent rates and travel to the stops.",
        ),
    ] = None,
    all_cases: Annotated[
        bool,
        typer.Option("--all", help="A table over every load case: largest deflection, nearest stop, pose."),
    ] = False,
    amplitude: AmplitudeOpt = None,
    json_out: JsonOpt = False,
) -> None:
    """Static deflection of the body and of each mount under the file's excitation (and, with --gravity,
    the body weight), or at the equilibrium of a load case (--case, --all)."""
    import numpy as np

    from mountlab.analysis._static import static as static_fn
    from mountlab.io.system_file import load

    system = apply_amplitude(load(file, allow_outside=allow_outside, units=units), amplitude)
    if case is not None or all_cases:
        from mountlab.cli._cases import static_cases

        static_cases(system, case, all_cases, gravity, json_out)
        return
    if gravity and system.receivers:
        from mountlab.errors import InputError

        raise InputError(
            "--gravity adds the bodies' weights; a flexible receiver's static load path is not modelled: "
            "remove --gravity, or give the loads as the excitation"
        )
    if gravity and system.n_bodies > 1:  # every body's weight at its CG
        result = static_fn(system, gravity=np.array([0.0, 0.0, -STANDARD_GRAVITY]))
    else:
        result = static_fn(with_gravity(system) if gravity else system)
    if json_out:
        _emit_json(result.to_dict())
        return
    from rich.markup import escape
    from rich.table import Table

    from mountlab.model.system import DOF_NAMES

    console = _console()
    body = Table(title="static body displacement at the CG")
    several = len(result.body_names) > 1
    if several:
        body.add_column("body")
    for name in DOF_NAMES:
        body.add_column(escape(f"{name} [{'mm' if name in 'xyz' else 'mrad'}]"), justify="right")
    for b, values in enumerate(result.body_displacements):
        body.add_row(
            *([escape(result.body_names[b])] if several else []), *(f"{1e3 * v:.4g}" for v in values)
        )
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
    if result.target_names:
        targets = Table(title="target displacement")
        targets.add_column("target")
        targets.add_column(escape("displacement [mm]"), justify="right")
        for name, value in zip(result.target_names, result.target_displacements, strict=True):
            targets.add_row(escape(name), f"{1e3 * value:.4g}")
        console.print(targets)
