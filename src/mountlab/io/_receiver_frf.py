"""Measured receivers of a system file (``bodies:`` entries with ``frf:``): a CSV or UFF 58 file of FRFs.

CSV, one row per frequency, a column pair per measured FRF::

    frequency [Hz],seat.z/fl.x.re [m/N],seat.z/fl.x.im [m/N],fl.x/fl.x.re [m/s^2/N],fl.x/fl.x.im [m/s^2/N],...

``RESPONSE/REFERENCE`` names the response dof and the force dof (``NODE.AXIS``, AXIS x, y or z in global
axes), then ``.re`` and ``.im`` with the same unit: a receptance (``m/N``, ``mm/N``), a mobility
(``m/s/N``) or an accelerance (``m/s^2/N``, also written ``(m/s^2)/N``), each converted to receptance,
H = X, V/(jω) or A/(−ω²). Units are in the header (or in a second row, or ``# units: SI``, which reads
receptances). Node names match case-blind.

UFF: datasets 58 (pyuff, the ``io`` extra) with ``uff_nodes: {fl: 101, ...}`` naming the file's node
numbers; directions ±1, ±2, ±3 are ±x, ±y, ±z (a negative direction flips the sign), rotations (4-6) and
nodes not named are skipped; the ordinate is displacement (8), velocity (11) or acceleration (12) over
force (9, 13); values are SI (dataset 164 with another unit system is refused). All datasets share one
abscissa.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from numpy.typing import NDArray

from mountlab._units import QuantityError, known_kind, parse_unit, short_repr
from mountlab.errors import InputError, SourceLocation
from mountlab.io._csv import _NAME_UNIT, _float, data_rows, not_a_finite_number
from mountlab.io._uff import complex_function, read_uff_sets
from mountlab.model.measured_receiver import RECIPROCITY_TOLERANCE, MeasuredReceiver
from mountlab.model.system import GROUND, System

__all__ = [
    "MAX_FRF_FREQUENCY_HZ",
    "MAX_FRF_POINTS",
    "MAX_RECEPTANCE",
    "frf_csv",
    "frf_uff",
    "measured_receiver",
]

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Most frequencies in one FRF file (a 0.1 Hz grid to 10 kHz).
MAX_FRF_POINTS = 100_000
# Highest measured frequency [Hz].
MAX_FRF_FREQUENCY_HZ = 1.0e5
# Largest |H| [m/N] after conversion: the compliance of a 1 mN/m spring, far softer than any structure.
MAX_RECEPTANCE = 1.0e3
_KINDS = ("receptance", "mobility", "accelerance")
_POWER = {"receptance": 0, "mobility": 1, "accelerance": 2}
_EXAMPLE = "frequency [Hz],seat.z/fl.x.re [m/N],seat.z/fl.x.im [m/N]"
_AXES = ("x", "y", "z")
# UFF specific data types (records 8-10, field 1).
_UFF_DISPLACEMENT, _UFF_VELOCITY, _UFF_ACCELERATION = 8, 11, 12
_UFF_FORCES = (9, 13)
_UFF_KIND = {_UFF_DISPLACEMENT: "receptance", _UFF_VELOCITY: "mobility", _UFF_ACCELERATION: "accelerance"}


class _Builder(Protocol):
    si: bool

    def error(self, message: str, *loc: str | int) -> InputError: ...

    def lengths(self, values: list[float], *loc: str | int) -> None: ...

    def data_file(self, name: str, what: str, *loc: str | int) -> Path: ...


def _to_receptance(values: ComplexArray, kind: str, f_hz: FloatArray) -> ComplexArray:
    """X, V/(jω) or A/(−ω²) along the leading axis."""
    power = _POWER[kind]
    if power == 0:
        return values
    jw = 1j * 2.0 * np.pi * f_hz
    return np.asarray(values / (jw**power).reshape(-1, *([1] * (values.ndim - 1))), dtype=complex)


def _unit_kind(unit: str, where: SourceLocation) -> tuple[str, float]:
    """(kind, SI factor) of a receptance, mobility or accelerance unit (a common one without pint)."""
    first = known_kind(unit)
    for kind in sorted(_KINDS, key=lambda k: k != first):
        try:
            return kind, parse_unit(unit, kind)
        except QuantityError:
            continue
    raise InputError(
        f"unit {short_repr(unit)} is no receptance (m/N), mobility (m/s/N) or accelerance (m/s^2/N)", where
    )


def frf_csv(
    path: Path, shown: str, nodes: list[str], *, si: bool = False
) -> tuple[FloatArray, tuple[str, ...], tuple[str, ...], ComplexArray]:
    """Read an FRF CSV: frequencies [Hz] (n_f,), response and reference dofs (n_pairs,), receptances
    (n_f, n_pairs) [m/N]. Every column is checked (name, unit, each value and its bound)."""
    rows, si_comment = data_rows(path, shown)
    si = si or si_comment
    if not rows:
        raise InputError(f"the FRF file is empty; write a header such as {_EXAMPLE!r}", SourceLocation(shown))
    header_line, header = rows[0]
    by_lower = {n.lower(): n for n in nodes}
    names: list[tuple[str, str, str] | None] = []  # (response, reference, part) per column; None: frequency
    units: dict[int, str] = {}
    for index, cell in enumerate(header):
        match = _NAME_UNIT.match(cell)
        label = (match.group(1) if match else cell).strip()
        where = SourceLocation(shown, header_line, cell.strip() or f"column {index + 1}")
        if match and match.group(2) is not None:
            units[index] = match.group(2)
        if label.lower() in ("frequency", "f", "freq"):
            if any(n is None for n in names):
                raise InputError("the frequency column appears twice; keep one", where)
            names.append(None)
            continue
        names.append(_pair_column(label, by_lower, where))
    if None not in names:
        raise InputError(
            f"the header has no 'frequency [Hz]' column (e.g. {_EXAMPLE!r})",
            SourceLocation(shown, header_line),
        )
    data = rows[1:]
    if data and all(_float(c) is None for c in data[0][1]):  # a row of units
        units |= {i: c.strip() for i, c in enumerate(data[0][1]) if c.strip()}
        data = data[1:]
    if not data:
        raise InputError("the FRF file has no rows below its header", SourceLocation(shown, header_line))
    if len(data) > MAX_FRF_POINTS:
        raise InputError(
            f"{len(data)} frequencies are more than the limit of {MAX_FRF_POINTS}; thin the grid",
            SourceLocation(shown, data[MAX_FRF_POINTS][0]),
        )
    values = np.empty((len(data), len(header)))
    for r, (line, row) in enumerate(data):
        if len(row) != len(header):
            raise InputError(
                f"the row has {len(row)} values but the header {len(header)} columns; give one value per column",
                SourceLocation(shown, line),
            )
        for index, cell in enumerate(row):
            number = _float(cell.strip())
            if number is None or not math.isfinite(number):
                raise InputError(
                    not_a_finite_number(cell.strip(), number),
                    SourceLocation(shown, line, header[index].strip()),
                )
            values[r, index] = number
    f_col = names.index(None)
    f_factor = _frequency_factor(
        units.get(f_col), si, SourceLocation(shown, header_line, header[f_col].strip())
    )
    f_hz = values[:, f_col] * f_factor
    _check_grid(f_hz, shown, [line for line, _ in data], header[f_col].strip())
    lines = [line for line, _ in data]
    return (f_hz, *_pairs(names, units, values, f_hz, si, shown, (header_line, lines), header))


def _pair_column(label: str, by_lower: dict[str, str], where: SourceLocation) -> tuple[str, str, str]:
    stem, dot, part = label.rpartition(".")
    response, slash, reference = stem.partition("/")
    if not dot or not slash or part.lower() not in ("re", "im"):
        raise InputError(
            f"column {short_repr(label)} is not RESPONSE/REFERENCE.re or .im (e.g. 'seat.z/fl.x.re [m/N]')",
            where,
        )
    out = []
    for dof in (response, reference):
        node, _, axis = dof.strip().rpartition(".")
        if node.lower() not in by_lower or axis.lower() not in _AXES:
            raise InputError(
                f"column {short_repr(label)}: {short_repr(dof.strip())} is no node dof; write NODE.AXIS with NODE "
                f"one of {', '.join(by_lower.values())} and AXIS x, y or z",
                where,
            )
        out.append(f"{by_lower[node.lower()]}.{axis.lower()}")
    return out[0], out[1], part.lower()


def _frequency_factor(unit: str | None, si: bool, where: SourceLocation) -> float:
    if unit is None:
        if si:
            return 1.0
        raise InputError("the frequency column has no unit; write 'frequency [Hz]'", where)
    try:
        return parse_unit(unit, "frequency")
    except QuantityError as exc:
        raise InputError(f"unit {short_repr(unit)}: {exc}", where) from None


def _check_grid(f_hz: FloatArray, shown: str, lines: list[int], field: str) -> None:
    for k in range(f_hz.size):
        bad = not 0.0 < f_hz[k] <= MAX_FRF_FREQUENCY_HZ or (k > 0 and f_hz[k] <= f_hz[k - 1])
        if bad:
            raise InputError(
                f"frequency {f_hz[k]:g} Hz: the measured frequencies must rise strictly within "
                f"(0, {MAX_FRF_FREQUENCY_HZ:g}] Hz (an accelerance has no receptance at 0 Hz)",
                SourceLocation(shown, lines[k], field),
            )
    if f_hz.size < 2:
        raise InputError("the FRF file needs at least two frequencies", SourceLocation(shown, lines[0]))


def _pairs(
    names: list[tuple[str, str, str] | None],
    units: dict[int, str],
    values: FloatArray,
    f_hz: FloatArray,
    si: bool,
    shown: str,
    at_lines: tuple[int, list[int]],
    header: list[str],
) -> tuple[tuple[str, ...], tuple[str, ...], ComplexArray]:
    header_line, lines = at_lines  # the header's line and each data row's
    found: dict[tuple[str, str], dict[str, int]] = {}
    for index, name in enumerate(names):
        if name is None:
            continue
        parts = found.setdefault((name[0], name[1]), {})
        if name[2] in parts:
            raise InputError(
                f"column {name[0]}/{name[1]}.{name[2]} appears twice; keep one",
                SourceLocation(shown, header_line, header[index].strip()),
            )
        parts[name[2]] = index
    responses, references, columns = [], [], []
    for (response, reference), parts in found.items():
        label = f"{response}/{reference}"
        where = SourceLocation(shown, header_line, label)
        if set(parts) != {"re", "im"}:
            gone = "im" if "re" in parts else "re"
            raise InputError(f"{label}.{gone} is missing; give each FRF as a .re and an .im column", where)
        unit_re, unit_im = units.get(parts["re"]), units.get(parts["im"])
        if unit_re != unit_im:
            raise InputError(f"{label}.re and .im have different units ({unit_re!r}, {unit_im!r})", where)
        if unit_re is None:
            if not si:
                raise InputError(
                    f"{label} has no unit; write it in the header as '{label}.re [m/N]' (or m/s^2/N for an "
                    "accelerance), or start the file with '# units: SI' to read receptances in m/N",
                    where,
                )
            kind, factor = "receptance", 1.0
        else:
            kind, factor = _unit_kind(unit_re, where)
        pair = np.asarray((values[:, parts["re"]] + 1j * values[:, parts["im"]]) * factor, dtype=complex)
        h = _to_receptance(pair, kind, f_hz)
        big = np.flatnonzero(np.abs(h) > MAX_RECEPTANCE)
        if big.size:
            raise InputError(
                f"|H| = {abs(h[big[0]]):.3g} m/N at {f_hz[big[0]]:g} Hz is more than {MAX_RECEPTANCE:g} m/N "
                "as a receptance; check the unit",
                SourceLocation(shown, lines[big[0]], label),
            )
        responses.append(response)
        references.append(reference)
        columns.append(h)
    if not columns:
        raise InputError(
            f"the FRF file has no FRF columns (e.g. {_EXAMPLE!r})", SourceLocation(shown, header_line)
        )
    return tuple(responses), tuple(references), np.stack(columns, axis=1)


def frf_uff(
    path: Path, shown: str, node_ids: dict[str, int]
) -> tuple[FloatArray, tuple[str, ...], tuple[str, ...], ComplexArray]:
    """Read FRFs from UFF 58 datasets (see the module notes); same outputs as :func:`frf_csv`."""
    sets = read_uff_sets(path, shown)
    names = {int(v): k for k, v in node_ids.items()}
    f_hz: FloatArray | None = None
    found: dict[tuple[str, str], ComplexArray] = {}
    for k, s in enumerate(x for x in sets if x.get("type") == 58):
        pair = _uff_pair(s, names)
        if pair is None:
            continue
        where = SourceLocation(shown, None, f"dataset 58 #{k}")
        (response, reference), sign = pair
        x, y = _uff_values(s, where)
        if f_hz is None:
            _check_grid(x, shown, [0] * x.size, f"dataset 58 #{k}")
            f_hz = x
        elif x.shape != f_hz.shape or not np.allclose(x, f_hz, rtol=1e-9, atol=0.0):
            raise InputError(
                "the dataset's abscissa differs from the first one's; give all FRFs on one grid", where
            )
        numer = int(s.get("ordinate_spec_data_type", 0))
        denom = int(s.get("orddenom_spec_data_type", 0))
        if numer not in _UFF_KIND or denom not in _UFF_FORCES:
            raise InputError(
                f"ordinate {numer} over {denom} (UFF specific data types) is not displacement (8), velocity (11) "
                "or acceleration (12) over force (9, 13)",
                where,
            )
        if (response, reference) in found:
            raise InputError(f"FRF {response}/{reference} appears twice", where)
        h = sign * _to_receptance(y, _UFF_KIND[numer], f_hz)
        if np.any(np.abs(h) > MAX_RECEPTANCE):
            raise InputError(
                f"|H| is more than {MAX_RECEPTANCE:g} m/N as a receptance; check the data", where
            )
        found[(response, reference)] = h
    if f_hz is None or not found:
        raise InputError(
            f"the file has no dataset 58 between the nodes {', '.join(f'{k} ({v})' for k, v in node_ids.items())} "
            "in directions x, y, z; check uff_nodes",
            SourceLocation(shown),
        )
    keys = list(found)
    return (
        f_hz,
        tuple(r for r, _ in keys),
        tuple(c for _, c in keys),
        np.stack([found[key] for key in keys], axis=1),
    )


def _uff_pair(s: dict[str, Any], names: dict[int, str]) -> tuple[tuple[str, str], float] | None:
    dofs, sign = [], 1.0
    for node_key, dir_key in (("rsp_node", "rsp_dir"), ("ref_node", "ref_dir")):
        node, direction = int(s.get(node_key, -1)), int(s.get(dir_key, 0))
        if node not in names or abs(direction) not in (1, 2, 3):
            return None
        sign *= 1.0 if direction > 0 else -1.0
        dofs.append(f"{names[node]}.{_AXES[abs(direction) - 1]}")
    return (dofs[0], dofs[1]), sign


def _uff_values(s: dict[str, Any], where: SourceLocation) -> tuple[FloatArray, ComplexArray]:
    x, y = complex_function(s, where, "an FRF")
    if x.shape != y.shape or x.size < 2:
        raise InputError(
            f"abscissa and ordinate differ in length or are shorter than 2 ({x.size}, {y.size})", where
        )
    if not np.all(np.isfinite(x)) or not np.all(np.isfinite(y)):
        raise InputError("the dataset holds a value that is not finite", where)
    if x.size > MAX_FRF_POINTS:
        raise InputError(f"{x.size} frequencies are more than the limit of {MAX_FRF_POINTS}", where)
    return x, y.astype(complex)


def measured_receiver(builder: _Builder, entry: Any, i: int, origin: FloatArray) -> MeasuredReceiver:
    """The :class:`MeasuredReceiver` of a ``bodies:`` entry with ``frf:`` (node positions moved into the
    model's frame, origin at the first body's CG)."""
    at: tuple[str | int, ...] = ("bodies", i, "frf")
    spec = entry.frf
    if "." in entry.name:
        raise builder.error(
            f"the receiver name {short_repr(entry.name)} holds a '.'; give a name such as 'vehicle'",
            "bodies",
            i,
            "name",
        )
    names = list(spec.nodes)
    for name in names:
        if not name.strip() or "." in name or "/" in name or name != name.strip():
            raise builder.error(
                f"node name {short_repr(name)} is empty, has spaces around it or holds '.' or '/'; give names "
                "such as 'fl' or 'seat'",
                *at,
                "nodes",
                name,
            )
        builder.lengths(spec.nodes[name], *at, "nodes", name)
    if len({n.lower() for n in names}) != len(names):
        raise builder.error(
            "two node names differ only in case; the CSV header names nodes case-blind", *at, "nodes"
        )
    path = builder.data_file(spec.file, "FRF file", *at, "file")
    if path.suffix.lower() in (".uff", ".unv"):
        if not spec.uff_nodes:
            raise builder.error(
                "a UFF file needs 'uff_nodes', the file's node number of each node, e.g. {fl: 101, seat: 301}",
                *at,
            )
        unknown = sorted(set(spec.uff_nodes) - set(names))
        if unknown:
            raise builder.error(f"uff_nodes names no node of 'nodes': {', '.join(unknown)}", *at, "uff_nodes")
        f_hz, responses, references, data = frf_uff(path, spec.file, dict(spec.uff_nodes))
    else:
        if spec.uff_nodes:
            raise builder.error(
                "uff_nodes is for a UFF file (.uff, .unv); a CSV names its nodes", *at, "uff_nodes"
            )
        f_hz, responses, references, data = frf_csv(path, spec.file, names, si=builder.si)
    tolerance = RECIPROCITY_TOLERANCE if spec.reciprocity is None else float(spec.reciprocity)
    try:
        return MeasuredReceiver(
            name=entry.name,
            node_names=tuple(names),
            node_positions=np.array([spec.nodes[n] for n in names], dtype=float) - origin,
            f_hz=f_hz,
            responses=responses,
            references=references,
            data=data,
            reciprocity_tolerance=tolerance,
            source=spec.file,
        )
    except ValueError as exc:
        raise builder.error(str(exc), *at) from None


def measured_receivers(builder: _Builder, spec: Any, origin: FloatArray) -> list[MeasuredReceiver]:
    """The measured receivers of the ``bodies:`` entries with ``frf:``."""
    from mountlab.io._schema import MeasuredBodySpec

    return [
        measured_receiver(builder, entry, i, origin)
        for i, entry in enumerate(spec.bodies or ())
        if isinstance(entry, MeasuredBodySpec)
    ]


def grounded_at_measured(system: System) -> System:
    """The system with every mount end at a measured receiver's node held by the ground instead (and no
    measured receivers): what the free-motion check at load examines, since the measured receiver has no
    coordinates. The system itself unchanged when it has no measured receiver."""
    if not system.measured_receivers:
        return system
    names = {r.name for r in system.measured_receivers}
    mounts = []
    for mount in system.mounts:
        ends = mount.connects
        if ends is not None and ends[1].partition(".")[0] in names:
            mount = dataclasses.replace(mount, connects=(ends[0], GROUND))
        elif ends is not None and ends[0].partition(".")[0] in names:
            mount = dataclasses.replace(mount, connects=(ends[1], GROUND))  # the sign does not matter to K
        mounts.append(mount)
    kept = {r.name for r in system.receivers}
    return dataclasses.replace(
        system,
        mounts=tuple(mounts),
        measured_receivers=(),
        targets=tuple(t for t in system.targets if t.receiver in kept),
    )
