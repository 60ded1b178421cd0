"""Write a :class:`~mountlab.model.System` as a Nastran deck (large-field format) for SOL 103 or 111.

Layout (ids in :mod:`mountlab.io.nastran._ids`): the CG is the basic origin and grid 1, with the body's
CONM2; mount i has a body grid 1000+i and a coincident ground grid 2000+i (SPC1 123456), joined by CBUSH
1000+i whose axes are CORD2R 1000+i (A at the origin, B on w, C on u: the columns of the mount's
rotation); RBE2 1 makes grid 1, the excitation grid 2 and the body grids one rigid body. Each element is
a PBUSH direction (Kelvin-Voigt: K, B; hysteretic: K, GE); a table element is a PBUSHT with TABLED1 of
k(f) and c(f) = Im K/ω at its own points; an element with a rational or mechanical model (tf, hydraulic,
Maxwell) is a PBUSHT of its K(jω) sampled on the given frequencies, with its static rate as the nominal
PBUSH value (Nastran's modes use that). The excitation is RLOAD1 30 (DAREA 31, a constant TABLED1 32);
SOL 111 adds FREQ 20 with the grid. Numbers fill 16 columns (up to 13 significant digits), so
:func:`~mountlab.io.nastran.read_bdf` gives the same system back to about 1e-13.

Several bodies: body k (0-based) has its CG grid, CONM2 and RBE2 ``ids.cg_grid(k)`` (1, then 101, 102,
...), tagged ``$ mountlab: body NAME``; a mount between two bodies joins grid 1000+i, on the RBE2 of its
first body, to the coincident grid 2000+i on its second body's RBE2 (instead of the SPC1). A torque rod is
a body tagged ``$ mountlab: torque rod NAME``: its CG grid has the rod's axes (u, v, w) as its displacement
system (CD = CORD2R of the same id) and SPC component 4 holds its spin, which is no coordinate.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError
from mountlab.io.nastran import _ids as ids
from mountlab.io.nastran._units import UnitSystem, unit_system
from mountlab.io.results import write_atomic
from mountlab.model.curves import Curve
from mountlab.model.elements import Element, Hysteretic, KelvinVoigt, Table
from mountlab.model.system import DOF_NAMES, System

__all__ = ["dump_bdf", "not_in_deck", "write_bdf"]

# Element kinds whose dependence on the motion's amplitude a deck cannot hold (written at their
# reference amplitude).
_AMPLITUDE_KINDS = ("amplitude-table", "payne")

FloatArray = NDArray[np.float64]
Field = str | int | float | None


def _real(value: float) -> str:
    """``value`` in at most 16 characters, Nastran style (``1.5+3``, ``.25``), as exact as fits."""
    v = float(value)
    if v == 0.0:
        return "0."
    if not np.isfinite(v):
        raise ValueError(f"cannot write the non-finite number {v} into a deck")
    shortest = repr(v)  # the shortest text that reads back as v
    candidates = [shortest] if "e" in shortest or "." in shortest else []
    exact = next(d for d in range(1, 18) if float(f"{v:.{d}g}") == v)
    candidates += [f"{v:.{d}g}" for d in range(exact, 0, -1)]
    for candidate in candidates:
        mantissa, _, exponent = candidate.partition("e")
        if "." not in mantissa:
            mantissa += "."
        mantissa = mantissa.rstrip("0") if "." in mantissa and not exponent else mantissa
        if mantissa.startswith("0."):
            mantissa = mantissa[1:]
        elif mantissa.startswith("-0."):
            mantissa = "-" + mantissa[2:]
        text = mantissa + (f"{int(exponent):+d}" if exponent else "")
        if len(text) <= 16:
            return text
    raise ValueError(f"cannot write {v!r} in 16 characters")  # pragma: no cover - 1 digit always fits


def _text(value: Field) -> str:
    if value is None:
        return ""
    if isinstance(value, bool):  # pragma: no cover - no card takes a bool
        raise TypeError("no boolean fields")
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return _real(float(value))
    return str(value)


def _card(name: str, fields: list[Field]) -> list[str]:
    """The large-field lines of one card: 4 fields of 16 columns per line, continuations with ``*``."""
    texts = [_text(v) for v in fields] or [""]
    lines = []
    for start in range(0, len(texts), 4):
        head = f"{name}*" if start == 0 else "*"
        lines.append((f"{head:<8}" + "".join(f"{t:>16}" for t in texts[start : start + 4])).rstrip())
    return lines


def _pad(fields: list[Field], width: int) -> list[Field]:
    return fields + [None] * (-len(fields) % width)


def _tabled1(tid: int, x: FloatArray, y: FloatArray) -> list[str]:
    points: list[Field] = [float(v) for pair in zip(x, y, strict=True) for v in pair]
    return _card("TABLED1", [tid, "LINEAR", "LINEAR", None, None, None, None, None, *points, "ENDT"])


def _sampled(
    element: Element, f_hz: FloatArray | None, where: str
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(f [Hz], k [N/m], c [N s/m]) of an element with a model, sampled on ``f_hz``."""
    if f_hz is None:
        raise InputError(
            f"{where}: the {element.kind} element needs a frequency band to be written as PBUSHT tables of "
            "its K(jω); give --fmin, --fmax and --points"
        )
    f = np.asarray(f_hz, dtype=float)
    if f.size < 2 or np.any(f <= 0) or np.any(np.diff(f) <= 0):
        raise InputError(f"{where}: the sampling frequencies must be positive and increasing (at least two)")
    value = element.dynamic_stiffness(2 * np.pi * f)
    k, c = value.real, value.imag / (2 * np.pi * f)
    if np.any(k <= 0) or np.any(c < 0):
        raise InputError(
            f"{where}: the {element.kind} element's K(jω) has Re K <= 0 or Im K < 0 on the band; a PBUSHT "
            "table needs k > 0 and c >= 0: choose another band"
        )
    return f, k, c


def _body_cards(system: System, units: UnitSystem) -> list[str]:
    """Each body's CG grid and CONM2 (and for a torque rod its axes as the grid's displacement system)."""
    several = system.n_bodies > 1
    rods = {rod.name for rod in system.torque_rods}
    lines = [] if several else ["$ body: CG grid, mass and inertia about the CG"]
    for b, body in enumerate(system.bodies):
        gid = ids.cg_grid(b)
        grid: list[Field] = [gid, 0, *(float(v) for v in body.cg / units.length)]
        if np.any(body.axes != np.eye(3)):
            a = body.axes
            lines += _card(
                "CORD2R", [gid, 0, 0.0, 0.0, 0.0, *(float(v) for v in a[:, 2]), *map(float, a[:, 0])]
            )
            grid.append(gid)
        lines += _card("GRID", grid)
        if several:  # the tag is read from the comments before the CONM2
            kind = "torque rod" if body.name in rods else "body"
            lines.append(f"$ mountlab: {kind} {body.name}")
        # Body.inertia is about the body's axes; CONM2 (CID 0) takes it in basic axes, with
        # I21 = ∫x1 x2 dm, the negative of the tensor entry (its Remark 6).
        j = body.axes @ body.inertia @ body.axes.T / units.inertia
        inertia = [j[0, 0], -j[1, 0], j[1, 1], -j[2, 0], -j[2, 1], j[2, 2]]
        lines += _card(
            "CONM2", [gid, gid, 0, body.mass / units.mass, 0.0, 0.0, 0.0, None, *map(float, inertia)]
        )
    return lines


def _mount_cards(system: System, units: UnitSystem, f_hz: FloatArray | None) -> list[str]:
    lines: list[str] = []
    length, stiffness, damping = units.length, units.stiffness, units.damping
    for i, mount in enumerate(system.mounts, start=1):
        body_grid, ground_grid, eid = ids.BODY_GRID + i, ids.GROUND_GRID + i, ids.ELEMENT + i
        at = [float(v) for v in mount.position / length]
        r = mount.rotation
        lines.append(f"$ mount {mount.name}")
        lines += _card("GRID", [body_grid, 0, *at])
        lines += _card("GRID", [ground_grid, 0, *at])
        lines += _card(
            "CORD2R", [eid, 0, 0.0, 0.0, 0.0, *(float(v) for v in r[:, 2]), *(float(v) for v in r[:, 0])]
        )
        nominal: dict[str, list[Field]] = {"K": [], "B": [], "GE": []}
        table_ids: dict[str, list[Field]] = {"K": [None] * 3, "B": [None] * 3}
        notes: list[str] = []
        for j, (axis, element) in enumerate(zip("uvw", mount.elements, strict=True)):
            where = f"mount {mount.name}, {axis}"
            ge: float | None = None
            if isinstance(element, KelvinVoigt):
                k, c = element.k, element.c
            elif isinstance(element, Hysteretic):
                k, c, ge = element.k, 0.0, element.loss_factor
            else:
                if isinstance(element, Table):
                    f, kf, cf = element.f_hz, element.k, element.c
                    k, c = float(kf[0]), float(cf[0])
                else:
                    f, kf, cf = _sampled(element, f_hz, where)
                    k, c = element.reference_stiffness(), 0.0
                    notes.append(
                        f"$ {axis}: {element.describe()}; PBUSHT tables of its K(jw) at {f.size} frequencies "
                        f"{f[0]:g}-{f[-1]:g} Hz; Nastran's modes use the nominal (static) K"
                    )
                tk, tb = ids.TABLE + 10 * i + j, ids.TABLE + 10 * i + 3 + j
                table_ids["K"][j], table_ids["B"][j] = tk, tb
                notes += _tabled1(tk, f / units.frequency, kf / stiffness)
                notes += _tabled1(tb, f / units.frequency, cf / damping)
            nominal["K"].append(k / stiffness)
            nominal["B"].append(c / damping)
            nominal["GE"].append(ge)
        fields: list[Field] = [eid, "K", *nominal["K"], None, None, None]
        fields += _pad(["B", *nominal["B"]], 8)
        if any(g is not None for g in nominal["GE"]):
            fields += _pad(["GE", *(0.0 if g is None else g for g in nominal["GE"])], 8)
        lines += _card("PBUSH", fields)
        if any(t is not None for t in table_ids["K"]):
            pbusht: list[Field] = [eid, "K", *table_ids["K"], None, None, None]
            pbusht += _pad(["B", *table_ids["B"]], 8)
            lines += _card("PBUSHT", pbusht)
        lines += notes
        lines.append(f"$ mountlab: mount {mount.name}")
        lines += _card("CBUSH", [eid, eid, body_grid, ground_grid, None, None, None, eid])
    return lines


def _excitation_cards(system: System, units: UnitSystem) -> tuple[list[str], list[int]]:
    """The load set (RLOAD1 30, DAREA 31, TABLED1 32) and the extra body grids it needs."""
    exc = system.excitation
    if not np.any(exc.generalized):  # no load (a base excitation is not written: not_in_deck)
        return [], []
    lines: list[str] = []
    grids: list[int] = []
    loaded = system.body_index(exc.body)
    cg_grid = ids.cg_grid(loaded)
    force_grid = cg_grid
    if np.any(exc.force) and np.any(exc.point):
        force_grid = ids.EXCITATION_GRID
        grids.append(force_grid)
        at = (system.bodies[loaded].cg + exc.point) / units.length
        lines += _card("GRID", [force_grid, 0, *(float(v) for v in at)])
    for c in range(3):
        if exc.force[c]:
            lines += _card("DAREA", [ids.DAREA, force_grid, c + 1, float(exc.force[c] / units.force)])
        if exc.torque[c]:
            lines += _card("DAREA", [ids.DAREA, cg_grid, c + 4, float(exc.torque[c] / units.moment)])
    lines += _card("RLOAD1", [ids.RLOAD, ids.DAREA, None, None, ids.LOAD_TABLE])
    lines += _tabled1(ids.LOAD_TABLE, np.array([0.0, 1.0]), np.array([1.0, 1.0]))
    return lines, grids


def _axes(system: System, keep: Callable[[Curve | None, Element], bool]) -> list[str]:
    return [
        f"{m.name}.{a}"
        for m in system.mounts
        for a, curve, element in zip("uvw", m.curves, m.elements, strict=True)
        if keep(curve, element)
    ]


def not_in_deck(system: System) -> tuple[str, ...]:
    """What of ``system`` a deck of :func:`dump_bdf` leaves out (it holds the body, the linear mounts
    and a force/torque excitation), one phrase per kind, e.g. ``"gravity"``; empty when nothing is lost.
    """
    lost: list[str] = []
    if system.gravity is not None:
        lost.append("gravity")
    if system.load_cases:
        names = ", ".join(c.name for c in system.load_cases)
        lost.append(
            f"{len(system.load_cases)} load case{'s' if len(system.load_cases) > 1 else ''} ({names})"
        )
    curves = _axes(system, lambda c, e: c is not None)
    if curves:
        lost.append(f"the static force-deflection curves of {', '.join(curves)}")
    stops = _axes(system, lambda c, e: c is not None and c.has_stops)
    if stops:
        lost.append(f"the stops of {', '.join(stops)}")
    amplitude = _axes(system, lambda c, e: e.kind in _AMPLITUDE_KINDS)
    if amplitude:
        lost.append(
            f"the amplitude dependence of {', '.join(amplitude)} (written at its reference amplitude)"
        )
    base = system.excitation.base
    if base is not None and not base.is_zero:
        lost.append("the base excitation")
    return tuple(lost)


def dump_bdf(
    system: System,
    *,
    units: str = "mm-t-s",
    sol: Literal[103, 111] = 103,
    f_hz: FloatArray | None = None,
) -> str:
    """The deck of ``system`` in ``units`` for SOL 103 (modes) or 111 (modal frequency response).

    Parameters
    ----------
    f_hz : ndarray, shape (n,) [Hz], optional
        SOL 111's frequencies (FREQ), and where elements with a model (tf, hydraulic, Maxwell) are
        sampled as PBUSHT tables; required for either.
    """
    u = unit_system(units)
    if system.n_bodies > ids.MAX_BODIES:
        raise InputError(f"a deck holds at most {ids.MAX_BODIES} bodies; the system has {system.n_bodies}")
    if system.receivers or system.measured_receivers:
        names = (*system.receiver_names, *(m.name for m in system.measured_receivers))
        raise InputError(
            f"the Nastran writer handles rigid bodies; the system has the flexible receiver(s) "
            f"{', '.join(names)}: export a system without receivers"
        )
    if sol not in (103, 111):
        raise InputError(f"--sol {sol}: give 103 (modes) or 111 (modal frequency response)")
    if sol == 111 and f_hz is None:
        raise InputError("SOL 111 needs frequencies: give --fmin, --fmax and --points")
    name = " ".join((system.name or "mountlab system").split())
    head = [
        f"$ written by mountlab{' from ' + system.source if system.source else ''}",
        f"$ units {u.name}: {u.description}; the basic origin is the CG",
        f"SOL {sol}",
        "CEND",
        f"TITLE = {name[:64]}",
        "ECHO = NONE",
        f"SPC = {ids.SPC}",
        f"METHOD = {ids.EIGRL}",
    ]
    if sol == 111:
        head += [
            f"FREQUENCY = {ids.FREQ}",
            f"DLOAD = {ids.RLOAD}",
            "DISPLACEMENT(PHASE) = ALL",
            "FORCE(PHASE) = ALL",
        ]
    else:
        head += ["DISPLACEMENT = ALL"]
    lost = not_in_deck(system)
    if lost:  # comment lines within 72 columns, as the deck's cards
        import textwrap

        note = f"not in this deck (Nastran's linear cards cannot hold them): {'; '.join(lost)}"
        head[2:2] = [f"$ {line}" for line in textwrap.wrap(note, 70, break_on_hyphens=False)]
    head.append("BEGIN BULK")
    bulk = [f"$ mountlab: name {name}", *_body_cards(system, u)]
    excitation, extra = _excitation_cards(system, u)
    bulk += _mount_cards(system, u, f_hz)
    # Each body's rigid set: its CG grid, the mount grids on it (1000+i on a mount's first body, 2000+i on
    # its second) and the excitation grid of the loaded body; the other 2000+i are the fixed base.
    members: list[list[int]] = [[] for _ in system.bodies]
    members[system.body_index(system.excitation.body)] += extra
    fixed = []
    for i, mount in enumerate(system.mounts, start=1):
        a, b = system.mount_bodies(mount)
        members[a].append(ids.BODY_GRID + i)
        if b is None:
            fixed.append(ids.GROUND_GRID + i)
        else:
            members[b].append(ids.GROUND_GRID + i)
    bulk += [
        "$ the rigid body and the fixed base"
        if system.n_bodies == 1
        else "$ the rigid bodies and the fixed base"
    ]
    for b, grids in enumerate(members):
        gid = ids.cg_grid(b)
        bulk += _card("RBE2", [ids.RIGID if b == 0 else gid, gid, 123456, *grids])
    if fixed:
        bulk += _card("SPC1", [ids.SPC, 123456, *fixed])
    for b, body in enumerate(system.bodies):
        kept = system.dofs if b == 0 else body.dofs
        held = "".join(str(i + 1) for i, d in enumerate(DOF_NAMES) if d not in kept)
        if held:
            bulk += _card("SPC", [ids.SPC, ids.cg_grid(b), held, 0.0])
    bulk += _card("EIGRL", [ids.EIGRL, None, None, system.n_dof])
    bulk += excitation
    if sol == 111:
        assert f_hz is not None
        bulk += _card("FREQ", [ids.FREQ, *(float(f / u.frequency) for f in np.asarray(f_hz, dtype=float))])
    return "\n".join([*head, *bulk, "ENDDATA", ""])


def write_bdf(
    system: System,
    path: str | Path,
    *,
    units: str = "mm-t-s",
    sol: Literal[103, 111] = 103,
    f_hz: FloatArray | None = None,
) -> None:
    """Write :func:`dump_bdf` to ``path``, whole or not at all."""
    write_atomic(path, dump_bdf(system, units=units, sol=sol, f_hz=f_hz))
