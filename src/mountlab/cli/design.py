"""Coupling and design commands: coupling, focalize, decouple, optimize."""

from __future__ import annotations

from enum import Enum
from pathlib import Path
from typing import Annotated, Any

import typer

from mountlab.cli._app import (
    NO_GEOMETRIC,
    AllowOutsideOpt,
    CaseOpt,
    DeckUnitsOpt,
    FileArg,
    ForceOpt,
    GeometricOpt,
    JsonOpt,
    ModesMethodChoice,
    _emit_json,
    app,
    at_case,
)
from mountlab.cli._util import (
    MAX_FREQUENCIES,
    check_frequency_count,
    commit_outputs,
    note_inputs,
)
from mountlab.cli._util import console as _console
from mountlab.cli._util import guard as _guard

RESPONSE_INDEX_OMITTED = (
    "response index: not computed, because it needs a frequency response over a band and no --fmin "
    "was given; add --fmin HZ (and --fmax, --points) to compute it"
)


@app.command("coupling")
@_guard
def coupling_command(
    file: FileArg,
    allow_outside: AllowOutsideOpt = False,
    units: DeckUnitsOpt = None,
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
    case: CaseOpt = None,
    geometric_stiffness: GeometricOpt = False,
    body: Annotated[
        str | None,
        typer.Option(
            "--body",
            help="For several bodies: only this body (default every body but the torque rods), on its own "
            "mounts with the other bodies held fixed, and the system's modes seen from it.",
        ),
    ] = None,
    json_out: JsonOpt = False,
) -> None:
    """Torque roll axis, elastic centre, modal coupling indices and the TRA decoupling check; with
    --fmin also the response-based index. For several bodies, each body's (see --body)."""
    from mountlab.analysis._blocked import body_system
    from mountlab.analysis._frf import frequency_grid
    from mountlab.design._body_coupling import body_coupling
    from mountlab.design._coupling import coupling
    from mountlab.io.system_file import load

    check_frequency_count(points)
    f_hz = None if fmin is None else frequency_grid(fmin, fmax, points, "lin")
    system = load(file, allow_outside=allow_outside, units=units)
    if body is not None:
        body_system(system, body)  # an unknown name or a rod: one line, before any work
    system = at_case(system, case, geometric_stiffness, NO_GEOMETRIC)
    if system.n_bodies > 1:
        bodies = None if body is None else (body,)
        several = body_coupling(system, method.value, bodies=bodies, f_hz=f_hz)
        if json_out:
            data = several.to_dict()
            if f_hz is None:
                data["response_note"] = RESPONSE_INDEX_OMITTED
            _emit_json(data)
            return
        for entry in several.bodies:
            _print_body(entry)
        return
    report = coupling(system, method.value, f_hz=f_hz, body=body)
    if json_out:
        data = report.to_dict()
        if report.response is None:
            data["response_note"] = RESPONSE_INDEX_OMITTED
        _emit_json(data)
        return
    _print_report(report, "")


def _ke_table(title: str, result: Any, share: str | None = None) -> Any:
    """A rich table of modes: mode, f, kind, (the body's share), KE fractions %, TRA alignment."""
    from rich.markup import escape
    from rich.table import Table

    from mountlab.model.system import DOF_NAMES

    table = Table(title=escape(title))
    for header in ("mode", "f [Hz]", "kind", *(() if share is None else (share,))):
        table.add_column(escape(header))
    for name in DOF_NAMES:
        table.add_column(f"KE {name} %", justify="right")
    table.add_column("TRA align", justify="right")
    for r, f in enumerate(result.natural_frequencies_hz):
        cells = [f"{100 * result.body_share[r]:.1f}"] if share is not None else []
        table.add_row(
            str(r + 1),
            f"{f:.3f}",
            result.kinds[r],
            *cells,
            *(f"{100 * v:.1f}" for v in result.ke_fractions[r]),
            f"{result.tra_alignment[r]:.4f}",
        )
    return table


def _print_body(entry: Any) -> None:
    """One body of several: its blocked report, then the system's modes seen from it."""
    from rich.markup import escape

    console = _console()
    console.rule(escape(f"{entry.body}: on its own mounts, the other bodies held fixed"))
    _print_report(entry.blocked, "blocked ")
    for result in (entry.real, entry.modal) if entry.modal is not entry.real else (entry.real,):
        title = (
            f"system {result.method} modes seen from {entry.body}: its share and its KE fractions (within it)"
        )
        console.print(_ke_table(title, result, f"{entry.body} %"))
        console.print(
            f"{entry.body} roll mode {result.roll_mode + 1} of the system ({result.method}): roll "
            f"{100 * result.roll_purity:.2f} % within {entry.body}, which has "
            f"{100 * result.roll_share:.1f} % of the mode's energy",
            markup=False,
        )


def _print_report(report: Any, prefix: str) -> None:
    """The text output of one body's coupling report (``prefix``: ``"blocked "`` for one of several)."""
    import numpy as np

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
        console.print(
            _ke_table(f"{prefix}{result.method} modes: kinetic-energy fractions and TRA alignment", result)
        )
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
    from mountlab.design._focalize import focalize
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
    case: Annotated[
        str | None,
        typer.Option(
            "--case",
            help="Decouple the roll mode at the operating point of this load case, solved again for every "
            "candidate design (--output writes the unloaded design).",
        ),
    ] = None,
    geometric_stiffness: GeometricOpt = False,
    units: DeckUnitsOpt = None,
) -> None:
    """Find mount positions, orientations or rates that decouple the roll mode of the complex system."""
    from mountlab.design._decouple import decouple as decouple_fn
    from mountlab.errors import InputError
    from mountlab.io.spec_file import parse_vary
    from mountlab.io.system_file import load

    if not 0 < goal <= 1:
        raise InputError(
            f"--goal is {goal:g}; give a kinetic-energy fraction above 0 and at most 1, e.g. 0.999"
        )
    system = load(file, allow_outside=allow_outside, units=units)
    note_inputs(system)
    at_case(system, None, geometric_stiffness, NO_GEOMETRIC)
    if case is not None:
        system.load_case(case)  # an unknown name: the error lists the cases
    variables = [parse_vary(text, system) for text in vary]
    result = decouple_fn(
        system, variables, method.value, target, starts=starts, seed=seed, purity_goal=goal, case=case
    )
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
    case: Annotated[
        str | None,
        typer.Option(
            "--case",
            help="Judge the modal requirements at the operating point of this load case, solved again for "
            "every design (the static limits use every load case of the file).",
        ),
    ] = None,
    geometric_stiffness: GeometricOpt = False,
    units: DeckUnitsOpt = None,
) -> None:
    """Optimise mount positions, orientations and rates against a spec; prints a before/after table."""
    import dataclasses

    from mountlab.design._optimize import optimize as optimize_fn
    from mountlab.io.spec_file import load_spec
    from mountlab.io.system_file import load

    system = load(file, allow_outside=allow_outside, units=units)
    note_inputs(system)
    at_case(system, None, geometric_stiffness, NO_GEOMETRIC)
    design = load_spec(spec, system)
    overrides: dict[str, Any] = {}
    if case is not None:
        system.load_case(case)  # an unknown name: the error lists the cases
        overrides["case"] = case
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
