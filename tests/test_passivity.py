"""Non-passive elements (issue 9): an element with Im K(jω) < 0 at some ω > 0 is an error at load time,
unless it says ``allow_active: true``; then every analysis warns (ActiveElementWarning).

The active_* fixtures are good_minimal.yaml with one non-passive element; lines read off by hand.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import mountlab
from _bad_fixtures import fixture_tests
from mountlab import signals
from mountlab.errors import ActiveElementWarning, InputError
from mountlab.io.write_system import dump_system
from mountlab.model.elements import Hydraulic, KelvinVoigt, Maxwell, TransferFunction
from mountlab.model.passivity import passivity_violation

GOOD = Path(__file__).parent / "fixtures" / "good_minimal.yaml"

ACTIVE_BAD = [
    (
        "active_tf_negative_damping.yaml",
        "active_tf_negative_damping.yaml",
        14,
        "mounts[0].w.tf",
        r"not passive.*allow_active: true",
    ),
    ("active_tf_band.yaml", "active_tf_band.yaml", 26, "mounts[2].w.tf", r"not passive"),
    ("active_allow_not_bool.yaml", "active_allow_not_bool.yaml", 18, "mounts[1].u.allow_active", r"boolean"),
    ("active_tf_lag.yaml", "active_tf_lag.yaml", 31, "mounts[3].v.tf", r"not passive"),
]

test_every_active_fixture_is_in_the_table, test_bad_active_fixture = fixture_tests("active_", ACTIVE_BAD)


def test_band_violation_matches_the_closed_form() -> None:
    # K = k (s² + 2ζ1 w s + w²)/(s² + 2ζ2 w s + w²): Im K = 2 k w ω (w² − ω²)(ζ1 − ζ2)/|D|², negative for
    # ω < w when ζ1 < ζ2 and positive above: the violation must be found below w (20 Hz), none above.
    k, w, z1, z2 = 280e3, 2 * np.pi * 20, 0.05, 0.5
    element = TransferFunction.from_coefficients(
        np.array([k, 2 * z1 * w * k, w * w * k]), np.array([1.0, 2 * z2 * w, w * w])
    )
    violation = passivity_violation(element)
    assert violation is not None and violation.f_hz < 20
    omega = 2 * np.pi * violation.f_hz
    d = (w * w - omega**2) ** 2 + (2 * z2 * w * omega) ** 2
    assert violation.imag == pytest.approx(2 * k * w * omega * (w * w - omega**2) * (z1 - z2) / d, rel=1e-9)
    swapped = TransferFunction.from_coefficients(
        np.array([k, 2 * z2 * w * k, w * w * k]), np.array([1.0, 2 * z1 * w, w * w])
    )
    assert passivity_violation(swapped) is not None  # now Im K < 0 above w


def test_physical_elements_are_passive() -> None:
    assert passivity_violation(KelvinVoigt(k=1e5, c=30.0)) is None
    assert passivity_violation(Hydraulic(k_r=512.95e3, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=436.95e3)) is None
    assert passivity_violation(Maxwell(k0=1e5, branches=((5e4, 300.0), (1e4, 10.0)))) is None
    assert (
        passivity_violation(TransferFunction.from_coefficients(np.array([30.0, 280e3]), np.array([1.0])))
        is None
    )


def _active_text() -> str:
    text = GOOD.read_text(encoding="utf-8")
    # K = 280000 - 3 s on mount 1, w: Im K = -3 ω. With the other mounts' damping (30 N s/m each) the
    # system stays stable, but the element is active.
    return text.replace(
        "w: {k: 280 N/mm, c: 30 N*s/m}", "w: {tf: {num: [-3, 280000], den: [1]}, allow_active: true}", 1
    )


def test_allow_active_loads_and_every_analysis_warns() -> None:
    with pytest.raises(InputError, match="not passive"):
        mountlab.loads(_active_text().replace(", allow_active: true", ""))
    system = mountlab.loads(_active_text())
    assert system.active_elements == ("1.w",)
    f = np.array([5.0, 10.0])
    t = signals.time_grid(0.01, 1e-3)
    history = signals.scaled(t, np.ones_like(t), system.excitation.generalized)
    calls = [
        lambda: mountlab.modes(system),
        lambda: mountlab.real_modes(system),
        lambda: mountlab.complex_modes(system, method="tf"),
        lambda: mountlab.frf(system, f),
        lambda: mountlab.static(system),
        lambda: mountlab.impulse(system, duration_s=0.01, dt_s=1e-3, method="tf"),
        lambda: mountlab.coupling(system),
        lambda: mountlab.transient(system, history, method="tf"),
    ]
    for call in calls:
        with pytest.warns(ActiveElementWarning, match=r"1\.w"):
            call()
    # The flag survives writing the system file.
    assert mountlab.loads(dump_system(system)).active_elements == ("1.w",)


def test_passive_system_does_not_warn() -> None:
    system = mountlab.load(GOOD)
    assert system.active_elements == ()
    with warnings.catch_warnings():
        warnings.simplefilter("error", ActiveElementWarning)
        mountlab.modes(system)


def test_one_warning_per_call_pointing_at_the_caller() -> None:
    system = mountlab.loads(_active_text())
    for call in (lambda: mountlab.modes(system), lambda: mountlab.coupling(system)):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            call()
        active = [w for w in caught if issubclass(w.category, ActiveElementWarning)]
        assert len(active) == 1, [str(w.message) for w in active]
        assert active[0].filename == __file__
