"""Several bodies in the system file and the model (issue 12, step 1).

`body:` alone stays one body named "body" with CG-relative positions; `bodies:` names several bodies whose
CGs are in the frame of the mount positions; the model's origin is the first body's CG. Each bad input
names its file, line and field (lines read off the texts below by hand, 1-based).
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from mountlab import load, loads
from mountlab.cli import app
from mountlab.errors import InputError, UnrestrainedError
from mountlab.model.body import Body
from mountlab.model.elements import KelvinVoigt
from mountlab.model.system import Excitation, Mount, System

FIXTURES = Path(__file__).parent / "fixtures"

_INERTIA = "{xx: 2 kg*m^2, yy: 3 kg*m^2, zz: 4 kg*m^2, xy: 0 kg*m^2, xz: 0 kg*m^2, yz: 0 kg*m^2}"
_KV = "u: {k: 100 N/mm}, v: {k: 100 N/mm}, w: {k: 200 N/mm}"


def _two_bodies(mounts: str = "", excitation: str = "", first_cg: str = "[10 mm, 0 mm, 0 mm]") -> str:
    """A powertrain on three mounts to a subframe on four bushings to ground."""
    default = f"""
      - {{name: e1, connects: [powertrain, subframe], position: [200 mm, 300 mm, 0 mm], {_KV}}}
      - {{name: e2, connects: [powertrain, subframe], position: [200 mm, -300 mm, 0 mm], {_KV}}}
      - {{name: e3, connects: [powertrain, subframe], position: [-300 mm, 0 mm, 50 mm], {_KV}}}
      - {{name: s1, connects: [subframe, ground], position: [300 mm, 400 mm, -300 mm], {_KV}}}
      - {{name: s2, connects: [subframe, ground], position: [300 mm, -400 mm, -300 mm], {_KV}}}
      - {{name: s3, connects: [subframe, ground], position: [-500 mm, 400 mm, -300 mm], {_KV}}}
      - {{name: s4, connects: [subframe, ground], position: [-500 mm, -400 mm, -300 mm], {_KV}}}"""
    return (
        textwrap.dedent(
            f"""\
        bodies:
          - name: powertrain
            mass: 150 kg
            inertia: {_INERTIA}
            cg: {first_cg}
          - name: subframe
            mass: 30 kg
            inertia: {_INERTIA}
            cg: [-110 mm, 0 mm, -280 mm]
        mounts:"""
        )
        + textwrap.dedent(mounts or default)
        + ("\n" + textwrap.dedent(excitation) if excitation else "")
        + "\n"
    )


def test_single_body_file_is_one_body_named_body() -> None:
    system = load(FIXTURES / "good_minimal.yaml")
    assert system.n_bodies == 1 and system.body_names == ("body",) and system.other_bodies == ()
    np.testing.assert_array_equal(system.body.cg, np.zeros(3))
    assert all(m.connects is None for m in system.mounts)
    assert system.mount_bodies(system.mounts[0]) == (0, None)
    assert system.n_dof == 6 and system.body_basis.shape == (6, 6)


def test_bodies_file_frame_is_the_first_body_cg() -> None:
    system = loads(_two_bodies(), file="two.yaml")
    assert system.body_names == ("powertrain", "subframe") and system.n_dof == 12
    # Positions and CGs shift by the first CG (10 mm in x): exact decimal arithmetic in metres.
    np.testing.assert_allclose(system.bodies[1].cg, [-0.12, 0.0, -0.28], rtol=0, atol=1e-15)
    np.testing.assert_allclose(system.mounts[0].position, [0.19, 0.3, 0.0], rtol=0, atol=1e-15)
    assert system.mounts[0].connects == ("powertrain", "subframe")
    assert system.mount_bodies(system.mounts[0]) == (0, 1)
    assert system.mount_bodies(system.mounts[3]) == (1, None)
    assert system.bodies[0].mass == 150.0 and system.bodies[1].mass == 30.0


def test_excitation_on_a_named_body_is_relative_to_its_cg() -> None:
    text = _two_bodies(
        excitation="""\
        excitation:
          force: [0 N, 0 N, 1 N]
          point: [-110 mm, 0 mm, -180 mm]
          body: subframe
        """
    )
    system = loads(text, file="two.yaml")
    assert system.excitation.body == "subframe" and system.body_index("subframe") == 1
    # 100 mm above the subframe's CG (the file's frame is shifted, the offset is not).
    np.testing.assert_allclose(system.excitation.point, [0.0, 0.0, 0.1], rtol=0, atol=1e-15)


def test_default_connection_is_first_body_to_ground() -> None:
    mounts = f"""
      - {{name: g1, position: [200 mm, 300 mm, 0 mm], {_KV}}}
      - {{name: g2, position: [200 mm, -300 mm, 0 mm], {_KV}}}
      - {{name: g3, position: [-300 mm, 0 mm, 50 mm], {_KV}}}
      - {{name: s1, connects: [subframe, ground], position: [300 mm, 400 mm, -300 mm], {_KV}}}
      - {{name: s2, connects: [subframe, ground], position: [300 mm, -400 mm, -300 mm], {_KV}}}
      - {{name: s3, connects: [subframe, ground], position: [-500 mm, 0 mm, -250 mm], {_KV}}}"""
    system = loads(_two_bodies(mounts), file="two.yaml")
    assert [system.mount_bodies(m) for m in system.mounts] == [(0, None)] * 3 + [(1, None)] * 3


# (what to change in the valid two-body text, line, field, regex of the message)
BAD = [
    ("- name: subframe", "- name: powertrain", 6, "bodies[1].name", r"already used"),
    ("- name: subframe", "- name: ground", 6, "bodies[1].name", r"ground"),
    ("connects: [powertrain, subframe], position: [200 mm, 300", "connects: [powertrain, frame], position: [200 mm, 300", 11, "mounts[0].connects[1]", r"no body 'frame'.*powertrain, subframe, ground"),
    ("connects: [powertrain, subframe], position: [200 mm, 300", "connects: [powertrain, powertrain], position: [200 mm, 300", 11, "mounts[0].connects", r"itself"),
    ("connects: [subframe, ground], position: [300 mm, 400", "connects: [ground, subframe], position: [300 mm, 400", 14, "mounts[3].connects[0]", r"no body 'ground'.*second"),
    ("connects: [powertrain, subframe], position: [200 mm, 300", "connects: [powertrain], position: [200 mm, 300", 11, "mounts[0].connects", r"at least 2"),
    ("mass: 30 kg", "mass: -30 kg", 7, "bodies[1].mass", r"positive"),
    ("mass: 30 kg", "mas: 30 kg", 7, "bodies[1].mas", r"did you mean 'mass'"),
]  # fmt: skip


@pytest.mark.parametrize(("old", "new", "line", "field", "pattern"), BAD)
def test_bad_bodies_name_line_and_field(old: str, new: str, line: int, field: str, pattern: str) -> None:
    text = _two_bodies()
    assert old in text
    with pytest.raises(InputError, match=pattern) as info:
        loads(text.replace(old, new, 1), file="two.yaml")
    assert info.value.location.line == line
    assert info.value.location.field == field


def test_bad_excitation_body() -> None:
    text = _two_bodies(excitation="excitation: {torque: [1 N*m, 0 N*m, 0 N*m], body: engine}")
    with pytest.raises(InputError, match=r"no body 'engine'; the bodies are: powertrain, subframe") as info:
        loads(text, file="two.yaml")
    assert info.value.location.field == "excitation.body"


def test_body_and_bodies_together_or_neither() -> None:
    both = _two_bodies().replace("bodies:", f"body: {{mass: 1 kg, inertia: {_INERTIA}}}\nbodies:", 1)
    with pytest.raises(InputError, match=r"either 'body'.*or 'bodies'.*not both"):
        loads(both, file="two.yaml")
    neither = "mounts:\n" + _two_bodies().split("mounts:", 1)[1]
    with pytest.raises(InputError, match=r"one of them is required"):
        loads(neither, file="two.yaml")


def test_a_subframe_without_bushings_is_unrestrained() -> None:
    mounts = f"""
      - {{name: e1, connects: [powertrain, subframe], position: [200 mm, 300 mm, 0 mm], {_KV}}}
      - {{name: e2, connects: [powertrain, subframe], position: [200 mm, -300 mm, 0 mm], {_KV}}}
      - {{name: e3, connects: [powertrain, subframe], position: [-300 mm, 0 mm, 50 mm], {_KV}}}"""
    # Nothing holds the pair to ground: the pair moves as one rigid body, six free motions.
    with pytest.raises(UnrestrainedError, match=r"subframe\.|powertrain\."):
        loads(_two_bodies(mounts), file="two.yaml")


def test_system_checks_names() -> None:
    body = Body(mass=1.0, inertia=np.eye(3))
    mount = Mount("m", np.zeros(3), np.eye(3), _kv3(), connects=("body", "frame"))
    with pytest.raises(ValueError, match="no body 'frame'"):
        System(body=body, mounts=(mount,))
    with pytest.raises(ValueError, match="unique"):
        System(body=body, mounts=(), other_bodies=(Body(mass=1.0, inertia=np.eye(3)),))
    with pytest.raises(ValueError, match="two different bodies"):
        Mount("m", np.zeros(3), np.eye(3), _kv3(), connects=("body", "body"))
    with pytest.raises(ValueError, match="no body 'x'"):
        System(body=body, mounts=(), excitation=Excitation(body="x"))


def _kv3() -> tuple[KelvinVoigt, KelvinVoigt, KelvinVoigt]:
    return (KelvinVoigt(k=1.0), KelvinVoigt(k=1.0), KelvinVoigt(k=1.0))


def test_axes_and_coupling_take_several_bodies(tmp_path: Path) -> None:
    # Ported in issue 12 (tests/test_multibody_axes.py checks the numbers): each runs on the first body
    # with the other held fixed, and the CLI reports every body.
    import mountlab

    path = tmp_path / "two.yaml"
    path.write_text(_two_bodies(excitation="excitation: {torque: [1 N*m, 0 N*m, 0 N*m]}"))
    system = mountlab.load(path)
    assert mountlab.torque_roll_axis(system).direction.shape == (3,)
    assert mountlab.elastic_centre(system).position.shape == (3,)
    assert mountlab.coupling(system, "real").real.ke_fractions.shape == (6, 6)
    result = CliRunner().invoke(app, ["coupling", str(path), "--method", "real"])
    assert result.exit_code == 0 and "Traceback" not in result.output, result.output


def test_written_two_body_file_reads_back_the_same() -> None:
    from mountlab.assembly import mass_matrix, stiffness_matrix
    from mountlab.io.write_system import dump_system

    text = _two_bodies(
        excitation="excitation: {force: [0 N, 1 N, 0 N], point: [0 mm, 0 mm, -180 mm], body: subframe}"
    )
    system = loads(text, file="two.yaml")
    again = loads(dump_system(system), file="again.yaml")
    assert again.body_names == system.body_names
    assert [m.connects for m in again.mounts] == [m.connects for m in system.mounts]
    # The writer prints 15 significant digits (_number); mm round trips lose at most ~1e-15 relative.
    np.testing.assert_allclose(mass_matrix(again), mass_matrix(system), rtol=1e-12, atol=0)
    np.testing.assert_allclose(stiffness_matrix(again), stiffness_matrix(system), rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(again.excitation.point, system.excitation.point, rtol=0, atol=1e-15)
    assert again.excitation.body == "subframe"
