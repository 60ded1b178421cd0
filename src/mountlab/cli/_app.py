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
