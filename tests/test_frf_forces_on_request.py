"""Mount forces on request (issue 10): ``frf(..., mount_forces=True)`` computes them in the call (a modal
method in the same kernel pass as q), a first access of ``mount_force`` block by block from q; both
through ``assembly.ForceKernel`` ([q; jω q; element forces] against the mounts' maps on the
frequency-interleaved layout). Each path is checked against the eager formula written here independently
of the library: a mount force is K_j(jω) times the mount point's displacement along the element's axis,
in global axes, from the result's own CG response.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.analysis._complex import eigensolution
from mountlab.analysis._modal_frf import response_and_forces
from mountlab.assembly import ForceKernel, extended_system
from mountlab.errors import NumericalError
from mountlab.model import Hydraulic, KelvinVoigt, System

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "park_singh_sec52_hydraulic.yaml"
F_HZ = np.linspace(0.5, 100.0, 5000)  # more than one block of the modal kernel (2048 frequencies)
MODAL = ["mechanical", "tf", "tf-paper"]
# Same q, same K_j(jω): the two sides differ only in the order of floating-point sums (a dozen terms),
# so 1e-12 of the largest force is ample and tight; a wrong sign, a missing element or a wrong axis
# shows at the 1e-2 level.
TOLERANCE = 1e-12


def eager_mount_forces(system: System, f_hz: np.ndarray, q: np.ndarray) -> np.ndarray:
    """F_m = R_m (K_m(jω) ⊙ R_mᵀ (q_t + θ × r_m)) per mount, shape (n, n_mounts, 3)."""
    omega = 2.0 * np.pi * f_hz
    out = np.zeros((f_hz.size, len(system.mounts), 3), dtype=complex)
    for m, mount in enumerate(system.mounts):
        moved = q[:, :3] + np.cross(q[:, 3:], mount.position[None, :])
        local = moved @ mount.rotation
        k = np.stack([element.dynamic_stiffness(omega) for element in mount.elements], axis=-1)
        out[:, m, :] = (k * local) @ mount.rotation.T
    return out


def _close(got: np.ndarray, expected: np.ndarray) -> bool:
    return bool(np.max(np.abs(got - expected)) <= TOLERANCE * np.max(np.abs(expected)))


@pytest.mark.parametrize("method", [*MODAL, "direct"])
def test_forces_asked_for_in_the_call_equal_the_eager_formula(method: str) -> None:
    system = mountlab.load(EXAMPLE)
    result = mountlab.frf(system, F_HZ, method, mount_forces=True)  # type: ignore[arg-type]
    assert _close(result.mount_force, eager_mount_forces(system, F_HZ, np.array(result.response)))
    assert result.mount_force is result.mount_force  # kept, not recomputed
    with pytest.raises(ValueError, match="read-only"):
        result.mount_force[0, 0, 0] = 0


@pytest.mark.parametrize("method", MODAL)
def test_asking_in_the_call_changes_neither_q_nor_the_forces_of_a_first_access(method: str) -> None:
    """The CG response is the same to rounding (the same basis, a product with more outputs), and the
    forces of the two paths come from the same kernel."""
    system = mountlab.load(EXAMPLE)
    asked = mountlab.frf(system, F_HZ, method, mount_forces=True)  # type: ignore[arg-type]
    lazy = mountlab.frf(system, F_HZ, method)  # type: ignore[arg-type]
    # 1e-15 of the largest value: a few ulp of sums over 16 basis rows.
    assert np.max(np.abs(asked.response - lazy.response)) <= 1e-15 * np.max(np.abs(lazy.response))
    assert _close(lazy.mount_force, asked.mount_force)
    assert _close(lazy.mount_force, eager_mount_forces(system, F_HZ, np.array(lazy.response)))


def test_block_size_changes_nothing() -> None:
    """Blocks of 7 frequencies (many boundaries, a short last block) against one block for the grid,
    for the fused pass and for forces from a given q."""
    system = mountlab.load(EXAMPLE)
    sol = eigensolution(extended_system(system, "tf"))
    omega = 2.0 * np.pi * F_HZ[:600]
    force = system.excitation.generalized
    small = response_and_forces(sol, omega, force, ForceKernel(system, 7), block=7)
    whole = response_and_forces(sol, omega, force, ForceKernel(system, 600), block=600)
    for a, b in zip(small[:2], whole[:2], strict=True):
        assert np.max(np.abs(a - b)) <= 1e-14 * np.max(np.abs(b))  # a few ulp: same sums, other blocks
    assert small[2:] == whole[2:] == (True, True)
    from_q = ForceKernel(system, 7).forces(np.ascontiguousarray(whole[0]), omega)  # C-ordered q, too
    assert np.max(np.abs(from_q - whole[1])) <= 1e-14 * np.max(np.abs(whole[1]))


def _system_with_undamped_inner_mass(f_pole_hz: float) -> System:
    """Mount 1's w element with an undamped inner mass: K(jω) has a pole exactly at ``f_pole_hz``."""
    hydraulic = Hydraulic(k_r=512.95e3, c_r=198.0, m_M=1.0, c_M=0.0, k_M=(2.0 * np.pi * f_pole_hz) ** 2)
    system = mountlab.load(EXAMPLE)
    first = system.mounts[0]
    return replace(
        system, mounts=(replace(first, elements=(*first.elements[:2], hydraulic)), *system.mounts[1:])
    )


@pytest.mark.parametrize("method", MODAL)
def test_an_element_pole_on_the_grid_raises_in_the_call_when_forces_are_asked_for(method: str) -> None:
    system = _system_with_undamped_inner_mass(10.0)
    f_hz = np.array([5.0, 10.0, 20.0])
    with pytest.raises(NumericalError, match="mount forces are undefined at 10 Hz"):
        mountlab.frf(system, f_hz, method, mount_forces=True)  # type: ignore[arg-type]
    assert np.all(np.isfinite(mountlab.frf(system, f_hz, method).response))  # q alone is fine


def test_modal_results_are_frequency_contiguous_views() -> None:
    """The kernel writes each output's series contiguously; the result's arrays index as before."""
    system = mountlab.load(EXAMPLE)
    result = mountlab.frf(system, F_HZ[:50], "mechanical", mount_forces=True)
    assert result.response.shape == (50, 6) and result.mount_force.shape == (50, 4, 3)
    assert result.response[:, 2].flags.c_contiguous and result.mount_force[:, 1, 2].flags.c_contiguous


@pytest.mark.parametrize("method", ["mechanical", "direct"])
def test_only_polynomial_elements(method: str) -> None:
    """No element needs K_g(jω) on the grid (mount 1's hydraulic element replaced by a Kelvin-Voigt one)."""
    system = mountlab.load(EXAMPLE)
    first = system.mounts[0]
    kv = KelvinVoigt(k=280e3, c=30.0)
    system = replace(system, mounts=(replace(first, elements=(*first.elements[:2], kv)), *system.mounts[1:]))
    asked = mountlab.frf(system, F_HZ, method, mount_forces=True)  # type: ignore[arg-type]
    lazy = mountlab.frf(system, F_HZ, method)  # type: ignore[arg-type]
    eager = eager_mount_forces(system, F_HZ, np.array(asked.response))
    assert _close(asked.mount_force, eager) and _close(lazy.mount_force, eager)
