"""Adversarial pass over the paths API and CLI (issue 13): bad arguments raise mountlab errors that say
what is wrong, never ValueError or a result of overflowed numbers."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.cli import app
from mountlab.errors import InputError

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "vehicle_receiver.yaml"
F_HZ = np.linspace(1.0, 100.0, 34)


@pytest.fixture(scope="module")
def system() -> mountlab.System:
    return mountlab.load(EXAMPLE)


@pytest.mark.parametrize(
    ("grid", "pattern"),
    [
        ("abc", r"not a number"),
        ([1.0, "x"], r"not a number"),
        ([[1.0, 2.0], [3.0, 4.0]], r"has shape \(2, 2\); give a one-dimensional"),  # was: "is empty"
        ([1.0, 1e300], r"reaches 1e\+300 Hz, above the bound of 1e\+12 Hz"),  # was: overflow warnings
    ],
)
def test_a_bad_grid_is_an_input_error(system: mountlab.System, grid: object, pattern: str) -> None:
    with pytest.raises(InputError, match=pattern):
        mountlab.paths(system, grid)  # type: ignore[arg-type]


def test_a_grid_at_the_bound_still_solves(system: mountlab.System) -> None:
    result = mountlab.paths(system, [1.0, 1e12])
    assert np.all(np.isfinite(result.total))


def test_one_target_as_a_string_is_that_target(system: mountlab.System) -> None:
    """Was: "no target 's', 'e', 'a', 't', '_', 'z'" (the string's letters)."""
    one = mountlab.paths(system, F_HZ, targets="seat_z")  # type: ignore[arg-type]
    listed = mountlab.paths(system, F_HZ, targets=["seat_z"])
    assert one.target_names == ("seat_z",)
    np.testing.assert_array_equal(one.total, listed.total)


@pytest.mark.parametrize(
    ("bands", "pattern"),
    [
        ([(5.0,)], r"have shape \(1, 1\); give pairs"),  # was: ValueError from reshape
        ([(float("nan"), 10.0)], r"negative or not finite"),  # was: "no band holds a frequency"
        ([(5.0, float("inf"))], r"negative or not finite"),
        ([(-5.0, 10.0)], r"negative or not finite"),
        ([("a", "b")], r"must be numbers"),
        ([], r"have shape \(0,\)"),
    ],
)
def test_bad_ranking_bands_are_input_errors(system: mountlab.System, bands: object, pattern: str) -> None:
    result = mountlab.paths(system, F_HZ)
    with pytest.raises(InputError, match=pattern):
        result.ranking("seat_z", bands)  # type: ignore[arg-type]


def test_one_band_as_a_pair_is_still_accepted(system: mountlab.System) -> None:
    result = mountlab.paths(system, F_HZ)
    one = result.ranking("seat_z", (10.0, 50.0))  # type: ignore[arg-type]
    listed = result.ranking("seat_z", [(10.0, 50.0)])
    np.testing.assert_array_equal(one.rms, listed.rms)


def test_a_scale_factor_that_is_no_number_is_an_input_error(system: mountlab.System) -> None:
    with pytest.raises(InputError, match=r"the factor must be a finite number"):  # was: ValueError
        mountlab.paths(system, F_HZ, scale={"1.u": "abc"})  # type: ignore[dict-item]
    with pytest.raises(InputError, match=r"the factor must be a finite number"):  # was: TypeError
        mountlab.paths(system, F_HZ, scale={"1.u": None})  # type: ignore[dict-item]


@pytest.mark.parametrize(
    ("option", "pattern"),
    [
        ("1.u=abc", r"--scale '1.u=abc': the factor 'abc' is not a number"),
        # Was: "write MOUNT.AXIS=FACTOR" for a well-formed option whose factor is not finite.
        ("1.u=nan", r"--scale 1.u=nan: the factor must be a finite number from 0.001 to 1000"),
        ("1.u", r"write MOUNT.AXIS=FACTOR"),
    ],
)
def test_cli_scale_says_which_part_is_wrong(option: str, pattern: str) -> None:
    result = CliRunner().invoke(app, ["paths", str(EXAMPLE), "--scale", option, "--points", "5"])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    errors = [line for line in result.output.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1, result.output
    assert re.search(pattern, errors[0]), errors[0]
