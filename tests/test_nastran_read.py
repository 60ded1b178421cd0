"""Reading Nastran decks: hand-written decks of the Sec. 5.2 rubber system against its YAML, CONM2 and
CONM1 inertia against hand computations, INCLUDE, the unit systems and the refusals."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.errors import InputError
from mountlab.io.nastran import RotationalRatesWarning, read_bdf

# Sec. 5.2 rubber system (examples/park_singh_sec52_rubber.yaml) by hand in mm-t-s, CG at basic
# (1000, 500, 200) mm: the mount grids are given in CORD2R 7, whose origin is the CG (CP = 7); the mount
# axes are CORD2R 31 (w turned -30 deg about x: B = (0, 0.5, cos 30)) and 32 (+30 deg); small, large
# and free field mixed; the unit torque about x (1000 N mm) is a MOMENT through RLOAD1.
DECK_CORD2R = """\
SOL 111
CEND
TITLE = rubber by CORD2R
SPC = 1
DLOAD = 9
BEGIN BULK
$ body
GRID           1           1000.    500.    200.
CONM2          1       1           .1005
           1650.      0.   2430.      0.      0.   2540.
CORD2R         7       0   1000.    500.    200.   1000.    500.    201.
           1001.    500.    200.
GRID          11       7    318.   -198.    -94.
GRID,12,7,318.,198.,-94.
GRID*                 13               7           -318.           -198.
*                   -94.
GRID          14       7   -318.    198.    -94.
GRID          21       7    318.   -198.    -94.
GRID          22       7    318.    198.    -94.
GRID          23       7   -318.   -198.    -94.
GRID          24       7   -318.    198.    -94.       0  123456
RBE2           1       1  123456      11      12
RBE2           2      12  123456      13      14
SPC1           1  123456      21    THRU      23
SPC1           8  123456      11
CORD2R*               31               0              0.              0.
*                     0.              0.              .5.866025403784439
*                     1.              0.              0.
CORD2R,32,0,0.,0.,0.,0.,-.5,.8660254037844386
,1.,0.,0.
PBUSH         41       K    112.    112.    280.
               B    .012    .012     .03
CBUSH          1      41      11      21                              31
CBUSH          2      41      12      22                              32
CBUSH          3      41      13      23                              31
CBUSH          4      41      14      24                              32
RLOAD1         9       2                       4
MOMENT         2       1       0   1000.      1.      0.      0.
TABLED1        4
              0.      1.    1.+6      1.    ENDT
PARAM       POST      -1
ENDDATA
"""

# The same system in free field with the element axes from X vectors and G0, GA to GB along the mount's
# u (= global x): mount 1 by X = v (the mount's y axis: (0, cos 30, -sin 30)) with the spring at S = 0.5
# between GA and GB 10 mm apart; mount 2 by X with GA-GB 40 mm long and the spring at the OCID = 0 offset
# 18 mm from GA; mount 3 by G0 (a grid at GA + 1000 v); mount 4 with GA fixed and GB on the body (its x
# axis is -u, so its axes are (-u, v, -w): the same stiffness). The CONM2 is on grid 5, 50 mm below the
# CG, with an offset of +50 mm; the unit torque is a DAREA.
DECK_XVECTOR = """\
BEGIN BULK
GRID,5,,0.,0.,-50.
CONM2,1,5,,.1005,0.,0.,50.
,1650.,0.,2430.,0.,0.,2540.
GRID,11,,313.,-198.,-94.
GRID,21,,323.,-198.,-94.
GRID,12,,300.,198.,-94.
GRID,22,,340.,198.,-94.
GRID,13,,-323.,-198.,-94.
GRID,23,,-313.,-198.,-94.
GRID,33,,-323.,668.0254037844386,-594.
GRID,14,,-323.,198.,-94.
GRID,24,,-313.,198.,-94.
RBE2,1,5,123456,11,12,13,14
SPC1,1,123456,21,22,23,24
PBUSH,41,K,112.,112.,280.
,B,.012,.012,.03
CBUSH,1,41,11,21,0.,.8660254037844386,-.5
CBUSH,2,41,12,22,0.,.8660254037844386,.5
,,0,18.,0.,0.
CBUSH,3,41,13,23,33
CBUSH,4,41,24,14,0.,.8660254037844386,.5
RLOAD1,9,3,,,4
DAREA,3,5,4,1000.
TABLED1,4
,0.,1.,1.+6,1.,ENDT
ENDDATA
"""


def _write(tmp_path: Path, text: str, name: str = "deck.bdf") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def reference(examples_dir: Path) -> mountlab.System:
    return mountlab.load(examples_dir / "park_singh_sec52_rubber.yaml")


@pytest.mark.parametrize("deck", [DECK_CORD2R, DECK_XVECTOR], ids=["cord2r", "x-vector"])
def test_hand_written_deck_gives_the_yaml_modes_and_frf(
    tmp_path: Path, deck: str, reference: mountlab.System
) -> None:
    system = read_bdf(_write(tmp_path, deck), units="mm-t-s")
    # 1e-9: the only differences are the 16-digit cosines and the mm/t conversions (~1e-15); 1e-9 is the
    # issue's bound and far above them.
    tol = 1e-9
    expected = mountlab.modes(reference)
    got = mountlab.modes(system)
    np.testing.assert_allclose(got.natural_frequencies_hz, expected.natural_frequencies_hz, rtol=tol)
    np.testing.assert_allclose(got.damping_ratios, expected.damping_ratios, rtol=tol)
    f_hz = np.geomspace(1.0, 80.0, 60)
    a = mountlab.frf(reference, f_hz)
    b = mountlab.frf(system, f_hz)
    scale = np.max(np.abs(a.response))
    assert np.max(np.abs(b.response - a.response)) <= tol * scale
    force_scale = np.max(np.abs(a.mount_force))
    assert np.max(np.abs(b.mount_force - a.mount_force)) <= tol * force_scale
    assert [m.name for m in system.mounts] == ["1", "2", "3", "4"]
    np.testing.assert_allclose(system.excitation.generalized, [0, 0, 0, 1, 0, 0], atol=1e-15)


def test_title_and_spc_set_selection(tmp_path: Path) -> None:
    # SPC = 1 selects set 1; set 8 (which would fix a body grid) is not used. TITLE names the system.
    system = read_bdf(_write(tmp_path, DECK_CORD2R), units="mm-t-s")
    assert system.name == "rubber by CORD2R"
    assert system.dofs == ("x", "y", "z", "rx", "ry", "rz")


def _body_deck(mass_cards: str, extra: str = "") -> str:
    """A body on four grounded CBUSHes (CID 0, 100 N/mm each way) at (±200, ±200, 0) mm, SI-free mm-kg-s."""
    mounts = "".join(
        f"GRID,{10 + i},,{x},{y},0.\nCBUSH,{i},9,{10 + i},,,,,0\n"
        for i, (x, y) in enumerate([(200.0, 200.0), (200.0, -200.0), (-200.0, 200.0), (-200.0, -200.0)], 1)
    )
    return (
        "BEGIN BULK\n"
        + mass_cards
        + mounts
        + "RBE2,1,1,123456,11,12,13,14"
        + extra
        + "\nPBUSH,9,K,1.+5,1.+5,1.+5\nENDDATA\n"
    )


def test_conm2_products_of_inertia_offset_and_cid(tmp_path: Path) -> None:
    # CORD2R 5 is basic turned 90 deg about z: x' = y, y' = -x, z' = z (A = 0, B = (0,0,1), C = (0,1,0)).
    # CONM2 on grid 1 at (10, 20, 30) mm, CID 5, offset X = (1, 2, 3) mm, 2 kg (mm-kg-s), I11 = 1000,
    # I21 = 100, I22 = 2000, I31 = 50, I32 = 20, I33 = 3000 kg mm^2.
    # By hand: CG = (10, 20, 30) + 1 x' + 2 y' + 3 z' = (8, 21, 33) mm.
    # Local tensor (CONM2 Remark 6: off-diagonals enter with a minus sign):
    #   J' = [[1000, -100, -50], [-100, 2000, -20], [-50, -20, 3000]].
    # Basic x = -y', y = x', z = z': J_xx = J'_y'y' = 2000, J_yy = J'_x'x' = 1000, J_zz = 3000,
    # J_xy = -J'_y'x' = 100, J_xz = -J'_y'z' = 20, J_yz = J'_x'z' = -50  [kg mm^2 = 1e-6 kg m^2].
    cards = (
        "GRID,1,,10.,20.,30.\nCORD2R,5,,0.,0.,0.,0.,0.,1.\n,0.,1.,0.\n"
        "CONM2,1,1,5,2.,1.,2.,3.\n,1000.,100.,2000.,50.,20.,3000.\n"
    )
    system = read_bdf(_write(tmp_path, _body_deck(cards)), units="mm-kg-s")
    expected = 1e-6 * np.array([[2000.0, 100.0, 20.0], [100.0, 1000.0, -50.0], [20.0, -50.0, 3000.0]])
    # 1e-15 relative: one rotation by exact 0/1 entries and a unit scale.
    np.testing.assert_allclose(system.body.inertia, expected, rtol=1e-15, atol=1e-21)
    assert system.body.mass == pytest.approx(2.0, rel=1e-15)
    # Mount 1 sits at (200, 200, 0) mm; relative to the CG (8, 21, 33) mm.
    np.testing.assert_allclose(system.mounts[0].position, 1e-3 * np.array([192.0, 179.0, -33.0]), rtol=1e-14)


def test_several_conm2_are_combined_by_the_parallel_axis_theorem(tmp_path: Path) -> None:
    # 1 kg with inertia diag(1, 1, 1) kg m^2 at grid 1 (origin) and a 1 kg point mass at grid 2,
    # (100, 200, 0) mm, joined by the RBE2 (SI deck, lengths in m). By hand: CG = (0.05, 0.1, 0) m;
    # each mass is d = ±(0.05, 0.1, 0) from it, |d|^2 = 0.0125, so the two add
    # 2 (|d|^2 I - d d^T) = [[0.02, -0.01, 0], [-0.01, 0.005, 0], [0, 0, 0.025]] to diag(1, 1, 1).
    cards = "GRID,1,,0.,0.,0.\nCONM2,1,1,,1.\n,1.,0.,1.,0.,0.,1.\nGRID,2,,.1,.2,0.\nCONM2,2,2,,1.\n"
    deck = _body_deck(cards, ",2").replace("200.", ".2").replace("1.+5", "1.+8")
    system = read_bdf(_write(tmp_path, deck), units="SI")
    expected = np.array([[1.02, -0.01, 0.0], [-0.01, 1.005, 0.0], [0.0, 0.0, 1.025]])
    np.testing.assert_allclose(system.body.inertia, expected, rtol=1e-14, atol=1e-16)
    assert system.body.mass == 2.0
    np.testing.assert_allclose(system.mounts[0].position, [0.2 - 0.05, 0.2 - 0.1, 0.0], rtol=1e-14)


def test_conm1_rigid_body_mass_matrix(tmp_path: Path) -> None:
    # A CONM1 holding a 2 kg mass whose CG is d = (0.1, 0, 0) m from grid 1, with J_G = diag(1, 2, 3):
    # M = [[m I, -m [d]x], [m [d]x, J_G - m [d]x^2]] with [d]x = [[0, 0, 0], [0, 0, -0.1], [0, 0.1, 0]];
    # -m [d]x^2 = m (|d|^2 I - d d^T) = diag(0, 0.02, 0.02). Lower triangle M11 ... M66 by rows.
    m = np.zeros((6, 6))
    m[:3, :3] = 2 * np.eye(3)
    cross = np.array([[0, 0, 0], [0, 0, -0.1], [0, 0.1, 0]])
    m[:3, 3:] = -2 * cross
    m[3:, :3] = 2 * cross
    m[3:, 3:] = np.diag([1.0, 2.02, 3.02])
    lower = [m[i, j] for i in range(6) for j in range(i + 1)]
    texts = [f"{v:.6f}" for v in lower]
    fields = ["1", "1", "", *texts]
    lines = ["CONM1," + ",".join(fields[:8])]
    rest = fields[8:]
    lines += ["," + ",".join(rest[k : k + 8]) for k in range(0, len(rest), 8)]
    cards = "GRID,1,,0.,0.,0.\n" + "\n".join(lines) + "\n"
    deck = _body_deck(cards).replace("200.", ".2").replace("1.+5", "1.+8")
    system = read_bdf(_write(tmp_path, deck), units="SI")
    assert system.body.mass == 2.0
    np.testing.assert_allclose(system.body.inertia, np.diag([1.0, 2.0, 3.0]), rtol=1e-14, atol=1e-15)
    np.testing.assert_allclose(system.mounts[0].position, [0.1, 0.2, 0.0], rtol=1e-14)


def test_include_and_unit_systems(tmp_path: Path, reference: mountlab.System) -> None:
    head, _, tail = DECK_CORD2R.partition("PBUSH ")
    (tmp_path / "props.bdf").write_text("PBUSH " + tail.split("CBUSH", 1)[0], encoding="utf-8")
    rest = "CBUSH" + tail.split("CBUSH", 1)[1]
    deck = _write(tmp_path, head + "INCLUDE 'props.bdf'\n" + rest)
    system = read_bdf(deck, units="mm-t-s")
    assert str((tmp_path / "props.bdf").resolve()) in system.input_files
    np.testing.assert_allclose(
        mountlab.modes(system).natural_frequencies_hz,
        mountlab.modes(reference).natural_frequencies_hz,
        rtol=1e-9,
    )
    # The same numbers read as mm-kg-ms: masses and inertias 1e-3 of mm-t-s, stiffness (kN/mm instead of
    # N/mm) 1e3, so every undamped frequency sqrt(k/m) scales by sqrt(1e6) = 1e3.
    fast = read_bdf(deck, units="mm-kg-ms")
    np.testing.assert_allclose(
        mountlab.real_modes(fast).natural_frequencies_hz,
        1e3 * mountlab.real_modes(system).natural_frequencies_hz,
        rtol=1e-12,
    )


def test_rotational_rates_refused_or_dropped_with_a_warning(tmp_path: Path) -> None:
    deck = _write(
        tmp_path,
        _body_deck("GRID,1,,0.,0.,0.\nCONM2,1,1,,1.\n,1.,0.,1.,0.,0.,1.\n").replace(
            "PBUSH,9,K,1.+5,1.+5,1.+5", "PBUSH,9,K,1.+5,1.+5,1.+5,4.+9,0.,0."
        ),
    )
    with pytest.raises(InputError, match=r"deck.bdf:\d+: PBUSH 9: rotational rates \(K4\)"):
        read_bdf(deck, units="mm-kg-s")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        system = read_bdf(deck, units="mm-kg-s", ignore_rotational=True)
    (warning,) = [w for w in caught if issubclass(w.category, RotationalRatesWarning)]
    # K4 = 4e9 kg mm^2/s^2 per rad over K1 = 1e5 kg/s^2: the lever sqrt(4e9 / 1e5) = 200 mm.
    assert "K4=4e+09" in str(warning.message) and "rate 100000 times (200 mm)^2" in str(warning.message)
    assert system.mounts[0].elements[0].reference_stiffness() == pytest.approx(1e5)


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        (
            ("PBUSH,9,K,1.+5", "CELAS2,7,1.,1,1\nPBUSH,9,K,1.+5"),
            "CELAS2 7: cannot be represented: a scalar spring",
        ),
        (("PBUSH,9,K,1.+5,", "PBUSH,9,K,100000,"), "PBUSH 9 K1: '100000' is not a real number"),
        (("CBUSH,1,9,11,,,,,0", "CBUSH,1,9,11,99,,,,0"), "CBUSH 1 GB: grid 99 is not defined"),
        (("RBE2,1,1,123456,11,12,13,14", "RBE2,1,1,123456,11,12,13"), "CBUSH 4: joins grids 14 and (blank)"),
        (("RBE2,1,1,123456,11,12,13,14", "RBE2,1,1,123,11,12,13,14"), "RBE2 1: CM = '123'"),
        (("CBUSH,1,9,11,,,,,0", "CBUSH,1,9,11"), "CBUSH 1 CID: GA and GB coincide"),
        (("CBUSH,2,9,12,,,,,0", "CBUSH,2,9,12,,,,,3"), "CBUSH 2 CID: coordinate system 3 is not defined"),
        (
            ("ENDDATA", "CQUAD4,5,1,1,11,12,13\nENDDATA"),
            "CQUAD4 5: cannot be represented: part of a flexible",
        ),
        (("ENDDATA", "CORD2C,5,,0.,0.,0.,0.,0.,1.\n,1.,0.,0.\nENDDATA"), "CORD2C 5: cannot be represented"),
    ],
    ids=lambda v: v if isinstance(v, str) else v[1][:20],
)
def test_bad_decks_name_the_card_and_line(tmp_path: Path, change: tuple[str, str], needle: str) -> None:
    base = _body_deck("GRID,1,,0.,0.,0.\nCONM2,1,1,,1.\n,1.,0.,1.,0.,0.,1.\n")
    assert change[0] in base
    deck = _write(tmp_path, base.replace(change[0], change[1], 1))
    with pytest.raises(InputError) as info:
        read_bdf(deck, units="mm-kg-s")
    assert needle in str(info.value)
    assert str(info.value).startswith(f"{deck}:"), str(info.value)


def test_two_rigid_sets_are_refused(tmp_path: Path) -> None:
    base = _body_deck(
        "GRID,1,,0.,0.,0.\nCONM2,1,1,,1.\n,1.,0.,1.,0.,0.,1.\nGRID,2,,5.,0.,0.\nCONM2,2,2,,1.\n"
    )
    with pytest.raises(InputError, match=r"CONM2 2: the masses lie on 2 separate rigid sets.*no CBUSH joins"):
        read_bdf(_write(tmp_path, base), units="mm-kg-s")


def test_units_are_required_and_listed(tmp_path: Path) -> None:
    deck = _write(tmp_path, DECK_CORD2R)
    with pytest.raises(InputError, match=r"has no units of its own.*SI, mm-t-s, mm-kg-ms"):
        read_bdf(deck, units=None)
    with pytest.raises(InputError, match="'furlong' is not a known unit system; give one of SI, mm-t-s"):
        read_bdf(deck, units="furlong")


def test_include_outside_the_folder_is_refused(tmp_path: Path) -> None:
    inner = tmp_path / "deck"
    inner.mkdir()
    (tmp_path / "outside.bdf").write_text("PARAM,POST,-1\n", encoding="utf-8")
    deck = _write(inner, "BEGIN BULK\nINCLUDE '../outside.bdf'\nENDDATA\n")
    with pytest.raises(InputError, match=r"deck.bdf:2: INCLUDE: '../outside.bdf' is outside"):
        read_bdf(deck, units="SI")


def test_pbusht_tables_by_hand(tmp_path: Path) -> None:
    # Direction 1: TKID 101 (k at 1, 10, 100 Hz: 100, 120, 200 N/mm) and TBID 102 (b at 1 and 100 Hz:
    # 0.2 and 0.1 N s/mm). mountlab's table takes the union of the points, 1, 10, 100 Hz, with Nastran's
    # linear interpolation for b at 10 Hz: 0.2 + (10 - 1)/(100 - 1) (0.1 - 0.2) = 0.19090909... N s/mm.
    # Direction 3: TGEID 103 (GE 0.1 at 5 Hz, 0.3 at 50 Hz) with the PBUSH K3 = 300 N/mm: c = GE k / ω.
    tables = (
        "PBUSHT,9,K,101\n,B,102\n,GE,,,103\n"
        "TABLED1,101\n,1.,100.,10.,120.,100.,200.,ENDT\n"
        "TABLED1,102\n,1.,.2,100.,.1,ENDT\n"
        "TABLED1,103\n,5.,.1,50.,.3,ENDT\n"
    )
    deck = _body_deck(
        "GRID,1,,0.,0.,0.\nCONM2,1,1,,.001\n,1000.,0.,1000.,0.,0.,1000.\n", "\n" + tables.rstrip()
    )
    deck = deck.replace("PBUSH,9,K,1.+5,1.+5,1.+5", "PBUSH,9,K,100.,100.,300.")
    system = read_bdf(_write(tmp_path, deck), units="mm-t-s")
    u, v, w = system.mounts[0].elements
    assert isinstance(u, mountlab.Table) and isinstance(w, mountlab.Table)
    assert isinstance(v, mountlab.KelvinVoigt) and v.k == pytest.approx(1e5)
    np.testing.assert_allclose(u.f_hz, [1.0, 10.0, 100.0])
    np.testing.assert_allclose(u.k, [1e5, 1.2e5, 2e5], rtol=1e-15)
    np.testing.assert_allclose(u.c, [200.0, 200.0 - 100.0 * 9.0 / 99.0, 100.0], rtol=1e-14)
    np.testing.assert_allclose(w.f_hz, [5.0, 50.0])
    np.testing.assert_allclose(
        w.c, [0.1 * 3e5 / (2 * np.pi * 5.0), 0.3 * 3e5 / (2 * np.pi * 50.0)], rtol=1e-14
    )


def test_x_vector_in_the_displacement_system_of_ga(tmp_path: Path, reference: mountlab.System) -> None:
    # Mount 1's GA gets CD = CORD2R 8, basic turned 90 deg about x (x' = x, y' = z, z' = -y: A = 0,
    # B = (0, -1, 0), C = (1, 0, 0)); its X vector (0, cos 30, -sin 30) in basic is (0, -sin 30, -cos 30)
    # in CD 8 (v_y' = v . z = -0.5, v_z' = v . (-y) = -cos 30).
    deck = DECK_XVECTOR.replace(
        "GRID,11,,313.,-198.,-94.", "GRID,11,,313.,-198.,-94.,8\nCORD2R,8,,0.,0.,0.,0.,-1.,0.\n,1.,0.,0."
    )
    deck = deck.replace(
        "CBUSH,1,41,11,21,0.,.8660254037844386,-.5", "CBUSH,1,41,11,21,0.,-.5,-.8660254037844386"
    )
    system = read_bdf(_write(tmp_path, deck), units="mm-t-s")
    # 1e-15: one exact rotation of 16-digit numbers.
    np.testing.assert_allclose(system.mounts[0].rotation, reference.mounts[0].rotation, atol=1e-15)
