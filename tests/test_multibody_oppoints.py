"""Operating points of several bodies (issue 12 with issue 11): each body's weight, load-case loads on a
named body, the joint equilibrium with exact kinematics of every body, and the posed system.

Expected values come from a hand calculation (the vertical chain), an independent scipy solution of the
stated model (tests/_multibody_statics.py), the linear static solve (first order), and the one-body
operating point (the heavy, stiff subframe limit).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import mountlab
from _multibody_statics import G, Statics, chain_file
from mountlab import loads
from mountlab.model.body import Body
from mountlab.model.elements import KelvinVoigt
from mountlab.model.load_cases import LoadCase
from mountlab.model.system import Mount

EXAMPLES = Path(__file__).parent.parent / "examples"


def test_two_body_chain_sags_by_hand() -> None:
    system = loads(chain_file(), file="chain.yaml")
    m1, m2, k1, k2 = 120.0, 40.0, 200e3, 800e3
    point = mountlab.operating_point(system, "curb")
    # Hand: the lower stage carries both weights, the upper one the top body's.
    sag_bottom = (m1 + m2) * G / k2
    sag_top = m1 * G / k1 + sag_bottom
    # Linear curves under a pure translation: Newton lands on the exact answer up to rounding; 1e-12
    # relative leaves room for the 1e-10 convergence test of the scaled residual.
    assert point.body_displacements[:, 2] == pytest.approx([-sag_top, -sag_bottom], rel=1e-10)
    assert np.abs(point.body_displacements[:, [0, 1, 3, 4, 5]]).max() < 1e-15
    assert point.body_names == ("top", "bottom")
    # The weights as the loads of each body at its CG.
    assert point.body_loads[:, 2] == pytest.approx([-m1 * G, -m2 * G], rel=1e-15)
    # A load on the named body only: 500 N down on the bottom body moves both by 500/k2 more.
    push = mountlab.operating_point(system, "push")
    assert push.body_displacements[:, 2] - point.body_displacements[:, 2] == pytest.approx(
        [-500.0 / k2, -500.0 / k2], rel=1e-9
    )
    # Each mount's force: the upper ones carry m1 g / 4 each, the lower ones (m1 + m2) g / 4.
    names = point.mount_names
    upper = [i for i, n in enumerate(names) if n.startswith("upper")]
    lower = [i for i, n in enumerate(names) if n.startswith("lower")]
    assert point.force[upper, 2] == pytest.approx(-m1 * G / 4, rel=1e-10)
    assert point.force[lower, 2] == pytest.approx(-(m1 + m2) * G / 4, rel=1e-10)


def test_tilted_pendulum_matches_an_independent_solution() -> None:
    """The pendulum with stops engaged, a torque rod, the drive torque on the powertrain and every weight."""
    system = mountlab.load(EXAMPLES / "transverse_pendulum_cases.yaml")
    for name in ("drive_1st", "braking"):
        case = system.load_case(name)
        masses = np.array([b.mass for b in system.bodies])
        load = np.zeros((3, 6))
        load[:, :3] = masses[:, None] * (np.array([0.0, 0.0, -G]) - case.acceleration)
        load[0, :3] += case.force  # body: powertrain, the first body
        load[0, 3:] += case.torque
        poses, deflections = Statics(system, load).solve()
        point = mountlab.operating_point(system, name)
        got = point.body_displacements.copy()
        # The rod's rotation is reported about its own axes (spin zero): back to the global vector.
        got[2, 3:] = system.bodies[2].axes @ got[2, 3:]
        assert abs(point.body_displacements[2, 3]) < 1e-15
        # 1e-9 m and 1e-9 rad (the tolerance): both solutions converge to ~1e-13 of the load.
        np.testing.assert_allclose(got, poses, rtol=0, atol=1e-9)
        np.testing.assert_allclose(point.deflection, deflections, rtol=0, atol=1e-9)
    # drive_1st is a real tilted case: the powertrain pitches by tens of mrad and the u snubbers engage.
    assert abs(point.body_displacements[0, 4]) > 5e-3
    drive = mountlab.operating_point(system, "drive_1st")
    assert abs(drive.body_displacements[0, 4]) > 0.03
    assert drive.rate[0, 0] > 5 * 180e3


def test_tangent_equals_finite_differences_of_the_independent_residual() -> None:
    """The exact tangent (material + geometric) against central differences of the independent
    residual, rotations applied as R → exp([δφ]×) R about each posed body's rotation axes."""
    system = mountlab.load(EXAMPLES / "transverse_pendulum_cases.yaml")
    point = mountlab.operating_point(system, "drive_1st", geometric_stiffness=True)
    case = system.load_case("drive_1st")
    masses = np.array([b.mass for b in system.bodies])
    load = np.zeros((3, 6))
    load[:, :3] = masses[:, None] * np.array([0.0, 0.0, -G])
    load[0, 3:] = case.torque
    model = Statics(system, load)
    posed_axes = [b.axes for b in point.system.bodies]
    base = [
        (
            point.body_displacements[i, :3],
            Rotation.from_rotvec(system.bodies[i].axes @ point.body_displacements[i, 3:]),
        )
        for i in range(3)
    ]

    def g(i: int, k: int, h: float) -> np.ndarray:
        poses = list(base)
        c, r = poses[i]
        if k < 3:
            poses[i] = (c + h * np.eye(3)[k], r)
        else:
            poses[i] = (c, Rotation.from_rotvec(h * posed_axes[i][:, k - 3]) * r)
        force, moment, _ = model.wrenches(poses)
        return np.concatenate([np.r_[force[j], posed_axes[j].T @ moment[j]] for j in range(3)])

    h = 1e-7
    fd = np.zeros((18, 18))
    for col in range(18):
        i, k = divmod(col, 6)
        fd[:, col] = -(g(i, k, h) - g(i, k, -h)) / (2 * h)
    keep = system.dof_indices
    tangent = point.tangent_stiffness[np.ix_(keep, keep)]
    # Central differences with h = 1e-7 on forces of kN: truncation ~h² K''' and rounding ~1e-16 F / h,
    # both below 1e-6 of ‖K‖ (the snubbers' kinks are far from the operating deflections).
    assert np.abs(tangent - fd[np.ix_(keep, keep)]).max() < 1e-6 * np.abs(tangent).max()
    # The geometric part is what the posed system carries, and it is asymmetric (a dead torque).
    assert point.system.geometric_stiffness is not None
    assert np.allclose(point.system.geometric_stiffness, point.geometric_stiffness)
    kg = point.geometric_stiffness
    assert np.abs(kg - kg.T).max() > 1.0


def test_linear_curves_and_small_loads_equal_the_linear_static_solve() -> None:
    """transverse_pendulum.yaml has linear mounts; its excitation (1 N m about y on the powertrain) as a
    load case gives the linear static solve to first order: the difference shrinks as the load squared."""
    system = mountlab.load(EXAMPLES / "transverse_pendulum.yaml")
    errors = []
    for scale in (1.0, 0.1):
        sys_s = dataclasses.replace(
            system,
            excitation=dataclasses.replace(system.excitation, torque=scale * system.excitation.torque),
            load_cases=(LoadCase("small", torque=scale * system.excitation.torque, body="powertrain"),),
        )
        linear = mountlab.static(sys_s).body_displacements
        point = mountlab.operating_point(sys_s, "small")
        size = np.abs(linear).max()
        errors.append(np.abs(point.body_displacements - linear).max() / size)
        # The deflections too.
        assert (
            np.abs(point.deflection - mountlab.static(sys_s).deflection).max()
            < 1e-3 * np.abs(point.deflection).max()
        )
    # First order: the relative difference is of the order of the rotation (~1e-5 rad at 1 N m) ...
    assert errors[0] < 1e-3
    # ... and second order in the load: a tenth of the load, a tenth of the relative difference (±50 %).
    assert 5.0 < errors[0] / errors[1] < 20.0


def _with_heavy_subframe(system: mountlab.System, factor: float) -> mountlab.System:
    """The one-body system's mounts moved onto a subframe (CG 300 mm below the body's, four bushings
    level with it), ``factor`` times heavier and stiffer than a 30 kg subframe on 2000 N/mm bushings."""
    subframe = Body(
        mass=30.0 * factor,
        inertia=factor * np.diag([1.5, 0.8, 2.0]),
        name="subframe",
        cg=np.array([0.0, 0.0, -0.3]),
    )
    k = 2e6 * factor
    bushings = tuple(
        Mount(
            f"b{j}",
            np.array([x, y, -0.3]),
            np.eye(3),
            (KelvinVoigt(k=k), KelvinVoigt(k=k), KelvinVoigt(k=k)),
            connects=("subframe", "ground"),
        )
        for j, (x, y) in enumerate(((0.4, 0.5), (0.4, -0.5), (-0.4, 0.5), (-0.4, -0.5)))
    )
    mounts = tuple(dataclasses.replace(m, connects=("body", "subframe")) for m in system.mounts)
    return dataclasses.replace(system, mounts=mounts + bushings, other_bodies=(subframe,))


@pytest.mark.parametrize("case", ["curb", "drive_1st", "cornering"])
def test_heavy_stiff_subframe_gives_the_one_body_operating_point(case: str) -> None:
    one = mountlab.load(EXAMPLES / "powertrain_load_cases.yaml")
    two = _with_heavy_subframe(one, 1e6)
    p1 = mountlab.operating_point(one, case)
    p2 = mountlab.operating_point(two, case)
    n = len(one.mounts)
    # The subframe sits level on its bushings and moves by a pure translation under its weight and the
    # base acceleration (its bushings are level with its CG); the body moves with it and relative to it
    # exactly as on the ground, up to the subframe's compliance to the mount forces, 1e-6 of the body's.
    relative = p2.body_displacements[0] - np.r_[p2.body_displacements[1, :3], np.zeros(3)]
    scale = np.abs(p1.displacement).max()
    assert np.abs(relative - p1.displacement).max() < 1e-6 * scale
    assert np.abs(p2.deflection[:n] - p1.deflection).max() < 1e-6 * np.abs(p1.deflection).max()
    assert np.abs(p2.rate[:n] - p1.rate).max() < 1e-6 * np.abs(p1.rate).max()
    assert np.abs(p2.scale[:n] - p1.scale).max() < 1e-6
    # The posed systems' modes: the body's six modes (those with most energy in the body) are the
    # one-body operating point's (real modes at K(0); 1e-6 as the issue asks).
    f1 = mountlab.modes(p1.system, "real").natural_frequencies_hz
    m2 = mountlab.modes(p2.system, "real")
    body = m2.body_share[:, 0] > 0.5
    assert body.sum() == 6
    np.testing.assert_allclose(np.sort(m2.natural_frequencies_hz[body]), np.sort(f1), rtol=1e-6)


def test_operating_point_json_is_keyed_by_body() -> None:
    system = mountlab.load(EXAMPLES / "transverse_pendulum_cases.yaml")
    point = mountlab.operating_point(system, "curb")
    data = point.to_dict()
    assert set(data["bodies"]) == {"powertrain", "subframe", "lower_rod"}
    assert data["bodies"]["powertrain"]["displacement"] == data["displacement"]
    assert data["bodies"]["lower_rod"]["load"]["z"] == pytest.approx(-1.4 * G, rel=1e-15)
    # A single body keeps today's keys.
    one = mountlab.operating_point(mountlab.load(EXAMPLES / "powertrain_load_cases.yaml"), "curb").to_dict()
    assert "bodies" not in one


def test_posed_system_holds_both_sides_of_each_mount() -> None:
    """At the pose a mount between two bodies holds A at A's moved point and B at B's; their difference
    is the mount's deflection in global axes (E δ)."""
    system = mountlab.load(EXAMPLES / "transverse_pendulum_cases.yaml")
    point = mountlab.operating_point(system, "drive_1st")
    for j, mount in enumerate(point.system.mounts):
        if mount.position_second is None:
            continue
        gap = mount.position - mount.position_second
        assert np.allclose(gap, system.mounts[j].rotation @ point.deflection[j], rtol=0, atol=1e-15)
    # The rod's rotation axes turn with it; the powertrain keeps global axes and turns its inertia.
    rod = point.system.bodies[2]
    r = Rotation.from_rotvec(system.bodies[2].axes @ point.body_displacements[2, 3:]).as_matrix()
    assert np.allclose(rod.axes, r @ system.bodies[2].axes, atol=1e-14)
    r0 = Rotation.from_rotvec(point.displacement[3:]).as_matrix()
    assert np.allclose(point.system.body.inertia, r0 @ system.body.inertia @ r0.T, atol=1e-12)


def test_dofs_per_body_hold_in_the_equilibrium() -> None:
    """dofs: {top: [z], bottom: [z]}: the chain solves in z alone and sags as by hand; a sideways force on
    the top body moves nothing (x is held), its load goes to the supports."""
    text = chain_file(extra="dofs: {top: [z], bottom: [z]}").replace(
        "force: [0 N, 0 N, -500 N]\n    body: bottom", "force: [300 N, 0 N, 0 N]\n    body: top"
    )
    system = loads(text, file="chain.yaml")
    assert system.n_dof == 2
    point = mountlab.operating_point(system, "curb")
    sag_bottom = 160.0 * G / 800e3
    assert point.body_displacements[:, 2] == pytest.approx(
        [-(120.0 * G / 200e3 + sag_bottom), -sag_bottom], rel=1e-10
    )
    push = mountlab.operating_point(system, "push")
    assert np.abs(push.body_displacements[:, [0, 1, 3, 4, 5]]).max() == 0.0
    assert push.body_displacements[:, 2] == pytest.approx(point.body_displacements[:, 2], rel=1e-12)


def test_heavy_stiff_subframe_with_geometric_stiffness_gives_the_one_body_modes() -> None:
    """--geometric-stiffness on several bodies: the preload stiffness enters the posed system in each
    body's coordinates; with the heavy, stiff subframe the complex modes (mechanical, with the hydraulic
    mount's internal coordinate) are the one-body operating point's, and so is the body's preload block."""
    one = mountlab.load(EXAMPLES / "powertrain_load_cases.yaml")
    two = _with_heavy_subframe(one, 1e6)
    p1 = mountlab.operating_point(one, "drive_1st", geometric_stiffness=True)
    p2 = mountlab.operating_point(two, "drive_1st", geometric_stiffness=True)
    # The body's block: the same mount forces at the same arms, to the subframe's compliance (1e-6).
    block = p2.geometric_stiffness[:6, :6]
    assert np.abs(block - p1.geometric_stiffness).max() < 1e-6 * np.abs(p1.geometric_stiffness).max()
    m1 = mountlab.modes(p1.system, "mechanical")
    m2 = mountlab.modes(p2.system, "mechanical")
    body = m2.body_share[:, 0] > 0.5
    assert body.sum() == m1.natural_frequencies_hz.size
    # 1e-6 as the issue asks (measured 2e-7: the subframe's compliance to the mount forces).
    np.testing.assert_allclose(m2.natural_frequencies_hz[body], m1.natural_frequencies_hz, rtol=1e-6)
    # Damping ratios (Re/|λ| of the same eigenvalues) are less well conditioned than |λ|: 1e-5.
    np.testing.assert_allclose(m2.damping_ratios[body], m1.damping_ratios, rtol=1e-5, atol=1e-9)
