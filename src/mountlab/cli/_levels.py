"""``frf --level``: output of the equivalent linearisation; ``--amplitude`` for linear analyses."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from mountlab.cli._app import _emit_json, _excitation_unit, _wrote
from mountlab.cli._util import commit_outputs
from mountlab.cli._util import console as _console

__all__ = ["AmplitudeOpt", "LevelOpt", "apply_amplitude", "frf_levels"]

AmplitudeOpt = Annotated[
    str | None,
    typer.Option(
        "--amplitude",
        help="Displacement amplitude for amplitude-dependent elements in a linear analysis, with its unit "
        "(e.g. '0.1 mm'); overrides each element's reference_amplitude.",
    ),
]
LevelOpt = Annotated[
    list[float] | None,
    typer.Option(
        "--level",
        help="Equivalent linearisation of amplitude-dependent mounts at this scale on the file's "
        "excitation (Method I only). Repeatable: one response per level.",
    ),
]


def apply_amplitude(system: Any, text: str | None, option: str = "--amplitude") -> Any:
    """The system with every amplitude-dependent element at the amplitude ``text`` (None: unchanged)."""
    if text is None:
        return system
    from mountlab._units import QuantityError, parse_quantity
    from mountlab.errors import InputError
    from mountlab.model.amplitude import amplitude_elements, at_amplitude

    try:
        value = parse_quantity(text, "length")
    except QuantityError as exc:
        raise InputError(f"{option}: {exc}") from None
    from mountlab.io._amplitude_file import MAX_AMPLITUDE

    if not 0 < value <= MAX_AMPLITUDE:
        raise InputError(
            f"{option} is {text!r}; give a positive amplitude of at most {1e3 * MAX_AMPLITUDE:g} mm, e.g. '0.1 mm'"
        )
    if not amplitude_elements(system):
        raise InputError(f"{option}: the system has no amplitude-dependent element; drop {option}")
    return at_amplitude(system, value)


def frf_levels(
    system: Any,
    file: Path,
    f_hz: Any,
    levels: list[float],
    method: str,
    body_points: Any,
    outputs: tuple[Path | None, Path | None, Path | None],
    forces: bool,
    json_out: bool,
) -> None:
    """Run and report ``frf --level``."""
    from mountlab.analysis._linearise import frf_level
    from mountlab.errors import InputError

    csv, plot, uff = outputs
    if uff is not None:
        raise InputError("--uff writes one linear response; with --level use --csv or --json")
    result = frf_level(system, f_hz, levels, method=method, points=body_points)
    if csv is not None:
        from mountlab.io._levels_csv import levels_csv_text
        from mountlab.io.results import write_atomic

        write_atomic(csv, levels_csv_text(result, forces=forces, points=body_points is not None))
    if plot is not None:
        import dataclasses

        from mountlab.plotting import plot_frf, save_figure

        axes = None
        for (
            level
        ) in result.levels:  # per unit of excitation (response / level): the curves meet at small levels
            per_unit = dataclasses.replace(level.response, response=level.response.response / level.level)
            axes = plot_frf(
                per_unit, axes, label=f"level {level.level:g}", excitation_unit=_excitation_unit(system)
            )
        assert axes is not None
        figure = axes[0].get_figure(root=True)
        assert figure is not None
        figure.suptitle(f"{system.name or file}: equivalent linearisation, response / level")
        save_figure(figure, plot)
    commit_outputs()
    if json_out:
        data = result.to_dict()
        if not forces:
            for level in data["levels"]:
                level.pop("mount_force", None)
        _emit_json(data)
        return
    import numpy as np

    from mountlab.model.system import DOF_NAMES

    console = _console()
    console.print(
        f"{result.f_hz.size} frequencies {result.f_hz[0]:g}-{result.f_hz[-1]:g} Hz, method direct, "
        f"equivalent linearisation (tolerance {result.tolerance:.0e}, at most {result.max_iterations} "
        "iterations per frequency)",
        markup=False,
    )
    for level in result.levels:
        q = level.response.response
        peaks = ", ".join(
            f"{name}: {result.f_hz[int(np.argmax(np.abs(q[:, i])))]:.2f} Hz"
            for i, name in enumerate(DOF_NAMES)
            if np.any(q[:, i])
        )
        largest = ", ".join(
            f"{name} {1e3 * float(np.max(level.amplitude[:, i])):.4g} mm"
            for i, name in enumerate(level.axis_labels)
        )
        console.print(
            f"level {level.level:g}: peak of |response| per dof: {peaks}; largest amplitude {largest}; "
            f"iterations {int(level.iterations.min())}-{int(level.iterations.max())}",
            markup=False,
        )
        for jump in level.jumps:
            console.print(f"  continuation jumps at {jump.describe()}", markup=False)
    _wrote(csv, plot)
