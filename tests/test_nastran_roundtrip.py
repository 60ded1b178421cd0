"""Round trips: System -> Nastran deck -> System, frequency response -> UFF 58 -> pyuff, and the CLI's
convert, export, --units and frf --uff."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import mountlab
from conftest import cli_refused_check
from mountlab.cli import app
from mountlab.io.nastran import dump_bdf, read_bdf
from mountlab.model.body import rotation_xyz
from mountlab.model.elements import Hydraulic, Hysteretic, KelvinVoigt, Table

runner = CliRunner()
# 1e-12: the bound. A deck's 16-column numbers keep 13 significant digits for the values these
# systems have (relative error below 5e-14), and the unit factors are powers of ten.
TOL = 1e-12
BAND = np.geomspace(0.5, 100.0, 40)


def invoke(*args: str | Path) -> object:
    return runner.invoke(app, [str(a) for a in args])


def _close(a: np.ndarray, b: np.ndarray, what: str) -> None:
    scale = max(float(np.max(np.abs(a))), 1e-300)
    assert np.max(np.abs(np.asarray(a) - np.asarray(b))) <= TOL * scale, what


def assert_same_system(a: mountlab.System, b: mountlab.System) -> None:
    assert a.name == b.name
    assert a.dofs == b.dofs
    assert b.body.mass == pytest.approx(a.body.mass, rel=TOL)
    _close(a.body.inertia, b.body.inertia, "inertia")
    _close(a.excitation.generalized, b.excitation.generalized, "excitation")
    assert [m.name for m in a.mounts] == [m.name for m in b.mounts]
    for ma, mb in zip(a.mounts, b.mounts, strict=True):
        _close(ma.position, mb.position, f"{ma.name} position")
        assert np.max(np.abs(ma.rotation - mb.rotation)) <= TOL, ma.name
        for ea, eb in zip(ma.elements, mb.elements, strict=True):
            if isinstance(ea, KelvinVoigt | Hysteretic | Table):
                assert type(ea) is type(eb), (ea, eb)
            else:  # an element with a model comes back as its K(jω) sampled on the band
                assert isinstance(eb, Table)
            omega = 2 * np.pi * (eb.f_hz if isinstance(eb, Table) else BAND)
            _close(ea.dynamic_stiffness(omega), eb.dynamic_stiffness(omega), f"{ma.name} element")


def _synthetic() -> mountlab.System:
    """Every element kind mountlab writes, odd axes, products of inertia, a force at a point, held dofs."""
    table = Table(np.array([1.0, 10.0, 80.0]), np.array([2e5, 2.4e5, 3.1e5]), np.array([40.0, 35.0, 20.0]))
    hydraulic = Hydraulic(k_r=512950.0, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=436950.0)
    mounts = (
        mountlab.Mount(
            "front left",
            [0.3181, -0.2, -0.1],
            rotation_xyz(np.radians([-30.0, 7.0, 11.0])),
            (KelvinVoigt(1.12e5, 12.0), Hysteretic(1.3e5, 0.12), hydraulic),
        ),
        mountlab.Mount(
            "rear",
            [-0.31, 0.05, 0.02],
            rotation_xyz(np.radians([12.5, -3.0, 95.0])),
            (table, KelvinVoigt(2e5, 0.0), KelvinVoigt(2.8e5, 30.0)),
        ),
        mountlab.Mount(
            "7",
            [0.1, 0.25, -0.12],
            np.eye(3),
            (KelvinVoigt(1e5, 10.0), KelvinVoigt(1e5, 10.0), KelvinVoigt(3e5, 20.0)),
        ),
    )
    body = mountlab.Body(120.0, np.array([[1.7, -0.05, 0.02], [-0.05, 2.5, 0.01], [0.02, 0.01, 2.6]]))
    excitation = mountlab.Excitation(torque=[0.0, 3.0, 1.0], force=[0.0, 0.0, 100.0], point=[0.3, 0.0, 0.2])
    return mountlab.System(
        body, mounts, excitation, name="synthetic: every element", dofs=("x", "y", "z", "rx", "ry")
    )


@pytest.mark.parametrize(
    "example",
    [
        "park_singh_sec52_rubber",
        "park_singh_sec52_damped",
        "park_singh_sec52_hydraulic",
        "park_singh_sec83_two_hydraulic",
        "optimize_coupled_hydraulic",
    ],
)
@pytest.mark.parametrize("units", ["mm-t-s", "SI", "mm-kg-ms"])
def test_yaml_to_deck_to_system(tmp_path: Path, examples_dir: Path, example: str, units: str) -> None:
    system = mountlab.load(examples_dir / f"{example}.yaml")
    deck = tmp_path / "deck.bdf"
    deck.write_text(dump_bdf(system, units=units, sol=111, f_hz=BAND), encoding="utf-8")
    assert_same_system(system, read_bdf(deck, units=units))


@pytest.mark.parametrize("units", ["mm-t-s", "in-lbf-s", "mm-g-ms"])
def test_every_element_kind_round_trips(tmp_path: Path, units: str) -> None:
    system = _synthetic()
    deck = tmp_path / "deck.dat"
    deck.write_text(dump_bdf(system, units=units, f_hz=BAND), encoding="utf-8")
    back = read_bdf(deck, units=units)
    assert_same_system(system, back)
    # Held dofs come back as an SPC on the CG grid; the excitation force keeps its point.
    _close(system.excitation.point, back.excitation.point, "force point")


def test_deck_cards_for_sol_111(tmp_path: Path) -> None:
    text = dump_bdf(_synthetic(), units="mm-t-s", sol=111, f_hz=BAND)
    assert "SOL 111" in text and "FREQUENCY = 20" in text and "DLOAD = 30" in text
    assert "Nastran's modes use the nominal (static) K" in text  # the hydraulic mount's comment
    assert "PBUSHT*" in text and text.count("TABLED1*") == 1 + 2 * 2  # load table, two tabled mounts x (k, c)
    # The CONM2 takes I21 = -J_xy = 0.05 kg m^2 = 50 t mm^2.
    conm2 = text[text.index("CONM2*") :].splitlines()[:4]
    assert conm2[2].split()[2] == "50."


def test_uff_round_trip_through_the_cli(tmp_path: Path, examples_dir: Path) -> None:
    import pyuff

    example = examples_dir / "park_singh_sec52_hydraulic.yaml"
    out = tmp_path / "frf.uff"
    result = invoke(
        "frf",
        example,
        "--fmin",
        "1",
        "--fmax",
        "60",
        "--points",
        "25",
        "--point",
        "p=400 mm,0 mm,300 mm",
        "--uff",
        out,
    )
    assert result.exit_code == 0, result.stderr  # type: ignore[attr-defined]
    system = mountlab.load(example)
    response = mountlab.frf(system, np.linspace(1.0, 60.0, 25), points={"p": [0.4, 0.0, 0.3]})
    sets = pyuff.UFF(str(out)).read_sets()
    assert sets[0]["type"] == 164 and sets[0]["units_code"] == 1
    records = sets[1:]
    expected = [(1, d, response.response[:, d - 1]) for d in range(1, 7)]
    expected += [(3001, a + 1, response.point_displacement[:, 0, a]) for a in range(3)]
    expected += [(2001 + m, a + 1, response.mount_force[:, m, a]) for m in range(4) for a in range(3)]
    assert len(records) == len(expected)
    for record, (node, direction, values) in zip(records, expected, strict=True):
        assert record["type"] == 58 and record["func_type"] == 4  # FRF per unit torque about x
        assert (record["rsp_node"], record["rsp_dir"], record["ref_node"], record["ref_dir"]) == (
            node,
            direction,
            1,
            4,
        )
        assert record["abscissa_spec_data_type"] == 18 and record["orddenom_spec_data_type"] == 13
        assert record["ordinate_spec_data_type"] == (9 if node > 2000 and node < 3000 else 8)
        # Binary 58: double precision both ways, so 1e-12 holds with room (the values are exact).
        np.testing.assert_allclose(record["x"], response.f_hz, rtol=TOL)
        _close(values, record["data"], f"node {node} dir {direction}")


def test_uff_output_joins_the_all_or_nothing_outputs(tmp_path: Path, examples_dir: Path) -> None:
    example = examples_dir / "park_singh_sec52_rubber.yaml"
    csv = tmp_path / "frf.csv"
    result = invoke("frf", example, "--points", "5", "--csv", csv, "--uff", tmp_path / "missing" / "frf.uff")
    cli_refused_check(result, "--uff", "does not exist")
    assert not csv.exists()
    cli_refused_check(
        invoke("frf", example, "--points", "5", "--uff", example), "one of the command's inputs"
    )


def test_cli_convert_export_and_units(tmp_path: Path, examples_dir: Path) -> None:
    deck = examples_dir / "park_singh_sec52_rubber.bdf"
    out = tmp_path / "rubber.yaml"
    result = invoke("convert", deck, "--units", "mm-t-s", "-o", out)
    assert result.exit_code == 0, result.stderr  # type: ignore[attr-defined]
    converted = mountlab.load(out)
    assert_same_system(read_bdf(deck, units="mm-t-s"), converted)
    exported = tmp_path / "again.bdf"
    result = invoke(
        "export",
        out,
        "--format",
        "nastran",
        "-o",
        exported,
        "--sol",
        "111",
        "--fmin",
        "1",
        "--fmax",
        "50",
        "--points",
        "50",
    )
    assert result.exit_code == 0, result.stderr  # type: ignore[attr-defined]
    assert_same_system(converted, read_bdf(exported, units="mm-t-s"))
    for command in (("validate",), ("modes",), ("static",), ("frf", "--points", "5"), ("coupling",)):
        result = invoke(command[0], deck, *command[1:], "--units", "mm-t-s")
        assert result.exit_code == 0, (command, result.stderr)  # type: ignore[attr-defined]
    cli_refused_check(invoke("modes", deck), "no units of its own", "mm-t-s")
    cli_refused_check(
        invoke("modes", examples_dir / "park_singh_sec52_rubber.yaml", "--units", "SI"),
        "is for Nastran decks",
    )


def test_example_deck_matches_its_yaml(examples_dir: Path) -> None:
    deck = read_bdf(examples_dir / "park_singh_sec52_rubber.bdf", units="mm-t-s")
    yaml = mountlab.load(examples_dir / "park_singh_sec52_rubber.yaml")
    # 1e-9: the deck's cosines have 15-16 digits.
    np.testing.assert_allclose(
        mountlab.modes(deck).natural_frequencies_hz, mountlab.modes(yaml).natural_frequencies_hz, rtol=1e-9
    )


def test_cli_bad_deck_is_one_line_naming_card_and_line(tmp_path: Path, examples_dir: Path) -> None:
    text = (examples_dir / "park_singh_sec52_rubber.bdf").read_text(encoding="utf-8")
    bad = tmp_path / "bad.bdf"
    bad.write_text(
        text.replace(
            "PBUSH         41       K    112.    112.    280.",
            "PBUSH         41       K    112.    112.    280.   1.+6",
        ),
        encoding="utf-8",
    )
    line = 1 + text.splitlines().index("PBUSH         41       K    112.    112.    280.")
    out = tmp_path / "out.yaml"
    cli_refused_check(
        invoke("convert", bad, "--units", "mm-t-s", "-o", out),
        f"bad.bdf:{line}: PBUSH 41: rotational rates (K4)",
        "--ignore-rotational",
    )
    assert not out.exists()
    result = invoke("convert", bad, "--units", "mm-t-s", "-o", out, "--ignore-rotational")
    assert result.exit_code == 0
    assert result.stderr.count("warning: ") == 1 and "dropped rotational rates K4=1e+06" in result.stderr  # type: ignore[attr-defined]
    assert out.exists()
