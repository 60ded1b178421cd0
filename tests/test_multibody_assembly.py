"""Assembly of several bodies (issue 12, step 2): M, K(ω)/D(ω) over 6 coordinates per body and the extended
systems of Methods II/III with internal coordinates between two bodies.

Independent references: a two-mass chain written out by hand; rigid motions of the whole set; the one-body
system (a heavy, stiff subframe) and the merged rigid body (built here with the parallel-axis theorem);
Method I solved from D(ω) against the extended state-space pencils solved in this file.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.typing import NDArray

from mountlab.assembly import (
    dynamic_stiffness_matrix,
    extended_system,
    mass_matrix,
    stiffness_matrix,
    transmitted_forces,
)
from mountlab.assembly._bodies import assemble
from mountlab.model.body import Body, skew_L
from mountlab.model.elements import Element, Hydraulic, KelvinVoigt, Maxwell, TransferFunction
from mountlab.model.system import Excitation, Mount, System

FloatArray = NDArray[np.float64]


def _kv(k: float, c: float = 0.0) -> KelvinVoigt:
    return KelvinVoigt(k=k, c=c)


def _iso(k: float, c: float = 0.0) -> tuple[Element, Element, Element]:
    return (_kv(k, c), _kv(k, c), _kv(1.5 * k, 1.5 * c))


POWERTRAIN = Body(
    mass=150.0, inertia=np.array([[9.1, 0.4, 0.0], [0.4, 5.2, 0.1], [0.0, 0.1, 8.3]]), name="powertrain"
)
SUBFRAME_CG = np.array([-0.12, 0.02, -0.28])
SUBFRAME = Body(mass=32.0, inertia=np.diag([1.5, 0.8, 2.0]), name="subframe", cg=SUBFRAME_CG)
ENGINE_POINTS = np.array([[0.25, 0.3, 0.05], [0.25, -0.3, 0.0], [-0.3, 0.02, 0.08]])
BUSHING_POINTS = np.array([[0.3, 0.4, -0.3], [0.3, -0.4, -0.32], [-0.5, 0.4, -0.3], [-0.5, -0.4, -0.27]])
ROT = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(0.4), -np.sin(0.4)], [0.0, np.sin(0.4), np.cos(0.4)]])


def _two_body(
    engine: tuple[Element, Element, Element] = _iso(2.0e5, 150.0),
    bushing: tuple[Element, Element, Element] = _iso(8.0e5, 300.0),
    subframe: Body = SUBFRAME,
    ground_engine: bool = False,
) -> System:
    """The powertrain on three engine mounts to the subframe, the subframe on four bushings to ground."""
    pair = ("powertrain", "subframe")
    engine_b = ("powertrain", "ground") if ground_engine else pair
    mounts = [
        Mount(f"e{i}", p, ROT if i == 0 else np.eye(3), engine, connects=engine_b)
        for i, p in enumerate(ENGINE_POINTS)
    ]
    if not ground_engine:
        mounts += [
            Mount(f"s{i}", p, np.eye(3), bushing, connects=("subframe", "ground"))
            for i, p in enumerate(BUSHING_POINTS)
        ]
    others = () if ground_engine else (subframe,)
    return System(
        body=POWERTRAIN,
        mounts=tuple(mounts),
        excitation=Excitation(torque=np.array([1.0, 0.2, 0.0])),
        other_bodies=others,
    )


def _rigid(system: System, d: FloatArray, theta: FloatArray) -> FloatArray:
    """q of every body for one rigid motion of the whole set (translation d of the origin, rotation θ):
    u(x) = d + θ × x, so body i moves d + θ × c_i at its CG and turns by θ."""
    return np.concatenate([np.concatenate([d + np.cross(theta, b.cg), theta]) for b in system.bodies])


def test_two_mass_chain_by_hand() -> None:
    # ground -k1- body 1 -k2- body 2 along z, point-like bodies at one place: the z-z block of K is
    # [[k1 + k2, -k2], [-k2, k2]] (any vibration textbook's two-mass chain).
    k1, k2 = 3.0e5, 1.0e5
    a = Body(mass=2.0, inertia=np.eye(3), name="a")
    b = Body(mass=1.0, inertia=np.eye(3), name="b")
    m1 = Mount("m1", np.zeros(3), np.eye(3), (_kv(1.0), _kv(1.0), _kv(k1)))
    m2 = Mount("m2", np.zeros(3), np.eye(3), (_kv(1.0), _kv(1.0), _kv(k2)), connects=("b", "a"))
    system = System(body=a, mounts=(m1, m2), other_bodies=(b,))
    k = stiffness_matrix(system)
    np.testing.assert_allclose(k[np.ix_([2, 8], [2, 8])], [[k1 + k2, -k2], [-k2, k2]], rtol=1e-15)
    np.testing.assert_array_equal(mass_matrix(system)[np.ix_([2, 8], [2, 8])], np.diag([2.0, 1.0]))
    assert assemble(system).connections == ((0, None), (1, 0))


def test_rigid_motion_of_the_set_strains_only_ground_mounts() -> None:
    system = _two_body()
    rng = np.random.default_rng(12)
    t = assemble(system).vectors
    between = np.arange(9)  # the engine mounts' nine elements join the two bodies
    for _ in range(5):
        q = _rigid(system, rng.normal(size=3), rng.normal(size=3))
        # Exact kinematics: only rounding (|t| ~ 1, |q| ~ 1).
        np.testing.assert_allclose(t[between] @ q, 0.0, atol=1e-14)
    # Without the bushings the set is free: K annihilates every rigid motion of the set.
    free = dataclasses.replace(system, mounts=system.mounts[:3])
    k = stiffness_matrix(free)
    q = _rigid(free, rng.normal(size=3), rng.normal(size=3))
    assert np.linalg.norm(k @ q) <= 1e-9 * np.linalg.norm(k, 2) * np.linalg.norm(q)


def test_k_symmetric_positive_definite_and_forces_balance() -> None:
    system = _two_body()
    k = stiffness_matrix(system)
    np.testing.assert_array_equal(k, k.T)
    assert np.linalg.eigvalsh(k).min() > 0
    # An engine mount's force on the powertrain (-E K δ) and on the subframe (+E K δ) cancel: the
    # assembled generalised force of one inter-body element, summed as a resultant, is zero.
    t = assemble(system).vectors[0]
    force_pt, force_sf = -t[:3], -t[6:9]  # translational parts of -t (K δ = 1)
    np.testing.assert_allclose(force_pt + force_sf, 0.0, atol=1e-15)


def _receptance(system: System, omega: FloatArray, force: FloatArray) -> NDArray[np.complex128]:
    """Method I, solved here: (D(ω) − ω² M) q = f over the kept coordinates."""
    d = dynamic_stiffness_matrix(system, omega) - omega[:, None, None] ** 2 * mass_matrix(system)
    return np.asarray(
        np.linalg.solve(d, np.broadcast_to(force, (omega.size, force.size))[..., None])[..., 0], dtype=complex
    )


def test_heavy_stiff_subframe_gives_the_one_body_response() -> None:
    # Subframe 1e6 times heavier and 1e6 times stiffer on its bushings: it moves 1e-6 as much under the
    # engine-mount forces, so the powertrain responds as if its mounts were grounded. The engine mounts'
    # effective stiffness changes by ~1e-6 · k_engine / |k_bushing − ω² m_sub| (≤ 0.25e-6 here, the
    # subframe resonances lying above 60 Hz), so the six powertrain frequencies agree to 1e-6 relative,
    # and the response to 1e-6 of its peak (at a peak the resonance shift ε/2 shows multiplied by the
    # quality factor Q in the error, so the mounts are damped to Q of a few and the comparison is
    # against the peak).
    heavy = dataclasses.replace(SUBFRAME, mass=SUBFRAME.mass * 1e6, inertia=SUBFRAME.inertia * 1e6)
    engine = _iso(2.0e5, 1500.0)  # well damped (ζ ~ 0.1-0.3): the peak error is ε Q with Q of a few
    system = _two_body(engine=engine, bushing=_iso(8.0e5 * 1e6, 300.0 * 1e6), subframe=heavy)
    single = _two_body(engine=engine, ground_engine=True)
    omega = 2 * np.pi * np.linspace(1.0, 40.0, 400)
    f1 = np.array([0.0, 0.0, 1.0, 1.0, 0.2, 0.0])
    q2 = _receptance(system, omega, np.concatenate([f1, np.zeros(6)]))[:, :6]
    q1 = _receptance(single, omega, f1)
    assert np.max(np.abs(q2 - q1)) < 1e-6 * np.max(np.abs(q1))
    two = _frequencies(system)
    one = _frequencies(single)
    # Each one-body frequency has a two-body partner within 1e-6 (the subframe's six lie above 60 Hz).
    for f in one:
        assert np.min(np.abs(two - f)) < 1e-6 * f
    assert np.sum(two < 0.5 * 60.0 * 2 * np.pi) == 6


def _frequencies(system: System) -> FloatArray:
    """Undamped natural frequencies [rad/s] of (K(0), M), ascending (numpy's eig of M⁻¹K)."""
    m, k = mass_matrix(system), stiffness_matrix(system)
    return np.asarray(np.sqrt(np.sort(np.linalg.eigvals(np.linalg.solve(m, k)).real)))


def _merged(a: Body, b: Body) -> tuple[Body, FloatArray]:
    """The merged rigid body at the common CG (parallel-axis theorem: J_c = Σ J_i + m_i (|r_i|² I − r_i r_iᵀ)),
    and its CG in the system frame."""
    mass = a.mass + b.mass
    c = (a.mass * a.cg + b.mass * b.cg) / mass
    inertia = np.zeros((3, 3))
    for body in (a, b):
        r = body.cg - c
        inertia += body.inertia + body.mass * (r @ r * np.eye(3) - np.outer(r, r))
    return Body(mass=mass, inertia=inertia), c


def test_very_stiff_joints_give_one_merged_rigid_body() -> None:
    # Engine mounts 1e6 times stiffer than the bushings: the set's six lowest modes are the merged
    # body's on the bushings, with relative frequency errors ~ (k_bushing / k_joint) = 1e-6 < 1e-5.
    system = _two_body(engine=_iso(8.0e5 * 1e6))
    two = _frequencies(system)[:6]
    body, c = _merged(POWERTRAIN, SUBFRAME)
    bushings = tuple(
        dataclasses.replace(mm, position=mm.position - c, connects=None) for mm in system.mounts[3:]
    )
    merged = System(body=body, mounts=bushings)
    one = _frequencies(merged)
    np.testing.assert_allclose(two, one, rtol=1e-5)


def _hydraulic() -> Hydraulic:
    return Hydraulic(k_r=512.95e3, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=436.95e3)


def _tf_bushing() -> TransferFunction:
    # K(s) = (k0 (τ s + 1) + ... ) / (s²/ω² + 2ζ s/ω + 1): a second-order bushing, stable and passive.
    return TransferFunction.from_coefficients(
        np.array([8.0e5 * 1.2 / (2 * np.pi * 90) ** 2, 8.0e5 * 2 * 0.3 / (2 * np.pi * 90), 8.0e5]),
        np.array([1.0 / (2 * np.pi * 90) ** 2, 2 * 0.3 / (2 * np.pi * 90), 1.0]),
    )


def _state_response(
    system: System, method: str, omega: FloatArray, force: FloatArray
) -> NDArray[np.complex128]:
    """(jω A + B) p = Σ (jω)^i G_i f, q = C_q p: the extended system solved here (Eq. 31)."""
    ext = extended_system(system, method)
    out = np.empty((omega.size, ext.n_coordinates), dtype=complex)
    for i, w in enumerate(omega):
        s = 1j * w
        rhs = sum(s**p * g @ force for p, g in enumerate(ext.forcing))
        out[i] = ext.body_output @ np.linalg.solve(s * ext.A + ext.B, rhs)
    return out


@pytest.mark.parametrize(
    ("ground", "methods"),
    [
        (lambda: (_kv(8.0e5, 300.0), _kv(8.0e5, 300.0), _tf_bushing()), ("tf", "tf-paper")),
        (
            lambda: (_kv(8.0e5, 300.0), Maxwell(k0=6.0e5, branches=((3.0e5, 900.0),)), _kv(9.0e5)),
            ("mechanical", "tf"),
        ),
    ],
)
def test_methods_agree_with_a_hydraulic_mount_between_the_bodies(
    ground: object, methods: tuple[str, ...]
) -> None:
    # A hydraulic mount (inertia-track coordinate) between the bodies along w, a tf bushing (or a Maxwell
    # branch, a massless node) to ground. Every method is exact for these elements: they agree to rounding,
    # 1e-9 relative (the pencils' condition numbers on this grid are below ~1e5).
    engine = (_kv(2.0e5, 150.0), _kv(2.0e5, 150.0), _hydraulic())
    system = _two_body(engine=engine, bushing=ground())  # type: ignore[operator]
    omega = 2 * np.pi * np.geomspace(0.5, 200.0, 40)
    for force in (np.r_[0, 0, 0, 1.0, 0.2, 0, np.zeros(6)], np.r_[np.zeros(6), 0, 1.0, 0, 0, 0, 0.3]):
        direct = _receptance(system, omega, force)
        scale = np.max(np.abs(direct), axis=1, keepdims=True)
        for method in methods:
            ext = _state_response(system, method, omega, force)
            assert np.max(np.abs(ext - direct) / scale) < 1e-9, method


def test_extended_systems_carry_internal_coordinates_between_bodies() -> None:
    engine = (_kv(2.0e5), _kv(2.0e5), _hydraulic())
    system = _two_body(engine=engine)
    ext = extended_system(system, "mechanical")
    assert ext.n_body == 12 and ext.n_coordinates == 12
    assert ext.internal_labels == ("e0.w.x_M", "e1.w.x_M", "e2.w.x_M")
    assert ext.forcing[0].shape == (ext.n_states, 12)


def test_mount_forces_are_on_the_second_body() -> None:
    # Mount e0 joins the powertrain (A) to the subframe (B). Move the powertrain alone by 1 mm in z: the
    # mount is compressed (δ_z = +1 mm in its frame rotated about x) and pushes the subframe with +E K δ.
    system = _two_body(engine=_iso(2.0e5))
    q = np.zeros((1, 12), dtype=complex)
    q[0, 2] = 1e-3
    forces = transmitted_forces(system, np.array([0.0]), q)[0]
    k = np.diag([2.0e5, 2.0e5, 3.0e5])
    expected = ROT @ k @ ROT.T @ np.array([0.0, 0.0, 1e-3])  # E K Eᵀ u_A, u_B = 0
    np.testing.assert_allclose(forces[0].real, expected, rtol=1e-12)
    # The subframe's bushings carry nothing (it did not move).
    np.testing.assert_allclose(forces[3:], 0.0, atol=1e-12)


def test_lever_arms_use_each_body_cg() -> None:
    system = _two_body()
    t = assemble(system).vectors
    p = ENGINE_POINTS[1]
    # Element e1.u (row 3): +[1, 0, 0] · [I, L(p − 0)] on the powertrain, −[1, 0, 0] · [I, L(p − c_sub)].
    np.testing.assert_allclose(t[3, :6], np.r_[1.0, 0, 0, skew_L(p)[0]], atol=1e-15)
    np.testing.assert_allclose(t[3, 6:], -np.r_[1.0, 0, 0, skew_L(p - SUBFRAME_CG)[0]], atol=1e-15)
