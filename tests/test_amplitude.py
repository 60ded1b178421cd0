"""Amplitude-dependent elements and the equivalent linearisation (issue 16).

Expected numbers come from equations written here: the one-dof harmonic balance a |K(ω, a) − m ω²| = F
of a body on one axis, and the linear FRF of today's Method I at a fixed amplitude.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app
from mountlab.errors import ExtrapolationWarning, InputError, MethodError
from mountlab.model import Body, Excitation, KelvinVoigt, Mount, System
from mountlab.model.amplitude import AmplitudeTable, PayneScaled, at_amplitude, payne_ratio

M = 10.0  # kg
K0 = 1.0e5  # N/m
C = 20.0  # N s/m


def one_dof(element: object, force: float = 1.0) -> System:
    """A body on one mount, only z kept: m z'' + K z = F (the u, v elements are held out with x, y)."""
    mount = Mount("a", np.zeros(3), np.eye(3), (KelvinVoigt(K0), KelvinVoigt(K0), element))  # type: ignore[arg-type]
    return System(Body(mass=M, inertia=np.eye(3)), (mount,), Excitation(force=[0.0, 0.0, force]), dofs=("z",))


def test_payne_law_amplitudes_satisfy_the_harmonic_balance() -> None:
    element = PayneScaled(KelvinVoigt(K0, C), 0.6, 3e-4, source="a.w")
    f = np.linspace(5.0, 25.0, 161)
    result = mountlab.frf_level(one_dof(element), f, [0.5, 5.0])
    w = 2 * np.pi * f
    for level in result.levels:
        a = level.amplitude[:, 0]
        k = (K0 + 1j * w * C) * (0.6 + 0.4 / (1 + (a / 3e-4) ** 2))
        # The fixed point stops at 1e-10 relative change; the balance holds to the same order.
        assert np.max(np.abs(a * np.abs(k - M * w**2) - level.level) / level.level) < 1e-8
        # and the response is the linear one with that K, z = F / (K − m ω²)
        z = level.response.response[:, 2]
        assert np.allclose(z, level.level / (k - M * w**2), rtol=1e-8, atol=0)
        assert np.all(level.iterations >= 1)


def test_known_law_table_amplitudes_satisfy_the_law() -> None:
    # A law bilinear in (f, log a) is interpolated exactly by the table, so the converged amplitudes
    # must satisfy it at every frequency: k = k0 (1 + f/100)(1 − 0.1 ln(a/a0)), c = 30 (1 − 0.05 ln(a/a0)).
    a0 = 1e-8
    grid_f = np.array([1.0, 40.0])
    grid_a = np.geomspace(a0, 1e-2, 4)

    def law(f_hz: np.ndarray, a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        la = np.log(a / a0)
        k = K0 * (1 + f_hz / 100) * (1 - 0.1 * la / 10)
        return k, np.broadcast_to(30.0 * (1 - 0.05 * la / 10), np.shape(k))

    k, c = law(grid_f[:, None], grid_a[None, :])
    table = AmplitudeTable(grid_f, grid_a, k, c, source="law table")
    f = np.linspace(2.0, 35.0, 120)
    result = mountlab.frf_level(one_dof(table), f, [0.3, 3.0])
    w = 2 * np.pi * f
    for level in result.levels:
        a = level.amplitude[:, 0]
        assert np.all((a > grid_a[0]) & (a < grid_a[-1]))  # inside the grid: no hold
        kk, cc = law(f, a)
        residual = a * np.abs(kk + 1j * w * cc - M * w**2) - level.level
        assert np.max(np.abs(residual) / level.level) < 1e-8


def test_small_level_tends_to_linear_frf_at_reference_amplitude() -> None:
    # A table at a level whose amplitudes fall below its grid is held at the smallest amplitude: the
    # result is the linear FRF at that reference amplitude, scaled by the level (to round-off; 1e-9).
    grid_a = np.array([1e-4, 1e-3, 1e-2])
    k = np.array([[1.0, 0.8, 0.6], [1.1, 0.9, 0.7]]) * K0
    c = np.full((2, 3), 25.0)
    table = AmplitudeTable(np.array([1.0, 50.0]), grid_a, k, c, source="t")
    system = one_dof(table)
    f = np.linspace(3.0, 30.0, 50)
    level = 1e-6
    with pytest.warns(ExtrapolationWarning, match="holding the table's edge values"):
        eq = mountlab.frf_level(system, f, level)
    linear = mountlab.frf(at_amplitude(system, 1e-4), f)
    assert np.allclose(eq.levels[0].response.response / level, linear.response, rtol=1e-9, atol=0)
    # Payne law: amplitudes ~1e-11 m against a_c = 0.3 mm, r − 1 ~ 1e-15: equal to the linear FRF at r = 1.
    payne = one_dof(PayneScaled(KelvinVoigt(K0, C), 0.65, 3e-4, source="p"))
    eq = mountlab.frf_level(payne, f, level)
    assert not eq.levels[0].jumps  # weakly nonlinear: one branch
    linear = mountlab.frf(one_dof(KelvinVoigt(K0, C)), f)
    assert np.allclose(eq.levels[0].response.response / level, linear.response, rtol=1e-9, atol=0)
    # mount forces of the equivalent system are K(ω, a) δ: the base force of the one mount is F-ish
    forces = eq.levels[0].response.mount_force[:, 0, 2]
    assert np.allclose(forces, linear.mount_force[:, 0, 2] * level, rtol=1e-9, atol=0)


def test_softening_resonance_reports_a_jump() -> None:
    # Strong softening, light damping, a large level: the branch from below folds over and the
    # continuation jumps; every converged point still satisfies the balance.
    element = PayneScaled(KelvinVoigt(K0, 10.0), 0.5, 1e-3, source="a.w")
    f = np.linspace(8.0, 20.0, 241)
    level = mountlab.frf_level(one_dof(element), f, 1.0).levels[0]
    assert level.jumps, "a softening fold must show as a jump"
    w = 2 * np.pi * f
    a = level.amplitude[:, 0]
    k = (K0 + 1j * w * 10.0) * payne_ratio(a, 0.5, 1e-3)
    assert np.max(np.abs(a * np.abs(k - M * w**2) - 1.0)) < 1e-8


def test_method_and_reference_errors() -> None:
    system = one_dof(PayneScaled(KelvinVoigt(K0, C), 0.65, 3e-4, source="mount 'a' axis w"))
    with pytest.raises(MethodError, match="Method I"):
        mountlab.frf_level(system, [10.0], 1.0, method="mechanical")
    with pytest.raises(InputError, match="no reference amplitude"):
        mountlab.frf(system, [10.0])
    with pytest.raises(InputError, match="amplitude-dependent element"):
        mountlab.frf_level(one_dof(KelvinVoigt(K0, C)), [10.0], 1.0)
    # with a reference amplitude every linear method works: K scaled by r(a_ref)
    ref = at_amplitude(system, 3e-4)
    r = 0.65 + 0.35 / 2
    direct = mountlab.frf(ref, [10.0]).response[0, 2]
    assert direct == pytest.approx(
        1.0 / ((K0 + 1j * 2 * np.pi * 10 * C) * r - M * (2 * np.pi * 10) ** 2), rel=1e-12
    )
    assert mountlab.frf(ref, [10.0], "mechanical").response[0, 2] == pytest.approx(direct, rel=1e-9)


def test_table_interpolation_is_bilinear_in_f_and_log_amplitude() -> None:
    table = AmplitudeTable(
        np.array([10.0, 20.0]), np.array([1e-4, 1e-2]), np.array([[1.0, 3.0], [5.0, 7.0]]) * 1e5,
        np.zeros((2, 2)), source="t",
    )  # fmt: skip
    # f = 15 Hz (half way), a = 1e-3 (half way in log): mean of the four corners.
    value = table.evaluate(np.array(2 * np.pi * 15.0), np.array(1e-3))
    assert value.real == pytest.approx(4.0e5, rel=1e-12)
    with pytest.raises(ValueError, match="two amplitudes"):
        AmplitudeTable(np.array([1.0]), np.array([1e-3]), np.ones((1, 1)), np.zeros((1, 1)))


SYSTEM = """\
name: amplitude demo
body:
  mass: 10 kg
  inertia: {xx: 1 kg*m^2, yy: 1 kg*m^2, zz: 1 kg*m^2}
dofs: [z]
excitation:
  force: [0 N, 0 N, 1 N]
mounts:
  - name: a
    position: [0 mm, 0 mm, 0 mm]
    u: {k: 100 N/mm}
    v: {k: 100 N/mm}
    w: WSPEC
"""


def write(tmp_path: Path, wspec: str, csv_text: str | None = None) -> Path:
    path = tmp_path / "sys.yaml"
    path.write_text(SYSTEM.replace("WSPEC", wspec))
    if csv_text is not None:
        (tmp_path / "w.csv").write_text(csv_text)
    return path


def test_file_forms_and_cli(tmp_path: Path) -> None:
    rows = ["f [Hz],amplitude [mm],k [N/mm],c [N*s/m]"]
    for f in (1, 50):
        for a in (0.01, 0.1, 1.0):
            rows.append(f"{f},{a},{100 * (1 - 0.1 * np.log10(a / 0.01)):.6g},20")
    path = write(tmp_path, "{table: {file: w.csv}, reference_amplitude: 0.1 mm}", "\n".join(rows) + "\n")
    system = mountlab.load(path)
    element = system.mounts[0].elements[2]
    assert isinstance(element, AmplitudeTable)
    assert element.reference_amplitude == pytest.approx(1e-4)
    assert element.k[0, 1] == pytest.approx(0.9e5)
    runner = CliRunner()
    out = runner.invoke(app, ["frf", str(path), "--fmin", "5", "--fmax", "30", "--points", "40", "--level", "0.1",
                              "--level", "1", "--json"])  # fmt: skip
    assert out.exit_code == 0, out.output
    data = json.loads(out.stdout)
    assert [lv["level"] for lv in data["levels"]] == [0.1, 1.0]
    assert len(data["levels"][1]["amplitude_m"]["a.w"]) == 40
    out = runner.invoke(app, ["frf", str(path), "--level", "1", "--method", "mechanical"])
    assert out.exit_code == 2 and "Method I" in out.output
    csv_path = tmp_path / "lv.csv"
    out = runner.invoke(
        app, ["frf", str(path), "--level", "1", "--level", "2", "--points", "10", "--csv", str(csv_path)]
    )
    assert out.exit_code == 0, out.output
    lines = csv_path.read_text().splitlines()
    assert lines[0].startswith("level [-],f [Hz]") and lines[0].endswith("a.w.amplitude [m],iterations [-]")
    assert len(lines) == 1 + 2 * 10

    payne = write(
        tmp_path, "{k: 100 N/mm, c: 20 N*s/m, amplitude: {model: payne, k_ratio_inf: 0.65, a_c: 0.3 mm}}"
    )
    out = runner.invoke(app, ["frf", str(payne)])
    assert out.exit_code == 2 and "no reference amplitude" in out.output and "--amplitude" in out.output
    out = runner.invoke(app, ["frf", str(payne), "--amplitude", "0.3 mm", "--json"])
    assert out.exit_code == 0, out.output
    z = json.loads(out.stdout)["response"]["z"]
    w = 2 * np.pi * 0.5  # the first frequency of the default grid
    expected = 1 / ((1e5 + 1j * w * 20) * (0.65 + 0.35 / 2) - 10 * w**2)
    assert complex(z["re"][0], z["im"][0]) == pytest.approx(expected, rel=1e-12)
    bad = write(tmp_path, "{k: 100 N/mm, amplitude: {model: payne, k_ratio_inf: 1.5, a_c: 0.3 mm}}")
    out = runner.invoke(app, ["frf", str(bad), "--amplitude", "0.1 mm"])
    assert out.exit_code == 2 and "k_ratio_inf" in out.output and "sys.yaml:13" in out.output
    plain = write(tmp_path, "{k: 100 N/mm, reference_amplitude: 0.1 mm}")
    out = runner.invoke(app, ["frf", str(plain)])
    assert out.exit_code == 2 and "reference_amplitude is for amplitude-dependent" in out.output


def test_modes_amplitude_and_write_system(tmp_path: Path) -> None:
    payne = write(
        tmp_path,
        "{k: 100 N/mm, c: 20 N*s/m, amplitude: {model: payne, k_ratio_inf: 0.65, a_c: 0.3 mm}, "
        "reference_amplitude: 0.3 mm}",
    )
    runner = CliRunner()
    out = runner.invoke(app, ["modes", str(payne), "--method", "mechanical", "--json"])
    assert out.exit_code == 0, out.output
    f_ref = json.loads(out.stdout)["modes"][0]["frequency_hz"]
    out = runner.invoke(app, ["modes", str(payne), "--method", "mechanical", "--amplitude", "3 mm", "--json"])
    f_big = json.loads(out.stdout)["modes"][0]["frequency_hz"]
    # undamped sqrt(k r / m) / 2π closely (light damping): r(0.3 mm) = 0.825, r(3 mm) = 0.65 + 0.35/101
    assert f_big / f_ref == pytest.approx(np.sqrt((0.65 + 0.35 / 101) / 0.825), rel=1e-4)
    from mountlab.io.write_system import dump_system

    again = mountlab.loads(dump_system(mountlab.load(payne)))
    element = again.mounts[0].elements[2]
    assert isinstance(element, PayneScaled)
    assert (element.k_ratio_inf, element.a_c, element.reference_amplitude) == pytest.approx(
        (0.65, 3e-4, 3e-4)
    )


def test_level_at_an_operating_point_of_the_example() -> None:
    # The bundled example: Payne mounts with reference amplitudes and load cases. At the drive_1st
    # operating point each element is scaled by its curve's tangent ratio, Payne law kept; a small level
    # equals the linear FRF of that posed system with every Payne element at r = 1 (a -> 0), to 1e-9.
    example = Path(__file__).resolve().parents[1] / "examples" / "powertrain_amplitude.yaml"
    system = mountlab.load(example)
    posed = mountlab.operating_point(system, "drive_1st").system
    f = np.linspace(2.0, 40.0, 60)
    eq = mountlab.frf_level(posed, f, 1e-7)
    assert not eq.levels[0].jumps
    amplitudes = eq.levels[0].amplitude
    assert amplitudes.shape == (60, 3) and np.all(amplitudes < 1e-8)
    limit = at_amplitude(posed, 1e-14)  # r = 1 to 1e-20
    linear = mountlab.frf(limit, f)
    assert np.allclose(eq.levels[0].response.response / 1e-7, linear.response, rtol=1e-9, atol=0)
    runner = CliRunner()
    out = runner.invoke(
        app, ["frf", str(example), "--case", "drive_1st", "--level", "5", "--points", "20", "--json"]
    )
    assert out.exit_code == 0, out.output
    assert set(json.loads(out.stdout)["levels"][0]["amplitude_m"]) == {"transmission.w", "front.w", "rear.w"}
