"""Base (ground) excitation in the time domain (issue 12): ``transient`` with a BaseHistory.

References: the base-excited single-dof oscillator z̈ + 2σż + ω²z = −a(t) from rest, step and sine, solved
in closed form here (Rao, Mechanical Vibrations, Secs. 3.6 and 4.3: the relative coordinate of a base-excited
system obeys the equation of a force-excited one with the force −m a); the ground displacement as the
double antiderivative of the linear-between-samples acceleration (scipy's degree-1 B-spline integrated
twice, an implementation independent of the code under test); the frequency response of the same system
(``mountlab.frf`` with the base) for a harmonic input in steady state; the quasi-static limit (the set
follows the base).
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray
from scipy.interpolate import make_interp_spline
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app
from mountlab.errors import InputError, MethodError
from mountlab.model.base_motion import BaseHistory, BaseMotion
from mountlab.model.body import Body
from mountlab.model.elements import KelvinVoigt
from mountlab.model.system import Excitation, Mount, System
from mountlab.signals import LoadHistory, harmonic, time_grid
from test_multibody_assembly import _hydraulic, _iso, _two_body

FloatArray = NDArray[np.float64]
EXAMPLES = Path(__file__).parent.parent / "examples"
BAD = Path(__file__).parent / "fixtures" / "bad"

# A general rigid base motion: translation and rotation, about a point away from the origin.
BASE = BaseMotion(
    acceleration=np.array([0.3, -0.2, 1.0]),
    angular_acceleration=np.array([0.5, 1.0, -0.4]),
    at=np.array([0.1, -0.2, -0.5]),
)


def _damped_two_body(c: float = 600.0) -> System:
    """Powertrain on three engine mounts (one hydraulic) to a subframe on four bushings (damping 3c):
    the slowest mode decays at σ ≈ 4.4 1/s for c = 600 N s/m, 14 1/s for 2000 (complex modes)."""
    engine = (KelvinVoigt(k=2.0e5, c=c), KelvinVoigt(k=2.0e5, c=c), _hydraulic())
    return _two_body(engine=engine, bushing=_iso(8.0e5, 3 * c))


# One-dof oscillator: four identical vertical mounts symmetric about the CG in its plane, so z is decoupled
# from the other dofs; k, c, m give ω = 100 rad/s and ζ = 0.08.
K_Z, C_Z, MASS = 2.5e5, 400.0, 100.0
OMEGA = np.sqrt(4 * K_Z / MASS)
SIGMA = 4 * C_Z / (2 * MASS)
OMEGA_D = np.sqrt(OMEGA**2 - SIGMA**2)


def _oscillator() -> System:
    mounts = tuple(
        Mount(
            f"m{i}",
            np.array([x, y, 0.0]),
            np.eye(3),
            (KelvinVoigt(1e5), KelvinVoigt(1e5), KelvinVoigt(K_Z, C_Z)),
        )
        for i, (x, y) in enumerate([(0.3, 0.2), (0.3, -0.2), (-0.3, 0.2), (-0.3, -0.2)])
    )
    return System(body=Body(mass=MASS, inertia=np.diag([2.0, 3.0, 4.0])), mounts=mounts)


def _vertical(t: FloatArray, signal: FloatArray) -> BaseHistory:
    return BaseHistory.along(t, signal, BaseMotion(acceleration=np.array([0.0, 0.0, 1.0])))


def test_single_dof_step_closed_form() -> None:
    # a(t) = A for t >= 0 from rest: z_r = -(A/ω²)[1 - e^{-σt}(cos ω_d t + (σ/ω_d) sin ω_d t)],
    # ż_r = -(A/ω_d) e^{-σt} sin ω_d t, and the ground moves A t²/2. The input is constant, so the
    # first-order hold is exact and only the eigensolution's rounding remains: 1e-9 of the peak.
    amplitude = 2.0
    t = time_grid(0.6, 2e-4)
    history = _vertical(t, np.full(t.size, amplitude))
    decay = np.exp(-SIGMA * t)
    z_rel = -(amplitude / OMEGA**2) * (
        1 - decay * (np.cos(OMEGA_D * t) + SIGMA / OMEGA_D * np.sin(OMEGA_D * t))
    )
    v_rel = -(amplitude / OMEGA_D) * decay * np.sin(OMEGA_D * t)
    for method in ("mechanical", "tf"):
        relative = mountlab.transient(_oscillator(), history, method, relative=True)
        absolute = mountlab.transient(_oscillator(), history, method)
        peak = np.max(np.abs(z_rel))
        assert np.max(np.abs(relative.response[:, 2] - z_rel)) < 1e-9 * peak
        others = relative.response[:, [0, 1, 3, 4, 5]]
        assert np.max(np.abs(others)) < 1e-9 * peak
        ground = amplitude * t**2 / 2
        # The absolute response is dominated by the ground's A t²/2 (0.36 m): 1e-12 of it.
        np.testing.assert_allclose(absolute.base_responses[:, 0, 2], ground, rtol=1e-12, atol=0)
        assert np.max(np.abs(absolute.response[:, 2] - (z_rel + ground))) < 1e-9 * peak
        # The mounts pass K z_r + C ż_r to the ground, in both views.
        total = 4 * K_Z * z_rel + 4 * C_Z * v_rel
        force = np.max(np.abs(total))
        for result in (relative, absolute):
            assert np.max(np.abs(result.mount_force[:, :, 2].sum(axis=1) - total)) < 1e-9 * force


def test_single_dof_sine_closed_form() -> None:
    # a(t) = A sin Ωt from rest: z_r = Im(X e^{jΩt}) + e^{-σt}(C1 cos ω_d t + C2 sin ω_d t) with
    # X = -A/(ω² - Ω² + 2jσΩ), C1 = -Im X, C2 = (σ C1 - Ω Re X)/ω_d (z_r(0) = ż_r(0) = 0). The sampled
    # sine is linear between samples: an error of about (Ωh)²/12 = 1.6e-8 of the amplitude at
    # Ω = 2π 7 Hz, h = 1e-5 s; the test allows 1e-6 of the peak.
    amplitude, f0 = 3.0, 7.0
    big = 2 * np.pi * f0
    t = time_grid(0.8, 1e-5)
    history = _vertical(t, harmonic(t, amplitude, f0))
    x = -amplitude / (OMEGA**2 - big**2 + 2j * SIGMA * big)
    c1 = -x.imag
    c2 = (SIGMA * c1 - big * x.real) / OMEGA_D
    z_rel = np.imag(x * np.exp(1j * big * t)) + np.exp(-SIGMA * t) * (
        c1 * np.cos(OMEGA_D * t) + c2 * np.sin(OMEGA_D * t)
    )
    result = mountlab.transient(_oscillator(), history, "mechanical", relative=True)
    assert result.relative
    assert np.max(np.abs(result.response[:, 2] - z_rel)) < 1e-6 * np.max(np.abs(z_rel))
    # The ground from rest: A (t/Ω - sin Ωt / Ω²) for the true sine; the interpolated one differs by
    # about (Ωh)²/12 of it as well (1e-6 allowed).
    ground = amplitude * (t / big - np.sin(big * t) / big**2)
    assert np.max(np.abs(result.base_responses[:, 0, 2] - ground)) < 1e-6 * np.max(np.abs(ground))


def _hand_follow(system: System, history: BaseHistory) -> FloatArray:
    """R q_g(t) by hand: q_g the double antiderivative (zero value and slope at t₀) of the degree-1
    B-spline through the samples; body i's CG moves d + θ × c_i and turns θ."""
    spline = make_interp_spline(history.time_s, history.acceleration, k=1)
    q_g = spline.antiderivative(2)(history.time_s)
    q_g = q_g - q_g[0]  # the antiderivative is zero at the first knot already; make it exact
    d, theta = q_g[:, :3], q_g[:, 3:]
    blocks = [np.hstack([d + np.cross(theta, body.cg), theta]) for body in system.bodies]
    return np.stack(blocks, axis=1)


def test_absolute_equals_relative_plus_base_motion() -> None:
    # A chirp of a general rigid base motion on the two-body hydraulic system. The absolute response is
    # the relative one plus each body's rigid follow-up, to rounding: 1e-12 of the largest absolute value.
    # The follow-up equals the hand double integral of the interpolated acceleration to 1e-12 (two exact
    # integrations of the same piecewise-linear input, rounding only).
    system = _damped_two_body()
    t = time_grid(0.5, 2e-4)
    history = BaseHistory.along(t, mountlab.signals.chirp(t, 2.0, 3.0, 60.0), BASE)
    points = {"front": [0.4, 0.1, 0.3]}
    absolute = mountlab.transient(system, history, "mechanical", points=points)
    relative = mountlab.transient(system, history, "mechanical", points=points, relative=True)
    assert not absolute.relative and relative.relative
    follow = _hand_follow(system, history)
    scale = np.max(np.abs(follow))
    assert np.max(np.abs(absolute.base_responses - follow)) < 1e-12 * scale
    np.testing.assert_array_equal(absolute.base_responses, relative.base_responses)
    both = relative.body_responses + relative.base_responses
    assert np.max(np.abs(absolute.body_responses - both)) < 1e-12 * np.max(np.abs(absolute.body_responses))
    np.testing.assert_array_equal(absolute.response, absolute.body_responses[:, 0])
    # A point of the first body follows the base as d + θ × (c_1 + p); c_1 = 0 (the origin).
    q_b = absolute.base_responses[:, 0]
    point = q_b[:, :3] + np.cross(q_b[:, 3:], np.array(points["front"]))
    gap = absolute.point_displacement[:, 0] - relative.point_displacement[:, 0] - point
    assert np.max(np.abs(gap)) < 1e-12 * np.max(np.abs(absolute.point_displacement))
    # The mount forces come from the deflections, which the rigid motion leaves alone.
    np.testing.assert_array_equal(absolute.mount_force, relative.mount_force)
    np.testing.assert_array_equal(absolute.base_acceleration, history.acceleration)
    np.testing.assert_array_equal(absolute.load, 0.0)


def test_slow_ramp_every_body_follows_the_base() -> None:
    # a(t) = r t over 100 s: the ground moves r t³/6 (1.7e5 r) while the mounts deflect about
    # K⁻¹ M R r t (r t / ω₁², ω₁ ≈ 2π 8.6 Hz): the relative part is 6/(ω₁² t²) ≈ 2e-7 of the follow-up
    # at the end, below the 1e-6 asked. The ramp is linear, so the first-order hold is exact whatever the
    # step (0.05 s here).
    system = _damped_two_body()
    t = time_grid(100.0, 0.05)
    history = BaseHistory.along(t, 1e-3 * t, BASE)
    result = mountlab.transient(system, history, "mechanical")
    end, follow = result.body_responses[-1], result.base_responses[-1]
    for b in range(system.n_bodies):
        for part in (slice(0, 3), slice(3, 6)):
            gap = np.linalg.norm(end[b, part] - follow[b, part])
            assert gap < 1e-6 * np.linalg.norm(follow[b, part])


def test_harmonic_base_steady_state_equals_the_frf() -> None:
    # a_g(t) = sin(Ωt) BASE at 12 Hz (near the inertia track's resonance) for 1.5 s: the slowest mode
    # (σ ≈ 14 1/s) has decayed by e^-21 ≈ 1e-9, and the sampled sine's hold error is about
    # (Ωh)²/12 = 1.9e-7 at h = 2e-5 s. In the last quarter second the relative response and the mount
    # forces equal Im(H(Ω) e^{jΩt}) from frf to 1e-6 of their amplitude.
    system = _damped_two_body(2000.0)
    f0 = 12.0
    big = 2 * np.pi * f0
    t = time_grid(1.5, 2e-5)
    history = BaseHistory.along(t, harmonic(t, 1.0, f0), BASE)
    result = mountlab.transient(system, history, "mechanical", relative=True)
    frf = mountlab.frf(
        dataclasses.replace(system, excitation=Excitation(base=BASE)), np.array([f0]), relative=True
    )
    tail = t >= 1.25
    phase = np.exp(1j * big * t[tail])
    expected = np.imag(frf.body_responses[0][None] * phase[:, None, None])
    amplitude = np.max(np.abs(frf.body_responses[0]))
    assert np.max(np.abs(result.body_responses[tail] - expected)) < 1e-6 * amplitude
    forces = np.imag(frf.mount_force[0][None] * phase[:, None, None])
    assert np.max(np.abs(result.mount_force[tail] - forces)) < 1e-6 * np.max(np.abs(frf.mount_force[0]))


def test_methods_two_and_three_agree() -> None:
    # The same input through Method III (mechanical), Method II (tf) and the paper's form (tf-paper):
    # each is exact for the linear-between-samples load −M R a_g(t), so they agree to the rounding of
    # their eigensolutions, 1e-9 of the peak (the frequency-domain methods agree to 1e-9 as well).
    system = _damped_two_body()
    t = time_grid(0.4, 1e-4)
    history = BaseHistory.along(t, mountlab.signals.chirp(t, 1.0, 5.0, 80.0), BASE)
    results = [
        mountlab.transient(system, history, m, relative=True) for m in ("mechanical", "tf", "tf-paper")
    ]
    peak = np.max(np.abs(results[0].body_responses))
    force = np.max(np.abs(results[0].mount_force))
    for other in results[1:]:
        assert np.max(np.abs(other.body_responses - results[0].body_responses)) < 1e-9 * peak
        assert np.max(np.abs(other.mount_force - results[0].mount_force)) < 1e-9 * force


def test_from_components_moves_the_point_to_the_origin() -> None:
    # a(0) = a(at) + α × (0 − at), written out by hand for one sample.
    t = np.array([0.0, 1.0])
    a = np.array([[1.0, 2.0, 3.0], [0.0, 0.0, 0.0]])
    alpha = np.array([[0.5, -1.0, 2.0], [0.0, 0.0, 0.0]])
    at = np.array([0.2, 0.3, -0.1])
    history = BaseHistory.from_components(t, a, alpha, at)
    by_hand = a[0] + np.cross(alpha[0], -at)
    np.testing.assert_allclose(history.acceleration[0], [*by_hand, *alpha[0]], rtol=1e-15)
    np.testing.assert_array_equal(history.acceleration[1], 0.0)
    motion = BaseMotion(acceleration=a[0], angular_acceleration=alpha[0], at=at)
    np.testing.assert_allclose(history.acceleration[0], motion.generalized, rtol=1e-15)


def test_library_refusals() -> None:
    system = _damped_two_body()
    t = time_grid(0.1, 1e-3)
    history = BaseHistory.along(t, np.ones(t.size), BASE)
    with pytest.raises(InputError, match="bound of 1000 m/s\\^2"):
        BaseHistory.along(t, 2e3 * np.ones(t.size), BaseMotion(acceleration=np.array([0.0, 0.0, 1.0])))
    with pytest.raises(InputError, match="bound of 10000 rad/s\\^2"):
        BaseHistory.from_components(t, np.zeros((t.size, 3)), np.full((t.size, 3), 2e4))
    with pytest.raises(InputError, match="does not increase"):
        BaseHistory(np.array([0.0, 0.0]), np.zeros((2, 6)))
    with pytest.raises(InputError, match="finite"):
        BaseHistory(np.array([0.0, 1.0]), np.full((2, 6), np.nan))
    loads = LoadHistory(t, np.zeros((t.size, 6)))
    with pytest.raises(InputError, match="need a base excitation"):
        mountlab.transient(system, loads, relative=True)
    based = dataclasses.replace(system, excitation=Excitation(base=BASE))
    with pytest.raises(MethodError, match="BaseHistory"):
        mountlab.transient(based, loads)
    with pytest.raises(MethodError, match="history to transient"):
        mountlab.impulse(based, 0.1, 1e-3)
    # A preload's geometric stiffness sees a rotation of the whole set (here a made-up K_G on the
    # rotations) but not a translation: the rotating base is refused in time and in frequency, the
    # translating one is accepted.
    kg = np.diag(np.tile([0.0, 0.0, 0.0, 300.0, 200.0, 100.0], 2))
    preloaded = dataclasses.replace(system, geometric_stiffness=kg)
    with pytest.raises(MethodError, match="geometric"):
        mountlab.transient(preloaded, history)
    with pytest.raises(MethodError, match="geometric"):
        mountlab.frf(dataclasses.replace(preloaded, excitation=Excitation(base=BASE)), np.array([5.0]))
    lift = BaseMotion(acceleration=np.array([0.0, 0.0, 1.0]), at=np.array([0.3, 0.1, 0.0]))
    result = mountlab.transient(preloaded, BaseHistory.along(t, np.ones(t.size), lift))
    assert np.all(np.isfinite(result.body_responses))


# --- the command line -------------------------------------------------------------------------------


def _run(*args: str) -> tuple[int, str]:
    result = CliRunner().invoke(app, list(args))
    return result.exit_code, result.output


def test_cli_base_input_csv_units_and_json(tmp_path: Path) -> None:
    # The CSV in mm/s² and deg/s² equals the library's history in SI; JSON keeps the shape of a transient
    # and adds relative, base and base_acceleration.
    csv = tmp_path / "base.csv"
    csv.write_text(
        "t [ms],az [mm/s^2],alpha_x [deg/s^2]\n0,0,0\n10,1000,0\n20,1000,57.29577951308232\n50,0,0\n"
    )
    code, out = _run("transient", str(EXAMPLES / "engine_shake.yaml"), "--base-input", str(csv), "--json")
    assert code == 0, out
    data = json.loads(out)
    assert data["relative"] is False and set(data) >= {"time_s", "response", "base", "base_acceleration"}
    np.testing.assert_allclose(data["time_s"], [0.0, 0.01, 0.02, 0.05], rtol=1e-15)
    np.testing.assert_allclose(data["base_acceleration"]["z"], [0.0, 1.0, 1.0, 0.0], rtol=1e-15)
    np.testing.assert_allclose(data["base_acceleration"]["rx"], [0.0, 0.0, 1.0, 0.0], rtol=1e-15)
    system = mountlab.load(EXAMPLES / "engine_shake.yaml")
    # engine_shake's base point is the origin (its body's CG): the CSV's linear column is a_g itself.
    a = np.zeros((4, 6))
    a[:, 2] = [0.0, 1.0, 1.0, 0.0]
    a[:, 3] = [0.0, 0.0, 1.0, 0.0]
    direct = mountlab.transient(system, BaseHistory(np.array([0.0, 0.01, 0.02, 0.05]), a))
    np.testing.assert_allclose(data["response"]["z"], direct.response[:, 2], rtol=1e-12, atol=1e-18)
    code, out = _run(
        "transient", str(EXAMPLES / "engine_shake.yaml"), "--base-input", str(csv), "--json", "--relative"
    )
    assert code == 0 and json.loads(out)["relative"] is True


def test_cli_generator_applies_to_the_base() -> None:
    # --generator step with excitation.base in the file: the step multiplies the file's 1 m/s² vertical.
    file = EXAMPLES / "engine_shake.yaml"
    code, out = _run(
        "transient", str(file), "--generator", "step", "--duration", "0.2", "--dt", "1e-3", "--json"
    )
    assert code == 0, out
    data = json.loads(out)
    system = mountlab.load(file)
    t = time_grid(0.2, 1e-3)
    assert system.excitation.base is not None
    direct = mountlab.transient(system, BaseHistory.along(t, np.ones(t.size), system.excitation.base))
    np.testing.assert_allclose(data["response"]["z"], direct.response[:, 2], rtol=1e-12)
    np.testing.assert_allclose(data["base"]["body"]["z"], t**2 / 2, rtol=1e-12)
    code, out = _run(
        "transient",
        str(file),
        "--generator",
        "chirp",
        "--frequency",
        "2",
        "--frequency-end",
        "40",
        "--duration",
        "0.5",
        "--dt",
        "1e-3",
    )
    assert code == 0 and "peak |relative|" in out, out


def test_chirp_sweeps_linearly() -> None:
    # A linear sweep from 2 to 40 Hz over 1 s has the phase θ(t) = 2π(2t + 19t²) (dθ/dt = 2π(2 + 38t)):
    # the signal equals sin θ to rounding.
    t = time_grid(1.0, 1e-5)
    s = mountlab.signals.chirp(t, 1.0, 2.0, 40.0)
    np.testing.assert_allclose(s, np.sin(2 * np.pi * (2.0 * t + 19.0 * t**2)), atol=1e-12)
    with pytest.raises(InputError, match="positive"):
        mountlab.signals.chirp(t, 1.0, 0.0, 40.0)


BAD_BASE = [
    ("base_no_unit.csv", 1, "az", "no unit"),
    ("base_wrong_unit.csv", 1, "az", "acceleration"),
    ("base_too_large.csv", 3, "az", "bound of 1000 m/s\\^2"),
    ("base_angular_too_large.csv", 4, "alpha_y", "bound of 10000 rad/s\\^2"),
    ("base_nan.csv", 2, "ax", "not a finite number"),
    ("base_not_a_number.csv", 3, "az", "not a number"),
    ("base_time_not_increasing.csv", 4, "t", "does not increase"),
    ("base_one_row.csv", 2, None, "at least two samples"),
    ("base_no_acceleration.csv", 1, None, "no acceleration column"),
]


@pytest.mark.parametrize(("fixture", "line", "field", "pattern"), BAD_BASE, ids=[r[0] for r in BAD_BASE])
def test_bad_base_input(fixture: str, line: int, field: str | None, pattern: str, tmp_path: Path) -> None:
    # Exit 2, one error line naming file, line and field, no traceback, and no output file written.
    path = BAD / fixture
    out = tmp_path / "out"
    out.mkdir()
    code, text = _run(
        "transient",
        str(EXAMPLES / "engine_shake.yaml"),
        "--base-input",
        str(path),
        "--csv",
        str(out / "t.csv"),
    )
    assert code == 2, text
    assert "Traceback" not in text
    errors = [row for row in text.splitlines() if row.startswith("error: ")]
    assert len(errors) == 1, text
    where = f"{path}:{line}" + (f": {field}" if field else "") + ": "
    assert where in errors[0], errors[0]
    assert __import__("re").search(pattern, errors[0].split(where, 1)[1], flags=2), errors[0]
    assert list(out.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (["--generator", "firing"], "engine torque"),
        (["--generator", "step", "--nonlinear", "--case", "x"], "--nonlinear takes loads"),
        (["--generator", "ramp", "--amplitude", "1e4", "--duration", "1"], "bound of 1000"),
        (["--base-input", "BASE", "--dt", "1e-3"], "--dt is for generators"),
        (["--base-input", "BASE", "--duration", "5"], "not extended with zeros"),
        (["--base-input", "BASE", "--generator", "step"], "exactly one of"),
    ],
)
def test_cli_base_errors_exit_two(args: list[str], pattern: str, tmp_path: Path) -> None:
    csv = tmp_path / "base.csv"
    csv.write_text("t [s],az [m/s^2]\n0,0\n0.1,1\n")
    args = [str(csv) if a == "BASE" else a for a in args]
    code, text = _run("transient", str(EXAMPLES / "engine_shake.yaml"), *args)
    assert code == 2, text
    assert "Traceback" not in text and pattern in text, text
    code, text = _run(
        "transient", str(EXAMPLES / "park_singh_sec52_hydraulic.yaml"), "--generator", "step", "--relative"
    )
    assert code == 2 and "need a base excitation" in text, text


def test_road_step_example() -> None:
    # examples/engine_shake_road_step.csv: one period of a 10 m/s² sine over T = 50 ms, then zero. The ground
    # rises A T²/(2π) = 3.979 mm and stops; sampled at 1 ms (50 samples a period) the held sine's integral
    # is low by about (2π/50)²/12 = 1.3e-3 of it (2e-3 allowed); after the pulse the ground is at rest, its
    # displacement constant to rounding.
    csv = EXAMPLES / "engine_shake_road_step.csv"
    code, out = _run("transient", str(EXAMPLES / "engine_shake.yaml"), "--base-input", str(csv), "--json")
    assert code == 0, out
    data = json.loads(out)
    ground = np.array(data["base"]["body"]["z"])
    np.testing.assert_allclose(ground[-1], 10.0 * 0.05**2 / (2 * np.pi), rtol=2e-3)
    np.testing.assert_allclose(ground[60:], ground[-1], rtol=1e-12)
