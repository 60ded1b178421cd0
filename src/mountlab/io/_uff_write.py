"""Write a frequency response as UFF 58 records (pyuff, the ``io`` extra), for test-analysis correlation.

One dataset 164 (units code 1, SI) and then one binary dataset 58 (58b: double precision, so the values
and frequencies read back exactly; pyuff's ASCII form keeps 12 digits and 6-digit abscissae) per function:

- the CG response, node 1, directions 1-6 (x, y, z, rx, ry, rz) [m, rad]; for several bodies every body's,
  the first at node 1 and body number b (1-based, b >= 2) at node 4000 + b, each labelled ``BODY CG DOF``;
- each body point p (1-based), node 3000 + p, directions 1-3 [m];
- each mount m's force on the base, node 2000 + m (the ground grid of mountlab's Nastran decks),
  directions 1-3, global axes [N] (ordinate: reaction force).

Node numbers are those of the decks :func:`mountlab.io.nastran.write_bdf` writes. The reference is the
file's excitation: a unit torque about one axis is node 1, direction 4-6 (FRF, function type 4, per N m);
a unit force along one axis is node 1 (at the CG) or 2 (at its point), direction 1-3 (per N). Any other
excitation gives function type 0 (general) with the response itself, reference direction 0. A load on a
body other than the first has that body's CG node as reference.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError
from mountlab.io.nastran import _ids as ids
from mountlab.io.results import atomic_path
from mountlab.model.system import System

__all__ = ["uff_records", "write_uff"]

# UFF specific data types (records 8-10, field 1).
_GENERAL, _DISPLACEMENT, _REACTION_FORCE, _EXCITATION_FORCE, _FREQUENCY = 1, 8, 9, 13, 18
_FRF, _GENERAL_FUNCTION = 4, 0


class _Response(Protocol):
    @property
    def f_hz(self) -> NDArray[np.float64]: ...

    @property
    def response(self) -> NDArray[np.complex128]: ...

    @property
    def body_names(self) -> tuple[str, ...]: ...

    @property
    def body_responses(self) -> NDArray[np.complex128]: ...

    @property
    def mount_names(self) -> tuple[str, ...]: ...

    @property
    def point_names(self) -> tuple[str, ...]: ...

    @property
    def mount_force(self) -> NDArray[np.complex128]: ...

    @property
    def point_displacement(self) -> NDArray[np.complex128]: ...


def cg_node(body: int) -> int:
    """The UFF node of body number ``body`` (0-based)'s CG: 1 for the first, 4000 + (body + 1) after."""
    return ids.CG_GRID if body == 0 else ids.BODY_CG_GRID + body + 1


def _reference(system: System) -> tuple[int, int, int, str, tuple[int, int]]:
    """(function type, ref node, ref dir, unit label, (length exp, force exp)) of the excitation."""
    exc = system.excitation
    generalized = np.concatenate([exc.force, exc.torque])
    nonzero = np.flatnonzero(generalized)
    cg = cg_node(system.body_index(exc.body))
    if nonzero.size == 1 and generalized[nonzero[0]] == 1.0:
        c = int(nonzero[0])
        if c >= 3:
            return _FRF, cg, c + 1, "N m", (1, 1)
        node = ids.EXCITATION_GRID if np.any(exc.point) else cg
        return _FRF, node, c + 1, "N", (0, 1)
    return _GENERAL_FUNCTION, ids.CG_GRID, 0, "", (0, 0)


def uff_records(result: _Response, system: System, *, points: bool = True) -> list[dict[str, Any]]:
    """The datasets (pyuff dictionaries) of ``result``: 164, then one 58 per CG dof, point axis, mount axis."""
    import pyuff

    func_type, ref_node, ref_dir, ref_unit, (ref_len, ref_force) = _reference(system)
    f_hz = np.asarray(result.f_hz, dtype=float)
    if f_hz.size < 2:
        raise InputError("a UFF 58 record needs at least two frequencies; give --points 2 or more")
    name = (system.name or "mountlab")[:80]
    records: list[dict[str, Any]] = [
        pyuff.prepare_164(
            units_code=1,
            units_description="SI",
            temp_mode=1,
            length=1.0,
            force=1.0,
            temp=1.0,
            temp_offset=273.15,
        )
    ]

    def add(
        node: int,
        direction: int,
        values: Any,
        label: str,
        what: str,
        kind: int,
        unit: str,
        exps: tuple[int, int],
    ) -> None:
        per = f" per {ref_unit}" if func_type == _FRF else ""
        records.append(
            pyuff.prepare_58(
                binary=1,
                id1=f"{what}{per}"[:80],
                id2=name,
                id3="mountlab frequency response",
                id4=label[:80],
                id5="NONE",
                func_type=func_type,
                rsp_node=node,
                rsp_dir=direction,
                ref_node=ref_node,
                ref_dir=ref_dir,
                abscissa_spacing=0,
                abscissa_spec_data_type=_FREQUENCY,
                abscissa_axis_units_lab="Hz",
                ordinate_spec_data_type=kind,
                ordinate_len_unit_exp=exps[0],
                ordinate_force_unit_exp=exps[1],
                ordinate_axis_units_lab=unit,
                orddenom_spec_data_type=_EXCITATION_FORCE if func_type == _FRF else _GENERAL,
                orddenom_len_unit_exp=ref_len,
                orddenom_force_unit_exp=ref_force,
                orddenom_axis_units_lab=ref_unit or "NONE",
                data=np.asarray(values, dtype=complex),
                x=f_hz,
            )
        )

    names = result.body_names
    responses = result.response[:, None, :] if len(names) == 1 else result.body_responses
    for b, body in enumerate(names):
        owner = "CG" if len(names) == 1 else f"{body} CG"
        for d, dof in enumerate(("x", "y", "z", "rx", "ry", "rz")):
            unit, exps = ("m", (1, 0)) if d < 3 else ("rad", (0, 0))
            add(
                cg_node(b),
                d + 1,
                responses[:, b, d],
                f"{owner} {dof}",
                f"{owner} {dof} [{unit}]",
                _DISPLACEMENT,
                unit,
                exps,
            )
    if points and result.point_names:
        displacement = result.point_displacement
        for p, point in enumerate(result.point_names):
            for a, axis in enumerate("xyz"):
                add(
                    ids.POINT_GRID + p + 1,
                    a + 1,
                    displacement[:, p, a],
                    f"point {point}",
                    f"{point}.{axis} [m]",
                    _DISPLACEMENT,
                    "m",
                    (1, 0),
                )
    force = result.mount_force
    for m, mount in enumerate(result.mount_names):
        for a, axis in enumerate("xyz"):
            add(
                ids.GROUND_GRID + m + 1,
                a + 1,
                force[:, m, a],
                f"mount {mount} force on the base",
                f"{mount}.{axis} [N]",
                _REACTION_FORCE,
                "N",
                (0, 1),
            )
    return records


def write_uff(path: str | Path, result: _Response, system: System) -> None:
    """Write :func:`uff_records` to ``path`` (whole or not at all; inside the CLI's output set)."""
    try:
        import pyuff
    except ImportError:
        raise InputError(
            "writing UFF files needs pyuff; install it with: pip install 'mountlab[io]'"
        ) from None
    records = uff_records(result, system)
    with atomic_path(path) as temp:
        temp.unlink(missing_ok=True)  # pyuff appends in "add" mode; start from an empty file
        writer = pyuff.UFF(str(temp))
        # pyuff's binary writer reopens the file and leaves the new handles to be closed when they go out
        # of scope (CPython closes them at once, flushing the data) with a ResourceWarning each.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ResourceWarning)
            writer.write_sets(records, mode="overwrite")
