"""Base (ground) excitation (issue 12, step 4): a prescribed harmonic rigid motion of the ground.

References: the textbook base-excited single-dof transmissibility (k + jωc)/(k − ω²m + jωc) (Rao,
Mechanical Vibrations, Sec. 3.6); the absolute formulation (−ω²M + D) q = Σ_ground K_j t_j g_jᵀ q_g
assembled in this file from the mounts' positions and axes; the limit ω → 0 (the set follows the base).
"""

from __future__ import annotations

import dataclasses
import json
import textwrap
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray
from typer.testing import CliRunner

import mountlab
from mountlab.analysis._frf import FrfMethod
from mountlab.assembly import dynamic_stiffness_matrix, element_stiffnesses, mass_matrix
from mountlab.cli import app
from mountlab.errors import InputError
from mountlab.model.base_motion import BaseMotion
from mountlab.model.body import Body, skew_L
from mountlab.model.elements import KelvinVoigt
from mountlab.model.system import Excitation, Mount, System
from test_multibody_assembly import _hydraulic, _two_body

FIXTURES = Path(__file__).parent / "fixtures"
ComplexArray = NDArray[np.complex128]

BASE = BaseMotion(
    acceleration=np.array([0.3, -0.2, 1.0]),
    angular_acceleration=np.array([0.5, 1.0, -0.4]),
    at=np.array([0.1, -0.2, -0.5]),
)


def _based(system: System, base: BaseMotion = BASE) -> System:
    return dataclasses.replace(system, excitation=Excitation(base=base))


def _hydraulic_two_body() -> System:
    engine = (KelvinVoigt(k=2.0e5, c=150.0), KelvinVoigt(k=2.0e5, c=150.0), _hydraulic())
    return _based(_two_body(engine=engine))


def _absolute(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
    """The absolute formulation, assembled here: the ground side of a grounded mount at p moves
    u_g(p) = d + θ × p (at the origin: d = −a_g,t/ω², θ = −α/ω²), element j along axis e_j sees
    e_j · u_g(p); the bodies feel Σ_ground K_j t_j (e_j · u_g(p))."""
    base = system.excitation.base
    assert base is not None
    omega = 2 * np.pi * f_hz
    # a_g at the origin by hand: a + α × (0 − at).
    a0 = base.acceleration + np.cross(base.angular_acceleration, -base.at)
    kj = element_stiffnesses(system, omega)  # (n, n_el)
    t = mountlab.assembly.axis_matrix(system).vectors
    d = dynamic_stiffness_matrix(system, omega) - omega[:, None, None] ** 2 * mass_matrix(system)
    out = np.empty((omega.size, t.shape[1]), dtype=complex)
    for i, w in enumerate(omega):
        disp, theta = -a0 / w**2, -base.angular_acceleration / w**2
        rhs = np.zeros(t.shape[1], dtype=complex)
        j = 0
        for mount in system.mounts:
            grounded = mount.connects is None or mount.connects[1] == "ground"
            for axis in range(3):
                if grounded:
                    ug = disp + np.cross(theta, mount.position)
                    rhs += kj[i, j] * t[j] * (mount.rotation[:, axis] @ ug)
                j += 1
        out[i] = np.linalg.solve(d[i], rhs)
    return out


def _follow(system: System, f_hz: NDArray[np.float64]) -> ComplexArray:
    """Each body's rigid follow-up of the base, by hand: CG moves d + θ × c_i, turns θ."""
    base = system.excitation.base
    assert base is not None
    a0 = base.acceleration + np.cross(base.angular_acceleration, -base.at)
    omega = 2 * np.pi * f_hz
    rows = []
    for w in omega:
        d, theta = -a0 / w**2, -base.angular_acceleration / w**2
        rows.append(
            np.concatenate([np.concatenate([d + np.cross(theta, b.cg), theta]) for b in system.bodies])
        )
    return np.array(rows, dtype=complex)


def test_absolute_equals_relative_plus_base() -> None:
    # Two exact Method I formulations with different right-hand sides and magnitudes: agreement to
    # rounding, 1e-12 of each frequency's largest response on a grid above the lowest mode (below it the
    # absolute formulation subtracts two nearly equal terms and loses digits as (f_n/f)²).
    system = _hydraulic_two_body()
    f = np.geomspace(5.0, 200.0, 40)
    result = mountlab.frf(system, f)
    absolute = _absolute(system, f)
    got = result.body_responses.reshape(f.size, -1)
    scale = np.max(np.abs(absolute), axis=1, keepdims=True)
    assert np.max(np.abs(got - absolute) / scale) < 1e-12
    relative = mountlab.frf(system, f, relative=True)
    np.testing.assert_allclose(result.base_responses.reshape(f.size, -1), _follow(system, f), rtol=1e-14)
    both = relative.body_responses + relative.base_responses
    assert np.max(np.abs(both - result.body_responses).reshape(f.size, -1) / scale) < 1e-12
    # Mount deflections are the same in both views: the forces do not depend on the flag.
    np.testing.assert_array_equal(relative.mount_force, result.mount_force)


def test_transmissibility_is_one_at_low_frequency() -> None:
    # f = 1e-3 Hz against a lowest mode near 8 Hz: q_rel / q_follow ~ (f/f_1)² ≈ 2e-8 < 1e-6.
    for system in (_hydraulic_two_body(), _based(mountlab.load(FIXTURES / "good_minimal.yaml"))):
        f = np.array([1e-3, 2e-3])
        result = mountlab.frf(system, f)
        base = result.base_responses
        ratio = result.body_responses / base
        np.testing.assert_allclose(ratio[np.abs(base) > 1e-6 * np.abs(base).max()], 1.0, atol=1e-6)


@pytest.mark.parametrize("method", ["mechanical", "tf", "tf-paper"])
def test_method_one_equals_the_modal_path(method: FrfMethod) -> None:
    # The relative load −M R a_g is an ordinary load: modal superposition is exact, to rounding (1e-9).
    system = _hydraulic_two_body()
    f = np.geomspace(0.5, 200.0, 50)
    direct = mountlab.frf(system, f, "direct")
    modal = mountlab.frf(system, f, method)
    for relative in (False, True):
        a = mountlab.frf(system, f, "direct", relative=relative).body_responses
        b = mountlab.frf(system, f, method, relative=relative).body_responses
        scale = np.max(np.abs(a), axis=(1, 2))[:, None, None]
        assert np.max(np.abs(a - b) / scale) < 1e-9
    forces = np.max(np.abs(direct.mount_force), axis=(1, 2))[:, None, None]
    assert np.max(np.abs(modal.mount_force - direct.mount_force) / forces) < 1e-9


def test_single_dof_transmissibility_closed_form() -> None:
    # Four identical vertical mounts symmetric about the CG in its plane: z is decoupled, and a vertical
    # base acceleration gives T(ω) = (k + jωc)/(k − ω²m + jωc) with k, c the sums (Rao Sec. 3.6).
    k, c, m = 2.5e5, 400.0, 100.0
    mounts = tuple(
        Mount(
            f"m{i}", np.array([x, y, 0.0]), np.eye(3), (KelvinVoigt(1e5), KelvinVoigt(1e5), KelvinVoigt(k, c))
        )
        for i, (x, y) in enumerate([(0.3, 0.2), (0.3, -0.2), (-0.3, 0.2), (-0.3, -0.2)])
    )
    system = System(body=Body(mass=m, inertia=np.diag([2.0, 3.0, 4.0])), mounts=mounts)
    based = _based(system, BaseMotion(acceleration=np.array([0.0, 0.0, 1.0])))
    f = np.geomspace(0.5, 50.0, 30)
    w = 2 * np.pi * f
    transmissibility = (4 * k + 1j * w * 4 * c) / (4 * k - w**2 * m + 1j * w * 4 * c)
    result = mountlab.frf(based, f)
    # Rounding of one 6x6 solve per frequency: 1e-12 relative.
    np.testing.assert_allclose(
        result.response[:, 2] / result.base_responses[:, 0, 2], transmissibility, rtol=1e-12
    )
    np.testing.assert_allclose(
        result.response[:, [0, 1, 3, 4, 5]], 0.0, atol=1e-12 * np.abs(result.response).max()
    )


def _base_file(tmp_path: Path, base: str) -> Path:
    text = (FIXTURES / "good_minimal.yaml").read_text()
    text = text.replace(
        "excitation:\n  torque: [1 N*m, 0 N*m, 0 N*m]\n", "excitation:\n" + textwrap.indent(base, "  ")
    )
    path = tmp_path / "base.yaml"
    path.write_text(text)
    return path


def test_file_base_motion_and_cli(tmp_path: Path) -> None:
    path = _base_file(
        tmp_path,
        "base: {acceleration: [0 m/s^2, 0 m/s^2, 1 m/s^2], angular_acceleration: [0 rad/s^2, 0 rad/s^2, 0 rad/s^2], at: [0 mm, 0 mm, 100 mm]}\n",
    )
    system = mountlab.load(path)
    assert system.excitation.base is not None
    np.testing.assert_array_equal(system.excitation.base.generalized, [0, 0, 1.0, 0, 0, 0])
    runner = CliRunner()
    out = runner.invoke(app, ["frf", str(path), "--fmin", "1", "--fmax", "40", "--points", "5", "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.output)
    assert data["relative"] is False and set(data["base"]["body"]) == {"x", "y", "z", "rx", "ry", "rz"}
    rel = runner.invoke(
        app, ["frf", str(path), "--fmin", "1", "--fmax", "40", "--points", "5", "--json", "--relative"]
    )
    assert rel.exit_code == 0 and json.loads(rel.output)["relative"] is True
    summary = runner.invoke(app, ["frf", str(path), "--fmin", "1", "--fmax", "40", "--points", "5"])
    assert summary.exit_code == 0 and "peak transmissibility |q/q_base|: z:" in summary.output
    zero = runner.invoke(app, ["frf", str(path), "--fmin", "0", "--fmax", "40", "--points", "5"])
    assert zero.exit_code == 2 and "0 Hz" in zero.output and "Traceback" not in zero.output
    static = runner.invoke(app, ["static", str(path)])
    assert static.exit_code == 2 and "base motion" in static.output
    plain = runner.invoke(app, ["frf", str(FIXTURES / "good_minimal.yaml"), "--relative"])
    assert plain.exit_code == 2 and "base excitation" in plain.output
    # The writer keeps the base motion.
    from mountlab.io.write_system import dump_system

    again = mountlab.loads(dump_system(system), file="again.yaml")
    assert again.excitation.base is not None
    np.testing.assert_allclose(
        again.excitation.base.generalized, system.excitation.base.generalized, atol=1e-15
    )


@pytest.mark.parametrize(
    ("base", "pattern"),
    [
        (
            "torque: [1 N*m, 0 N*m, 0 N*m]\nbase: {acceleration: [0 m/s^2, 0 m/s^2, 1 m/s^2]}\n",
            r"either 'base' or torque",
        ),
        ("base: {acceleration: [0 m/s^2, 0 m/s^2, 0 m/s^2]}\n", r"base motion is zero"),
        ("base: {acceleration: [0 m/s^2, 0 m/s^2, 1 N]}\n", r"acceleration|m/s\^2|dimension"),
        ("base: {acceleration: [0 m/s^2, 0 m/s^2, 1e5 m/s^2]}\n", r"more than 1000"),
        ("base: {angular_acceleration: [0 rad/s^2, 0 rad/s^2, 3 m/s^2]}\n", r"angular acceleration|rad/s\^2"),
    ],
)
def test_bad_base_motion(tmp_path: Path, base: str, pattern: str) -> None:
    with pytest.raises(InputError, match=pattern) as info:
        mountlab.load(_base_file(tmp_path, base))
    assert info.value.location.field is not None and info.value.location.field.startswith("excitation")


def test_base_lever_by_hand() -> None:
    # a_g at the origin: a + α × (0 − at) with a = 0, α = ẑ, at = x̂: ẑ × (−x̂) = −ŷ.
    motion = BaseMotion(angular_acceleration=np.array([0.0, 0.0, 1.0]), at=np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(motion.generalized, [0.0, -1.0, 0.0, 0.0, 0.0, 1.0], atol=1e-15)
    assert skew_L(np.array([1.0, 0.0, 0.0])) @ np.array([0.0, 0.0, 1.0]) == pytest.approx([0.0, 1.0, 0.0])
