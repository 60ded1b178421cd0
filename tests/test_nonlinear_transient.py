"""Nonlinear transient from a load case's equilibrium (issue 16).

The reference solutions are written here: the equations of a body on one hydraulic mount with a stop,
in physical coordinates (inertia-track mass x_M), integrated with scipy's explicit DOP853.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from typer.testing import CliRunner

import mountlab
from mountlab import signals
from mountlab.analysis._nonlinear_time import nonlinear_transient
from mountlab.cli import app
from mountlab.model import Body, Excitation, Hydraulic, KelvinVoigt, Maxwell, Mount, System
from mountlab.model.curves import Stop, StopCurve
from mountlab.model.load_cases import LoadCase

M = 100.0  # kg
KR, CR, MM, CM, KM = 2.0e5, 150.0, 40.0, 1500.0, 2.0e5  # hydraulic mount
CLEAR, KSTOP = 3e-3, 1.0e6  # positive stop along w (= z)


def system(element: object, gravity: bool = False, clearance: float = CLEAR) -> System:
    curve = StopCurve(KR, positive=Stop(clearance, KSTOP), negative=Stop(clearance, KSTOP))
    mount = Mount(
        "m", np.zeros(3), np.eye(3), (KelvinVoigt(1e6), KelvinVoigt(1e6), element),  # type: ignore[arg-type]
        curves=(None, None, curve),
    )  # fmt: skip
    return System(
        Body(mass=M, inertia=np.eye(3)), (mount,), Excitation(force=[0.0, 0.0, 1.0]), dofs=("z",),
        gravity=np.array([0.0, 0.0, -9.80665]), load_cases=(LoadCase("rest"), LoadCase("curb", gravity=True)),
    )  # fmt: skip


def test_tip_in_with_stop_matches_independent_dop853() -> None:
    # Ramp 0 -> 1200 N in 50 ms: the static deflection 1200/KR = 6 mm is past the 3 mm stop.
    hyd = Hydraulic(KR, CR, MM, CM, KM)
    sys_ = system(hyd)
    t = signals.time_grid(0.3, 1e-3)
    history = signals.scaled(t, signals.step(t, 1200.0, 0.0, 0.05), sys_.excitation.generalized)
    result = nonlinear_transient(sys_, "rest", history, rtol=1e-10)

    def curve(z: float) -> float:
        return KR * z + KSTOP * max(z - CLEAR, 0.0) - KSTOP * max(-z - CLEAR, 0.0)

    def rhs(time: float, y: np.ndarray) -> list[float]:
        z, v, xm, vm = y
        load = 1200.0 * min(time / 0.05, 1.0)
        force = curve(z) + CR * v + KM * (z - xm)  # K(0) = k_r is in the curve; the track adds k_M (z - x_M)
        return [v, (load - force) / M, vm, (-CM * vm - KM * (xm - z)) / MM]

    ref = solve_ivp(rhs, (0.0, 0.3), [0, 0, 0, 0], method="DOP853", rtol=1e-10, atol=1e-14, t_eval=t,
                    max_step=1e-4)  # fmt: skip
    z, v, xm = ref.y[0], ref.y[1], ref.y[2]
    force = np.array([curve(a) for a in z]) + CR * v + KM * (z - xm)
    got = result.axis_force[:, 0, 2]
    # 1e-5 relative to the peak force (both integrations at 1e-10; the kink at the stop is resolved
    # by the error control of each).
    assert np.max(np.abs(got - force)) / np.max(np.abs(force)) < 1e-5
    contact = next(s for s in result.stops if s.axis == "m.w" and s.side == "positive")
    first = t[np.argmax(z > CLEAR)]
    assert contact.first_touch_s == pytest.approx(first, abs=1.5e-3)
    assert result.steps > 0 and result.peak_force[0, 2] == pytest.approx(np.max(np.abs(force)), rel=1e-5)


# A Maxwell chain with relaxation times 1e-4, 1e-2 and 1 s (its static rate k0 = KR, as the curve's).
MAXWELL = Maxwell(KR, ((5e4, 5e4 * 1e-4), (3e4, 3e4 * 1e-2), (2e4, 2e4 * 1.0)))


@pytest.mark.parametrize("element", [Hydraulic(KR, CR, MM, CM, KM), MAXWELL], ids=["hydraulic", "maxwell"])
def test_tiny_load_equals_linear_modal_transient_at_the_operating_point(element: object) -> None:
    # At curb the 4.9 mm sag engages the stop: tangent KR + KSTOP, the element scaled by that ratio. The
    # element's K(0) equals the curve's rate at zero, so the nonlinear model linearises to the posed
    # system exactly; loads 1e-6 of the stop-engaging level (~1e3 N) stay in the linear range.
    sys_ = system(element, clearance=2e-3)
    t = signals.time_grid(0.4, 5e-4)
    history = signals.scaled(t, signals.step(t, 1e-3, 0.01, 0.02), sys_.excitation.generalized)
    nonlinear = nonlinear_transient(sys_, "curb", history, rtol=1e-11)
    point = mountlab.operating_point(sys_, "curb")
    linear = mountlab.transient(point.system, history, "mechanical")
    z_nl, z_lin = nonlinear.response[:, 2], linear.response[:, 2]
    # 1e-6 relative to the peak: the curve is linear near the operating point (no kink within the
    # ~1e-8 m motion) and the linear transient is exact for piecewise-linear input.
    assert np.max(np.abs(z_nl - z_lin)) / np.max(np.abs(z_lin)) < 1e-6


def test_energy_is_conserved_without_damping() -> None:
    sys_ = system(KelvinVoigt(KR, 0.0))
    t = signals.time_grid(1.0, 1e-3)
    history = signals.LoadHistory(t, np.zeros((t.size, 6)))
    z0 = -5e-3  # released 2 mm into the negative stop
    result = nonlinear_transient(sys_, "rest", history, rtol=1e-12, initial_displacement=[0, 0, z0, 0, 0, 0])

    def stored(z: np.ndarray) -> np.ndarray:  # ∫0^z f, f = KR z + KSTOP (z - c)+ - KSTOP (-z - c)+
        return 0.5 * KR * z**2 + 0.5 * KSTOP * (
            np.maximum(z - CLEAR, 0) ** 2 + np.maximum(-z - CLEAR, 0) ** 2
        )

    z, v = result.response[:, 2], result.velocity[:, 2]
    energy = 0.5 * M * v**2 + stored(z)
    assert np.min(z) < -CLEAR and np.max(z) > CLEAR  # both stops engaged each cycle
    # 1e-6 relative over 1 s (about 8 cycles): Radau is not symplectic, its drift is set by rtol.
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-6


def test_non_causal_element_is_refused() -> None:
    sys_ = system(mountlab.Hysteretic(KR, 0.1))
    t = signals.time_grid(0.01, 1e-3)
    with pytest.raises(mountlab.InputError, match="no time-domain model"):
        nonlinear_transient(sys_, "rest", signals.LoadHistory(t, np.zeros((t.size, 6))))


EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "tip_in.yaml"


def test_tip_in_example_through_the_cli(tmp_path: Path) -> None:
    runner = CliRunner()
    args = ["transient", str(EXAMPLE), "--nonlinear", "--case", "curb", "--generator", "step", "--amplitude",
            "1450", "--rise-time", "0.08", "--duration", "0.25", "--dt", "1e-3"]  # fmt: skip
    out = runner.invoke(app, [*args, "--json"])
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    assert data["case"] == "curb" and data["steps"] > 0
    assert len(data["deflection"]["rear"]["w"]) == len(data["time_s"]) == 251
    touched = {(s["axis"], s["side"]) for s in data["stops"] if s["first_touch_s"] is not None}
    # the drive torque rolls the powertrain onto the rear restrictor's snubber (positive w, 4 mm)
    assert ("rear.w", "positive") in touched
    csv_path, png = tmp_path / "tip.csv", tmp_path / "tip.png"
    out = runner.invoke(app, [*args, "--csv", str(csv_path), "--plot", str(png)])
    assert out.exit_code == 0, out.output
    assert "first touch" in out.output and png.stat().st_size > 0
    assert csv_path.read_text().splitlines()[0].startswith("t [s],x [m]")
    out = runner.invoke(app, ["transient", str(EXAMPLE), "--nonlinear", "--generator", "step"])
    assert out.exit_code == 2 and "--case" in out.output
    out = runner.invoke(app, [*args, "--rtol", "1"])
    assert out.exit_code == 2 and "--rtol" in out.output
