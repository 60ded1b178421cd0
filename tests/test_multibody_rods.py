"""Torque rods (issue 12, step 5): a light link with a bushing at each end, five coordinates.

References by hand: the bushing axes of a horizontal and a vertical rod; the slender rod's m L²/12; a
massless rod with translational bushings is a two-force member, an axial spring of k₁k₂/(k₁ + k₂) between
its end points and nothing across (the rod swings freely about its pinned ends).
"""

from __future__ import annotations

import dataclasses
import textwrap
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.assembly import mass_matrix, stiffness_matrix
from mountlab.errors import InputError
from mountlab.io.write_system import dump_system
from mountlab.model.body import Body
from mountlab.model.elements import KelvinVoigt
from mountlab.model.system import Excitation, Mount, System, rod_mounts
from mountlab.model.torque_rod import TorqueRod, rod_axes

FIXTURES = Path(__file__).parent / "fixtures"


def test_rod_axes_by_hand() -> None:
    # Along x: u = x̂, v = ẑ × x̂ = ŷ, w = u × v = ẑ.
    np.testing.assert_allclose(rod_axes(np.zeros(3), np.array([2.0, 0, 0])), np.eye(3), atol=1e-15)
    # Vertical (up): u = ẑ, v = ŷ (the rule's fallback), w = ẑ × ŷ = −x̂.
    vertical = rod_axes(np.zeros(3), np.array([0, 0, 0.3]))
    np.testing.assert_allclose(
        vertical, np.column_stack([[0, 0, 1.0], [0, 1.0, 0], [-1.0, 0, 0]]), atol=1e-15
    )
    # Along y: v = ẑ × ŷ = −x̂.
    np.testing.assert_allclose(rod_axes(np.zeros(3), np.array([0, 1.0, 0]))[:, 1], [-1.0, 0, 0], atol=1e-15)
    with pytest.raises(ValueError, match="coincide"):
        rod_axes(np.ones(3), np.ones(3))


def _kv(k: float, c: float = 0.0) -> KelvinVoigt:
    return KelvinVoigt(k=k, c=c)


def _body_on_mounts() -> System:
    mounts = tuple(
        Mount(
            f"m{i}",
            np.array([x, y, -0.1]),
            np.eye(3),
            (_kv(1.0e5, 200.0), _kv(1.2e5, 200.0), _kv(3.0e5, 400.0)),
        )
        for i, (x, y) in enumerate([(0.3, 0.2), (0.3, -0.2), (-0.3, 0.25), (-0.3, -0.2)])
    )
    body = Body(mass=120.0, inertia=np.array([[3.0, 0.1, 0], [0.1, 4.0, 0], [0, 0, 5.0]]))
    excitation = Excitation(torque=np.array([1.0, 0.3, 0.0]), force=np.array([0.0, 0.5, 1.0]))
    return System(body=body, mounts=mounts, excitation=excitation)


P = np.array([-0.35, 0.05, 0.1])  # on the body
Q = np.array([-0.6, 0.1, 0.05])  # on the ground
K1, K2 = 2.0e8, 6.0e8  # axial bushing rates at the two ends


def _with_rod(mass: float = 1e-6) -> System:
    base = _body_on_mounts()
    rod = TorqueRod(
        name="rod",
        connects=("body", "ground"),
        ends=np.array([P, Q]),
        mass=mass,
        bushings=((_kv(K1), _kv(5e8), _kv(5e8)), (_kv(K2), _kv(7e8), _kv(7e8))),
    )
    return dataclasses.replace(
        base, mounts=base.mounts + rod_mounts(rod), other_bodies=(rod.body(),), torque_rods=(rod,)
    )


def _two_force_member() -> System:
    """The hand model: an axial spring k₁k₂/(k₁ + k₂) at P along the rod, nothing across."""
    base = _body_on_mounts()
    axes = rod_axes(P, Q)
    link = Mount("link", P, axes, (_kv(K1 * K2 / (K1 + K2)), _kv(0.0), _kv(0.0)))
    return dataclasses.replace(base, mounts=(*base.mounts, link))


def test_slender_rod_body() -> None:
    rod = _with_rod(mass=1.4).torque_rods[0]
    length = float(np.linalg.norm(Q - P))
    assert rod.transverse_inertia == pytest.approx(1.4 * length**2 / 12, rel=1e-15)
    body = rod.body()
    assert body.dofs == ("x", "y", "z", "ry", "rz") and body.name == "rod"
    np.testing.assert_allclose(body.cg, 0.5 * (P + Q), atol=1e-15)
    system = _with_rod(mass=1.4)
    assert system.n_dof == 11


def test_two_force_member_statics_exactly() -> None:
    # Condense the rod's five coordinates out of K (exact for statics, whatever its mass): the body's
    # stiffness equals the hand model's, to rounding against rates of 1e8 (1e-7 absolute on ~1e5 entries).
    system = _with_rod()
    keep = system.dof_indices
    k = stiffness_matrix(system)[np.ix_(keep, keep)]
    kbb, kbr, krr = k[:6, :6], k[:6, 6:], k[6:, 6:]
    condensed = kbb - kbr @ np.linalg.solve(krr, kbr.T)
    reference = stiffness_matrix(_two_force_member())
    np.testing.assert_allclose(condensed, reference, rtol=0, atol=1e-9 * np.abs(reference).max())


def test_two_force_member_response() -> None:
    # A 1e-6 kg rod on very stiff bushings: the body's response (Method I, damped mounts so that the peaks
    # are finite) is the hand model's to 1e-6 of its peak (the rod's inertia forces are ~ω² 1e-6 kg against the body's 120 kg). The comparison is by
    # response: the eigenvalues of a pencil whose own rod modes lie ~1e13 times higher in ω² than the body
    # modes are computed only to eps·1e13 relative, while each LU solve here is well conditioned.
    f = np.linspace(1.0, 40.0, 200)
    rod = mountlab.frf(_with_rod(), f).response
    hand = mountlab.frf(_two_force_member(), f).response
    assert np.max(np.abs(rod - hand)) < 1e-6 * np.max(np.abs(hand))
    assert mountlab.frf(_with_rod(), f).body_responses.shape == (200, 2, 6)


def test_spin_is_not_resisted() -> None:
    # The bushing centres lie on the rod's axis: a spin about u strains nothing, which is why it is no
    # coordinate. Spin the rod's (full, six-coordinate) block about u: K annihilates it.
    system = _with_rod()
    k = stiffness_matrix(system)
    spin = np.zeros(12)
    spin[9] = 1.0  # the rod's rotation about its own u
    # Rounding only: the lever arms cross u exactly up to 1e-16 relative.
    assert np.linalg.norm(k @ spin) <= 1e-12 * np.linalg.norm(k, 2)
    assert np.all(np.linalg.eigvalsh(mass_matrix(system)) > 0)


def _rod_file(tmp_path: Path, rod: str) -> Path:
    text = (FIXTURES / "good_minimal.yaml").read_text() + textwrap.dedent(rod)
    path = tmp_path / "rod.yaml"
    path.write_text(text)
    return path


ROD = """\
torque_rods:
  - name: lower_rod
    connects: [body, ground]
    ends: [[-350 mm, 50 mm, 100 mm], [-600 mm, 100 mm, 50 mm]]
    mass: 1.4 kg
    bushings:
      - {u: {k: 900 N/mm}, v: {k: 150 N/mm}, w: {k: 150 N/mm}}
      - {u: {k: 900 N/mm}, v: {k: 150 N/mm}, w: {k: 150 N/mm}}
"""


def test_rod_in_a_file_and_written_back(tmp_path: Path) -> None:
    system = mountlab.load(_rod_file(tmp_path, ROD))
    assert system.body_names == ("body", "lower_rod") and system.n_dof == 11
    assert [m.name for m in system.mounts][-2:] == ["lower_rod.1", "lower_rod.2"]
    assert system.mounts[-1].connects == ("lower_rod", "ground")
    modes = mountlab.modes(system, "mechanical")
    assert modes.natural_frequencies_hz.size == 11
    again = mountlab.loads(dump_system(system), file="again.yaml")
    assert again.body_names == system.body_names
    np.testing.assert_allclose(stiffness_matrix(again), stiffness_matrix(system), rtol=1e-12, atol=1e-6)
    np.testing.assert_allclose(mass_matrix(again), mass_matrix(system), rtol=1e-12)


@pytest.mark.parametrize(
    ("old", "new", "field", "pattern"),
    [
        (
            "connects: [body, ground]",
            "connects: [frame, ground]",
            "torque_rods[0].connects[0]",
            r"no body 'frame'",
        ),
        ("connects: [body, ground]", "connects: [body, body]", "torque_rods[0].connects", r"itself"),
        ("[-600 mm, 100 mm, 50 mm]]", "[-350 mm, 50 mm, 100 mm]]", "torque_rods[0].ends", r"coincide"),
        ("mass: 1.4 kg", "mass: 0 kg", "torque_rods[0].mass", r"positive"),
        ("name: lower_rod", "name: body", "torque_rods[0].name", r"already names"),
        (
            "- {u: {k: 900 N/mm}, v",
            "- {u: {k: 900 N}, v",
            "torque_rods[0].bushings[0].u.k",
            r"stiffness|N/mm",
        ),
    ],
)
def test_bad_rod(tmp_path: Path, old: str, new: str, field: str, pattern: str) -> None:
    assert old in ROD
    with pytest.raises(InputError, match=pattern) as info:
        mountlab.load(_rod_file(tmp_path, ROD.replace(old, new, 1)))
    assert info.value.location.field == field
