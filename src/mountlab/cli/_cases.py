"""Output of ``static --case NAME`` and ``static --all``: operating points of the file's load cases."""

from __future__ import annotations

from typing import Any

from mountlab.cli._app import _emit_json
from mountlab.cli._util import console as _console

__all__ = ["static_cases"]


def _mm(value: float | None) -> str:
    return "-" if value is None else f"{1e3 * value:.3g}"


def static_cases(system: Any, case: str | None, all_cases: bool, gravity: bool, json_out: bool) -> None:
    """Print one operating point (``case``) or the table over every load case (``all_cases``)."""
    from mountlab.analysis._operating import operating_point
    from mountlab.errors import InputError

    if case is not None and all_cases:
        raise InputError("give either --case NAME or --all, not both")
    if gravity:
        raise InputError("--gravity is for the linear response; a load case says 'gravity' itself")
    if all_cases and not system.load_cases:
        system.load_case("")  # the error that says the file has no load_cases
    points = [operating_point(system, c) for c in system.load_cases] if all_cases else []
    if case is not None:
        points = [operating_point(system, case)]
    if json_out:
        data = points[0].to_dict() if case is not None else {"cases": [p.to_dict() for p in points]}
        _emit_json(data)
        return
    if case is not None:
        _one(points[0])
    else:
        _table(points)


_POSE = ("x [mm]", "y [mm]", "z [mm]", "rx [mrad]", "ry [mrad]", "rz [mrad]")


def _table(points: list[Any]) -> None:
    """One row per case; with several bodies the poses go to a second table, a row per case and body."""
    import numpy as np
    from rich.markup import escape
    from rich.table import Table

    several = len(points[0].body_names) > 1 if points else False
    table = Table(title="operating points of the load cases")
    headers = (
        "case",
        "largest |d| [mm]",
        "at",
        "nearest stop",
        "travel [mm]",
        *(() if several else _POSE),
        "iter",
        "residual",
    )
    for header in headers:
        left = header in ("case", "at", "nearest stop")
        table.add_column(escape(header), justify="left" if left else "right", no_wrap=left)
    for p in points:
        flat = np.abs(p.deflection).ravel()
        j = int(np.argmax(flat))
        at = f"{p.mount_names[j // 3]}.{'uvw'[j % 3]}"
        near = p.nearest_stop()
        table.add_row(
            escape(p.case),
            f"{1e3 * flat[j]:.3g}",
            escape(at),
            "-" if near is None else escape(near[0]),
            "-" if near is None else _mm(near[1]),
            *(() if several else (f"{1e3 * v:.3g}" for v in p.displacement)),
            str(p.iterations),
            f"{p.residual:.1e}",
        )
    console = _console()
    console.print(table)
    if not several:
        return
    poses = Table(
        title="equilibrium pose of each body at its CG (rotation vector; a torque rod's about its u, v, w)"
    )
    for header in ("case", "body", *_POSE):
        left = header in ("case", "body")
        poses.add_column(escape(header), justify="left" if left else "right", no_wrap=left)
    for p in points:
        for b, (name, pose) in enumerate(zip(p.body_names, p.body_displacements, strict=True)):
            poses.add_row(
                escape(p.case) if b == 0 else "",
                escape(name),
                *(f"{1e3 * v:.3g}" for v in pose),
                end_section=b == len(p.body_names) - 1,
            )
    console.print(poses)


def _one(p: Any) -> None:
    from rich.markup import escape
    from rich.table import Table

    from mountlab.model.system import DOF_NAMES

    console = _console()
    several = len(p.body_names) > 1
    at = "each body's CG" if several else "the CG"
    body = Table(title=escape(f"load case {p.case}: equilibrium pose at {at} (rotation vector)"))
    if several:
        body.add_column("body", no_wrap=True)
    for name in DOF_NAMES:
        body.add_column(escape(f"{name} [{'mm' if name in 'xyz' else 'mrad'}]"), justify="right")
    for name, pose in zip(p.body_names, p.body_displacements, strict=True):
        body.add_row(*([escape(name)] if several else []), *(f"{1e3 * v:.4g}" for v in pose))
    console.print(body)
    mounts = Table(
        title="mount deflection, force, tangent rate and travel to the negative/positive stop along u, v, w"
    )
    mounts.add_column("mount", no_wrap=True)
    for axis in "uvw":
        mounts.add_column(escape(f"d_{axis} [mm]"), justify="right")
    for axis in "uvw":
        mounts.add_column(escape(f"F_{axis} [N]"), justify="right")
    for axis in "uvw":
        mounts.add_column(escape(f"k_{axis} [N/mm]"), justify="right")
    for axis in "uvw":
        mounts.add_column(escape(f"travel_{axis} [mm]"), justify="right", no_wrap=True)
    for i, name in enumerate(p.mount_names):
        travel = ["-" if pair is None else f"{_mm(pair[0])}/{_mm(pair[1])}" for pair in p.travel[i]]
        mounts.add_row(
            escape(name),
            *(f"{1e3 * v:.4g}" for v in p.deflection[i]),
            *(f"{v:.4g}" for v in p.force[i]),
            *(f"{1e-3 * v:.4g}" for v in p.rate[i]),
            *travel,
        )
    console.print(mounts)
    console.print(
        f"{p.iterations} Newton iterations in {p.load_steps} load step(s), residual {p.residual:.1e}",
        markup=False,
    )
