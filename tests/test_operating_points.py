"""Operating points: closed forms, exact kinematics against an independent solution, unchanged linear
results, the bundled load-case example through the CLI, and the errors.

Expected numbers come from hand derivations in the docstrings, or from an independent solver written here
(scipy's Rotation and root on a residual formulated from scratch), never from mountlab's own output.
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.analysis._equilibrium import _state, rodrigues
from mountlab.cli import app
from mountlab.model import Body, KelvinVoigt, Mount, System
from mountlab.model.curves import Stop, StopCurve, TableCurve
from mountlab.model.load_cases import LoadCase

G = 9.80665
FIXTURES = Path(__file__).parent / "fixtures"
runner = CliRunner()


def corner_system(k: float, curve: StopCurve | None = None, mass: float = 200.0) -> System:
    """Four identical mounts at (±0.3, ±0.2, −0.1) m, axes along x, y, z, w = z vertical."""
    mounts = []
    for i, (x, y) in enumerate(((0.3, 0.2), (0.3, -0.2), (-0.3, 0.2), (-0.3, -0.2))):
        elements = (KelvinVoigt(0.4 * k, 10.0), KelvinVoigt(0.5 * k, 10.0), KelvinVoigt(k, 30.0))
        mounts.append(Mount(str(i), np.array([x, y, -0.1]), np.eye(3), elements, (None, None, curve)))
    return System(
        body=Body(mass, np.diag([4.0, 6.0, 7.0])),
        mounts=tuple(mounts),
        excitation=mountlab.Excitation(torque=np.array([1.0, 0.0, 0.0])),
        gravity=np.array([0.0, 0.0, -G]),
        load_cases=(LoadCase("curb", gravity=True), LoadCase("none")),
    )


@pytest.mark.parametrize("with_curve", [False, True], ids=["element-rate", "linear-curve"])
def test_four_corner_mounts_sag_mg_over_4k(with_curve: bool) -> None:
    """Symmetric layout, load along −z through the CG: by symmetry a pure translation, each mount takes
    m g / 4, so the sag is m g / (4 k) exactly (Harris ch. 3 layout). Tolerance 1e-12 relative: Newton
    on a linear problem ends at round-off."""
    k = 250e3
    system = corner_system(k, StopCurve(k) if with_curve else None)
    op = mountlab.operating_point(system, "curb")
    sag = 200.0 * G / (4 * k)
    np.testing.assert_allclose(op.deflection[:, 2], -sag, rtol=1e-12)
    np.testing.assert_allclose(op.displacement[2], -sag, rtol=1e-12)
    np.testing.assert_allclose(op.displacement[[0, 1, 3, 4, 5]], 0.0, atol=1e-15)
    np.testing.assert_allclose(op.force[:, 2], -200.0 * G / 4, rtol=1e-12)
    assert op.residual < 1e-9
    assert op.iterations >= 1


def test_sag_on_a_stop_curve_by_hand() -> None:
    """Rate k = 100 N/mm, negative stop after c = 3 mm with k₋ = 900 N/mm. Each mount carries W = m g / 4 =
    490.33 N > k c = 300 N, so the stop is engaged: −f(δ) = W with δ = −(c + s), k c + (k + k₋) s = W,
    s = (W − k c)/(k + k₋) = 190.33/1e6 m, δ = −3.19033 mm; the tangent rate there is k + k₋."""
    k, c, k_stop = 100e3, 3e-3, 900e3
    curve = StopCurve(k, negative=Stop(c, k_stop), positive=Stop(8e-3, k_stop))
    system = corner_system(k, curve)
    op = mountlab.operating_point(system, "curb")
    w = 200.0 * G / 4
    expected = -(c + (w - k * c) / (k + k_stop))
    np.testing.assert_allclose(op.deflection[:, 2], expected, rtol=1e-12)
    np.testing.assert_allclose(op.rate[:, 2], k + k_stop, rtol=1e-15)
    # Remaining travel: to the negative stop δ + c (engaged: negative), to the positive one 8 mm − δ.
    for pair in (op.travel[i][2] for i in range(4)):
        assert pair is not None
        np.testing.assert_allclose(pair, [expected + c, 8e-3 - expected], rtol=1e-12)
    # The dynamic w element is scaled by k_t(δ0)/k_t(0) = (k + k₋)/k = 10.
    scaled = op.system.mounts[0].elements[2]
    assert isinstance(scaled, KelvinVoigt)
    np.testing.assert_allclose([scaled.k, scaled.c], [10 * k, 10 * 30.0], rtol=1e-15)
    assert op.system.mounts[0].elements[0] is system.mounts[0].elements[0]  # no curve: unchanged


def tilted_system() -> System:
    """Three inclined mounts (a table curve, stop curves, linear axes), loads that tilt the body ~0.1 rad."""
    table = TableCurve(
        np.array([-12e-3, -6e-3, -2e-3, 0.0, 3e-3, 8e-3]),
        np.array([-5200.0, -1800.0, -450.0, 0.0, 700.0, 2600.0]),
    )
    stops = StopCurve(120e3, positive=Stop(4e-3, 1.2e6), negative=Stop(2e-3, 0.8e6))
    rot = mountlab.model.rotation_xyz
    mounts = (
        Mount("a", np.array([0.35, 0.22, -0.12]), rot(np.radians([-25.0, 5.0, 0.0])),
              (KelvinVoigt(90e3), KelvinVoigt(110e3), KelvinVoigt(250e3)), (None, stops, table)),
        Mount("b", np.array([0.30, -0.25, -0.08]), rot(np.radians([30.0, 0.0, 10.0])),
              (KelvinVoigt(80e3), KelvinVoigt(100e3), KelvinVoigt(260e3)), (stops, None, table)),
        Mount("c", np.array([-0.40, 0.02, 0.15]), rot(np.radians([0.0, -15.0, 0.0])),
              (KelvinVoigt(70e3), KelvinVoigt(140e3), KelvinVoigt(300e3)), (None, None, stops)),
    )  # fmt: skip
    case = LoadCase(
        "tilt", force=np.array([300.0, -200.0, 0.0]), torque=np.array([900.0, -150.0, 80.0]), gravity=True
    )
    return System(
        body=Body(150.0, np.array([[6.0, 0.2, 0.1], [0.2, 8.0, -0.3], [0.1, -0.3, 7.0]])),
        mounts=mounts,
        gravity=np.array([0.0, 0.0, -G]),
        load_cases=(case,),
    )


def _independent_curve(curve: object, d: float) -> float:
    """f(δ) evaluated from the curve's definition (scipy's PchipInterpolator, linear end extrapolation)."""
    from scipy.interpolate import PchipInterpolator

    if isinstance(curve, StopCurve):
        f = curve.rate * d
        if curve.positive is not None:
            f += curve.positive.rate * max(d - curve.positive.clearance, 0.0)
        if curve.negative is not None:
            f -= curve.negative.rate * max(-d - curve.negative.clearance, 0.0)
        return f
    assert isinstance(curve, TableCurve)
    x, y = curve.deflection, curve.force
    p = PchipInterpolator(x, y)
    if d < x[0]:
        return float(y[0] + p.derivative()(x[0]) * (d - x[0]))
    if d > x[-1]:
        return float(y[-1] + p.derivative()(x[-1]) * (d - x[-1]))
    return float(p(d))


def _independent_solution(system: System, load: np.ndarray) -> np.ndarray:
    """Solve the equilibrium with scipy's root (MINPACK hybrid, its own finite-difference Jacobian) on
    the residual written from the definitions: body point X_i = c + R r_i (R from scipy's Rotation), mount
    deflection E_iᵀ(X_i − r_i), force on the body −E_i f, moments about the moved CG c."""
    from scipy.optimize import root
    from scipy.spatial.transform import Rotation

    def deflections(p: np.ndarray) -> list[np.ndarray]:
        rot = Rotation.from_rotvec(p[3:]).as_matrix()
        return [m.rotation.T @ (p[:3] + rot @ m.position - m.position) for m in system.mounts]

    def residual(p: np.ndarray) -> np.ndarray:
        rot = Rotation.from_rotvec(p[3:]).as_matrix()
        total = load.copy()
        for m, d in zip(system.mounts, deflections(p), strict=True):
            f = np.array(
                [
                    _independent_curve(c, float(di)) if c is not None else float(e.k) * di  # type: ignore[attr-defined]
                    for c, e, di in zip(m.curves, m.elements, d, strict=True)
                ]
            )
            force = -m.rotation @ f
            total[:3] += force
            total[3:] += np.cross(rot @ m.position, force)
        return total / 1e3

    sol = root(residual, np.zeros(6), method="hybr", options={"xtol": 1e-15})
    assert sol.success, sol.message
    return np.array(deflections(sol.x))


def test_tilted_case_against_an_independent_solution() -> None:
    system = tilted_system()
    case = system.load_cases[0]
    op = mountlab.operating_point(system, "tilt")
    assert np.linalg.norm(op.displacement[3:]) > 0.02  # a real tilt (~1.7 deg): the kinematics matter
    expected = _independent_solution(system, case.load(system.body.mass, system.gravity))
    # 1e-9 m: hybr converges to ~1e-13 relative in x; deflections are ~1e-2 m.
    np.testing.assert_allclose(op.deflection, expected, rtol=0, atol=1e-9)
    assert op.residual < 1e-9
    # The small-rotation (linear-kinematics) answer differs by far more than the tolerance.
    lin = system.mounts[0].rotation.T @ (
        op.displacement[:3] + np.cross(op.displacement[3:], system.mounts[0].position)
    )
    assert np.max(np.abs(lin - op.deflection[0])) > 1e-5


def test_tangent_stiffness_is_the_derivative_of_the_residual() -> None:
    """K_t = −∂g/∂q with q = [dc; δφ], R → exp([δφ]×) R: central differences of the residual (step 1e-7,
    truncation ~1e-14 of the entries, round-off ~1e-9 relative), so 1e-6 relative to the largest entry."""
    system = tilted_system()
    op = mountlab.operating_point(system, "tilt")
    from mountlab.analysis._equilibrium import AxisModel

    model = AxisModel.of(system)
    load = system.load_cases[0].load(system.body.mass, system.gravity)
    rot0 = op.rotation

    def g(q: np.ndarray) -> np.ndarray:
        from scipy.spatial.transform import Rotation

        rot = rodrigues(q[3:]) @ rot0
        pose = np.concatenate([op.displacement[:3] + q[:3], Rotation.from_matrix(rot).as_rotvec()])
        return _state(model, pose, load).residual

    h = 1e-7
    numeric = np.column_stack([-(g(h * e) - g(-h * e)) / (2 * h) for e in np.eye(6)])
    scale = np.max(np.abs(numeric))
    np.testing.assert_allclose(op.tangent_stiffness, numeric, rtol=0, atol=1e-6 * scale)
    assert np.max(np.abs(op.geometric_stiffness - op.geometric_stiffness.T)) > 1.0  # asymmetric


def test_linear_curves_and_zero_load_leave_results_unchanged() -> None:
    """No load: the pose is zero, every tangent ratio 1; modes and FRF equal today's to 1e-12."""
    for system in (corner_system(250e3), corner_system(250e3, StopCurve(250e3)), tilted_system()):
        system = dataclasses.replace(
            system,
            load_cases=(LoadCase("none"),),
            excitation=mountlab.Excitation(torque=np.array([1.0, 0.0, 0.0])),
        )
        op = mountlab.operating_point(system, "none")
        assert op.iterations == 0 and np.all(op.displacement == 0)
        f = np.linspace(1.0, 60.0, 40)
        for method in ("direct", "mechanical"):
            a = mountlab.frf(system, f, method).response
            b = mountlab.frf(op.system, f, method).response
            np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.max(np.abs(a)))
        ma, mb = mountlab.modes(system, "mechanical"), mountlab.modes(op.system, "mechanical")
        np.testing.assert_allclose(mb.natural_frequencies_hz, ma.natural_frequencies_hz, rtol=1e-12)
        np.testing.assert_allclose(mb.damping_ratios, ma.damping_ratios, rtol=1e-12, atol=1e-15)


def test_posed_system_rotates_body_and_positions() -> None:
    system = tilted_system()
    op = mountlab.operating_point(system, "tilt")
    r = op.rotation
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-14)
    np.testing.assert_allclose(op.system.body.inertia, r @ system.body.inertia @ r.T, rtol=1e-14)
    for a, b in zip(op.system.mounts, system.mounts, strict=True):
        np.testing.assert_allclose(a.position, r @ b.position, rtol=1e-14)
        np.testing.assert_array_equal(a.rotation, b.rotation)  # axes fixed to the base


def test_geometric_stiffness_direct_equals_modal() -> None:
    """With the asymmetric preload stiffness, Method I and the modal Method III give the same FRF
    (consistency between methods, to 1e-9 of the peak as for the symmetric case)."""
    system = dataclasses.replace(
        tilted_system(), excitation=mountlab.Excitation(torque=np.array([1.0, 0, 0]))
    )
    system = dataclasses.replace(system, mounts=tuple(
        dataclasses.replace(m, elements=tuple(KelvinVoigt(e.k, 1e-3 * e.k) for e in m.elements))  # type: ignore[attr-defined]
        for m in system.mounts
    ))  # fmt: skip
    op = mountlab.operating_point(system, "tilt", geometric_stiffness=True)
    plain = mountlab.operating_point(system, "tilt")
    f = np.linspace(2.0, 40.0, 60)
    direct = mountlab.frf(op.system, f, "direct").response
    modal = mountlab.frf(op.system, f, "mechanical").response
    np.testing.assert_allclose(modal, direct, rtol=0, atol=1e-9 * np.max(np.abs(direct)))
    without = mountlab.frf(plain.system, f, "direct").response
    assert np.max(np.abs(without - direct)) > 1e-4 * np.max(np.abs(direct))  # the preload matters
    with pytest.raises(mountlab.MethodError, match="geometric"):
        mountlab.modes(op.system, "real")
    with pytest.raises(mountlab.MethodError, match="geometric"):
        mountlab.static(op.system)


def test_unknown_case_lists_the_cases() -> None:
    with pytest.raises(mountlab.InputError, match=r"no load case 'drive'.*curb, none"):
        mountlab.operating_point(corner_system(250e3), "drive")


# --- the bundled example through the CLI -----------------------------------------------------------------


@pytest.fixture
def example(examples_dir: Path) -> Path:
    return examples_dir / "powertrain_load_cases.yaml"


def ok(*args: str | Path) -> str:
    result = runner.invoke(app, [str(a) for a in args])
    assert result.exit_code == 0, (result.output, result.exception)
    return result.output


def test_example_static_case_json(example: Path) -> None:
    data = json.loads(ok("static", example, "--case", "drive_1st", "--json"))
    assert data["case"] == "drive_1st" and data["iterations"] >= 1 and data["residual"] < 1e-9
    assert set(data["displacement"]) == {"x", "y", "z", "rx", "ry", "rz"}
    rear = next(m for m in data["mounts"] if m["name"] == "rear")
    assert set(rear["rate"]) == {"u", "v", "w"} and rear["travel"]["u"] is None
    neg, pos = rear["travel"]["w"]
    assert pos == pytest.approx(4e-3 - rear["deflection"]["w"], rel=1e-12)
    assert neg == pytest.approx(rear["deflection"]["w"] + 6e-3, rel=1e-12)
    engine = next(m for m in data["mounts"] if m["name"] == "engine")
    # The weight compresses the engine mount's w axis on its table curve (F = f(d) < 0 for d < 0).
    assert engine["deflection"]["w"] < 0 and engine["force"]["w"] < 0


def test_example_static_all_and_analyses(example: Path) -> None:
    table = ok("static", example, "--all")
    for name in ("curb", "drive_1st", "reverse", "braking", "cornering"):
        assert name in table
    ok("validate", example)
    curb = json.loads(ok("modes", example, "--case", "curb", "--json"))
    drive = json.loads(ok("modes", example, "--case", "drive_1st", "--json"))
    assert drive["case"] == "drive_1st"

    def roll(data: dict[str, object]) -> float:
        modes = data["modes"]  # type: ignore[index]
        best = max(modes, key=lambda m: m["ke_fraction"]["rx"])  # type: ignore[index]
        return float(best["frequency_hz"])  # type: ignore[index]

    assert roll(drive) > 1.5 * roll(curb)  # the restrictors run into their stops in first gear
    ok("modes", example, "--case", "drive_1st", "--geometric-stiffness")
    ok("frf", example, "--case", "reverse", "--points", "5", "--json")
    ok("frf", example, "--case", "reverse", "--points", "5", "--geometric-stiffness", "--method", "tf")
    ok("impulse", example, "--case", "braking", "--duration", "0.05", "--dt", "1e-3")
    ok(
        "transient",
        example,
        "--case",
        "cornering",
        "--generator",
        "step",
        "--duration",
        "0.05",
        "--dt",
        "1e-3",
    )
    ok("coupling", example, "--case", "drive_1st")
    args = ["decouple", str(example), "--case", "curb", "--vary", "front.position.z=-250 mm,-100 mm"]
    result = runner.invoke(app, [*args, "--starts", "1"])
    assert result.exit_code in (0, 1) and "rx purity" in result.output, result.output  # 1: goal not met


def test_example_optimize_uses_load_cases(example: Path, tmp_path: Path) -> None:
    spec = tmp_path / "spec.yaml"
    spec.write_text(
        "method: mechanical\nmaxiter: 2\nvariables:\n"
        "  - {mount: front, kind: rate, axis: w, bounds: [0.8, 1.5]}\n"
        "static: {max_deflection: 30 mm}\n",
        encoding="utf-8",
    )
    result = runner.invoke(
        app, ["optimize", str(example), "--spec", str(spec), "--case", "drive_1st", "--json"]
    )
    assert result.exit_code in (0, 1), result.output
    rows = json.loads(result.output)["table"]
    names = {r["quantity"] for r in rows}
    assert "deflection rear, drive_1st" in names and "deflection engine, cornering" in names
    system = mountlab.load(example)
    op = mountlab.operating_point(system, "drive_1st")
    row = next(r for r in rows if r["quantity"] == "deflection rear, drive_1st")
    assert row["before"] == pytest.approx(1e3 * np.linalg.norm(op.deflection[3]), rel=1e-12)


@pytest.mark.parametrize(
    ("args", "pattern"),
    [
        (("modes", "--case", "drive"), r"no load case 'drive'; the load cases are: curb, drive_1st"),
        (("modes", "--method", "real", "--case", "curb", "--geometric-stiffness"), r"symmetric"),
        (("coupling", "--case", "curb", "--geometric-stiffness"), r"--geometric-stiffness"),
        (("frf", "--geometric-stiffness"), r"needs --case"),
    ],
)
def test_cli_case_errors(example: Path, args: tuple[str, ...], pattern: str) -> None:
    result = runner.invoke(app, [args[0], str(example), *args[1:]])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    errors = [line for line in result.output.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and re.search(pattern, errors[0]), result.output


def test_case_without_equilibrium_names_case_and_axis() -> None:
    path = FIXTURES / "oppoints" / "no_equilibrium.yaml"
    for args in (["validate", str(path)], ["static", str(path), "--case", "heavy"]):
        result = runner.invoke(app, args)
        assert result.exit_code == 2, result.output
        (line,) = [x for x in result.output.splitlines() if x.startswith("error: ")]
        assert f"{path}:10: load_cases[1]: no static equilibrium for load case 'heavy'" in line
        assert "a.w" in line and "saturates" in line
    ok("static", path, "--case", "curb")


def test_written_system_keeps_curves_and_load_cases(example: Path) -> None:
    """dump_system writes gravity, load cases, curves (tables inline) and scale_dynamic; read back, every
    operating point is the same (numbers are written to 1e-13 relative, so 1e-12 of the deflections)."""
    system = mountlab.load(example)
    back = mountlab.loads(mountlab.dump_system(system))
    for case in system.load_cases:
        a, b = mountlab.operating_point(system, case.name), mountlab.operating_point(back, case.name)
        np.testing.assert_allclose(
            b.deflection, a.deflection, rtol=0, atol=1e-12 * np.max(np.abs(a.deflection))
        )


def test_equilibrium_invariant_under_a_rigid_rotation_of_everything() -> None:
    """Rotating the whole problem (positions, mount axes, inertia, gravity, loads) by Q leaves every
    deflection unchanged and rotates the pose: c -> Q c, θ -> Q θ (Q R Qᵀ = R(Q θ)). Tolerance 1e-10 of
    the largest deflection: two Newton solves each converged to ~1e-15."""
    from scipy.spatial.transform import Rotation

    system = tilted_system()
    q = Rotation.from_rotvec([0.4, -0.7, 1.1]).as_matrix()
    case = system.load_cases[0]
    turned = dataclasses.replace(
        system,
        body=Body(system.body.mass, q @ system.body.inertia @ q.T),
        mounts=tuple(
            dataclasses.replace(m, position=q @ m.position, rotation=q @ m.rotation) for m in system.mounts
        ),
        gravity=q @ system.gravity,  # type: ignore[operator]
        load_cases=(
            LoadCase(
                case.name,
                force=q @ case.force,
                torque=q @ case.torque,
                acceleration=q @ case.acceleration,
                gravity=True,
            ),
        ),
    )
    a, b = mountlab.operating_point(system, "tilt"), mountlab.operating_point(turned, "tilt")
    scale = np.max(np.abs(a.deflection))
    np.testing.assert_allclose(b.deflection, a.deflection, rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(b.displacement[:3], q @ a.displacement[:3], rtol=0, atol=1e-10 * scale)
    np.testing.assert_allclose(b.displacement[3:], q @ a.displacement[3:], rtol=0, atol=1e-10)


def test_decouple_at_a_case_solves_each_candidate_and_returns_the_unloaded_design(example: Path) -> None:
    from mountlab.design._decouple import roll_purity

    system = mountlab.load(example)
    variable = mountlab.DesignVariable(mount="front", kind="position", axis="z", lower=-0.25, upper=-0.1)
    result = mountlab.decouple(
        system, [variable], "mechanical", starts=1, max_evaluations=4, case="drive_1st"
    )
    at_drive = mountlab.operating_point(system, "drive_1st").system
    assert result.purity_before == pytest.approx(roll_purity(at_drive, "mechanical")[0], rel=1e-12)
    assert result.purity_before != pytest.approx(roll_purity(system, "mechanical")[0], rel=1e-3)
    # The result is the unloaded design: only the varied coordinate differs from the file.
    front = next(m for m in result.system.mounts if m.name == "front")
    np.testing.assert_array_equal(front.position[:2], system.mounts[2].position[:2])
    assert result.system.load_cases == system.load_cases


@pytest.mark.parametrize(
    "element",
    [
        mountlab.KelvinVoigt(250e3, 30.0),
        mountlab.Hysteretic(250e3, 0.1),
        mountlab.Table(
            np.array([1.0, 10.0, 100.0]), np.array([2.4e5, 2.6e5, 3.0e5]), np.array([50.0, 40.0, 30.0])
        ),
        mountlab.TransferFunction.from_coefficients(np.array([30.0, 250e3]), np.array([1.0])),
        mountlab.Hydraulic(k_r=250e3, c_r=100.0, m_M=40.0, c_M=1500.0, k_M=200e3),
        mountlab.Maxwell(200e3, ((50e3, 80.0), (20e3, 10.0))),
    ],
    ids=lambda e: e.kind,
)
def test_every_element_kind_is_scaled_by_the_tangent_ratio(element: object) -> None:
    """With the stop engaged the tangent ratio is (k + k₋)/k = 10 (hand value, see the stop-curve sag
    test); the posed element's K(jω) is 10 K(jω) on a grid (1e-12 relative: one product per value)."""
    k = 100e3
    curve = StopCurve(k, negative=Stop(3e-3, 900e3))
    base = corner_system(k, curve)
    mounts = tuple(
        dataclasses.replace(m, elements=(m.elements[0], m.elements[1], element)) for m in base.mounts
    )
    system = dataclasses.replace(base, mounts=mounts)
    op = mountlab.operating_point(system, "curb")
    omega = 2 * np.pi * np.array([1.0, 5.0, 30.0, 100.0])
    posed = op.system.mounts[0].elements[2]
    np.testing.assert_allclose(
        posed.dynamic_stiffness(omega),
        10.0 * element.dynamic_stiffness(omega),
        rtol=1e-12,  # type: ignore[attr-defined]
    )
    # With scale_dynamic false the element stays as written.
    kept = dataclasses.replace(
        system, mounts=tuple(dataclasses.replace(m, scale_dynamic=(True, True, False)) for m in mounts)
    )
    assert mountlab.operating_point(kept, "curb").system.mounts[0].elements[2] is element


def test_plane_model_solves_in_its_plane() -> None:
    """dofs [y, z, rx]: held dofs stay zero. The corner layout is mirror-symmetric in x, so under weight,
    a roll torque and a lateral force the full model moves only in y, z, rx too and both agree (1e-12)."""
    system = corner_system(250e3, StopCurve(250e3, negative=Stop(3e-3, 1e6), positive=Stop(3e-3, 1e6)))
    case = LoadCase(
        "roll", force=np.array([0.0, 800.0, 0.0]), torque=np.array([1500.0, 0.0, 0.0]), gravity=True
    )
    full = dataclasses.replace(system, load_cases=(case,))
    plane = dataclasses.replace(full, dofs=("y", "z", "rx"))
    a, b = mountlab.operating_point(full, "roll"), mountlab.operating_point(plane, "roll")
    np.testing.assert_array_equal(b.displacement[[0, 4, 5]], 0.0)
    np.testing.assert_allclose(a.displacement[[0, 4, 5]], 0.0, atol=1e-14)
    np.testing.assert_allclose(b.deflection, a.deflection, rtol=0, atol=1e-12 * np.max(np.abs(a.deflection)))
    assert b.residual < 1e-9 and np.max(np.abs(b.displacement[3])) > 0.01
