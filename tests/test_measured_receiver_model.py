"""MeasuredReceiver (model/measured_receiver.py): pairs by reciprocity, the reciprocity check, missing
pairs, interpolation inside the measured grid and refusal outside it."""

from __future__ import annotations

import numpy as np
import pytest

from mountlab.model.measured_receiver import MeasuredReceiver

F = np.array([10.0, 20.0, 30.0])


def _receiver(pairs: dict[str, np.ndarray], tolerance: float = 0.05) -> MeasuredReceiver:
    responses = [p.split("/")[0] for p in pairs]
    references = [p.split("/")[1] for p in pairs]
    return MeasuredReceiver(
        name="vehicle",
        node_names=("fl", "seat"),
        node_positions=np.zeros((2, 3)),
        f_hz=F,
        responses=tuple(responses),
        references=tuple(references),
        data=np.stack(list(pairs.values()), axis=1),
        reciprocity_tolerance=tolerance,
    )


def test_reciprocal_pair_is_served_and_both_ways_are_averaged() -> None:
    a = np.array([1.0 + 1j, 2.0, 3.0j])
    r = _receiver({"fl.x/fl.x": a, "seat.z/fl.x": 2 * a, "fl.x/seat.z": 2.02 * a, "fl.y/fl.x": 3 * a})
    np.testing.assert_array_equal(r.pair("fl.x", "fl.y"), 3 * a)  # only fl.y/fl.x measured
    np.testing.assert_allclose(r.pair("seat.z", "fl.x"), 2.01 * a, rtol=1e-15)  # the mean of both
    # 1 % apart: ‖Δ‖/max‖H‖ = 0.02/2.02.
    errors = r.reciprocity_errors(["fl.x", "seat.z"])
    assert errors == pytest.approx({"fl.x/seat.z": 0.02 / 2.02}, rel=1e-12)


def test_missing_pairs_are_listed() -> None:
    a = np.ones(3, dtype=complex)
    r = _receiver({"fl.x/fl.x": a, "fl.y/fl.x": a})
    assert r.missing(["fl.x", "fl.y"], ["fl.x", "fl.y"]) == ("fl.y/fl.y",)
    with pytest.raises(ValueError, match=r"lacks 3 FRF pair\(s\).*fl\.y/fl\.y, seat\.z/fl\.x, seat\.z/fl\.y"):
        r.check(["fl.x", "fl.y", "seat.z"], ["fl.x", "fl.y"])


def test_reciprocity_beyond_the_tolerance_is_refused() -> None:
    a = np.array([1.0, 2.0, 1.0], dtype=complex)
    r = _receiver({"fl.x/fl.x": a, "fl.y/fl.y": a, "fl.x/fl.y": a, "fl.y/fl.x": 1.2 * a})
    # ‖0.2 a‖ / ‖1.2 a‖ = 16.7 % > 5 %.
    with pytest.raises(ValueError, match=r"not reciprocal within 5 %.*fl\.x/fl\.y 16\.7 %"):
        r.check(["fl.x", "fl.y"], ["fl.x", "fl.y"])
    _receiver({"fl.x/fl.x": a, "fl.y/fl.y": a, "fl.x/fl.y": a, "fl.y/fl.x": 1.2 * a}, 0.2).check(
        ["fl.x", "fl.y"], ["fl.x", "fl.y"]
    )


def test_receptance_is_exact_on_the_grid_linear_between_and_refused_outside() -> None:
    a = np.array([1.0 + 2j, 3.0 - 1j, -1.0 + 0j])
    r = _receiver({"fl.z/fl.z": a})
    h = r.receptance(2 * np.pi * np.array([10.0, 15.0, 30.0]), ["fl.z"], ["fl.z"])[:, 0, 0]
    np.testing.assert_allclose(h, [a[0], 0.5 * (a[0] + a[1]), a[2]], rtol=1e-14)
    with pytest.raises(ValueError, match=r"measured from 10 to 30 Hz; the analysis asks 5-30 Hz"):
        r.receptance(2 * np.pi * np.array([5.0, 30.0]), ["fl.z"], ["fl.z"])


def test_bad_dofs_and_grids_are_refused() -> None:
    a = np.ones(3, dtype=complex)
    with pytest.raises(ValueError, match=r"'fl\.q' is no node dof"):
        _receiver({"fl.q/fl.x": a})
    with pytest.raises(ValueError, match="strictly increasing"):
        MeasuredReceiver("v", ("fl",), np.zeros((1, 3)), [2.0, 1.0, 3.0], ("fl.x",), ("fl.x",), a[:, None])
