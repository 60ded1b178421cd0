"""Torque roll axis, elastic centre and coupling indices per body (issue 12).

Each body is taken on its own mounts with the other bodies held fixed (mountlab.blocked_system). The
expected values do not come from the code under test: the one-body system (the powertrain's mounts to the
ground), the TRA M_i⁻¹[0; T] of Eq. 45 solved here, an elastic centre derived by hand for identical
mounts (their stiffness-weighted centroid), and a layout whose mounts are decoupled by construction.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.assembly import stiffness_matrix
from mountlab.cli import app
from mountlab.errors import InputError
from mountlab.model.body import Body
from mountlab.model.elements import KelvinVoigt
from mountlab.model.system import Excitation, Mount, System
from test_multibody_assembly import SUBFRAME, _hydraulic, _iso, _two_body

PENDULUM = "examples/transverse_pendulum.yaml"
K0 = (2.0e5, 3.0e5, 5.0e5)  # identical mounts: k along global x, y, z [N/m]


def _kv(k: float, c: float = 0.0) -> KelvinVoigt:
    return KelvinVoigt(k=k, c=c)


def _heavy() -> tuple[System, System]:
    """The two-body system with a subframe 1e6 heavier and stiffer on its bushings, and the one-body system
    (the engine mounts to the ground). Damped engine mounts and a hydraulic w axis: every method applies."""
    heavy = dataclasses.replace(SUBFRAME, mass=SUBFRAME.mass * 1e6, inertia=SUBFRAME.inertia * 1e6)
    engine = (_kv(2.0e5, 150.0), _kv(2.0e5, 150.0), _hydraulic())
    two = _two_body(engine=engine, bushing=_iso(8.0e5 * 1e6, 300.0 * 1e6), subframe=heavy)
    return two, _two_body(engine=engine, ground_engine=True)


def test_tra_per_body_is_each_bodys_own_by_eq45() -> None:
    system = _two_body()
    t = system.excitation.torque
    for body in system.bodies:
        # Eq. 45 with the coordinates at the body's CG: the axis is I_i⁻¹ T (no translation), normalised.
        expected = np.linalg.solve(body.inertia, t)
        expected /= np.linalg.norm(expected)
        tra = mountlab.torque_roll_axis(system, body=body.name)
        # Two 3x3 solves of a well-conditioned inertia: rounding only.
        np.testing.assert_allclose(tra.direction, expected, atol=1e-14)
        np.testing.assert_allclose(tra.vector[:3], 0.0, atol=0)
    # The default is the first body.
    np.testing.assert_array_equal(
        mountlab.torque_roll_axis(system).direction,
        mountlab.torque_roll_axis(system, body="powertrain").direction,
    )


def test_heavy_stiff_subframe_gives_the_one_body_axes_and_coupling() -> None:
    two, one = _heavy()
    tra2, tra1 = mountlab.torque_roll_axis(two, body="powertrain"), mountlab.torque_roll_axis(one)
    np.testing.assert_allclose(tra2.vector, tra1.vector, atol=1e-6)
    ec2, ec1 = mountlab.elastic_centre(two, body="powertrain"), mountlab.elastic_centre(one)
    # 1e-6 of the mount spread (about 0.5 m) on the position, 1e-6 on the dimensionless measures.
    np.testing.assert_allclose(ec2.position, ec1.position, atol=0.5e-6)
    np.testing.assert_allclose(ec2.coupling, ec1.coupling, atol=1e-6)
    np.testing.assert_allclose(ec2.principal_stiffnesses, ec1.principal_stiffnesses, rtol=1e-6)
    single = mountlab.coupling(one, "mechanical")
    several = mountlab.body_coupling(two, "mechanical")
    assert several.names == ("powertrain", "subframe")
    pt = several["powertrain"]
    np.testing.assert_allclose(pt.blocked.modal.ke_fractions, single.modal.ke_fractions, atol=1e-6)
    # The system's own modes seen from the powertrain: its first six (real) or its body modes (complex)
    # carry all but ~1e-6 of their energy in the powertrain, and their fractions within it are the
    # one-body fractions. The subframe moves by ~1e-6 of the powertrain: 1e-6 on fractions and cosines.
    for seen, ref in ((pt.real, single.real), (pt.modal, single.modal)):
        low = seen.natural_frequencies_hz < 50.0  # the subframe's modes lie above 60 Hz
        assert int(low.sum()) == ref.natural_frequencies_hz.size
        np.testing.assert_allclose(seen.natural_frequencies_hz[low], ref.natural_frequencies_hz, rtol=1e-6)
        np.testing.assert_allclose(seen.body_share[low], 1.0, atol=1e-5)
        np.testing.assert_allclose(seen.ke_fractions[low], ref.ke_fractions, atol=1e-6)
        np.testing.assert_allclose(seen.tra_alignment[low], ref.tra_alignment, atol=1e-6)
        assert seen.roll_mode == ref.roll_mode
        np.testing.assert_allclose(seen.roll_purity, ref.roll_purity, atol=1e-6)


def _grounded(k: float, points: np.ndarray, pair: tuple[str, str], prefix: str) -> list[Mount]:
    elements = (_kv(k * K0[0]), _kv(k * K0[1]), _kv(k * K0[2]))
    return [Mount(f"{prefix}{i}", p, np.eye(3), elements, connects=pair) for i, p in enumerate(points)]


def _symmetric(h: float, x0: float, subframe_cg: np.ndarray) -> System:
    """A powertrain on four identical engine mounts at (±a, ±b, h) to a subframe, the subframe on four
    bushings BETA times as stiff at (x0 ± a2, ±b2, H2) to the ground (symmetric about y = 0)."""
    a, b, a2, b2 = 0.25, 0.3, 0.4, 0.45
    engine = np.array([[sx * a, sy * b, h] for sx in (1, -1) for sy in (1, -1)])
    bushes = np.array([[x0 + sx * a2, sy * b2, H2] for sx in (1, -1) for sy in (1, -1)])
    subframe = Body(mass=32.0, inertia=np.diag([1.5, 0.8, 2.0]), name="subframe", cg=subframe_cg)
    powertrain = Body(mass=150.0, inertia=np.diag([9.1, 5.2, 8.3]), name="powertrain")
    mounts = _grounded(1.0, engine, ("powertrain", "subframe"), "e") + _grounded(
        BETA, bushes, ("subframe", "ground"), "s"
    )
    return System(
        body=powertrain,
        mounts=tuple(mounts),
        excitation=Excitation(torque=np.array([1.0, 0.0, 0.0])),
        other_bodies=(subframe,),
    )


BETA, H2 = 3.0, -0.32


def test_elastic_centre_of_each_body_by_hand() -> None:
    # Identical, parallel mounts K_m = w_m K0: about a point p the coupling block is
    # Σ w_m K0 [p − r_m]× = K0 [p·Σw − Σ w_m r_m]×, zero at the weighted centroid of the mount points: an
    # exact elastic centre. The powertrain (engine mounts, subframe held): (0, 0, h). The subframe (its
    # bushings, weight β, and the engine mounts, weight 1, with the powertrain held):
    # ((4·0 + 4β x0)/(4 + 4β), 0, (4h + 4β h2)/(4 + 4β)) − its CG.
    h, x0 = 0.04, -0.1
    system = _symmetric(h, x0, np.array([-0.12, 0.0, -0.28]))
    pt = mountlab.elastic_centre(system, body="powertrain")
    assert pt.exact
    np.testing.assert_allclose(pt.position, [0.0, 0.0, h], atol=1e-14)  # rounding of a 6x6 least squares
    sf = mountlab.elastic_centre(system, body="subframe")
    assert sf.exact
    centroid = np.array([BETA * x0 / (1 + BETA), 0.0, (h + BETA * H2) / (1 + BETA)])
    np.testing.assert_allclose(sf.position, centroid - system.bodies[1].cg, atol=1e-14)
    # The blocked stiffness is the body's diagonal block of the assembled K.
    blocked = mountlab.blocked_system(system, "subframe")
    np.testing.assert_allclose(stiffness_matrix(blocked), stiffness_matrix(system)[6:, 6:], rtol=1e-13)


def test_body_with_decoupled_mounts_has_diagonal_coupling() -> None:
    # The powertrain's mounts at (±a, ±b, 0) around its CG and its inertia diagonal: K_tr = 0 and K_rr,
    # K_tt diagonal about its CG (Σx = Σy = Σxy = 0), so on its own mounts every mode is one dof: each row
    # of KE fractions is a unit vector, each dof in one mode (a permutation). The subframe is made
    # decoupled too: its bushings centred on x = 0 and its CG at the weighted centroid of its mounts
    # (previous test), (0, 0, β H2 / (1 + β)).
    system = _symmetric(0.0, 0.0, np.array([0.0, 0.0, BETA * H2 / (1 + BETA)]))
    result = mountlab.body_coupling(system, "real")
    for name in ("powertrain", "subframe"):
        fractions = result[name].blocked.real.ke_fractions
        # Exact decoupling: off-diagonal fractions are rounding (1e-12 of the largest).
        assert np.all((np.abs(fractions) < 1e-12) | (np.abs(fractions - 1.0) < 1e-12)), fractions
        np.testing.assert_allclose(np.sort(fractions.argmax(axis=1)), np.arange(6))
        np.testing.assert_allclose(result[name].blocked.elastic_centre.position, 0.0, atol=1e-14)
        # The roll mode is pure roll and lies along the TRA (the torque is about x, a principal axis).
        assert result[name].blocked.real.roll_purity == pytest.approx(1.0, abs=1e-12)
        assert result[name].blocked.decoupling.decoupled


def test_unknown_body_and_rod_are_one_clear_error() -> None:
    system = mountlab.load(PENDULUM)
    with pytest.raises(InputError, match=r"no body 'engine'; the bodies are: powertrain, subframe"):
        mountlab.torque_roll_axis(system, body="engine")
    with pytest.raises(InputError, match="'lower_rod' is a torque rod"):
        mountlab.elastic_centre(system, body="lower_rod")
    with pytest.raises(InputError, match="no body 'engine'"):
        mountlab.body_coupling(system, bodies=("engine",))
    one = _two_body(ground_engine=True)
    with pytest.raises(InputError, match="no body 'subframe'; the bodies are: powertrain"):
        mountlab.coupling(one, body="subframe")
    runner = CliRunner()
    for name in ("engine", "lower_rod"):
        out = runner.invoke(app, ["coupling", PENDULUM, "--body", name, "--method", "real"])
        assert out.exit_code == 2, out.output
        lines = [line for line in out.output.splitlines() if line.strip()]
        assert len(lines) == 1 and "--body" in lines[0] and "Traceback" not in out.output, out.output


def test_coupling_json_keyed_by_body() -> None:
    runner = CliRunner()
    out = runner.invoke(app, ["coupling", PENDULUM, "--method", "real", "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    assert list(data["bodies"]) == ["powertrain", "subframe"]
    single_keys = {"tra", "elastic_centre", "real", "modal", "decoupling", "response"}
    for entry in data["bodies"].values():
        assert set(entry) == single_keys | {"in_system"}
        modes = entry["in_system"]["real"]["modes"]
        assert len(modes) == 17  # 6 + 6 + 5 coordinates
        # Fractions within the body sum to 1 where the body moves (rounding of a sum of six).
        for mode in modes:
            assert sum(mode["ke_fraction"].values()) == pytest.approx(1.0, abs=1e-12)
    # The system's modes: each body's shares of a mode add up to at most 1 (the rod has the rest).
    shares = np.array(
        [[m["body_share"] for m in data["bodies"][b]["in_system"]["real"]["modes"]] for b in data["bodies"]]
    )
    assert np.all(shares.sum(axis=0) <= 1.0 + 1e-12)
    # --body keeps one body; its numbers are those of the full output.
    out = runner.invoke(app, ["coupling", PENDULUM, "--method", "real", "--json", "--body", "subframe"])
    assert out.exit_code == 0, out.output
    assert json.loads(out.output)["bodies"] == {"subframe": data["bodies"]["subframe"]}


def test_single_body_coupling_output_unchanged_with_body_option() -> None:
    runner = CliRunner()
    file = "examples/park_singh_sec52_rubber.yaml"
    plain = runner.invoke(app, ["coupling", file, "--method", "real", "--json"])
    named = runner.invoke(app, ["coupling", file, "--method", "real", "--json", "--body", "body"])
    assert plain.exit_code == 0 and named.exit_code == 0, plain.output + named.output
    data = json.loads(plain.output)
    assert data == json.loads(named.output)
    assert set(data) == {"tra", "elastic_centre", "real", "modal", "decoupling", "response", "response_note"}
