"""Write a :class:`~mountlab.model.System` as a system file (YAML) that :func:`mountlab.loads` reads back.

Units at the edges: positions and force points in mm (relative to the CG, so no ``cg`` key is written),
stiffness in N/mm, damping in N*s/m, mass in kg, inertia in kg*m^2, torque in N*m, force in N,
orientations in degrees (the angles of R = Rz Ry Rx, paper notes item 3; explicit ``axes`` when the angles
do not reproduce R to :data:`ORIENTATION_TOLERANCE`), table frequencies in Hz. A table read from a CSV file
is written inline, so the file stands alone. Numbers are written with the fewest digits that give the
same double back after the unit conversion (to 1e-12 relative), so the matrices round-trip.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import numpy as np

from mountlab.errors import InputError
from mountlab.io.results import write_atomic
from mountlab.model.amplitude import AmplitudeTable, PayneScaled
from mountlab.model.body import orientation_angles, rotation_xyz
from mountlab.model.curves import Curve, StopCurve, TableCurve
from mountlab.model.elements import (
    Element,
    Hydraulic,
    Hysteretic,
    KelvinVoigt,
    Maxwell,
    Table,
    TransferFunction,
)
from mountlab.model.system import DOF_NAMES, Mount, System
from mountlab.model.torque_rod import TorqueRod

__all__ = ["ORIENTATION_TOLERANCE", "dump_system", "write_system"]

# Largest entry of |rotation_xyz(angles) - R| for which orientation angles are written instead of axes.
ORIENTATION_TOLERANCE = 1e-12
# Relative tolerance within which a shorter decimal is taken for a number.
_DIGITS_TOLERANCE = 1e-13


def _number(value: float) -> str:
    """Shortest decimal (up to 17 significant digits) equal to ``value`` within _DIGITS_TOLERANCE."""
    v = float(value)
    if v == 0.0:
        return "0"
    for digits in range(6, 18):
        text = f"{v:.{digits}g}"
        if abs(float(text) - v) <= _DIGITS_TOLERANCE * abs(v):
            return text
    return repr(v)


def _q(value: float, scale: float, unit: str) -> str:
    """``value`` (SI) divided by ``scale`` with its unit, e.g. ``_q(0.318, 1e-3, 'mm') == '318 mm'``."""
    return f"{_number(float(value) / scale)} {unit}"


def _flow(items: Any) -> Any:
    from ruamel.yaml.comments import CommentedMap, CommentedSeq

    node: Any = CommentedMap(items) if isinstance(items, dict) else CommentedSeq(items)
    node.fa.set_flow_style()
    return node


def _vector(values: np.ndarray, scale: float, unit: str) -> Any:
    return _flow([_q(v, scale, unit) for v in values])


def _element(element: Element) -> Any:
    stiff, damp = (1e3, "N/mm"), (1.0, "N*s/m")
    if isinstance(element, PayneScaled):
        node = _element(element.base)
        law = {
            "model": "payne",
            "k_ratio_inf": _number(element.k_ratio_inf),
            "a_c": _q(element.a_c, 1e-3, "mm"),
        }
        node["amplitude"] = _flow(law)
        if element.reference_amplitude is not None:
            node["reference_amplitude"] = _q(element.reference_amplitude, 1e-3, "mm")
        return node
    if isinstance(element, AmplitudeTable):
        raise InputError(
            f"{element.source}: an amplitude table cannot be written into a system file (it lives in its "
            "CSV file); keep the original file's table entry"
        )
    if isinstance(element, KelvinVoigt):
        return _flow({"k": _q(element.k, *stiff), "c": _q(element.c, *damp)})
    if isinstance(element, Hysteretic):
        return _flow({"k": _q(element.k, *stiff), "loss_factor": _number(element.loss_factor)})
    if isinstance(element, Hydraulic):
        data = {
            "k_r": _q(element.k_r, *stiff),
            "c_r": _q(element.c_r, *damp),
            "m_M": _q(element.m_M, 1.0, "kg"),
            "c_M": _q(element.c_M, *damp),
            "k_M": _q(element.k_M, *stiff),
        }
        return _flow({"hydraulic": _flow(data)})
    if isinstance(element, TransferFunction):
        rational = element.rational
        data = {
            "num": _flow([float(_number(v)) for v in rational.num]),
            "den": _flow([float(_number(v)) for v in rational.den]),
        }
        return _flow({"tf": _flow(data)})
    if isinstance(element, Maxwell):
        branches = [_flow({"k": _q(k, *stiff), "c": _q(c, *damp)}) for k, c in element.branches]
        return _flow({"maxwell": _flow({"k0": _q(element.k0, *stiff), "branches": _flow(branches)})})
    if isinstance(element, Table):
        data = {
            "f": _flow([_q(v, 1.0, "Hz") for v in element.f_hz]),
            "k": _flow([_q(v, *stiff) for v in element.k]),
            "c": _flow([_q(v, *damp) for v in element.c]),
            "extrapolate": element.extrapolate,
        }
        return _flow({"table": _flow(data)})
    raise TypeError(f"cannot write an element of kind {getattr(element, 'kind', type(element).__name__)!r}")


def _curve(curve: Curve) -> Any:
    """A static curve: the stop form in N/mm and mm, or a table as inline points in mm and N."""
    if isinstance(curve, StopCurve):
        data: dict[str, Any] = {"rate": _q(curve.rate, 1e3, "N/mm")}
        stops = {
            side: _flow({"clearance": _q(s.clearance, 1e-3, "mm"), "rate": _q(s.rate, 1e3, "N/mm")})
            for side, s in (("positive", curve.positive), ("negative", curve.negative))
            if s is not None
        }
        if stops:
            data["stops"] = _flow(stops)
        return _flow(data)
    if isinstance(curve, TableCurve):
        points = [
            _flow([_q(d, 1e-3, "mm"), _q(f, 1.0, "N")])
            for d, f in zip(curve.deflection, curve.force, strict=True)
        ]
        return _flow({"points": _flow(points)})
    raise TypeError(f"cannot write a curve of kind {getattr(curve, 'kind', type(curve).__name__)!r}")


def _mount(mount: Mount, active: tuple[str, ...] = ()) -> Any:
    from ruamel.yaml.comments import CommentedMap

    node = CommentedMap()
    node["name"] = mount.name
    node["position"] = _vector(mount.position, 1e-3, "mm")
    if mount.connects is not None:
        node["connects"] = _flow(list(mount.connects))
    angles = orientation_angles(mount.rotation)
    if np.max(np.abs(rotation_xyz(angles) - mount.rotation)) <= ORIENTATION_TOLERANCE:
        node["orientation"] = _flow([f"{_number(np.degrees(a))} deg" for a in angles])
    else:
        r = mount.rotation
        node["axes"] = _flow({a: _flow([float(_number(c)) for c in r[:, i]]) for i, a in enumerate("uvw")})
    for a, (axis, element) in enumerate(zip(("u", "v", "w"), mount.elements, strict=True)):
        node[axis] = _element(element)
        if f"{mount.name}.{axis}" in active:
            node[axis]["allow_active"] = True
        if mount.curves[a] is not None:
            node[axis]["curve"] = _curve(mount.curves[a])  # type: ignore[arg-type]
        if not mount.scale_dynamic[a]:
            node[axis]["scale_dynamic"] = False
    return node


def _rod(rod: TorqueRod, active: tuple[str, ...]) -> Any:
    from ruamel.yaml.comments import CommentedMap

    node = CommentedMap()
    node["name"] = rod.name
    node["connects"] = _flow(list(rod.connects))
    node["ends"] = [_vector(end, 1e-3, "mm") for end in rod.ends]
    node["mass"] = _q(rod.mass, 1.0, "kg")
    if rod.inertia is not None:
        node["inertia"] = _q(rod.inertia, 1.0, "kg*m^2")
    bushings = []
    for j, bushing in enumerate(rod.bushings):
        item = CommentedMap()
        for axis, element in zip(("u", "v", "w"), bushing, strict=True):
            item[axis] = _element(element)
            if f"{rod.name}.{j + 1}.{axis}" in active:
                item[axis]["allow_active"] = True
        bushings.append(item)
    node["bushings"] = bushings
    return node


def dump_system(system: System) -> str:
    """The system file (YAML) of ``system``; ``mountlab.loads(dump_system(s))`` rebuilds the same matrices."""
    from ruamel.yaml import YAML
    from ruamel.yaml.comments import CommentedMap

    if system.receivers:
        raise InputError(
            f"the system has the flexible receiver(s) {', '.join(system.receiver_names)}, whose modes live in a "
            "CSV file; writing receivers is not supported yet: keep the original system file and its mode file"
        )
    doc = CommentedMap()
    if system.name:
        doc["name"] = system.name
    dofs = tuple(getattr(system, "dofs", DOF_NAMES))
    if dofs != DOF_NAMES:
        doc["dofs"] = _flow(list(dofs))
    names = {"xx": (0, 0), "yy": (1, 1), "zz": (2, 2), "xy": (0, 1), "xz": (0, 2), "yz": (1, 2)}
    rod_names = {rod.name for rod in system.torque_rods}
    rod_mount_names = {name for rod in system.torque_rods for name in rod.mount_names()}
    several = system.n_bodies - len(rod_names) > 1 or system.body.name != "body"
    nodes = []
    for item in system.bodies:
        if item.name in rod_names:
            continue
        body = CommentedMap()
        if several:
            body["name"] = item.name
        body["mass"] = _q(item.mass, 1.0, "kg")
        body["inertia"] = _flow({k: _q(item.inertia[i, j], 1.0, "kg*m^2") for k, (i, j) in names.items()})
        if several:
            body["cg"] = _vector(item.cg, 1e-3, "mm")
        nodes.append(body)
    restricted = {
        b.name: _flow(list(b.dofs))
        for b in system.other_bodies
        if b.name not in rod_names and b.dofs != DOF_NAMES
    }
    if restricted:
        doc["dofs"] = _flow({system.body.name: _flow(list(dofs))} | restricted)
    if several:
        doc["bodies"] = nodes
    else:
        doc["body"] = nodes[0]
    exc = system.excitation
    if exc.base is not None:
        motion = CommentedMap()
        motion["acceleration"] = _vector(exc.base.acceleration, 1.0, "m/s^2")
        if np.any(exc.base.angular_acceleration):
            motion["angular_acceleration"] = _vector(exc.base.angular_acceleration, 1.0, "rad/s^2")
        if np.any(exc.base.at):
            motion["at"] = _vector(exc.base.at, 1e-3, "mm")
        doc["excitation"] = {"base": motion}
    elif not exc.is_zero:
        excitation = CommentedMap()
        excitation["torque"] = _vector(exc.torque, 1.0, "N*m")
        loaded = system.bodies[system.body_index(exc.body)]
        if np.any(exc.force):
            excitation["force"] = _vector(exc.force, 1.0, "N")
            if np.any(exc.point):
                # The file's point is in the frame of the positions; the model's is CG-relative.
                excitation["point"] = _vector(exc.point + loaded.cg, 1e-3, "mm")
        if exc.body is not None:
            excitation["body"] = exc.body
        doc["excitation"] = excitation
    if system.gravity is not None:
        doc["gravity"] = _vector(system.gravity, 1.0, "m/s^2")
    if system.load_cases:
        cases = []
        for case in system.load_cases:
            node = CommentedMap()
            node["name"] = case.name
            for key, unit in (("force", "N"), ("torque", "N*m"), ("acceleration", "m/s^2")):
                if np.any(getattr(case, key)):
                    node[key] = _vector(getattr(case, key), 1.0, unit)
            if case.gravity != (system.gravity is not None):
                node["gravity"] = case.gravity
            cases.append(node)
        doc["load_cases"] = cases
    doc["mounts"] = [
        _mount(m, system.active_elements) for m in system.mounts if m.name not in rod_mount_names
    ]
    if system.torque_rods:
        doc["torque_rods"] = [_rod(rod, system.active_elements) for rod in system.torque_rods]
    source = f" from {system.source}" if system.source else ""
    frame = "the first body's CG" if several else "the CG"
    doc.yaml_set_start_comment(
        f"System file written by mountlab{source}.\nPositions are relative to {frame}."
    )
    yaml = YAML(typ="rt")
    yaml.width = 4096  # one line per element, as in the examples
    yaml.indent(mapping=2, sequence=4, offset=2)
    buffer = io.StringIO()
    yaml.dump(doc, buffer)
    return buffer.getvalue()


def write_system(system: System, path: str | Path) -> None:
    """Write ``dump_system(system)`` to ``path``, whole or not at all."""
    write_atomic(path, dump_system(system))
