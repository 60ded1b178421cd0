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
from mountlab.analysis._design import DesignVariable, decouple
from mountlab.analysis._finite import MAGNITUDE_HINT, checked, nonfinite_fields
from mountlab.analysis._optimize import DesignSpec, FrequencyBand, optimize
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
