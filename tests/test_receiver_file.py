"""Modal receivers in the system file: ``bodies:`` entries with ``modal:``, the mode CSV, ``targets:``.

Every bad input is one InputError naming the file (system or mode CSV), the line and the field.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.errors import InputError
from mountlab.model.receiver import ModalReceiver

HEADER = "frequency [Hz],damping [1],a.x [kg^-0.5],a.y [kg^-0.5],a.z [kg^-0.5],b.x [kg^-0.5],b.y [kg^-0.5],b.z [kg^-0.5]"
ROWS = ["30,0.02,0.1,0,0.2,0,0.1,0.3", "55,0.03,0,0.2,0.1,0.1,0,-0.2", "80,0.01,0.05,0.02,0.1,-0.1,0.2,0.1"]
MODES = "# a test receiver\n" + HEADER + "\n" + "\n".join(ROWS) + "\n"

SYSTEM = """\
name: test receiver
bodies:
  - {name: pt, mass: 100 kg, inertia: {xx: 3 kg*m^2, yy: 4 kg*m^2, zz: 5 kg*m^2}, cg: [10 mm, 0 mm, 0 mm]}
  - name: car
    modal:
      file: modes.csv
      nodes: {a: [210 mm, 100 mm, -100 mm], b: [-190 mm, -100 mm, -100 mm]}
mounts:
  - {name: m1, connects: [pt, car.a], position: [210 mm, 100 mm, -100 mm], u: {k: 200 N/mm}, v: {k: 200 N/mm}, w: {k: 300 N/mm}}
  - {name: m2, connects: [pt, car.b], position: [-190 mm, -100 mm, -100 mm], u: {k: 200 N/mm}, v: {k: 200 N/mm}, w: {k: 300 N/mm}}
  - {name: m3, position: [10 mm, 200 mm, 100 mm], u: {k: 200 N/mm}, v: {k: 200 N/mm}, w: {k: 300 N/mm}}
excitation: {force: [0 N, 0 N, 1 N]}
targets: {az: car.a.z, by: car.b.y}
"""


def _write(tmp_path: Path, system: str = SYSTEM, modes: str = MODES) -> Path:
    (tmp_path / "modes.csv").write_text(modes)
    path = tmp_path / "sys.yaml"
    path.write_text(system)
    return path


def test_receiver_is_read_into_si_in_the_first_body_frame(tmp_path: Path) -> None:
    system = mountlab.load(_write(tmp_path))
    (receiver,) = system.receivers
    assert isinstance(receiver, ModalReceiver)
    assert receiver.node_names == ("a", "b")
    # Positions move with the origin to the first body's CG (10 mm along x): 210 mm -> 0.2 m.
    np.testing.assert_allclose(receiver.node_positions, [[0.2, 0.1, -0.1], [-0.2, -0.1, -0.1]], atol=1e-15)
    np.testing.assert_allclose(receiver.natural_frequencies, 2 * math.pi * np.array([30.0, 55.0, 80.0]))
    np.testing.assert_allclose(receiver.damping_ratios, [0.02, 0.03, 0.01])
    assert receiver.shapes.shape == (3, 2, 3)
    np.testing.assert_array_equal(receiver.shapes[1, 1], [0.1, 0.0, -0.2])
    assert [t.label for t in system.targets] == ["car.a.z", "car.b.y"]
    assert system.n_coordinates == 6 + 3
    assert str((tmp_path / "modes.csv").resolve()) in system.input_files


def test_units_in_the_header_are_converted(tmp_path: Path) -> None:
    modes = MODES.replace("frequency [Hz]", "frequency [rad/s]").replace("damping [1]", "damping [%]")
    modes = modes.replace("a.x [kg^-0.5]", "a.x [g^-0.5]")
    receiver = mountlab.load(_write(tmp_path, modes=modes)).receivers[0]
    np.testing.assert_allclose(receiver.natural_frequencies, [30.0, 55.0, 80.0])
    np.testing.assert_allclose(receiver.damping_ratios, [0.0002, 0.0003, 0.0001])
    # 1 g^-0.5 = sqrt(1000) kg^-0.5
    np.testing.assert_allclose(receiver.shapes[:, 0, 0], np.sqrt(1000.0) * np.array([0.1, 0.0, 0.05]))


def test_rigid_body_adds_six_coordinates(tmp_path: Path) -> None:
    system = SYSTEM.replace(
        "      nodes: {a:",
        "      rigid_body: {mass: 1350 kg, inertia: {xx: 500 kg*m^2, yy: 2000 kg*m^2, zz: 2200 kg*m^2}, "
        "cg: [1010 mm, 0 mm, 300 mm]}\n      nodes: {a:",
    )
    system = system.replace(
        "excitation:",
        "  - {name: s, connects: [car.b, ground], position: [-190 mm, -100 mm, -100 mm], u: {k: 200 N/mm}, "
        "v: {k: 200 N/mm}, w: {k: 300 N/mm}}\n"
        "  - {name: s2, connects: [car.a, ground], position: [210 mm, 100 mm, -100 mm], u: {k: 200 N/mm}, "
        "v: {k: 200 N/mm}, w: {k: 300 N/mm}}\n"
        "  - {name: s3, connects: [car.c, ground], position: [1010 mm, -900 mm, 400 mm], u: {k: 200 N/mm}, "
        "v: {k: 200 N/mm}, w: {k: 300 N/mm}}\nexcitation:",
    )
    system = system.replace(
        "b: [-190 mm, -100 mm, -100 mm]}", "b: [-190 mm, -100 mm, -100 mm], c: [1010 mm, -900 mm, 400 mm]}"
    )
    modes = MODES.replace(HEADER, HEADER + ",c.x [kg^-0.5],c.y [kg^-0.5],c.z [kg^-0.5]")
    modes = "\n".join(line + ",0,0,0.1" if line[:1].isdigit() else line for line in modes.splitlines()) + "\n"
    loaded = mountlab.load(_write(tmp_path, system, modes))
    receiver = loaded.receivers[0]
    assert receiver.rigid_body is not None
    assert receiver.rigid_body.mass == 1350.0
    np.testing.assert_allclose(receiver.rigid_body.cg, [1.0, 0.0, 0.3])
    assert receiver.n_coordinates == 9
    assert loaded.n_coordinates == 15


def test_a_free_floating_receiver_is_refused_as_unrestrained(tmp_path: Path) -> None:
    system = SYSTEM.replace(
        "      nodes: {a:",
        "      rigid_body: {mass: 1350 kg, inertia: {xx: 500 kg*m^2, yy: 2000 kg*m^2, zz: 2200 kg*m^2}, "
        "cg: [1010 mm, 0 mm, 300 mm]}\n      nodes: {a:",
    )
    with pytest.raises(mountlab.UnrestrainedError, match=r"car\."):
        mountlab.load(_write(tmp_path, system))


# (file the error names, what to change, in which file, the line, the field, a regex of the message)
BAD = [
    ("modes.csv", ",b.z [kg^-0.5]", "", 2, None, r"no column b\.z"),
    ("modes.csv", "b.z [kg^-0.5]", "q.z [kg^-0.5]", 2, "q.z", r"names no node.*nodes a, b"),
    ("modes.csv", "a.y [kg^-0.5]", "a.y [kg]", 2, "a.y", r"dimension \[mass\].*mode shape"),
    ("modes.csv", "a.y [kg^-0.5]", "a.y", 2, "a.y", r"has no unit"),
    ("modes.csv", "frequency [Hz]", "frequency [mm]", 2, "frequency", r"frequency"),
    ("modes.csv", "55,0.03", "-55,0.03", 4, "frequency", r"outside \(0, 100000\] Hz"),
    ("modes.csv", "55,0.03", "0,0.03", 4, "frequency", r"rigid_body"),
    ("modes.csv", "55,0.03", "55,1.5", 4, "damping", r"damping ratio 1.5 is outside \[0, 1\)"),
    ("modes.csv", "55,0.03,0,0.2", "55,0.03,nan,0.2", 4, "a.x", r"not finite"),
    ("modes.csv", "55,0.03,0,0.2", "55,0.03,inf,0.2", 4, "a.x", r"not finite"),
    ("modes.csv", "55,0.03,0,0.2", "55,0.03,x,0.2", 4, "a.x", r"not a number"),
    ("modes.csv", "55,0.03,0,0.2", "55,0.03,0,2e5", 4, "a.y", r"mass-normalised"),
    ("modes.csv", "80,0.01,0.05,0.02,0.1,-0.1,0.2,0.1", "80,0.01,0.05", 5, None, r"has 3 values but the header 8"),
    ("modes.csv", "frequency [Hz],damping [1],", "frequency [Hz],damping [1],a.x [kg^-0.5],", 2, "a.x", r"twice"),
    ("sys.yaml", "[210 mm, 100 mm, -100 mm], u:", "[260 mm, 100 mm, -100 mm], u:", 9, "mounts[0].position",
     r"50 mm from its receiver node car\.a.*no rotational stiffness at a node"),
    ("sys.yaml", "[pt, car.a]", "[pt, car.q]", 9, "mounts[0].connects[1]", r"no body 'car\.q'.*car\.a, car\.b"),
    ("sys.yaml", "az: car.a.z", "az: car.q.z", 13, "targets.az", r"no node 'q'; its nodes are: a, b"),
    ("sys.yaml", "az: car.a.z", "az: bus.a.z", 13, "targets.az", r"no receiver 'bus'"),
    ("sys.yaml", "az: car.a.z", "az: car.a.rz", 13, "targets.az", r"axis 'rz' is not x, y or z"),
    ("sys.yaml", "file: modes.csv", "file: none.csv", 6, "bodies[1].modal.file", r"not found"),
    ("sys.yaml", "a: [210 mm, 100 mm, -100 mm]", "a: [210, 100 mm, -100 mm]", 7, "bodies[1].modal.nodes.a[0]",
     r"bare number"),
    ("sys.yaml", "a: [210 mm", "a.1: [210 mm", 7, "bodies[1].modal.nodes.a.1", r"holds a '\.'"),
    ("sys.yaml", "file: modes.csv", "fil: modes.csv", 6, "bodies[1].modal.fil", r"file"),
    ("sys.yaml", "  - name: car", "  - name: pt", 4, "bodies[1].name", r"already used"),
]  # fmt: skip


@pytest.mark.parametrize(("where", "old", "new", "line", "field", "pattern"), BAD)
def test_bad_receiver_input_names_file_line_and_field(
    tmp_path: Path, where: str, old: str, new: str, line: int, field: str | None, pattern: str
) -> None:
    system, modes = SYSTEM, MODES
    if where == "modes.csv":
        assert old in modes
        modes = modes.replace(old, new, 1)
    else:
        assert old in system
        system = system.replace(old, new, 1)
    with pytest.raises(InputError, match=pattern) as info:
        mountlab.load(_write(tmp_path, system, modes))
    location = info.value.location
    assert location.file is not None and location.file.endswith(where)
    assert location.line == line
    assert location.field == field
    assert "\n" not in str(info.value)


def test_the_first_entry_must_be_a_rigid_body(tmp_path: Path) -> None:
    text = SYSTEM.replace(
        "  - {name: pt, mass: 100 kg, inertia: {xx: 3 kg*m^2, yy: 4 kg*m^2, zz: 5 kg*m^2}, cg: [10 mm, 0 mm, 0 mm]}\n",
        "",
    )
    text = text.replace(
        "mounts:\n",
        "  - {name: pt, mass: 100 kg, inertia: {xx: 3 kg*m^2, yy: 4 kg*m^2, zz: 5 kg*m^2}, cg: [10 mm, 0 mm, 0 mm]}\nmounts:\n",
    )
    with pytest.raises(InputError, match=r"first entry of 'bodies' must be a rigid body") as info:
        mountlab.load(_write(tmp_path, text))
    assert info.value.location.field == "bodies[0]"


def test_write_system_refuses_receivers_clearly(tmp_path: Path) -> None:
    system = mountlab.load(_write(tmp_path))
    with pytest.raises(InputError, match=r"flexible receiver\(s\) car.*not supported yet"):
        mountlab.dump_system(system)


def test_model_refuses_a_mount_off_its_node() -> None:
    receiver = ModalReceiver("car", ("a",), [[0.0, 0.0, 0.0]], [100.0], [0.01], np.ones((1, 1, 3)))
    body = mountlab.Body(mass=10.0, inertia=np.eye(3))
    kv = mountlab.KelvinVoigt(k=1e5)
    mount = mountlab.Mount("m", [0.0, 0.0, 0.01], np.eye(3), (kv, kv, kv), connects=("body", "car.a"))
    with pytest.raises(ValueError, match=r"not at its receiver node"):
        mountlab.System(body=body, mounts=(mount,), receivers=(receiver,))
