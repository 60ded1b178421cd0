"""Time responses (issue 4): impulse and first-order-hold transients by modal superposition.

References are independent of the modal code: the matrix exponential of the state matrix, scipy's
solve_ivp at tight tolerance, Method I direct inversion (steady state, Laplace transform), and the
paper's qualitative claims for Figs. 8 and 9.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from typer.testing import CliRunner

import mountlab
from mountlab import signals
from mountlab.assembly import extended_system, load_vector
from mountlab.cli import app
from mountlab.errors import InputError, MethodError
from mountlab.model import Table

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EXAMPLE_FILES = sorted(
    p for p in EXAMPLES.glob("*.yaml") if not p.name.endswith((".spec.yaml", "_study.yaml"))
)
# An impulse is a load on a body; the engine-shake examples are excited by the ground's motion instead
# (their time responses are checked in tests/test_multibody_base*.py).
IMPULSE_FILES = [p for p in EXAMPLE_FILES if mountlab.load(p).excitation.base is None]
METHODS = ("mechanical", "tf", "tf-paper")


def _state_matrix(system, method):  # type: ignore[no-untyped-def]
    ext = extended_system(system, method)
    a_inv = np.linalg.inv(ext.A)
    return ext, -a_inv @ ext.B, a_inv


def _impulse_initial_state(system, method):  # type: ignore[no-untyped-def]
    """p(0+) for A ṗ + B p = G0 e δ + G1 e δ': p = p_reg + A⁻¹G1 e δ, p_reg(0+) = A⁻¹(G0 − B A⁻¹ G1) e."""
    ext, _, a_inv = _state_matrix(system, method)
    e = load_vector(system)  # the generalised load in the loaded body's block (any number of bodies)
    g0 = ext.forcing[0] @ e
    if len(ext.forcing) == 1:
        return a_inv @ g0
    assert len(ext.forcing) == 2
    g1 = ext.forcing[1] @ e
    return a_inv @ (g0 - ext.B @ (a_inv @ g1))


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("path", IMPULSE_FILES, ids=lambda p: p.name)
def test_impulse_matches_matrix_exponential(path: Path, method: str) -> None:
    system = mountlab.load(path)
    dt, duration = 2e-3, 1.0
    result = mountlab.impulse(system, duration, dt, method)
    ext, a_sys, _ = _state_matrix(system, method)
    step = expm(a_sys * dt)
    p = _impulse_initial_state(system, method)
    response = result.body_responses.reshape(result.time_s.size, -1)  # every body's 6 coordinates
    reference = np.empty_like(response)
    for k in range(result.time_s.size):
        # q = body_basis @ p[body_rows]; its bodies' part (a receiver's coordinates follow the bodies')
        reference[k] = (ext.body_output @ p)[: response.shape[1]]
        p = step @ p
    peak = np.max(np.abs(reference))
    # Issue 4: agree to a relative 1e-7 of the peak.
    assert np.max(np.abs(response - reference)) < 1e-7 * peak
    # Paper notes item 9: q̇(0+) = M⁻¹ f; q(0+) = 0.
    assert np.max(np.abs(response[0])) < 1e-9 * peak


def test_impulse_mount_forces_agree_between_methods_and_with_the_mechanical_state() -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    results = {m: mountlab.impulse(system, 0.5, 1e-3, m) for m in METHODS}
    # Independent: Method III state by solve_ivp, mount-1 axial force k_r x + c_r ẋ + k_M (x − x_M).
    ext, a_sys, _ = _state_matrix(system, "mechanical")
    p0 = _impulse_initial_state(system, "mechanical")
    t = results["mechanical"].time_s
    sol = solve_ivp(
        lambda _t, p: a_sys @ p, (0, t[-1]), p0, t_eval=t, rtol=1e-11, atol=1e-14, method="DOP853"
    )
    n = ext.n_second_order
    from mountlab.assembly import axis_matrix

    t_w = axis_matrix(system).vectors[2]  # mount 1, axis w (hydraulic)
    x = sol.y[n : n + 6].T @ t_w
    v = sol.y[:6].T @ t_w
    x_m = sol.y[n + 6]
    hyd = system.mounts[0].elements[2]
    axial = hyd.k_r * x + hyd.c_r * v + hyd.k_M * (x - x_m)
    w_dir = system.mounts[0].rotation[:, 2]
    shear = system.mounts[0].rotation[:, :2]
    for method, result in results.items():
        force = result.mount_force[:, 0, :]
        # Project out the shear elements (Kelvin-Voigt), compare the axial (hydraulic) component.
        axial_mountlab = force @ w_dir
        peak = np.max(np.abs(axial))
        assert np.max(np.abs(axial_mountlab - axial)) < 1e-7 * peak, method
        assert np.all(np.isfinite(force @ shear))


def _pl_input(t_knots: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    values = rng.normal(size=(t_knots.size, 6)) * np.array([20.0, 20.0, 20.0, 5.0, 5.0, 5.0])
    values[0] = 0.0
    return values


@pytest.mark.parametrize("uniform", [True, False])
@pytest.mark.parametrize("method", METHODS)
def test_first_order_hold_is_exact_for_piecewise_linear_input(method: str, uniform: bool) -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    rng = np.random.default_rng(2026)
    if uniform:
        t = np.linspace(0.0, 0.4, 81)
    else:
        t = np.concatenate([[0.0], np.sort(rng.uniform(0.0, 0.4, 60)), [0.4]])
    f = _pl_input(t, rng)
    result = mountlab.transient(system, signals.LoadHistory(t, f), method)
    # Reference: Method III state integrated segment by segment with the exact linear input.
    ext, a_sys, a_inv = _state_matrix(system, "mechanical")
    g = a_inv @ ext.forcing[0]
    p = np.zeros(ext.n_states)
    reference = np.zeros((t.size, 6))
    for k in range(t.size - 1):
        t0, t1 = t[k], t[k + 1]
        slope = (f[k + 1] - f[k]) / (t1 - t0)

        def rhs(
            tt: float, pp: np.ndarray, t0: float = t0, k: int = k, slope: np.ndarray = slope
        ) -> np.ndarray:
            return a_sys @ pp + g @ (f[k] + slope * (tt - t0))

        sol = solve_ivp(rhs, (t0, t1), p, rtol=1e-12, atol=1e-15, method="DOP853")
        p = sol.y[:, -1]
        reference[k + 1] = p[ext.body_rows]
    peak = np.max(np.abs(reference))
    assert np.max(np.abs(result.response - reference)) < 1e-7 * peak


def test_harmonic_input_converges_to_the_steady_state_frequency_response() -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    f_hz, dt = 23.8, 2e-4  # the roll mode
    t = signals.time_grid(40.0, dt)
    history = signals.scaled(t, signals.harmonic(t, 1.0, f_hz), system.excitation.generalized)
    result = mountlab.transient(system, history)
    h = mountlab.frf(system, [f_hz]).response[0]  # Method I, independent of the modal code
    tail = t > 39.5
    steady = np.imag(h[None, :] * np.exp(1j * 2 * np.pi * f_hz * t[tail])[:, None])
    # Tolerance 1e-3 of the amplitude: the linear interpolation of a sampled sine differs from the sine by
    # up to (ω dt)²/8 = 1.1e-4; transients decay as exp(−0.31 t), 4e-6 after 40 s.
    assert np.max(np.abs(result.response[tail] - steady)) < 1e-3 * np.max(np.abs(h))


def test_fft_of_windowed_impulse_response_matches_the_frequency_response() -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    dt, duration, sigma = 1e-4, 20.0, 1.0  # exponential window e^{−σt}: H evaluated at s = σ + jω
    result = mountlab.impulse(system, duration, dt, "tf")
    t = result.time_s
    spectrum = dt * np.fft.rfft(result.response * np.exp(-sigma * t)[:, None], axis=0)
    f_bins = np.fft.rfftfreq(t.size, dt)
    pick = (f_bins > 2.0) & (f_bins < 40.0)
    s = sigma + 2j * np.pi * f_bins[pick]
    # Reference: Σ K_j(s) t_j t_jᵀ + s² M at complex s, from the element transfer functions.
    from mountlab.assembly import axis_matrix, mass_matrix

    vecs = axis_matrix(system).vectors
    kj = np.stack([e.transfer_function()(s) for _, _, e in system.elements()], axis=-1)
    dyn = np.einsum("ja,fj,jb->fab", vecs, kj, vecs) + (s**2)[:, None, None] * mass_matrix(system)
    h = np.linalg.solve(dyn, np.broadcast_to(system.excitation.generalized, (s.size, 6))[..., None])[..., 0]
    # The rectangle sum of a continuous h with h(0) = 0 is the trapezoid rule: relative error about
    # (|s| dt)²/12 <= 6e-5 at 40 Hz, and the window leaves e^{−20} of the tail.
    assert np.max(np.abs(spectrum[pick] - h)) < 1e-3 * np.max(np.abs(h))


def test_paper_figures_8_and_9_coupling_claims() -> None:
    def peaks(name: str) -> np.ndarray:
        response = mountlab.impulse(mountlab.load(EXAMPLES / f"park_singh_sec52_{name}.yaml"), 2.0, 2e-4)
        p = np.max(np.abs(response.response), axis=0)
        return p / p[3]

    rubber = peaks("rubber")  # proportional damping: roll only
    assert np.all(np.delete(rubber, [1, 3]) < 1e-10)
    # y is coupled only through the 0.5 mm focalization residue (paper notes item 16).
    assert rubber[1] < 1e-3
    hydraulic = peaks("hydraulic")  # Fig. 8: pitch and yaw peaks exceed 20 % of roll
    assert hydraulic[4] > 0.2 and hydraulic[5] > 0.2
    damped = peaks("damped")  # Fig. 8/9: with a 10 c_a rubber mount they stay below 5 %
    assert damped[4] < 0.05 and damped[5] < 0.05


def test_initial_state_and_zero_input_reproduce_the_impulse_response() -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    impulse = mountlab.impulse(system, 0.3, 1e-3, "mechanical")
    t = impulse.time_s
    free = mountlab.transient(
        system,
        signals.LoadHistory(t, np.zeros((t.size, 6))),
        "mechanical",
        initial_state=_impulse_initial_state(system, "mechanical"),
    )
    assert np.max(np.abs(free.response - impulse.response)) < 1e-9 * np.max(np.abs(impulse.response))


def test_frequency_domain_only_elements_are_refused_with_a_way_out() -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_rubber.yaml")
    from dataclasses import replace

    table = Table(np.array([1.0, 10.0, 100.0]), np.array([2.8e5, 2.9e5, 3.1e5]), np.array([30.0, 28.0, 25.0]))
    first = system.mounts[0]
    mount = replace(first, elements=(first.elements[0], first.elements[1], table))
    bad = replace(system, mounts=(mount, *system.mounts[1:]))
    with pytest.raises(MethodError, match=r"1\.w \(table\).*Fit a rational transfer function"):
        mountlab.impulse(bad, 0.1, 1e-3)
    with pytest.raises(MethodError, match="no time-domain form"):
        mountlab.impulse(system, 0.1, 1e-3, "direct")


def test_generators() -> None:
    t = signals.time_grid(2.0, 1e-4)
    torque = signals.firing_torque(t, rpm=800, cylinders=4, mean_torque=100.0, harmonic_amplitudes=(150.0,))
    spectrum = np.abs(np.fft.rfft(torque - torque.mean()))
    f_bins = np.fft.rfftfreq(t.size, 1e-4)
    # Four-stroke, 4 cylinders: firing frequency (4/2) * 800/60 = 26.67 Hz.
    assert f_bins[np.argmax(spectrum)] == pytest.approx(4 / 2 * 800 / 60, abs=0.5)
    assert torque.mean() == pytest.approx(100.0, rel=1e-2)
    sweep = signals.speed_sweep_torque(
        t, 600.0, 3000.0, cylinders=6, mean_torque=0.0, harmonic_amplitudes=(1.0,)
    )
    zero_crossings = np.flatnonzero(np.diff(np.sign(sweep)) != 0)
    # Instantaneous firing frequency 3 rpm/60 rises from 30 Hz to 150 Hz: crossings = 2 × ∫ f dt = 2 × 180.
    assert zero_crossings.size == pytest.approx(360, abs=3)
    s = signals.step(t, 5.0, t_start_s=0.5, rise_s=0.1)
    assert (
        s[t < 0.5].max() == 0.0
        and s[t > 0.6].min() == 5.0
        and s[np.argmin(np.abs(t - 0.55))] == pytest.approx(2.5)
    )
    r = signals.ramp(t, 10.0, t_start_s=1.0)
    assert r[-1] == pytest.approx(10.0)
    with pytest.raises(InputError):
        signals.time_grid(1.0, 0.0)


def test_load_history_csv_with_units(tmp_path: Path) -> None:
    from mountlab.io.load_csv import read_load_history

    path = tmp_path / "load.csv"
    path.write_text("t,tx,fz\nms,kN*m,N\n0,0,0\n10,0.1,5\n20,0.1,5\n", encoding="utf-8")
    history = read_load_history(path, force_point=np.array([0.1, 0.0, 0.0]))
    np.testing.assert_allclose(history.time_s, [0.0, 0.01, 0.02])
    np.testing.assert_allclose(
        history.load[1], [0.0, 0.0, 5.0, 100.0, -0.5, 0.0]
    )  # r × F = (0.1,0,0) × (0,0,5)
    path.write_text("t [s],tx [N*m]\n0,0\n0,1\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"load.csv:3: t: "):
        read_load_history(path)


def test_cli_impulse_json_and_transient(tmp_path: Path) -> None:
    runner = CliRunner()
    example = str(EXAMPLES / "park_singh_sec52_hydraulic.yaml")
    result = runner.invoke(app, ["impulse", example, "--duration", "0.1", "--dt", "0.01", "--json"])
    assert result.exit_code == 0, result.output
    import json

    data = json.loads(result.stdout)
    assert set(data) >= {"time_s", "response"}
    assert set(data["response"]) == {"x", "y", "z", "rx", "ry", "rz"}
    assert len(data["time_s"]) == len(data["response"]["rx"]) == 11
    out = tmp_path / "t.csv"
    result = runner.invoke(
        app,
        [
            "transient",
            example,
            "--generator",
            "firing",
            "--rpm",
            "900",
            "--duration",
            "0.2",
            "--dt",
            "1e-3",
            "--csv",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    assert out.read_text(encoding="utf-8").startswith("t [s],x [m],y [m],z [m],rx [rad],ry [rad],rz [rad]\n")
    result = runner.invoke(app, ["transient", example])
    assert result.exit_code == 2 and "exactly one of --input" in result.output


def test_progress_is_reported_for_long_runs() -> None:
    system = mountlab.load(EXAMPLES / "park_singh_sec52_rubber.yaml")
    t = signals.time_grid(50.0, 1e-4)
    seen: list[float] = []
    mountlab.transient(
        system, signals.scaled(t, signals.step(t), system.excitation.generalized), progress=seen.append
    )
    assert len(seen) >= 2 and seen[-1] == 1.0 and seen == sorted(seen)
