"""Reduced models: a system file may keep a subset of the body dofs (``dofs: [y, z, rx]``, Fig. 10)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import eigh

import mountlab
from mountlab.assembly import mass_matrix, stiffness_matrix
from mountlab.errors import InputError, UnrestrainedError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

# Two inclined mounts of the paper's Fig. 10 plane model (Sec. 8.1), below the CG and leaning inward
# (paper notes item 4): they leave x, ry and rz free, so only the plane model is restrained.
PLANE = """
name: plane model
{dofs}
body:
  mass: 70 kg
  inertia: {{xx: 20 kg*m^2, yy: 20 kg*m^2, zz: 20 kg*m^2}}
excitation:
  torque: [1 N*m, 0 N*m, 0 N*m]
mounts:
  - name: "1"
    position: [0 mm, -300 mm, -300 mm]
    orientation: [-22.5 deg, 0 deg, 0 deg]
    u: {{k: 0 N/mm}}
    v: {{k: 144.8 N/mm, c: 20 N*s/m}}
    w: {{hydraulic: {{k_r: 840 N/mm, c_r: 198 N*s/m, m_M: 62.8 kg, c_M: 2666 N*s/m, k_M: 436.95 N/mm}}}}
  - name: "2"
    position: [0 mm, 300 mm, -300 mm]
    orientation: [22.5 deg, 0 deg, 0 deg]
    u: {{k: 0 N/mm}}
    v: {{k: 144.8 N/mm, c: 20 N*s/m}}
    w: {{k: 840 N/mm, c: 198 N*s/m}}
"""


def _plane(dofs: str = "dofs: [y, z, rx]") -> mountlab.System:
    return mountlab.loads(PLANE.format(dofs=dofs))


def test_unrestrained_check_looks_only_at_kept_dofs() -> None:
    with pytest.raises(UnrestrainedError):
        _plane("")
    system = _plane()
    assert system.dofs == ("y", "z", "rx")


def test_real_modes_of_the_plane_model_equal_the_reduced_eigenproblem() -> None:
    system = _plane()
    keep = [1, 2, 3]
    k = stiffness_matrix(system)[np.ix_(keep, keep)]
    m = mass_matrix(system)[np.ix_(keep, keep)]
    expected = np.sqrt(eigh(k, m, eigvals_only=True)) / (2 * np.pi)
    modes = mountlab.modes(system, "real")
    np.testing.assert_allclose(modes.natural_frequencies_hz, expected, rtol=1e-12)
    assert modes.mode_shapes.shape == (6, 3)
    np.testing.assert_array_equal(modes.mode_shapes[[0, 4, 5]], 0.0)
    np.testing.assert_allclose(modes.ke_fractions.sum(axis=1), 1.0, rtol=1e-12)


def test_every_method_agrees_on_the_plane_model() -> None:
    system = _plane()
    f_hz = np.linspace(0.5, 100, 400)
    direct = mountlab.frf(system, f_hz).response
    assert np.all(direct[:, [0, 4, 5]] == 0)
    w = np.sqrt(np.diag(system.body.mass_matrix))
    for method in ("mechanical", "tf", "tf-paper"):
        modal = mountlab.frf(system, f_hz, method).response
        error = np.linalg.norm((modal - direct) * w, axis=1) / np.linalg.norm(direct * w, axis=1)
        assert np.max(error) < 1e-9, method
        modes = mountlab.modes(system, method)
        # 3 body dofs and one inertia-track mass: 4 modes.
        assert modes.natural_frequencies_hz.size == 4
        np.testing.assert_array_equal(modes.ke_fractions[:, [0, 4, 5]], 0.0)
    impulse = mountlab.impulse(system, 0.2, 1e-3, "tf-paper")
    reference = mountlab.impulse(system, 0.2, 1e-3, "mechanical")
    assert np.max(np.abs(impulse.response - reference.response)) < 1e-9 * np.max(np.abs(reference.response))


def test_static_response_holds_the_dropped_dofs() -> None:
    system = _plane()
    q = mountlab.static(system).displacement
    keep = [1, 2, 3]
    k = stiffness_matrix(system)[np.ix_(keep, keep)]
    np.testing.assert_allclose(q[keep], np.linalg.solve(k, [0.0, 0.0, 1.0]), rtol=1e-12)
    assert np.all(q[[0, 4, 5]] == 0)


def test_bad_dofs_are_input_errors() -> None:
    with pytest.raises(InputError, match="dofs"):
        mountlab.loads(PLANE.format(dofs="dofs: [y, y, rx]"))
    with pytest.raises(InputError, match="dofs"):
        mountlab.loads(PLANE.format(dofs="dofs: [y, q]"))
