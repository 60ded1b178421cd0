"""Nastran decks of several bodies (issue 12): one CONM2 per body at a grid at its CG, each mount a CBUSH
between grids on the two bodies' RBE2 sets (or to a fixed grid), a torque rod a body whose CG grid has the
rod's axes as displacement system with its spin held (SPC 4).

References: the system's own matrices (mass, D(ω) on a band, load vector) before and after the round
trip; a two-mass chain m₁ — k₁ — m₂ — k₂ — ground written by hand as an untagged deck, whose natural
frequencies follow from the 2x2 eigenproblem det(K − ω² M) = 0 solved in closed form here.
"""

from __future__ import annotations

import dataclasses
import warnings
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from mountlab.assembly import dynamic_stiffness_matrix, load_vector, mass_matrix
from mountlab.cli import app
from mountlab.errors import InputError
from mountlab.io.nastran import dump_bdf, read_bdf
from mountlab.model.system import Excitation
from test_multibody_assembly import _hydraulic, _tf_bushing, _two_body

# 1e-12, the bound: a deck's 16-column numbers keep 13 significant digits (relative error below
# 5e-14) and the unit factors are powers of ten.
TOL = 1e-12
BAND = np.geomspace(0.5, 100.0, 40)
EXAMPLES = Path(__file__).parent.parent / "examples"


def _close(a: np.ndarray, b: np.ndarray, what: str) -> None:
    scale = max(float(np.max(np.abs(a))), 1e-300)
    assert np.max(np.abs(np.asarray(a) - np.asarray(b))) <= TOL * scale, what


def _same(a: mountlab.System, b: mountlab.System, *, loads: bool = True) -> None:
    """The same bodies, connections, kept dofs and matrices (D(ω) on the band the deck sampled)."""
    assert a.body_names == b.body_names
    assert [m.name for m in a.mounts] == [m.name for m in b.mounts]
    assert [a.mount_bodies(m) for m in a.mounts] == [b.mount_bodies(m) for m in b.mounts]
    np.testing.assert_array_equal(a.dof_indices, b.dof_indices)
    for x, y in zip(a.bodies, b.bodies, strict=True):
        _close(x.cg, y.cg, f"{x.name} cg")
        np.testing.assert_allclose(y.axes, x.axes, rtol=0, atol=TOL)
    _close(mass_matrix(a), mass_matrix(b), "M")
    omega = 2 * np.pi * BAND
    _close(dynamic_stiffness_matrix(a, omega), dynamic_stiffness_matrix(b, omega), "D(ω)")
    if loads:
        _close(load_vector(a), load_vector(b), "load")
    assert [r.name for r in a.torque_rods] == [r.name for r in b.torque_rods]
    for x, y in zip(a.torque_rods, b.torque_rods, strict=True):
        assert x.connects == y.connects and x.inertia == y.inertia
        _close(x.ends, y.ends, f"{x.name} ends")
        assert y.mass == pytest.approx(x.mass, rel=TOL)


def _round_trip(system: mountlab.System, tmp_path: Path, units: str) -> mountlab.System:
    deck = tmp_path / "deck.bdf"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # tests of not_in_deck are below
        deck.write_text(dump_bdf(system, units=units, sol=111, f_hz=BAND), encoding="utf-8")
    return read_bdf(deck, units=units)


def _two_body_loaded() -> mountlab.System:
    """A hydraulic mount between the bodies, a tf bushing to ground, a force at a point of the subframe and
    a held dof of the subframe."""
    system = _two_body(engine=(_hydraulic(), _hydraulic(), _hydraulic()), bushing=(_tf_bushing(),) * 3)
    subframe = dataclasses.replace(system.other_bodies[0], dofs=("x", "y", "z", "rx", "ry"))
    excitation = Excitation(
        force=np.array([10.0, 0.0, 30.0]), point=np.array([0.1, 0.2, 0.05]), body="subframe"
    )
    return dataclasses.replace(system, other_bodies=(subframe,), excitation=excitation)


@pytest.mark.parametrize("units", ["mm-t-s", "SI"])
@pytest.mark.parametrize("example", ["transverse_pendulum", "engine_shake"])
def test_examples_round_trip(tmp_path: Path, example: str, units: str) -> None:
    system = mountlab.load(EXAMPLES / f"{example}.yaml")
    back = _round_trip(system, tmp_path, units)
    # engine_shake's base excitation is not in the deck (the writer warns): the load comes back zero.
    _same(system, back, loads=system.excitation.base is None)
    if system.excitation.base is not None:
        assert back.excitation.is_zero
    if example == "engine_shake":
        return  # the hydraulic mount comes back as a table of the band, which has no 0 Hz stiffness
    # The modes of the deck's system are the file's (the same matrices; 1e-9 for the eigensolver).
    np.testing.assert_allclose(
        mountlab.real_modes(back).natural_frequencies_hz,
        mountlab.real_modes(system).natural_frequencies_hz,
        rtol=1e-9,
    )


@pytest.mark.parametrize("units", ["mm-t-s", "in-lbf-s"])
def test_two_bodies_every_feature_round_trips(tmp_path: Path, units: str) -> None:
    system = _two_body_loaded()
    back = _round_trip(system, tmp_path, units)
    _same(system, back)
    assert back.excitation.body == "subframe"
    _close(system.excitation.point, back.excitation.point, "force point")
    assert back.other_bodies[0].dofs == ("x", "y", "z", "rx", "ry")


def test_deck_layout_of_a_torque_rod(tmp_path: Path) -> None:
    text = dump_bdf(mountlab.load(EXAMPLES / "transverse_pendulum.yaml"))
    assert "$ mountlab: body subframe" in text and "$ mountlab: torque rod lower_rod" in text
    assert "RBE2*                101             101          123456" in text
    # The rod's CG grid 102 has its axes (CORD2R 102) as displacement system and its spin held.
    assert "SPC*                   1             102               4" in text
    assert "SPC1" in text and "CORD2R*              102" in text


def test_export_warns_about_the_base_excitation(tmp_path: Path) -> None:
    out = tmp_path / "shake.bdf"
    result = CliRunner().invoke(
        app,
        [
            "export",
            str(EXAMPLES / "engine_shake.yaml"),
            "-o",
            str(out),
            "--fmin",
            "1",
            "--fmax",
            "50",
            "--points",
            "10",
        ],
    )
    assert result.exit_code == 0, result.output
    assert "cannot hold the base excitation" in result.output
    # The deck has no load set (a base motion is no load) and reads back.
    text = out.read_text()
    assert "RLOAD1" not in text and "DAREA" not in text
    assert read_bdf(out, units="mm-t-s").excitation.is_zero


CHAIN = """BEGIN BULK
$ m1 = 2 kg at z = 0.3 m on k1 = 4e4 N/m (CBUSH 1, to m2); m2 = 1 kg at z = 0.1 m on k2 = 6e4 N/m to ground
GRID,1,,0.,0.,.3
CONM2,1,1,,2.
,.1,0.,.1,0.,0.,.1
GRID,2,,0.,0.,.1
CONM2,2,2,,1.
,.1,0.,.1,0.,0.,.1
GRID,11,,0.,0.,.2
GRID,12,,0.,0.,.2
GRID,21,,0.,0.,0.
GRID,22,,0.,0.,0.
RBE2,1,1,123456,11
RBE2,2,2,123456,12,21
CBUSH,1,9,11,12,,,,0
CBUSH,2,8,21,22,,,,0
PBUSH,9,K,1.+4,1.+4,4.+4
PBUSH,8,K,1.+4,1.+4,6.+4
SPC1,1,123456,22
SPC,1,1,12456,0.
SPC,1,2,12456,0.
ENDDATA
"""


def test_untagged_two_mass_chain_by_hand(tmp_path: Path) -> None:
    # z only (SPC 12456 at each CG): M = diag(m1, m2), K = [[k1, -k1], [-k1, k1 + k2]]. With
    # a = m1 m2, b = -(m1 (k1 + k2) + m2 k1), c = k1 k2: ω² = (-b ± sqrt(b² - 4ac)) / (2a).
    deck = tmp_path / "chain.bdf"
    deck.write_text(CHAIN, encoding="utf-8")
    system = read_bdf(deck, units="SI")
    assert system.body_names == ("body1", "body2")
    assert [m.connects for m in system.mounts] == [("body1", "body2"), ("body2", "ground")]
    assert system.dofs == ("z",) and system.other_bodies[0].dofs == ("z",)
    np.testing.assert_allclose(system.other_bodies[0].cg, [0.0, 0.0, -0.2], rtol=0, atol=1e-15)
    m1, m2, k1, k2 = 2.0, 1.0, 4e4, 6e4
    a, b, c = m1 * m2, -(m1 * (k1 + k2) + m2 * k1), k1 * k2
    w2 = np.array([(-b - np.sqrt(b * b - 4 * a * c)) / (2 * a), (-b + np.sqrt(b * b - 4 * a * c)) / (2 * a)])
    # The real-mode eigensolver's rounding: 1e-12.
    np.testing.assert_allclose(
        mountlab.real_modes(system).natural_frequencies_hz, np.sqrt(w2) / (2 * np.pi), rtol=1e-12
    )


@pytest.mark.parametrize(
    ("changes", "needle"),
    [
        ([("CBUSH,2,8,21,22", "CBUSH,2,8,21,12")], "CBUSH 2: joins grids 21 and 12, both on one body"),
        (
            [
                (
                    "RBE2,2,2,123456,12,21",
                    "RBE2,2,2,123456,12,21\nRBE2,3,30,123456,31\nGRID,30,,0.,0.,0.\nGRID,31,,1.,0.,0.",
                )
            ],
            "RBE2 3: forms a rigid set without mass",
        ),
        (
            [("ENDDATA", "GRID,5,,1.,0.,0.\nCONM2,3,5,,1.\n,.1,0.,.1,0.,0.,.1\nENDDATA")],
            "CONM2 3: the masses lie on 3 separate rigid sets",
        ),
        (
            [
                (
                    "ENDDATA",
                    "DAREA,31,1,3,1.\nDAREA,31,2,3,1.\nRLOAD1,30,31,,,32\nTABLED1,32\n,0.,1.,1.,1.,ENDT\nENDDATA",
                )
            ],
            "loads act on 2 bodies",
        ),
        (
            [("CONM2,2,2,,1.", "$ mountlab: torque rod r\nCONM2,2,2,,1."), ("SPC,1,2,12456,0.\n", "")],
            "torque rod 'r' needs its bushing CBUSH r.1",
        ),
    ],
    ids=["one body", "massless set", "unmounted", "two loaded", "rod"],
)
def test_bad_multibody_decks(tmp_path: Path, changes: list[tuple[str, str]], needle: str) -> None:
    text = CHAIN
    for old, new in changes:
        assert old in text
        text = text.replace(old, new, 1)
    deck = tmp_path / "deck.bdf"
    deck.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as info:
        read_bdf(deck, units="SI")
    assert needle in str(info.value)
    assert str(info.value).startswith(f"{deck}:"), str(info.value)
