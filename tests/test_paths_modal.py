"""Path analysis with a modal receiver: by its coupled Method I solution and by FBS with its synthesised
receptance; both against the FE masses and springs assembled directly (tests/_receiver_systems.py)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import _receiver_systems as rs
import mountlab
from mountlab import paths

F_HZ = np.geomspace(1.0, 150.0, 200)


@pytest.fixture(scope="module")
def fe() -> rs.FeVehicle:
    return rs.fe_vehicle()


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b) / np.max(np.abs(b), axis=0)))


def test_modal_and_fbs_routes_agree_with_the_direct_assembly(fe: rs.FeVehicle) -> None:
    system = rs.modal_system(fe)
    modal = paths(system, F_HZ)
    fbs = paths(system, F_HZ, via="fbs")
    assert (modal.via, fbs.via) == ("modal", "fbs")
    _, x_ref, forces_ref = rs.direct_coupled(fe, F_HZ)
    # Tolerance 1e-9 (the issue's): three double-precision solves of well-conditioned systems
    # (cond <= 1e4 on this grid) agree to ~1e-12.
    assert _rel(modal.total, rs.target_values(x_ref)) < 1e-9
    assert _rel(fbs.total, rs.target_values(x_ref)) < 1e-9
    assert _rel(modal.element_force, forces_ref) < 1e-9
    assert _rel(modal.contributions.reshape(F_HZ.size, -1), fbs.contributions.reshape(F_HZ.size, -1)) < 1e-9
    # The total is frf's target response (the same coupled Method I solution).
    np.testing.assert_allclose(modal.total, mountlab.frf(system, F_HZ).target_responses, rtol=1e-13, atol=0)


def test_sum_of_paths_is_the_coupled_target_response(fe: rs.FeVehicle) -> None:
    result = paths(rs.modal_system(fe), F_HZ, targets=["seat_z"])
    assert result.target_names == ("seat_z",)
    # Tolerance 1e-12 relative to the largest term at each frequency: the paths use the receiver's
    # synthesised receptance and the coupled solution's element forces, the total the coupled solution's
    # receiver coordinates; they agree to the rounding of the coupled solve.
    scale = np.maximum(np.abs(result.total), np.abs(result.contributions).max(axis=2))
    assert np.max(np.abs(result.path_sum() - result.total) / scale) < 1e-12


def test_a_what_if_by_either_route_matches_the_direct_assembly(fe: rs.FeVehicle) -> None:
    system = rs.modal_system(fe)
    _, x_ref, _ = rs.direct_coupled(fe, F_HZ, element_scale={(2, 0): 2.0})  # rear.u doubled
    for via in ("modal", "fbs"):
        result = paths(system, F_HZ, scale={"rear.u": 2.0}, via=via)
        assert _rel(result.total, rs.target_values(x_ref)) < 1e-9


EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "vehicle_receiver.yaml"


def test_the_modal_example_by_both_routes_and_a_what_if() -> None:
    system = mountlab.load(EXAMPLE)
    f = np.linspace(0.5, 100.0, 400)
    modal, fbs = paths(system, f), paths(system, f, via="fbs")
    # Tolerance 1e-9: two solutions of the same coupled problem (Method I with the modal coordinates;
    # LM-FBS with the synthesised receptance, cond(B Y Bᵀ) < 1e5 here).
    assert _rel(fbs.total, modal.total) < 1e-9
    doubled = paths(system, f, scale={"1.w": 2.0})
    mounts = list(system.mounts)
    u, v, w = mounts[0].elements
    mounts[0] = dataclasses.replace(mounts[0], elements=(u, v, w.scaled(2.0)))
    again = paths(dataclasses.replace(system, mounts=tuple(mounts)), f)
    # Tolerance 1e-12: the what-if is the full recomputation (the same solve of the same matrices).
    assert np.max(np.abs(doubled.total - again.total)) <= 1e-12 * np.max(np.abs(again.total))
    assert _rel(doubled.total, modal.total) > 1e-3
