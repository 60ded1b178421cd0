"""Readers of measured dynamic stiffness: CSV layouts, units, Excel sheets, UFF dataset 58, and their errors."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

from mountlab.errors import InputError
from mountlab.io.measured import MeasuredData, read_measured
from mountlab.model import Hydraulic

MOUNT = Hydraulic(k_r=512.95e3, c_r=198.0, m_M=62.8, c_M=2666.0, k_M=436.95e3)
F = np.array([1.0, 2.0, 5.0, 10.0, 13.0, 20.0, 50.0])
K = MOUNT.dynamic_stiffness(2 * np.pi * F)
ROOT = Path(__file__).resolve().parents[1]


def write(tmp_path: Path, text: str, name: str = "m.csv") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def table(header: str, rows: list[list[str]], sep: str = ",", unit_row: str | None = None) -> str:
    lines = [header] + ([unit_row] if unit_row else []) + [sep.join(r) for r in rows]
    return "\n".join(lines) + "\n"


def kc_rows(decimal: str = ".") -> list[list[str]]:
    rows = [
        [f"{f:.10g}", f"{k / 1e3:.10g}", f"{c:.10g}"]
        for f, k, c in zip(F, K.real, K.imag / (2 * np.pi * F), strict=True)
    ]
    return [[cell.replace(".", decimal) for cell in row] for row in rows]


# Values written with 10 significant digits.
RTOL = 1e-9


def test_k_and_c_with_units_in_brackets(tmp_path: Path) -> None:
    data = read_measured(write(tmp_path, table("f [Hz],k [N/mm],c [N*s/m]", kc_rows())))
    assert data.f_hz == pytest.approx(F)
    assert data.K == pytest.approx(K, rel=RTOL)
    assert data.fields == ("k", "c") and data.lines == tuple(range(2, 2 + F.size))
    assert data.c == pytest.approx(K.imag / (2 * np.pi * F), rel=RTOL)


def test_unit_row(tmp_path: Path) -> None:
    text = table("frequency,stiffness,damping", kc_rows(), unit_row="Hz,N/mm,N*s/m")
    assert read_measured(write(tmp_path, text)).K == pytest.approx(K, rel=RTOL)


def test_semicolon_and_decimal_comma_detected(tmp_path: Path) -> None:
    text = table("f [Hz];k [N/mm];c [N*s/m]", kc_rows(","), sep=";")
    assert read_measured(write(tmp_path, text)).K == pytest.approx(K, rel=RTOL)


def test_tab_separator_detected_and_explicit_options(tmp_path: Path) -> None:
    path = write(tmp_path, table("f [Hz]\tk [N/mm]\tc [N*s/m]", kc_rows(","), sep="\t"))
    assert read_measured(path).K == pytest.approx(K, rel=RTOL)
    assert read_measured(path, sep="\t", decimal=",").K == pytest.approx(K, rel=RTOL)
    with pytest.raises(InputError, match="not a finite number"):
        read_measured(path, decimal=".")  # told wrong: '1,5' is not a number with a decimal point


def test_magnitude_and_loss_angle_in_degrees_and_radians(tmp_path: Path) -> None:
    rows = [
        [f"{f:.10g}", f"{abs(k) / 1e3:.10g}", f"{np.degrees(np.angle(k)):.10g}"]
        for f, k in zip(F, K, strict=True)
    ]
    data = read_measured(write(tmp_path, table("f [Hz],|K| [N/mm],loss angle [deg]", rows)))
    assert data.K == pytest.approx(K, rel=RTOL) and data.fields == ("mag", "loss_angle")
    rows = [[f"{f:.10g}", f"{abs(k):.10g}", f"{np.angle(k):.10g}"] for f, k in zip(F, K, strict=True)]
    data = read_measured(write(tmp_path, table("f,abs_K [N/m],phase [rad]", rows)))
    assert data.K == pytest.approx(K, rel=RTOL)


def test_loss_angle_without_unit_that_looks_like_degrees_is_refused(tmp_path: Path) -> None:
    rows = [
        [f"{f:.10g}", f"{abs(k):.10g}", f"{np.degrees(np.angle(k)):.10g}"] for f, k in zip(F, K, strict=True)
    ]
    with pytest.raises(InputError, match=r"m\.csv:\d+: loss_angle: .*looks like degrees"):
        read_measured(write(tmp_path, "# units: SI\n" + table("f,mag,loss_angle", rows)))


def test_real_and_imaginary_parts_and_loss_factor(tmp_path: Path) -> None:
    rows = [[f"{f:.10g}", f"{k.real:.10g}", f"{k.imag:.10g}"] for f, k in zip(F, K, strict=True)]
    data = read_measured(write(tmp_path, table("f [Hz],Re K [N/m],Im K [N/m]", rows)))
    assert data.K == pytest.approx(K, rel=RTOL) and data.fields == ("re", "im")
    rows = [[f"{f:.10g}", f"{k.real:.10g}", f"{k.imag / k.real:.10g}"] for f, k in zip(F, K, strict=True)]
    data = read_measured(write(tmp_path, table("f [Hz],k [N/m],eta", rows)))
    assert data.K == pytest.approx(K, rel=RTOL) and data.fields == ("k", "loss_factor")


def test_frequency_in_rad_per_second(tmp_path: Path) -> None:
    rows = [[f"{2 * np.pi * f:.12g}", r[1], r[2]] for f, r in zip(F, kc_rows(), strict=True)]
    data = read_measured(write(tmp_path, table("f [rad/s],k [N/mm],c [N*s/m]", rows)))
    assert data.f_hz == pytest.approx(F, rel=1e-10)


def test_metadata_comments_and_custom_column_names(tmp_path: Path) -> None:
    text = "# supplier: ACME hydromount, batch 7\n# preload: 1.5 kN\n# amplitude = 0.1 mm\n" + table(
        "Frequenz [Hz],Steifigkeit [N/mm],Daempfung [N*s/m],|K| [N/mm]", [[*r, "1"] for r in kc_rows()]
    )
    data = read_measured(
        write(tmp_path, text), columns={"f": "Frequenz", "k": "Steifigkeit", "c": "Daempfung"}
    )
    assert data.preload == pytest.approx(1500.0) and data.amplitude == pytest.approx(1e-4)
    assert "supplier: ACME hydromount, batch 7" in data.notes
    assert data.K == pytest.approx(K, rel=RTOL)
    with pytest.raises(InputError, match="unknown column role"):
        read_measured(write(tmp_path, text), columns={"freq": "Frequenz"})


def test_several_pairs_use_the_first_and_say_so(tmp_path: Path) -> None:
    rows = [[*r, "1", "2"] for r in kc_rows()]
    data = read_measured(
        write(tmp_path, table("f [Hz],k [N/mm],c [N*s/m],mag [N/mm],loss_angle [deg]", rows))
    )
    assert data.fields == ("k", "c")
    assert any("not used" in n for n in data.notes)


def test_foundation_table_format_and_the_example_file() -> None:
    data = read_measured(ROOT / "examples" / "measured_hydromount.csv")
    assert data.f_hz.size == 300 and data.fields == ("k", "c")
    assert data.f_hz[0] == pytest.approx(0.5) and data.f_hz[-1] == pytest.approx(100.0)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("", r"m\.csv: the file holds no table"),
        ("f [Hz],k [N/mm]\n1,2\n", r"m\.csv:1: the header has no complete pair .*found 'k'"),
        ("k,c\n1,2\n", r"m\.csv: no header row with a frequency column"),
        ("f [Hz],k [N/mm],c [N*s/m]\n1,2,3\n2,x,3\n", r"m\.csv:3: k: 'x' is not a finite number"),
        ("f [Hz],k [N/mm],c [N*s/m]\n1,2,3\n2,,3\n", r"m\.csv:3: k: an empty cell is not a finite number"),
        ("f [Hz],k [N/mm],c [N*s/m]\n1,2,3\n2,nan,3\n", r"m\.csv:3: k: 'nan' is not a finite number"),
        ("f [Hz],k [furlong],c [N*s/m]\n1,2,3\n", r"m\.csv:1: k: unit 'furlong'"),
        ("f [Hz],k [kg],c [N*s/m]\n1,2,3\n", r"m\.csv:1: k: unit 'kg'"),
        ("f [Hz],k [N/mm],c [N*s/m]\n0,2,3\n", r"m\.csv:2: f: frequency 0 Hz must be positive"),
        ("f,k,k,c\n1,2,3,4\n", r"m\.csv:1: k: column 'k' appears twice"),
        ("f [Hz],k [N/mm],c [N*s/m]\nHz,N/mm,N*s/m\n", r"m\.csv:1: the table has a header but no data rows"),
        ("# preload: heavy\nf,k,c\n1,2,3\n", r"m\.csv:1: preload: .*(force|number)"),
    ],
)
def test_csv_errors_name_file_line_and_column(tmp_path: Path, text: str, match: str) -> None:
    with pytest.raises(InputError, match=match):
        read_measured(write(tmp_path, text))


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="no such file"):
        read_measured(tmp_path / "absent.csv")


def test_measured_data_from_arrays() -> None:
    data = MeasuredData.from_kc(F, K.real, K.imag / (2 * np.pi * F))
    assert data.K == pytest.approx(K) and data.location(3).prefix() == "arrays: point 3"
    assert data.loss_angle_rad == pytest.approx(np.angle(K))
    with pytest.raises(ValueError, match="same length"):
        MeasuredData(F, K[:-1])


# ---------------------------------------------------------------- Excel


def test_excel_sheet_by_name_with_metadata_rows(tmp_path: Path) -> None:
    openpyxl = pytest.importorskip("openpyxl")
    book = openpyxl.Workbook()
    book.active.title = "notes"
    book.active.append(["not this sheet"])
    ws = book.create_sheet("2 kN")
    ws.append(["Hydromount rig test (synthetic)"])
    ws.append(["preload", "2 kN"])
    ws.append(["f", "k", "c"])
    ws.append(["Hz", "N/mm", "N*s/m"])
    for f, k, c in zip(F, K.real / 1e3, K.imag / (2 * np.pi * F), strict=True):
        ws.append([float(f), float(k), float(c)])
    ws.append([60.0, "n/a", 1.0])
    path = tmp_path / "rig.xlsx"
    book.save(path)
    with pytest.raises(InputError, match=r"rig\.xlsx\[2 kN\]:12: k: 'n/a' is not a finite number"):
        read_measured(path, sheet="2 kN")
    ws.delete_rows(12)
    book.save(path)
    data = read_measured(path, sheet="2 kN")
    assert data.K == pytest.approx(K, rel=1e-12) and data.preload == pytest.approx(2000.0)
    assert data.lines == tuple(range(5, 5 + F.size))
    assert "Hydromount rig test (synthetic)" in data.notes
    with pytest.raises(InputError, match=r"no sheet 'x'; the workbook has 'notes', '2 kN'"):
        read_measured(path, sheet="x")


def test_excel_without_openpyxl_says_what_to_install(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "openpyxl", None)
    (tmp_path / "x.xlsx").write_bytes(b"PK")
    with pytest.raises(InputError, match=r"needs openpyxl.*pip install 'mountlab\[io\]'"):
        read_measured(tmp_path / "x.xlsx")


# ---------------------------------------------------------------- UFF dataset 58


def uff_set(pyuff: object, y: np.ndarray, numer: int, denom: int, name: str) -> dict:
    return pyuff.prepare_58(  # type: ignore[attr-defined, no-any-return]
        binary=0,
        id1=name,
        func_type=4,
        rsp_node=1,
        rsp_dir=3,
        ref_node=1,
        ref_dir=3,
        ord_data_type=6,
        data=y,
        x=F,
        abscissa_spec_data_type=18,
        ordinate_spec_data_type=numer,
        orddenom_spec_data_type=denom,
        abscissa_spacing=0,
    )


def test_uff58_stiffness_and_inverted_receptance(tmp_path: Path) -> None:
    pyuff = pytest.importorskip("pyuff")
    path = tmp_path / "mount.uff"
    uff = pyuff.UFF(str(path))
    uff.write_sets(uff_set(pyuff, K, 13, 8, "dynamic stiffness"), mode="add")
    data = read_measured(path)
    # ASCII UFF58 in double precision keeps about 12 digits.
    assert data.f_hz == pytest.approx(F) and data.K == pytest.approx(K, rel=1e-9)
    uff.write_sets(uff_set(pyuff, 1.0 / K, 8, 13, "receptance"), mode="add")
    with pytest.raises(
        InputError, match=r"2 datasets 58 .*'dynamic stiffness'.*'receptance'.*dataset=<index>"
    ):
        read_measured(path)
    data = read_measured(path, dataset=1)
    assert data.K == pytest.approx(K, rel=1e-9) and any("receptance inverted" in n for n in data.notes)
    with pytest.raises(InputError, match="dataset 5 does not exist"):
        read_measured(path, dataset=5)


def test_uff58_of_a_time_signal_is_refused(tmp_path: Path) -> None:
    pyuff = pytest.importorskip("pyuff")
    path = tmp_path / "t.uff"
    s = uff_set(pyuff, K, 13, 8, "time")
    s["abscissa_spec_data_type"] = 17
    pyuff.UFF(str(path)).write_sets(s, mode="add")
    with pytest.raises(InputError, match=r"t\.uff: dataset 58 #0: the abscissa .* not frequency"):
        read_measured(path)


def test_uff_without_pyuff_says_what_to_install(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "pyuff", None)
    (tmp_path / "x.uff").write_bytes(b"    -1\n")
    with pytest.raises(InputError, match=r"needs pyuff.*pip install 'mountlab\[io\]'"):
        read_measured(tmp_path / "x.uff")
