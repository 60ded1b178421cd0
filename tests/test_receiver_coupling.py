"""A modal receiver coupled to a rigid powertrain equals the same structure assembled directly.

The receiver is a small finite-element model written here: point masses joined by 3D springs (axial and
transverse stiffness along each link), with Rayleigh damping C = αM + βK. Its modes come from
scipy.linalg.eigh, independently of mountlab; with every mode kept, the modal receiver is an exact change
of coordinates of the FE model, so the coupled system's modes and responses must equal those of the
directly assembled matrices (built by hand below, physical node translations as coordinates) to rounding.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

import mountlab
from mountlab.assembly import target_map
from mountlab.model.body import rotation_xyz, skew_L
from mountlab.model.elements import Element, Hydraulic, KelvinVoigt
from mountlab.model.receiver import ModalReceiver, Target
from mountlab.model.system import Excitation, Mount, System

# Rounding of eigensolutions and solves on matrices of this size and conditioning is near 1e-13; 1e-9
# (the bound) leaves four digits of margin.
TOL = 1e-9

NODES = {
    "fl": [0.318, -0.198, -0.094],
    "fr": [0.318, 0.198, -0.094],
    "rear": [-0.318, 0.0, -0.094],
    "seat": [-0.9, -0.35, 0.25],
}
MASSES = {"fl": 4.0, "fr": 4.5, "rear": 6.0, "seat": 3.0}
# Links (a, b, axial) [N/m]: a tetrahedral truss, rigid (6 zero modes) when free; ground springs (node, kx,
# ky, kz) [N/m] hold it in the grounded variant.
LINKS = [
    ("fl", "fr", 4.0e6),
    ("fl", "rear", 3.0e6),
    ("fr", "rear", 3.5e6),
    ("rear", "seat", 2.0e6),
    ("fl", "seat", 1.5e6),
    ("fr", "seat", 1.8e6),
]
GROUND = [("fl", 2.0e5, 3.0e5, 4.0e5), ("fr", 2.5e5, 2.0e5, 4.5e5), ("seat", 1.0e5, 1.5e5, 2.0e5)]
# Rayleigh damping C = αM + βK: ζ_r = α/(2ω_r) + βω_r/2. The free variant has α = 0: αM would damp the
# rigid-body motion, which a receiver's rigid body does not (its six modes carry no damping).
ALPHA, BETA = 2.0, 4.0e-5


def _alpha(grounded: bool) -> float:
    return ALPHA if grounded else 0.0


def fe_model(grounded: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, K, C of the point-mass model, coordinates [u_node (x, y, z)] in NODES order."""
    names = list(NODES)
    n = 3 * len(names)
    m = np.diag(np.repeat([MASSES[k] for k in names], 3))
    k = np.zeros((n, n))
    for a, b, axial in LINKS:
        d = np.subtract(NODES[b], NODES[a])
        d /= np.linalg.norm(d)
        block = axial * np.outer(d, d)
        ia, ib = 3 * names.index(a), 3 * names.index(b)
        for i, j, sign in ((ia, ia, 1), (ib, ib, 1), (ia, ib, -1), (ib, ia, -1)):
            k[i : i + 3, j : j + 3] += sign * block
    if grounded:
        for node, *stiff in GROUND:
            i = 3 * names.index(node)
            k[i : i + 3, i : i + 3] += np.diag(stiff)
    return m, k, _alpha(grounded) * m + BETA * k


def modal_receiver(grounded: bool = True) -> ModalReceiver:
    """The FE model as a modal receiver: every mode from scipy's eigh (mass-normalised), Rayleigh ζ."""
    m, k, _ = fe_model(grounded)
    w2, phi = scipy.linalg.eigh(k, m)
    rigid = None
    if not grounded:  # six zero modes: give them as the rigid body of the point masses instead
        w2, phi = w2[6:], phi[:, 6:]
        total = sum(MASSES.values())
        cg = sum(MASSES[n] * np.array(p) for n, p in NODES.items()) / total
        inertia = np.zeros((3, 3))
        for node, p in NODES.items():
            r = np.array(p) - cg
            inertia += MASSES[node] * (r @ r * np.eye(3) - np.outer(r, r))
        rigid = mountlab.Body(mass=total, inertia=inertia, name="vehicle", cg=cg)
    omega = np.sqrt(w2)
    return ModalReceiver(
        name="vehicle",
        node_names=tuple(NODES),
        node_positions=np.array(list(NODES.values())),
        natural_frequencies=omega,
        damping_ratios=_alpha(grounded) / (2 * omega) + BETA * omega / 2,
        shapes=phi.T.reshape(omega.size, len(NODES), 3),
        rigid_body=rigid,
    )


POWERTRAIN = mountlab.Body(mass=100.5, inertia=np.diag([1.65, 2.43, 2.54]), name="powertrain")


def _kv(k: float, c: float) -> KelvinVoigt:
    return KelvinVoigt(k=k, c=c)


def mounts(hydraulic: bool = False, suspension: bool = False) -> tuple[Mount, ...]:
    w1: Element = _kv(280e3, 30.0)
    if hydraulic:
        w1 = Hydraulic(k_r=512.95e3, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=436.95e3)
    out = [
        Mount("1", NODES["fl"], rotation_xyz(np.radians([-30, 0, 0])), (_kv(112e3, 12.0), _kv(112e3, 12.0), w1),
              connects=("powertrain", "vehicle.fl")),
        Mount("2", NODES["fr"], rotation_xyz(np.radians([30, 0, 0])), (_kv(112e3, 12.0), _kv(112e3, 12.0), _kv(280e3, 30.0)),
              connects=("powertrain", "vehicle.fr")),
        Mount("3", NODES["rear"], rotation_xyz(np.radians([0, 20, 10])), (_kv(90e3, 10.0), _kv(120e3, 15.0), _kv(250e3, 25.0)),
              connects=("powertrain", "vehicle.rear")),
        Mount("4", [-0.318, 0.198, 0.12], np.eye(3), (_kv(50e3, 8.0), _kv(60e3, 8.0), _kv(90e3, 10.0))),
    ]  # fmt: skip
    if suspension:  # tie the free-floating receiver to the ground at three nodes
        for name, node in (("s1", "fl"), ("s2", "fr"), ("s3", "seat")):
            out.append(Mount(name, NODES[node], np.eye(3), (_kv(3e5, 300.0), _kv(2e5, 200.0), _kv(4e5, 400.0)),
                             connects=(f"vehicle.{node}", "ground")))  # fmt: skip
    return tuple(out)


TARGETS = (Target("seat_z", "vehicle", "seat", "z"), Target("fl_y", "vehicle", "fl", "y"))
EXCITATION = Excitation(
    torque=np.array([1.0, 0.3, 0.0]), force=np.array([0.0, 0.0, 2.0]), point=np.array([0.1, 0.0, 0.05])
)


def system(hydraulic: bool = False, grounded: bool = True) -> System:
    return System(
        body=POWERTRAIN,
        mounts=mounts(hydraulic, suspension=not grounded),
        excitation=EXCITATION,
        receivers=(modal_receiver(grounded),),
        targets=TARGETS,
    )


def direct_matrices(
    hydraulic: bool = False, grounded: bool = True
) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[tuple[Element, np.ndarray]]]:
    """Hand assembly in physical coordinates q = [powertrain (6); node translations (12)]: M, K_fe, C_fe
    and each element with its axis vector (mounts act on E_aᵀ(u_pt at p − u_node))."""
    m_fe, k_fe, c_fe = fe_model(grounded)
    n = 6 + m_fe.shape[0]
    m = np.zeros((n, n))
    m[:6, :6] = POWERTRAIN.mass_matrix
    m[6:, 6:] = m_fe
    k = np.zeros((n, n))
    k[6:, 6:] = k_fe
    c = np.zeros((n, n))
    c[6:, 6:] = c_fe
    elements = []
    names = list(NODES)
    for mount in mounts(hydraulic, suspension=not grounded):
        a, b = mount.connects or ("powertrain", "ground")
        for axis in range(3):
            e = mount.rotation[:, axis]
            t = np.zeros(n)
            for side, sign in ((a, 1.0), (b, -1.0)):
                if side == "powertrain":
                    t[:6] += sign * e @ np.hstack([np.eye(3), skew_L(mount.position)])
                elif side != "ground":
                    i = 6 + 3 * names.index(side.split(".")[1])
                    t[i : i + 3] += sign * e
            elements.append((mount.elements[axis], t))
    return m, k, c, elements


def direct_frf(f_hz: np.ndarray, hydraulic: bool = False, grounded: bool = True) -> np.ndarray:
    m, k, c, elements = direct_matrices(hydraulic, grounded)
    load = np.zeros(m.shape[0])
    load[:6] = EXCITATION.generalized
    out = []
    for w in 2 * np.pi * f_hz:
        d = -(w**2) * m + k + 1j * w * c
        for element, t in elements:
            d = d + element.dynamic_stiffness(np.array([w]))[0] * np.outer(t, t)
        out.append(np.linalg.solve(d, load))
    return np.array(out)


F_HZ = np.linspace(0.5, 150.0, 60)


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("grounded", [True, False], ids=["grounded", "free-with-rigid-body"])
def test_frf_equals_direct_assembly(grounded: bool) -> None:
    sys_ = system(grounded=grounded)
    result = mountlab.frf(sys_, F_HZ)
    ref = direct_frf(F_HZ, grounded=grounded)
    assert _rel(result.response, ref[:, :6]) < TOL
    names = list(NODES)
    seat_z = ref[:, 6 + 3 * names.index("seat") + 2]
    fl_y = ref[:, 6 + 3 * names.index("fl") + 1]
    assert result.target_names == ("seat_z", "fl_y")
    assert _rel(result.target_responses[:, 0], seat_z) < TOL
    assert _rel(result.target_responses[:, 1], fl_y) < TOL
    # Mount forces: K_j(jω) times the element's deflection t_j q, from the hand-assembled response.
    _, _, _, elements = direct_matrices(grounded=grounded)
    element_force = np.array([[e.dynamic_stiffness(np.array([2 * np.pi * f]))[0] * (t @ q) for e, t in elements]
                              for f, q in zip(F_HZ, ref, strict=True)])  # fmt: skip
    rotations = [m.rotation for m in sys_.mounts]
    global_force = np.stack(
        [sum(rotations[i][:, a][None, :] * element_force[:, 3 * i + a, None] for a in range(3)) for i in range(len(rotations))],
        axis=1,
    )  # fmt: skip
    assert _rel(result.mount_force, global_force) < TOL


@pytest.mark.parametrize("grounded", [True, False], ids=["grounded", "free-with-rigid-body"])
def test_real_modes_equal_direct_assembly(grounded: bool) -> None:
    m, k, _, elements = direct_matrices(grounded=grounded)
    for element, t in elements:
        k = k + element.dynamic_stiffness(np.array([0.0]))[0].real * np.outer(t, t)
    expected = np.sqrt(scipy.linalg.eigh(k, m, eigvals_only=True)) / (2 * np.pi)
    modes = mountlab.real_modes(system(grounded=grounded))
    np.testing.assert_allclose(modes.natural_frequencies_hz, expected, rtol=TOL)
    # KE shares: the receiver's modal kinetic energy plus the bodies' is the whole.
    np.testing.assert_allclose(
        modes.body_share.sum(axis=1) + modes.receiver_share.sum(axis=1), 1.0, rtol=1e-12
    )


def _state_eigenvalues(hydraulic: bool) -> np.ndarray:
    """Eigenvalues of the hand-assembled system in first-order form (hydraulic: its inertia-track mass as an
    extra coordinate, Eq. 3: k_r, c_r on the deflection x, k_M between x and x_M, m_M and c_M on x_M)."""
    m, k, c, elements = direct_matrices(hydraulic)
    n = m.shape[0]
    extra = [(e, t) for e, t in elements if isinstance(e, Hydraulic)]
    size = n + len(extra)
    mm, cc, kk = (np.zeros((size, size)) for _ in range(3))
    mm[:n, :n], cc[:n, :n], kk[:n, :n] = m, c, k
    for element, t in elements:
        if isinstance(element, KelvinVoigt):
            kk[:n, :n] += element.k * np.outer(t, t)
            cc[:n, :n] += element.c * np.outer(t, t)
    for i, (h, t) in enumerate(extra):
        assert isinstance(h, Hydraulic)
        j = n + i
        kk[:n, :n] += (h.k_r + h.k_M) * np.outer(t, t)
        cc[:n, :n] += h.c_r * np.outer(t, t)
        kk[:n, j] -= h.k_M * t
        kk[j, :n] -= h.k_M * t
        kk[j, j] += h.k_M
        mm[j, j] += h.m_M
        cc[j, j] += h.c_M
    a = np.block(
        [[np.zeros((size, size)), np.eye(size)], [-np.linalg.solve(mm, kk), -np.linalg.solve(mm, cc)]]
    )
    values = scipy.linalg.eigvals(a)
    values = values[values.imag > 0]
    return values[np.argsort(np.abs(values))]


@pytest.mark.parametrize("method", ["mechanical", "tf", "tf-paper"])
@pytest.mark.parametrize("hydraulic", [False, True], ids=["rubber", "hydraulic"])
def test_complex_modes_equal_direct_assembly(method: str, hydraulic: bool) -> None:
    expected = _state_eigenvalues(hydraulic)
    modes = mountlab.complex_modes(system(hydraulic), method)
    got = modes.eigenvalues[modes.eigenvalues.imag > 0]
    assert got.size == expected.size
    np.testing.assert_allclose(np.sort_complex(got), np.sort_complex(expected), rtol=TOL)


@pytest.mark.parametrize("method", ["mechanical", "tf", "tf-paper"])
def test_methods_agree_with_modal_damping_and_a_hydraulic_mount(method: str) -> None:
    sys_ = system(hydraulic=True)
    direct = mountlab.frf(sys_, F_HZ, "direct")
    modal = mountlab.frf(sys_, F_HZ, method)
    assert _rel(modal.response, direct.response) < TOL
    assert _rel(modal.target_responses, direct.target_responses) < TOL
    assert _rel(modal.mount_force, direct.mount_force) < TOL
    ref = direct_frf(F_HZ, hydraulic=True)
    assert _rel(direct.response, ref[:, :6]) < TOL


def test_impulse_response_equals_the_direct_state_space() -> None:
    """q(t) = C exp(A t) x(0+) with x(0+) = [M⁻¹ e; 0] for a unit impulse e δ(t) (paper notes item 9)."""
    m, k, c, elements = direct_matrices()
    for element, t in elements:
        assert isinstance(element, KelvinVoigt)
        k = k + element.k * np.outer(t, t)
        c = c + element.c * np.outer(t, t)
    n = m.shape[0]
    a = np.block([[-np.linalg.solve(m, c), -np.linalg.solve(m, k)], [np.eye(n), np.zeros((n, n))]])
    load = np.zeros(n)
    load[:6] = EXCITATION.generalized
    x0 = np.concatenate([np.linalg.solve(m, load), np.zeros(n)])
    times = np.array([0.0, 0.003, 0.017, 0.05, 0.2])
    ref = np.array([(scipy.linalg.expm(a * t) @ x0)[n:] for t in times])
    sys_ = system()
    result = mountlab.impulse(sys_, duration_s=0.2, dt_s=0.001, method="mechanical")
    picked = np.searchsorted(result.time_s, times - 1e-12)
    np.testing.assert_allclose(result.time_s[picked], times, atol=1e-12)
    assert _rel(result.response[picked], ref[:, :6]) < 1e-8  # expm's own accuracy is near 1e-12
    seat_z = ref[:, 6 + 3 * list(NODES).index("seat") + 2]
    assert _rel(result.target_responses[picked, 0], seat_z) < 1e-8


def test_static_response_equals_direct_assembly() -> None:
    m, k, _, elements = direct_matrices()
    for element, t in elements:
        k = k + element.dynamic_stiffness(np.array([0.0]))[0].real * np.outer(t, t)
    load = np.zeros(m.shape[0])
    load[:6] = EXCITATION.generalized
    q = np.linalg.solve(k, load)
    result = mountlab.static(system())
    np.testing.assert_allclose(result.displacement, q[:6], rtol=TOL, atol=TOL * np.max(np.abs(q[:6])))
    seat_z = q[6 + 3 * list(NODES).index("seat") + 2]
    np.testing.assert_allclose(result.target_displacements[0], seat_z, rtol=TOL)


@pytest.mark.parametrize("grounded", [True, False], ids=["grounded", "free-with-rigid-body"])
def test_receptance_equals_the_fe_model(grounded: bool) -> None:
    m, k, c = fe_model(grounded)
    receiver = modal_receiver(grounded)
    dofs = ["fl.x", "seat.z", "rear.y"]
    index = [3 * list(NODES).index(d.split(".")[0]) + "xyz".index(d[-1]) for d in dofs]
    omega = 2 * np.pi * np.array([0.7, 13.0, 95.0, 400.0])
    got = receiver.receptance(omega, dofs, dofs[:2])
    for w, h in zip(omega, got, strict=True):
        full = np.linalg.inv(-(w**2) * m + 1j * w * c + k)
        assert _rel(h, full[np.ix_(index, index[:2])]) < TOL
    assert _rel(got, np.swapaxes(receiver.receptance(omega, dofs[:2], dofs), 1, 2)) < 1e-14  # reciprocal


def test_coordinate_layout_and_target_map() -> None:
    sys_ = system(grounded=False)
    receiver = sys_.receivers[0]
    assert receiver.n_coordinates == 6 + 12 - 6
    assert sys_.n_coordinates == 6 + receiver.n_coordinates
    assert sys_.receiver_offsets == (6,)
    g = target_map(sys_)
    np.testing.assert_array_equal(g[0, 6:], receiver.node_shape("seat")[2])
    assert not np.any(g[:, :6])


def test_base_excitation_needs_the_receivers_rigid_body() -> None:
    import dataclasses

    base = mountlab.BaseMotion(acceleration=np.array([0.0, 0.0, 1.0]))
    with pytest.raises(mountlab.MethodError, match=r"vehicle has none"):
        mountlab.frf(dataclasses.replace(system(), excitation=Excitation(base=base)), F_HZ)
    free = dataclasses.replace(system(grounded=False), excitation=Excitation(base=base))
    result = mountlab.frf(free, [0.01, 0.02])
    # Far below every mode the whole set follows the ground: transmissibility 1 for the powertrain and the
    # seat (the mounts' and suspension's static deflection under −M R a_g is of order (f/f_1)² ~ 1e-5).
    np.testing.assert_allclose(np.abs(result.response[:, 2] / result.base_responses[:, 0, 2]), 1.0, rtol=1e-3)
    follow = -1.0 / (2 * np.pi * np.array([0.01, 0.02])) ** 2
    np.testing.assert_allclose(result.target_responses[:, 0].real, follow, rtol=1e-3)


@pytest.mark.parametrize("method", ["direct", "mechanical", "tf"])
def test_mount_forces_asked_for_in_the_call_equal_the_lazy_ones(method: str) -> None:
    """The modal kernel's one-pass forces (mount_forces=True) run over every coordinate of q, receivers too."""
    sys_ = system(hydraulic=True)
    eager = mountlab.frf(sys_, F_HZ, method, mount_forces=True)
    lazy = mountlab.frf(sys_, F_HZ, method)
    assert _rel(eager.mount_force, lazy.mount_force) < 1e-12  # the same maps, a different evaluation order


def test_one_pass_mount_forces_work_for_several_bodies() -> None:
    """Regression: the one-pass kernel assumed 6 coordinates, so frf(..., mount_forces=True) by a modal
    method failed on several bodies ("output groups (6,) do not add up to 18 outputs")."""
    from pathlib import Path

    sys_ = mountlab.load(Path(__file__).resolve().parents[1] / "examples" / "transverse_pendulum.yaml")
    f = np.linspace(1.0, 50.0, 7)
    eager = mountlab.frf(sys_, f, "tf", mount_forces=True)
    lazy = mountlab.frf(sys_, f, "tf")
    assert _rel(eager.mount_force, lazy.mount_force) < 1e-12


def test_target_is_the_receivers_receptance_times_the_mount_forces() -> None:
    """What transfer path analysis builds on: the receiver moves only under the mount forces, so each
    target is Σ_mounts H_target,node(ω) F_mount(ω) with the free receiver's receptance and the force each
    mount applies to its second side (the receiver node)."""
    sys_ = system(hydraulic=True)
    result = mountlab.frf(sys_, F_HZ)
    receiver = sys_.receivers[0]
    omega = 2 * np.pi * F_HZ
    total = np.zeros((F_HZ.size, len(TARGETS)), dtype=complex)
    for m, mount in enumerate(sys_.mounts):
        if mount.connects is None or not mount.connects[1].startswith("vehicle."):
            continue
        node = mount.connects[1].split(".")[1]
        h = receiver.receptance(
            omega, [f"{t.node}.{t.axis}" for t in TARGETS], [f"{node}.{a}" for a in "xyz"]
        )
        total += np.einsum("fij,fj->fi", h, result.mount_force[:, m])
    assert _rel(total, result.target_responses) < TOL
