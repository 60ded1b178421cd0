"""Generalised Maxwell (Zener chain) element: closed forms and Methods I = II = III (massless nodes)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

import mountlab
from mountlab.model import Maxwell

sys.path.insert(0, str(Path(__file__).parent))
from test_complex_modes import _energy_relative_error, _four_mount_system

ELEMENT = Maxwell(2.0e5, ((8e4, 40.0), (5e4, 400.0)))


def test_closed_form_limits_and_transfer_function() -> None:
    # K(0) = k0 and K(∞) = k0 + Σ k_i; a branch's loss peaks at ω = k_i / c_i with Im = k_i / 2.
    assert ELEMENT.dynamic_stiffness(np.array([0.0]))[0] == 2.0e5
    assert abs(ELEMENT.dynamic_stiffness(np.array([1e9]))[0] - (2.0e5 + 8e4 + 5e4)) < 1.0
    single = Maxwell(1e5, ((4e4, 20.0),))
    assert abs(single.dynamic_stiffness(np.array([4e4 / 20.0]))[0].imag - 2e4) < 1e-9
    w = np.geomspace(1, 1e4, 50)
    np.testing.assert_allclose(ELEMENT.transfer_function()(1j * w), ELEMENT.dynamic_stiffness(w), rtol=1e-12)


def test_methods_agree_with_massless_internal_nodes() -> None:
    system = _four_mount_system(ELEMENT)
    f_hz = np.geomspace(0.5, 100, 300)
    direct = mountlab.frf(system, f_hz).response
    for method in ("mechanical", "tf"):
        assert _energy_relative_error(system, mountlab.frf(system, f_hz, method).response, direct) < 1e-9
        modes = mountlab.modes(system, method)
        assert modes.biorthonormality < 1e-10
        # Two relaxation branches: two real (overdamped) eigenvalues besides the six body modes.
        assert modes.kinds.count("overdamped") == 2 and modes.kinds.count("body") == 6
    a = mountlab.impulse(system, 0.3, 1e-3, "mechanical")
    b = mountlab.impulse(system, 0.3, 1e-3, "tf")
    assert np.max(np.abs(a.response - b.response)) < 1e-9 * np.max(np.abs(b.response))


def test_maxwell_in_a_system_file() -> None:
    text = (Path(__file__).parent / "fixtures" / "good_minimal.yaml").read_text(encoding="utf-8")
    text = text.replace(
        "w: {k: 280 N/mm, c: 30 N*s/m}",
        "w: {maxwell: {k0: 200 N/mm, branches: [{k: 80 N/mm, c: 40 N*s/m}, {k: 50 N/mm, c: 400 N*s/m}]}}",
        1,
    )
    system = mountlab.loads(text)
    element = system.mounts[0].elements[2]
    assert isinstance(element, Maxwell)
    assert element.branches == ((8e4, 40.0), (5e4, 400.0))
    assert mountlab.modes(system).method == "mechanical"
