"""Static responses and kept dofs per body (issue 12, step 6, in part).

References by hand: the two-mass chain ground −k₁− a −k₂− b under a force F on b (z_a = F/k₁,
z_b = F/k₁ + F/k₂, the chain's mount forces F); restricted dofs equal the full matrices' rows and
columns.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

import mountlab
from mountlab.assembly import mass_matrix, stiffness_matrix
from mountlab.cli import app
from mountlab.io.write_system import dump_system
from mountlab.model.body import Body
from mountlab.model.elements import KelvinVoigt
from mountlab.model.system import Excitation, Mount, System
from test_multibody_analysis import _file


def _chain(force_on: str = "b") -> System:
    k1, k2 = 3.0e5, 1.0e5
    a = Body(mass=2.0, inertia=np.eye(3), name="a")
    b = Body(mass=1.0, inertia=np.eye(3), name="b", cg=np.array([0.0, 0.0, 0.2]), dofs=("z",))
    kv = KelvinVoigt
    m1 = Mount("m1", np.zeros(3), np.eye(3), (kv(1.0), kv(1.0), kv(k1)))
    m2 = Mount("m2", np.array([0.0, 0.0, 0.1]), np.eye(3), (kv(1.0), kv(1.0), kv(k2)), connects=("b", "a"))
    excitation = Excitation(force=np.array([0.0, 0.0, 10.0]), body=force_on)
    return System(body=a, mounts=(m1, m2), other_bodies=(b,), dofs=("z",), excitation=excitation)


def test_two_mass_chain_static_by_hand() -> None:
    result = mountlab.static(_chain())
    f, k1, k2 = 10.0, 3.0e5, 1.0e5
    # One 2x2 solve: rounding only.
    np.testing.assert_allclose(result.body_displacements[:, 2], [f / k1, f / k1 + f / k2], rtol=1e-13)
    np.testing.assert_array_equal(result.displacement, result.body_displacements[0])
    # m2 (b on a) applies +F to a, its second body; m1 (a on the ground) passes F to the ground.
    np.testing.assert_allclose(result.force[:, 2], [f, f], rtol=1e-13)
    assert result.to_dict()["bodies"]["b"]["z"] == result.body_displacements[1, 2]
    assert _chain().n_dof == 2


def test_restricted_dofs_per_body(tmp_path: Path) -> None:
    path = _file(tmp_path)
    text = path.read_text()
    path.write_text("dofs: {powertrain: [y, z, rx], subframe: [z]}\n" + text)
    system = mountlab.load(path)
    assert system.dofs == ("y", "z", "rx") and system.bodies[1].dofs == ("z",) and system.n_dof == 4
    (tmp_path / "full").mkdir()
    full = mountlab.load(_file(tmp_path / "full"))
    keep = [1, 2, 3, 8]
    k, m = stiffness_matrix(full)[np.ix_(keep, keep)], mass_matrix(full)[np.ix_(keep, keep)]
    expected = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(m, k)).real)) / (2 * np.pi)
    # numpy's eig of the hand-restricted matrices against the Cholesky path: 1e-10 relative.
    np.testing.assert_allclose(mountlab.real_modes(system).natural_frequencies_hz, expected, rtol=1e-10)
    again = mountlab.loads(dump_system(system), file="again.yaml")
    assert again.dofs == system.dofs and again.bodies[1].dofs == ("z",)


def test_bad_dofs_body(tmp_path: Path) -> None:
    path = _file(tmp_path)
    path.write_text("dofs: {engine: [z]}\n" + path.read_text())
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 2 and "no body 'engine'" in result.output and ":1:" in result.output


def test_cli_static_of_two_bodies(tmp_path: Path) -> None:
    path = _file(tmp_path)
    runner = CliRunner()
    out = runner.invoke(app, ["static", str(path), "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    assert set(data["bodies"]) == {"powertrain", "subframe"}
    assert data["bodies"]["powertrain"] == data["displacement"]
    table = runner.invoke(app, ["static", str(path)])
    assert table.exit_code == 0 and "subframe" in table.output
    gravity = runner.invoke(app, ["static", str(path), "--gravity"])
    # --gravity adds every body's weight (issue 12's operating points of several bodies)
    assert gravity.exit_code == 0 and "subframe" in gravity.output, gravity.output
