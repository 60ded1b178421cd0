"""Flexible receivers of a system file (``bodies:`` entries with ``modal:``), their mode CSV and ``targets:``.

Called by :mod:`mountlab.io.system_file`. The mode file has one row per elastic mode::

    frequency [Hz],damping [1],fl.x [kg^-0.5],fl.y [kg^-0.5],fl.z [kg^-0.5],...

the natural frequency, the modal (viscous) damping ratio and each node's mass-normalised translations in
global axes, every node of ``nodes:`` with its three columns and no other column. Units are in the header
(or in a second row, or ``# units: SI``); lines starting with ``#`` are comments. Every problem names the
file, the line and the field.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import numpy as np

from mountlab._units import QuantityError, parse_unit, short_repr
from mountlab.errors import InputError, SourceLocation
from mountlab.io._csv import _NAME_UNIT, _float, data_rows, missing_unit, not_a_finite_number
from mountlab.io._schema import BodySpec, ReceiverBodySpec, SystemSpec
from mountlab.model.body import Body
from mountlab.model.measured_receiver import MeasuredReceiver
from mountlab.model.receiver import NODE_POSITION_TOLERANCE, TARGET_AXES, ModalReceiver, Target

__all__ = [
    "MAX_MODES",
    "MAX_MODE_FREQUENCY_HZ",
    "MAX_MODE_SHAPE",
    "modes_csv",
    "receiver_nodes",
    "receiver_parts",
]

# Most modes in one receiver file: a reduced vehicle model has tens to hundreds.
MAX_MODES = 2000
# Highest natural frequency [Hz] of a mode: far above any mounting analysis (structure-borne noise ends
# near 10 kHz).
MAX_MODE_FREQUENCY_HZ = 1.0e5
# Largest |φ| [kg^-0.5] of a mass-normalised shape: a 1e-8 kg modal mass, below any structure's point.
MAX_MODE_SHAPE = 1.0e4
_FREQUENCY = ("frequency", "f", "freq")
_DAMPING = ("damping", "zeta", "damping ratio")
_EXAMPLE = "frequency [Hz],damping [1],fl.x [kg^-0.5],fl.y [kg^-0.5],fl.z [kg^-0.5]"


class _Builder(Protocol):
    si: bool

    def error(self, message: str, *loc: str | int) -> InputError: ...

    def lengths(self, values: list[float], *loc: str | int) -> None: ...

    def body(self, spec: BodySpec, *at: str | int) -> Body: ...

    def data_file(self, name: str, what: str, *loc: str | int) -> Path: ...


def receiver_parts(
    builder: _Builder, spec: SystemSpec, origin: np.ndarray, measured: Sequence[MeasuredReceiver] = ()
) -> tuple[list[ModalReceiver], list[Target]]:
    """The receivers (node positions and CGs moved into the model's frame, origin at the first body's CG)
    and the targets; checks that mounts at a receiver node sit at the node (``measured``: the receivers
    from FRFs, io/_receiver_frf.py, whose nodes mounts and targets may name too)."""
    receivers: list[ModalReceiver] = []
    for i, entry in enumerate(spec.bodies or ()):
        if isinstance(entry, ReceiverBodySpec):
            receivers.append(_receiver(builder, entry, i, origin))
    _check_mounts(builder, spec, [*receivers, *measured], origin)
    return receivers, _targets(builder, spec, [*receivers, *measured])


def receiver_nodes(receivers: Sequence[ModalReceiver | MeasuredReceiver]) -> list[str]:
    """``"RECEIVER.NODE"`` for every node: the names a mount's ``connects`` may give."""
    return [f"{r.name}.{n}" for r in receivers for n in r.node_names]


def _receiver(builder: _Builder, entry: ReceiverBodySpec, i: int, origin: np.ndarray) -> ModalReceiver:
    at: tuple[str | int, ...] = ("bodies", i, "modal")
    if "." in entry.name:
        raise builder.error(
            f"the receiver name {short_repr(entry.name)} holds a '.'; a node is named RECEIVER.NODE, so give a "
            "name such as 'vehicle'",
            "bodies",
            i,
            "name",
        )
    names = list(entry.modal.nodes)
    for name in names:
        if not name.strip() or "." in name or name != name.strip():
            raise builder.error(
                f"node name {short_repr(name)} is empty, has spaces around it or holds a '.'; give names such "
                "as 'fl' or 'seat'",
                *at,
                "nodes",
                name,
            )
        builder.lengths(entry.modal.nodes[name], *at, "nodes", name)
    lowered = [n.lower() for n in names]
    if len(set(lowered)) != len(lowered):
        raise builder.error(
            "two node names differ only in case; the CSV header names nodes case-blind", *at, "nodes"
        )
    positions = np.array([entry.modal.nodes[n] for n in names], dtype=float) - origin
    rigid = None
    if entry.modal.rigid_body is not None:
        rb = entry.modal.rigid_body
        if rb.cg is None:
            raise builder.error(
                "the receiver's rigid_body needs its cg, e.g. 'cg: [1200 mm, 0 mm, 350 mm]'",
                *at,
                "rigid_body",
            )
        body = builder.body(rb, *at, "rigid_body")
        rigid = Body(mass=body.mass, inertia=body.inertia, name=entry.name, cg=np.array(rb.cg) - origin)
    path = builder.data_file(entry.modal.file, "mode file", *at, "file")
    omega, zeta, shapes = modes_csv(path, entry.modal.file, names, si=builder.si)
    return ModalReceiver(
        name=entry.name,
        node_names=tuple(names),
        node_positions=positions,
        natural_frequencies=omega,
        damping_ratios=zeta,
        shapes=shapes,
        rigid_body=rigid,
    )


def _damping_factor(unit: str) -> float:
    return 1.0 if unit in ("", "1", "-") else parse_unit(unit, "dimensionless")


def modes_csv(
    path: Path, shown: str, nodes: list[str], *, si: bool = False
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read a mode file: natural frequencies [rad/s] (n,), damping ratios (n,), shapes (n, n_nodes, 3)
    [kg^-0.5]. Every column is checked (name, unit, each value and its bound)."""
    rows, si_comment = data_rows(path, shown)
    si = si or si_comment
    if not rows:
        raise InputError(
            f"the mode file is empty; write a header such as {_EXAMPLE!r}", SourceLocation(shown)
        )
    header_line, header = rows[0]
    wanted = {"frequency": "frequency", "damping": "dimensionless"} | {
        f"{n}.{a}": "mode shape" for n in nodes for a in TARGET_AXES
    }
    by_lower = {key.lower(): key for key in wanted}
    columns: dict[str, int] = {}
    units: dict[str, str] = {}
    for index, cell in enumerate(header):
        match = _NAME_UNIT.match(cell)
        label = (match.group(1) if match else cell).strip().lower()
        key = "frequency" if label in _FREQUENCY else "damping" if label in _DAMPING else by_lower.get(label)
        where = SourceLocation(shown, header_line, label or f"column {index + 1}")
        if key is None:
            raise InputError(
                f"column {short_repr(cell.strip())} names no node of the receiver; the columns are 'frequency', "
                f"'damping' and NODE.x/y/z for the nodes {', '.join(nodes)}",
                where,
            )
        if key in columns:
            raise InputError(
                f"column {key!r} appears twice (columns {columns[key] + 1} and {index + 1}); keep one", where
            )
        columns[key] = index
        if match and match.group(2) is not None:
            units[key] = match.group(2)
    missing = [key for key in wanted if key not in columns]
    if missing:
        shown_missing = ", ".join(missing[:6]) + (f" and {len(missing) - 6} more" if len(missing) > 6 else "")
        raise InputError(
            f"the header has no column {shown_missing}; every node needs x, y and z (e.g. {_EXAMPLE!r})",
            SourceLocation(shown, header_line),
        )
    data = rows[1:]
    # A row of units: no cell a number, but the damping's unit may be '1'.
    if data and all(_float(c) is None for k, c in enumerate(data[0][1]) if k != columns["damping"]):
        for key, index in columns.items():
            if index < len(data[0][1]) and data[0][1][index].strip():
                units[key] = data[0][1][index].strip()
        data = data[1:]
    factors = _factors(columns, units, wanted, si, shown, header_line)
    if not data:
        raise InputError(
            "the mode file has no mode rows below its header", SourceLocation(shown, header_line)
        )
    if len(data) > MAX_MODES:
        raise InputError(
            f"{len(data)} modes are more than the limit of {MAX_MODES} per receiver; keep the modes of the "
            "frequency range analysed (up to about twice its top)",
            SourceLocation(shown, data[MAX_MODES][0]),
        )
    values = np.empty((len(data), len(header)))
    for r, (line, row) in enumerate(data):
        if len(row) != len(header):
            raise InputError(
                f"the row has {len(row)} values but the header {len(header)} columns; give one value per column",
                SourceLocation(shown, line),
            )
        for key, index in columns.items():
            number = _float(row[index].strip())
            if number is None or not math.isfinite(number):
                raise InputError(
                    not_a_finite_number(row[index].strip(), number),
                    SourceLocation(shown, line, key),
                )
            values[r, index] = number * factors[key]
            _check_bound(key, values[r, index], SourceLocation(shown, line, key))
    f_hz = values[:, columns["frequency"]]
    zeta = values[:, columns["damping"]]
    shapes = np.array(
        [[values[:, columns[f"{n}.{a}"]] for a in TARGET_AXES] for n in nodes], dtype=float
    ).transpose(2, 0, 1)
    _check_distinct(f_hz, shapes, [line for line, _ in data], shown, f"{nodes[0]}.x..{nodes[-1]}.z")
    return 2.0 * np.pi * f_hz, zeta, shapes


# Two mode rows are the same mode when their frequencies and shapes (up to sign) agree to this relative
# difference: far below the 7-10 digits a mode file prints, far above the rounding of reading them.
SAME_MODE_TOLERANCE = 1e-9


def _check_distinct(f_hz: np.ndarray, shapes: np.ndarray, lines: list[int], shown: str, field: str) -> None:
    """Refuse a mode whose shape is zero at every node, and a mode row repeated (same frequency, same
    shape up to sign): mass-normalised modes are M-orthogonal, so a repeat counts one mode's mass twice."""
    flat = shapes.reshape(len(f_hz), -1)
    size = np.max(np.abs(flat), axis=1)
    for r in np.flatnonzero(size == 0.0):
        raise InputError(
            f"the mode at {f_hz[r]:.6g} Hz has a zero shape at every node; a mode that moves no node couples "
            "nothing: remove the row, or check that its shape columns were filled",
            SourceLocation(shown, lines[r], field),
        )
    order = np.argsort(f_hz, kind="stable")
    for i, r in enumerate(order):
        j = i - 1
        while j >= 0 and f_hz[r] - f_hz[order[j]] <= SAME_MODE_TOLERANCE * f_hz[r]:
            k = order[j]
            scale = SAME_MODE_TOLERANCE * max(size[r], size[k])
            if min(np.max(np.abs(flat[r] - flat[k])), np.max(np.abs(flat[r] + flat[k]))) <= scale:
                first, later = min(r, k), max(r, k)
                raise InputError(
                    f"this row repeats the mode of line {lines[first]} (the same frequency {f_hz[first]:.6g} Hz "
                    "and shape); remove one of them: a repeated mode counts its modal mass twice",
                    SourceLocation(shown, lines[later], "frequency"),
                )
            j -= 1


def _factors(
    columns: dict[str, int], units: dict[str, str], wanted: dict[str, str], si: bool, shown: str, line: int
) -> dict[str, float]:
    factors: dict[str, float] = {}
    for key in columns:
        kind = wanted[key]
        unit = units.get(key)
        where = SourceLocation(shown, line, key)
        if unit is None and not si and kind != "dimensionless":
            raise missing_unit(key, kind, _EXAMPLE, where)
        try:
            factors[key] = (
                1.0 if unit is None else _damping_factor(unit) if key == "damping" else parse_unit(unit, kind)
            )
        except QuantityError as exc:
            raise InputError(f"unit {short_repr(unit)}: {exc}", where) from None
    return factors


def _check_bound(key: str, value: float, where: SourceLocation) -> None:
    if key == "frequency" and not 0.0 < value <= MAX_MODE_FREQUENCY_HZ:
        raise InputError(
            f"natural frequency {value:g} Hz is outside (0, {MAX_MODE_FREQUENCY_HZ:g}] Hz; an elastic mode has a "
            "positive frequency (give rigid-body modes as 'rigid_body: {mass, inertia, cg}')",
            where,
        )
    if key == "damping" and not 0.0 <= value < 1.0:
        raise InputError(
            f"damping ratio {value:g} is outside [0, 1); write the modal damping ratio, e.g. 0.02 (or '2 %' "
            "with 'damping [%]' in the header)",
            where,
        )
    if key not in ("frequency", "damping") and abs(value) > MAX_MODE_SHAPE:
        raise InputError(
            f"mode shape {value:g} kg^-0.5 is more than {MAX_MODE_SHAPE:g} kg^-0.5 in size; shapes are mass-"
            "normalised (phi^T M phi = 1): check the normalisation and the unit",
            where,
        )


def _check_mounts(
    builder: _Builder,
    spec: SystemSpec,
    receivers: Sequence[ModalReceiver | MeasuredReceiver],
    origin: np.ndarray,
) -> None:
    """A mount at a receiver node must sit at the node (a node carries translations only)."""
    nodes = {
        f"{r.name}.{n}": r.node_positions[k] + origin for r in receivers for k, n in enumerate(r.node_names)
    }
    for i, mount in enumerate(spec.mounts):
        _check_node_pair(
            builder, mount.connects or (), nodes, i, spec.bodies[0].name if spec.bodies else "BODY"
        )
        for side in mount.connects or ():
            node = nodes.get(side)
            if node is None:
                continue
            offset = float(np.linalg.norm(np.array(mount.position) - node))
            if offset > NODE_POSITION_TOLERANCE:
                raise builder.error(
                    f"the mount is {offset * 1e3:.6g} mm from its receiver node {side} "
                    f"({_mm(node)}); a node carries translations only, so a "
                    "mount there has no lever arm (no rotational stiffness at a node): put its position at the node",
                    "mounts",
                    i,
                    "position",
                )


def _mm(point: np.ndarray) -> str:
    return ", ".join(f"{v * 1e3:.6g} mm" for v in point)


def _check_node_pair(
    builder: _Builder, connects: Sequence[str], nodes: dict[str, np.ndarray], i: int, body: str
) -> None:
    """A mount between two receiver nodes must sit at both, so the nodes must coincide."""
    ends = [(side, nodes[side]) for side in connects if side in nodes]
    if len(ends) != 2:
        return
    (a, at_a), (b, at_b) = ends
    apart = float(np.linalg.norm(at_a - at_b))
    if apart > NODE_POSITION_TOLERANCE:
        raise builder.error(
            f"the mount connects two receiver nodes, {a} ({_mm(at_a)}) and {b} ({_mm(at_b)}), {apart * 1e3:.6g} mm "
            "apart; a mount sits at each node it connects (a node carries translations only), so it can join two "
            f"nodes only where they coincide: connect a body to one node instead, e.g. 'connects: [{body}, {b}]'",
            "mounts",
            i,
            "connects",
        )


def _targets(
    builder: _Builder, spec: SystemSpec, receivers: Sequence[ModalReceiver | MeasuredReceiver]
) -> list[Target]:
    out: list[Target] = []
    by_name = {r.name: r for r in receivers}
    for name, text in (spec.targets or {}).items():
        if not name.strip():
            raise builder.error("a target name is empty; give names such as 'seat_z'", "targets")
        receiver, _, rest = text.partition(".")
        node, _, axis = rest.rpartition(".")
        where = ("targets", name)
        if text.count(".") != 2 or not (receiver and node and axis):
            example = f"{receivers[0].name}.{receivers[0].node_names[0]}.z" if receivers else "vehicle.seat.z"
            raise builder.error(
                f"target {short_repr(text)} is not RECEIVER.NODE.AXIS (three names joined by '.'); write e.g. "
                f"{example!r}",
                *where,
            )
        if receiver not in by_name:
            known = ", ".join(by_name) or "none (add a bodies entry with 'modal:')"
            raise builder.error(
                f"target {short_repr(text)}: no receiver {short_repr(receiver)}; write RECEIVER.NODE.AXIS, the "
                f"receivers are: {known}",
                *where,
            )
        if node not in by_name[receiver].node_names:
            raise builder.error(
                f"target {short_repr(text)}: receiver {receiver} has no node {short_repr(node)}; its nodes are: "
                f"{', '.join(by_name[receiver].node_names)}",
                *where,
            )
        if axis not in TARGET_AXES:
            raise builder.error(
                f"target {short_repr(text)}: the axis {short_repr(axis)} is not x, y or z (global axes)",
                *where,
            )
        out.append(Target(name=name, receiver=receiver, node=node, axis=axis))
    return out
