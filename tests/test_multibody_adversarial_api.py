"""Adversarial bad arguments to the Python API of several bodies (issue 12): each must raise a mountlab
error (:class:`~mountlab.errors.MountlabError`) that says what is wrong, not a bare ValueError from numpy
or a misleading later failure. The systems are the examples, read as they are.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab as ml
from _bad_fixtures import error_line
from mountlab.cli import app
from mountlab.errors import InputError

EXAMPLES = Path(__file__).parents[1] / "examples"


@pytest.fixture(scope="module")
def pendulum() -> ml.System:
    return ml.load(EXAMPLES / "transverse_pendulum.yaml")


@pytest.fixture(scope="module")
def cases() -> ml.System:
    return ml.load(EXAMPLES / "transverse_pendulum_cases.yaml")


# --- load cases: a non-finite or huge load was taken, and the equilibrium search then reported
# "no static equilibrium ... (reached 0 % of the load): mount axis engine.u ran away to 0 mm".


@pytest.mark.parametrize(
    "kwargs",
    [
        {"torque": [0.0, np.nan, 0.0]},
        {"acceleration": [0.0, 0.0, np.inf]},
        {"force": [0.0, 0.0, 1e15]},  # beyond MAX_FORCE = 1e9 N, the file's bound
    ],
)
def test_load_case_with_a_non_finite_or_huge_load_is_refused(cases: ml.System, kwargs: dict) -> None:
    with pytest.raises(InputError, match=r"load case 'x': .* not finite or beyond the bound"):
        ml.operating_point(cases, ml.LoadCase("x", body="powertrain", **kwargs))


def test_load_case_with_two_components_is_refused() -> None:
    with pytest.raises(InputError, match=r"three components"):
        ml.LoadCase("x", force=np.array([0.0, 1.0]))


# --- torque rods: the model raised bare ValueErrors, and took a rod from a body to itself or one bushing


def _rod(pendulum: ml.System, **changes: object) -> ml.TorqueRod:
    rod = pendulum.torque_rods[0]
    fields = {f.name: getattr(rod, f.name) for f in dataclasses.fields(rod)}
    return ml.TorqueRod(**(fields | changes))  # type: ignore[arg-type]


@pytest.mark.parametrize(
    ("changes", "pattern"),
    [
        ({"connects": ("powertrain", "powertrain")}, r"two different bodies"),
        ({"mass": float("nan")}, r"positive and finite"),
        ({"mass": -1.0}, r"positive and finite"),
        ({"inertia": float("inf")}, r"inertia must be positive and finite"),
        ({"ends": np.zeros((2, 2))}, r"shape \(2, 3\)"),
        ({"ends": np.zeros((2, 3))}, r"coincide"),
    ],
)
def test_bad_torque_rod_raises_a_mountlab_error(pendulum: ml.System, changes: dict, pattern: str) -> None:
    with pytest.raises(InputError, match=pattern):
        _rod(pendulum, **changes)


def test_torque_rod_with_one_bushing_is_refused(pendulum: ml.System) -> None:
    with pytest.raises(InputError, match=r"two bushings"):
        _rod(pendulum, bushings=pendulum.torque_rods[0].bushings[:1])


# --- the system's bodies: bare ValueErrors before; an excitation on a torque rod was taken (the YAML
# reader refuses it: the part of the torque about the rod's own axis would be dropped without a word).


def test_duplicate_body_names_raise_a_mountlab_error(pendulum: ml.System) -> None:
    twice = (pendulum.other_bodies[0], pendulum.other_bodies[0])
    with pytest.raises(InputError, match=r"unique"):
        dataclasses.replace(pendulum, other_bodies=twice)


def test_mount_to_an_unknown_body_raises_a_mountlab_error(pendulum: ml.System) -> None:
    mount = dataclasses.replace(pendulum.mounts[0], connects=("powertrain", "nobody"))
    with pytest.raises(InputError, match=r"no body 'nobody'"):
        dataclasses.replace(pendulum, mounts=(mount, *pendulum.mounts[1:]))


def test_excitation_on_a_torque_rod_is_refused(pendulum: ml.System) -> None:
    with pytest.raises(InputError, match=r"torque rod 'lower_rod'"):
        dataclasses.replace(pendulum, excitation=ml.Excitation(torque=[0.0, 1.0, 0.0], body="lower_rod"))


def test_deck_load_on_a_torque_rod_is_refused(tmp_path: Path) -> None:
    deck = tmp_path / "pendulum.bdf"
    result = CliRunner().invoke(app, ["export", str(EXAMPLES / "transverse_pendulum.yaml"), "-o", str(deck)])
    assert result.exit_code == 0, result.output
    lines = deck.read_text(encoding="utf-8").splitlines()
    # The writer puts the drive torque on the powertrain's grid 1; move it to the rod's grid 102.
    line = next(i for i, s in enumerate(lines) if s.startswith("DAREA*"))
    assert lines[line].split()[2] == "1"
    lines[line] = lines[line][:24] + "102".rjust(16) + lines[line][40:]
    bad = tmp_path / "bad.bdf"
    bad.write_text("\n".join(lines) + "\n", encoding="utf-8")
    result = CliRunner().invoke(app, ["validate", str(bad), "--units", "mm-t-s"])
    assert result.exit_code == 2, result.output  # before: valid, the torque about the rod's axis dropped
    assert f"bad.bdf:{line + 1}: DAREA 31: loads a torque rod" in error_line(result.output)
