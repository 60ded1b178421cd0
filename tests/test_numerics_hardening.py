"""Numerical hardening (issue 9): finite results or NumericalError, unstable modes, mode labels.

Extreme but finite systems are built through the Python API (the file reader's magnitude checks are
another layer). Every analysis must either return a result whose every number is finite (checked through
strict JSON, ``allow_nan=False``, the way the CLI emits it) or raise :class:`NumericalError` whose message
says what to check; never NaN, never a LinAlgError or ZeroDivisionError traceback.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import mountlab as ml
from mountlab.analysis._finite import MAGNITUDE_HINT, checked, nonfinite_fields
from mountlab.design._decouple import DesignVariable, decouple
from mountlab.design._optimize import DesignSpec, FrequencyBand, optimize
from mountlab.errors import NumericalError
from mountlab.model.body import rotation_xyz
from mountlab.signals import LoadHistory, time_grid

POSITIONS = np.array([[0.3, 0.2, -0.1], [0.3, -0.2, -0.1], [-0.3, 0.2, 0.1], [-0.3, -0.25, 0.05]])


def _system(mass: float = 100.0, position_scale: float = 1.0, c: float = 10.0, k: float = 2e5) -> ml.System:
    """Four Kelvin-Voigt mounts under a 100 kg body (the reference case is well conditioned)."""
    body = ml.Body(mass, np.diag([1.6, 2.4, 2.5]) * (mass / 100.0))
    mounts = tuple(
        ml.Mount(
            str(i),
            p * position_scale,
            rotation_xyz(np.zeros(3)),
            (ml.KelvinVoigt(k, c), ml.KelvinVoigt(0.8 * k, c), ml.KelvinVoigt(1.5 * k, c)),
        )
        for i, p in enumerate(POSITIONS)
    )
    return ml.System(body, mounts, ml.Excitation(torque=[1.0, 0.0, 0.0]))


EXTREME = {
    "damping 1e300 N*s/m": _system(c=1e300),
    "positions 1e-200 m": _system(position_scale=1e-200),
    "mass 1e-300 kg": _system(mass=1e-300),
    "stiffness 1e300 N/m": _system(k=1e300),
}

_T = time_grid(0.05, 1e-3)
_TORQUE = LoadHistory(_T, np.tile([0.0, 0.0, 0.0, 1.0, 0.0, 0.0], (_T.size, 1)))
_VARIABLE = DesignVariable("0", "orientation", "x", -0.2, 0.2, mirror="1")

ANALYSES: dict[str, Callable[[ml.System], Any]] = {
    "modes real": lambda s: ml.modes(s, "real"),
    "modes mechanical": lambda s: ml.modes(s, "mechanical"),
    "modes tf": lambda s: ml.modes(s, "tf"),
    "modes tf-paper": lambda s: ml.modes(s, "tf-paper"),
    "static": ml.static,
    "impulse": lambda s: ml.impulse(s, 0.05, 1e-3),
    "transient": lambda s: ml.transient(s, _TORQUE),
    "coupling": lambda s: ml.coupling(s, f_hz=np.linspace(1.0, 50.0, 5)),
    "torque roll axis": ml.torque_roll_axis,
    "elastic centre": ml.elastic_centre,
    "decouple": lambda s: decouple(s, [_VARIABLE], "mechanical", starts=1, max_evaluations=3),
    "optimize": lambda s: optimize(
        s, DesignSpec(variables=(_VARIABLE,), bands=(FrequencyBand("rx", 1.0, 1e6),), maxiter=2)
    ),
}


def _strict_json(result: Any) -> str:
    return json.dumps(result.to_dict(), allow_nan=False)


@pytest.mark.parametrize("analysis", list(ANALYSES))
def test_reference_system_gives_finite_results(analysis: str) -> None:
    """The checks do not fire on an ordinary system (a check that always raises would pass the next test)."""
    result = ANALYSES[analysis](_system())
    assert nonfinite_fields(result, skip=("index", "peak_index", "table")) == []
    if hasattr(result, "to_dict"):
        _strict_json(result)


@pytest.mark.parametrize("case", list(EXTREME))
@pytest.mark.parametrize("analysis", list(ANALYSES))
def test_extreme_inputs_give_finite_results_or_numerical_error(case: str, analysis: str) -> None:
    system = EXTREME[case]
    with warnings.catch_warnings():
        # No warning may escape: numpy's floating-point warnings are off inside the checked analyses.
        warnings.simplefilter("error")
        try:
            result = ANALYSES[analysis](system)
        except NumericalError as exc:
            message = str(exc)
            assert "check" in message, message  # says what to check
            assert "nan" not in message.lower().replace("nan or infinite", ""), message
            return
    assert nonfinite_fields(result, skip=("index", "peak_index", "table")) == []
    if hasattr(result, "to_dict"):
        _strict_json(result)


def test_singular_static_solve_is_a_numerical_error_not_linalgerror() -> None:
    """Mounts all at the CG (1e-200 m off it) leave the rotations free: K(0) is singular."""
    with pytest.raises(NumericalError, match="singular"):
        ml.static(EXTREME["positions 1e-200 m"])


def test_huge_damping_complex_modes_are_refused_with_the_fields_named() -> None:
    with pytest.raises(NumericalError, match=r"complex modes: the result is not finite .* damping_ratios"):
        ml.modes(EXTREME["damping 1e300 N*s/m"], "mechanical")


def test_checked_turns_linalgerror_into_numerical_error() -> None:
    @checked("a solve")
    def solve() -> np.ndarray:
        return np.asarray(np.linalg.solve(np.zeros((2, 2)), np.ones(2)))

    with pytest.raises(NumericalError, match=r"a solve: a solve failed .*Singular"):
        solve()


def test_nonfinite_fields_walks_nested_results() -> None:
    report = ml.coupling(_system())
    assert nonfinite_fields(report) == []
    broken = {"a": [1.0, float("inf")], "b": np.array([1.0, np.nan])}
    assert sorted(nonfinite_fields(broken)) == ["['a'][1]", "['b']"]
    assert "1e300" in MAGNITUDE_HINT


# --- unstable modes ----------------------------------------------------------------------------------------


def _vertical_system(c_total: float, k_total: float = 4e5, mass: float = 100.0) -> ml.System:
    """Bounce only (dofs z): four equal Kelvin-Voigt mounts, a 1-dof oscillator m z'' + c z' + k z = 0."""
    mounts = tuple(
        ml.Mount(
            str(i),
            p,
            np.eye(3),
            (ml.KelvinVoigt(1e5, 0.0), ml.KelvinVoigt(1e5, 0.0), ml.KelvinVoigt(k_total / 4, c_total / 4)),
        )
        for i, p in enumerate(POSITIONS)
    )
    body = ml.Body(mass, np.diag([1.6, 2.4, 2.5]))
    return ml.System(body, mounts, ml.Excitation(force=[0.0, 0.0, 1.0]), dofs=("z",))


@pytest.mark.parametrize("method", ["mechanical", "tf", "tf-paper"])
def test_negative_damping_mode_is_reported_unstable(method: str) -> None:
    """1-dof closed form: ζ = c / (2 sqrt(k m)); with c < 0 (an active element) the mode grows."""
    c, k, m = -400.0, 4e5, 100.0
    result = ml.modes(_vertical_system(c, k, m), method)
    assert isinstance(result, ml.ComplexModes)
    zeta = c / (2.0 * np.sqrt(k * m))  # -0.0316
    np.testing.assert_allclose(result.damping_ratios, [zeta], rtol=1e-9)
    assert result.unstable.tolist() == [True]
    mode = result.to_dict()["modes"][0]
    assert mode["unstable"] is True and mode["damping_ratio"] < 0


def test_undamped_and_damped_modes_are_stable() -> None:
    """ζ = 0 exactly (round-off in Re λ of order 1e-16 must not read as unstable) and ζ > 0."""
    for c in (0.0, 400.0):
        result = ml.modes(_vertical_system(c), "mechanical")
        assert isinstance(result, ml.ComplexModes)
        assert not result.unstable.any()
        assert result.to_dict()["modes"][0]["unstable"] is False
    assert ml.modes(_vertical_system(0.0), "real").to_dict()["modes"][0]["unstable"] is False


def test_modes_cli_shows_unstable_in_table_and_json(
    monkeypatch: pytest.MonkeyPatch, examples_dir: Any
) -> None:
    from typer.testing import CliRunner

    from mountlab.cli import app

    # The file layer refuses non-passive elements (another check); here the active system comes from Python.
    monkeypatch.setattr("mountlab.io.system_file.load", lambda *a, **k: _vertical_system(-400.0))
    runner = CliRunner()
    example = str(examples_dir / "park_singh_sec52_rubber.yaml")
    table = runner.invoke(app, ["modes", example, "--method", "mechanical"])
    assert table.exit_code == 0, table.output
    assert "body, unstable" in table.output
    data = json.loads(runner.invoke(app, ["modes", example, "--method", "mechanical", "--json"]).output)
    assert [m["unstable"] for m in data["modes"]] == [True]


# --- mode labels: body+mount -------------------------------------------------------------------------------


def _tuned_hydraulic(m_track: float = 5.0, detune: float = 1.0) -> tuple[ml.System, np.ndarray, np.ndarray]:
    """Bounce only, a hydraulic mount whose inertia-track resonance √(k_M/m_M) equals the body's bounce
    frequency with the mount's static stiffness k_r (undamped, so the modes are real and the body
    participation is the body's share of the modal kinetic energy). Returns the system and the independent
    2-dof reference: frequencies [Hz] and body KE shares."""
    from scipy.linalg import eigh

    mass, k_other, k_r = 100.0, 3e5, 1e5
    omega_b2 = (k_other + k_r) / mass
    k_m = omega_b2 * m_track * detune**2  # track resonance = detune x the body's bounce frequency
    hydraulic = ml.Hydraulic(k_r=k_r, c_r=0.0, m_M=m_track, c_M=0.0, k_M=k_m)
    mounts = [
        ml.Mount(
            str(i),
            p,
            np.eye(3),
            (ml.KelvinVoigt(1e5), ml.KelvinVoigt(1e5), ml.KelvinVoigt(k_other / 3)),
        )
        for i, p in enumerate(POSITIONS[:3])
    ]
    mounts.append(
        ml.Mount("h", POSITIONS[3], np.eye(3), (ml.KelvinVoigt(1e5), ml.KelvinVoigt(1e5), hydraulic))
    )
    system = ml.System(ml.Body(mass, np.diag([1.6, 2.4, 2.5])), tuple(mounts), dofs=("z",))
    # Body z and track mass x_M: K = [[k_other + k_r + k_M, -k_M], [-k_M, k_M]], M = diag(mass, m_M).
    values, vectors = eigh(np.array([[k_other + k_r + k_m, -k_m], [-k_m, k_m]]), np.diag([mass, m_track]))
    body_share = mass * vectors[0] ** 2 / (mass * vectors[0] ** 2 + m_track * vectors[1] ** 2)
    return system, np.sqrt(values) / (2 * np.pi), body_share


def test_tuned_hydraulic_mount_modes_are_labelled_body_plus_mount() -> None:
    from mountlab.analysis._complex import MOUNT_MODE_PARTICIPATION, SHARED_MODE_PARTICIPATION

    system, f_ref, share = _tuned_hydraulic()
    result = ml.modes(system, "mechanical")
    assert isinstance(result, ml.ComplexModes)
    np.testing.assert_allclose(result.natural_frequencies_hz, f_ref, rtol=1e-9)
    # Participation = the body's KE share for undamped modes (Rayleigh quotient sensitivity).
    np.testing.assert_allclose(result.body_participation, share, rtol=1e-8)
    # Both modes are bounce-dominant (the only body dof); the split shows in the labels.
    assert result.dominant == ("z", "z")
    expected = [
        "mount"
        if p < MOUNT_MODE_PARTICIPATION
        else ("body+mount" if p < SHARED_MODE_PARTICIPATION else "body")
        for p in share
    ]
    assert list(result.kinds) == expected
    # Tuned exactly, the pair splits 4/9 : 5/9 (shares from the 2-dof reference): both are body+mount.
    assert result.kinds == ("body+mount", "body+mount")


def test_detuned_light_track_keeps_plain_labels() -> None:
    """A track 100 times lighter (resonance 10 times the body's) leaves a pure body mode and a mount mode."""
    system, f_ref, share = _tuned_hydraulic(0.05, detune=10.0)
    result = ml.modes(system, "mechanical")
    np.testing.assert_allclose(result.natural_frequencies_hz, f_ref, rtol=1e-9)
    assert share[0] > 0.99 and share[1] < 0.01
    assert result.kinds == ("body", "mount")


def test_sec52_hydraulic_example_labels(examples_dir: Any) -> None:
    """The paper's Sec. 5.2 mount sits at 9.7 Hz, apart from every body mode: one mount mode, six body."""
    result = ml.modes(ml.load(examples_dir / "park_singh_sec52_hydraulic.yaml"), "mechanical")
    assert result.kinds == ("mount",) + ("body",) * 6


def test_sec83_roll_modes_share_with_the_mounts(examples_dir: Any) -> None:
    """Sec. 8.3: the two hydraulic mounts' inertia tracks (9.0 Hz) sit on the coupled roll mode (8.9 Hz)."""
    result = ml.modes(ml.load(examples_dir / "park_singh_sec83_two_hydraulic.yaml"), "mechanical")
    assert isinstance(result, ml.ComplexModes)
    shared = [r for r, kind in enumerate(result.kinds) if kind == "body+mount"]
    assert shared and all(result.dominant[r] == "rx" for r in shared)
    data = result.to_dict()["modes"]
    assert [m["kind"] for m in data] == list(result.kinds)


# --- the same through the CLI: system files with extreme magnitudes (fixtures bad/numeric_*) --------------

NUMERIC_CASES = [
    ("numeric_huge_damping.yaml", ["modes"]),
    ("numeric_huge_damping.yaml", ["modes", "--json"]),
    ("numeric_huge_damping.yaml", ["impulse", "--duration", "0.1", "--dt", "1e-3", "--json"]),
    ("numeric_huge_damping.yaml", ["coupling"]),
    ("numeric_tiny_mass.yaml", ["modes", "--json"]),
    ("numeric_tiny_mass.yaml", ["impulse", "--duration", "0.1", "--dt", "1e-3"]),
    ("numeric_tiny_mass.yaml", ["coupling", "--json"]),
    ("numeric_tiny_positions.yaml", ["static"]),
    ("numeric_tiny_positions.yaml", ["modes", "--json"]),
]


@pytest.mark.parametrize(("fixture", "command"), NUMERIC_CASES)
def test_extreme_system_files_give_one_error_line(fixture: str, command: list[str]) -> None:
    """Exit 2 and one ``error:`` line, never NaN in a table or JSON (whichever layer refuses the file:
    the reader's magnitude checks or the analysis's finiteness check)."""
    from pathlib import Path

    from typer.testing import CliRunner

    from mountlab.cli import app

    path = Path(__file__).parent / "fixtures" / "bad" / fixture
    result = CliRunner().invoke(app, [command[0], str(path), *command[1:]])
    assert result.exit_code == 2, result.output
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    assert "Traceback" not in result.stderr and "nan" not in result.stdout.lower()
