"""The typer application and what its commands share: option types, method choices, output helpers."""

from __future__ import annotations

import json
import sys
from enum import Enum
from pathlib import Path
from typing import Annotated, Any

import typer

from mountlab.cli._util import (
    MountlabTyper,
    recorded_warnings,
)
from mountlab.cli._util import console as _console

app = MountlabTyper(
    name="mountlab",
    help="Rigid-body mounting systems with frequency-dependent mounts: modes, coupling, responses.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _emit_json(data: Any) -> None:
    found = recorded_warnings()
    if found and isinstance(data, dict):
        data = {**data, "warnings": found}
    sys.stdout.write(json.dumps(data, indent=2, allow_nan=False) + "\n")


FileArg = Annotated[
    Path,
    typer.Argument(
        help="System file (.yaml, .json or .toml) or Nastran deck (.bdf, .dat, .nas; give --units).",
        show_default=False,
    ),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print only JSON (SI units, fractions 0..1).")]
AllowOutsideOpt = Annotated[
    bool,
    typer.Option(
        "--allow-outside",
        help="Let the system file name data files (tables, fits) outside its own folder tree.",
    ),
]

DeckUnitsOpt = Annotated[
    str | None,
    typer.Option(
        "--units",
        help="Unit system of a Nastran deck (SI, mm-t-s, mm-kg-ms, mm-kg-s, mm-g-ms, m-t-s, cm-g-s, "
        "in-lbf-s, ft-lbf-s); required for decks, refused for system files.",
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


CaseOpt = Annotated[
    str | None,
    typer.Option(
        "--case",
        help="Analyse at the operating point of this load case of the file (its static equilibrium on the "
        "mounts' curves, with each dynamic element scaled by k_t(d0)/k_t(0)).",
    ),
]
GeometricOpt = Annotated[
    bool,
    typer.Option(
        "--geometric-stiffness",
        help="With --case: add the geometric (preload) part of the exact tangent stiffness (asymmetric); "
        "accepted by modes (not --method real), frf, impulse and transient.",
    ),
]


def at_case(system: Any, case: str | None, geometric: bool = False, refuse: str | None = None) -> Any:
    """The system at the operating point of ``case`` (unchanged without ``--case``).

    ``refuse``: the command's reason for not taking ``--geometric-stiffness`` (None: it takes it).
    """
    from mountlab.errors import InputError

    if geometric and refuse is not None:
        raise InputError(f"--geometric-stiffness: {refuse}")
    if case is None:
        if geometric:
            raise InputError("--geometric-stiffness needs --case NAME (the preload of a load case)")
        return system
    from mountlab.analysis._operating import operating_point

    return operating_point(system, case, geometric_stiffness=geometric).system


NO_GEOMETRIC = (
    "this command needs a symmetric stiffness or changes the design, and the geometric stiffness is "
    "asymmetric; it is accepted by modes (complex methods), frf, impulse and transient"
)
