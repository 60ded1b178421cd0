"""Outputs on request (issue 10): FrequencyResponse computes mount forces and body-point motion on first
access. Each lazily computed output is checked against its eager formula, written here independently of
the library: a mount force is K_j(jω) times the mount point's relative displacement along the element's
axis, in global axes; a point's displacement is translation plus rotation × r.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.errors import NumericalError
from mountlab.model import Body, Excitation, Hydraulic, KelvinVoigt, Mount, System

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "park_singh_sec52_hydraulic.yaml"
F_HZ = np.linspace(0.5, 100.0, 700)
POINTS = {"front_top": [0.4, 0.0, 0.3], "rear": [-0.5, 0.2, -0.1]}
# Same q, same K_j(jω): the lazy path differs from the eager formula only in the order of a few
# floating-point sums (products of 6-vectors), so 1e-12 of the largest value is ample and tight.
TOLERANCE = 1e-12


def eager_mount_forces(system: System, f_hz: np.ndarray, q: np.ndarray) -> np.ndarray:
    """F_m = R_m (K_m(jω) ⊙ R_mᵀ (q_t + θ × r_m)) per mount, shape (n, n_mounts, 3)."""
    omega = 2.0 * np.pi * f_hz
    out = np.zeros((f_hz.size, len(system.mounts), 3), dtype=complex)
    for m, mount in enumerate(system.mounts):
        moved = q[:, :3] + np.cross(q[:, 3:], mount.position[None, :])  # global displacement of the mount
        local = moved @ mount.rotation  # components along the mount's u, v, w axes (columns of R)
        k = np.stack([element.dynamic_stiffness(omega) for element in mount.elements], axis=-1)
        out[:, m, :] = (k * local) @ mount.rotation.T
    return out


def eager_points(q: np.ndarray) -> np.ndarray:
    return np.stack([q[:, :3] + np.cross(q[:, 3:], np.asarray(r)[None, :]) for r in POINTS.values()], axis=1)


@pytest.mark.parametrize("method", ["direct", "mechanical", "tf", "tf-paper"])
def test_lazy_outputs_equal_the_eager_formulas(method: str) -> None:
    system = mountlab.load(EXAMPLE)
    result = mountlab.frf(system, F_HZ, method, points=POINTS)  # type: ignore[arg-type]
    q = np.array(result.response)
    force = eager_mount_forces(system, F_HZ, q)
    assert np.max(np.abs(result.mount_force - force)) <= TOLERANCE * np.max(np.abs(force))
    disp = eager_points(q)
    assert np.max(np.abs(result.point_displacement - disp)) <= TOLERANCE * np.max(np.abs(disp))
    acc = -((2.0 * np.pi * F_HZ) ** 2)[:, None, None] * disp
    assert np.max(np.abs(result.point_acceleration - acc)) <= TOLERANCE * np.max(np.abs(acc))
    assert result.point_names == tuple(POINTS)
    data = result.to_dict()
    assert data["mount_force"]["1"]["z"]["re"] == pytest.approx(result.mount_force[:, 0, 2].real.tolist())
    assert set(data["points"]) == set(POINTS)


def test_outputs_are_cached_and_read_only() -> None:
    system = mountlab.load(EXAMPLE)
    user_grid = np.array(F_HZ)
    result = mountlab.frf(system, user_grid, "mechanical", points=POINTS)
    assert result.mount_force is result.mount_force  # computed once
    assert result.point_displacement is result.point_displacement
    for values in (result.response, result.f_hz, result.mount_force, result.point_displacement, result.omega):
        with pytest.raises(ValueError, match="read-only"):
            values[0] = 0
    user_grid[0] = 1.0  # the caller's own array is neither frozen nor shared
    assert result.f_hz[0] == F_HZ[0]


def test_no_points_gives_empty_outputs() -> None:
    result = mountlab.frf(mountlab.load(EXAMPLE), F_HZ[:5], "tf")
    assert result.point_displacement.shape == (5, 0, 3)
    assert "points" not in result.to_dict()


def _system_with_undamped_inner_mass(f_pole_hz: float) -> System:
    """The example with mount 1's w element replaced by a hydraulic mount whose inner mass is undamped, so
    that K(jω) = k_r + jωc_r + k_M − k_M²/(k_M − m_M ω²) has a pole exactly at ``f_pole_hz``."""
    k_m = (2.0 * np.pi * f_pole_hz) ** 2  # m_M = 1 kg: k_M − m_M ω² is exactly zero there
    hydraulic = Hydraulic(k_r=512.95e3, c_r=198.0, m_M=1.0, c_M=0.0, k_M=k_m)
    system = mountlab.load(EXAMPLE)
    first = system.mounts[0]
    changed = replace(first, elements=(*first.elements[:2], hydraulic))
    return replace(system, mounts=(changed, *system.mounts[1:]))


def test_an_element_pole_on_the_grid_raises_instead_of_returning_nan() -> None:
    """Method I needs K_j at the call; a modal method needs it only for the mount forces, which then
    raise on access instead of holding NaN (∞ · 0)."""
    f_hz = np.array([5.0, 10.0, 20.0])
    system = _system_with_undamped_inner_mass(10.0)
    with pytest.raises(NumericalError, match="10 Hz"):
        mountlab.frf(system, f_hz, "direct")
    result = mountlab.frf(system, f_hz, "mechanical")
    assert np.all(np.isfinite(result.response))
    with pytest.raises(NumericalError, match="mount forces are undefined at 10 Hz"):
        _ = result.mount_force


def test_singular_dynamic_stiffness_is_a_numerical_error() -> None:
    """Pure dampers: D(0) = 0 exactly, LAPACK reports a singular matrix; the user gets NumericalError."""
    damper = KelvinVoigt(k=0.0, c=50.0)
    mounts = tuple(
        Mount(str(i), [x, y, 0.0], np.eye(3), (damper, damper, damper))
        for i, (x, y) in enumerate([(0.3, 0.2), (0.3, -0.2), (-0.3, 0.2), (-0.3, -0.2)])
    )
    system = System(
        body=Body(100.0, np.diag([2.0, 3.0, 4.0])), mounts=mounts, excitation=Excitation(torque=[1, 0, 0])
    )
    with pytest.raises(NumericalError, match="undefined at 0 Hz"):
        mountlab.frf(system, [0.0, 1.0, 2.0], "direct")
