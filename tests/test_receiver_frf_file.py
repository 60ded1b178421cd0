"""Measured receivers in the system file: ``bodies:`` entries with ``frf:`` (CSV or UFF 58), the unit
conversion to receptance, and one InputError naming file, line and field for every bad input."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.errors import InputError, MethodError
from mountlab.model.measured_receiver import MeasuredReceiver

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "measured" / "vehicle_frf.yaml"

# Two nodes a, b (mounts) and a target node s. Pairs: a.x/a.x, a.y/a.y, ... the 6 x 6 attachment
# block's upper triangle and s.z per force at each attachment dof.
DOFS = [f"{n}.{a}" for n in "ab" for a in "xyz"]
PAIRS = [(DOFS[i], DOFS[j]) for i in range(6) for j in range(i, 6)] + [("s.z", d) for d in DOFS]
F_HZ = np.array([5.0, 10.0, 20.0, 40.0])

SYSTEM = """\
name: test measured receiver
bodies:
  - {name: pt, mass: 100 kg, inertia: {xx: 3 kg*m^2, yy: 4 kg*m^2, zz: 5 kg*m^2}, cg: [10 mm, 0 mm, 0 mm]}
  - name: car
    frf:
      file: FILE
      nodes: {a: [210 mm, 100 mm, -100 mm], b: [-190 mm, -100 mm, -100 mm], s: [-900 mm, 0 mm, 300 mm]}
EXTRA
mounts:
  - {name: m1, connects: [pt, car.a], position: [210 mm, 100 mm, -100 mm], u: {k: 200 N/mm}, v: {k: 200 N/mm}, w: {k: 300 N/mm, c: 100 N*s/m}}
  - {name: m2, connects: [pt, car.b], position: [-190 mm, -100 mm, -100 mm], u: {k: 200 N/mm}, v: {k: 200 N/mm}, w: {k: 300 N/mm, c: 100 N*s/m}}
  - {name: m3, position: [10 mm, 200 mm, 100 mm], u: {k: 200 N/mm}, v: {k: 200 N/mm}, w: {k: 300 N/mm}}
excitation: {force: [0 N, 0 N, 1 N]}
targets: {sz: car.s.z}
"""


def _values(i: int, j: int) -> np.ndarray:
    """A smooth complex receptance of pair (i, j) [m/N], symmetric in (i, j): made up."""
    s = min(i, j) + 1.0
    t = max(i, j) + 1.0
    return (1e-6 / (s + t)) * (1.0 + 0.1j * s) / (1.0 + (F_HZ / (15.0 * t)) ** 2)


def _csv(unit: str = "m/N", factor: object = None, pairs: list[tuple[str, str]] | None = None) -> str:
    pairs = PAIRS if pairs is None else pairs
    header = ["frequency [Hz]"] + [f"{r}/{c}.{p} [{unit}]" for r, c in pairs for p in ("re", "im")]
    rows = []
    for k, f in enumerate(F_HZ):
        row = [repr(float(f))]
        for r, c in pairs:
            h = _values(_index(r), _index(c))[k]
            value = h * (factor(f) if callable(factor) else 1.0)
            row += [repr(float(value.real)), repr(float(value.imag))]
        rows.append(",".join(row))
    return ",".join(header) + "\n" + "\n".join(rows) + "\n"


def _index(dof: str) -> int:
    return DOFS.index(dof) if dof in DOFS else 6 + "xyz".index(dof[-1])


def _write(tmp_path: Path, data: str, name: str = "car.csv", extra: str = "") -> Path:
    (tmp_path / name).write_text(data)
    path = tmp_path / "sys.yaml"
    path.write_text(SYSTEM.replace("FILE", name).replace("EXTRA", extra))
    return path


def test_csv_receptances_are_read_into_si_in_the_first_body_frame(tmp_path: Path) -> None:
    system = mountlab.load(_write(tmp_path, _csv()))
    (receiver,) = system.measured_receivers
    assert isinstance(receiver, MeasuredReceiver)
    # Positions move with the origin to the first body's CG (10 mm along x).
    np.testing.assert_allclose(receiver.node_positions[0], [0.2, 0.1, -0.1], atol=1e-15)
    np.testing.assert_array_equal(receiver.f_hz, F_HZ)
    np.testing.assert_allclose(receiver.pair("a.y", "b.z"), _values(1, 5), rtol=1e-15)
    np.testing.assert_allclose(receiver.pair("b.z", "a.y"), _values(1, 5), rtol=1e-15)  # by reciprocity
    assert str((tmp_path / "car.csv").resolve()) in system.input_files


@pytest.mark.parametrize(
    ("unit", "factor"),
    [
        # H = A / (−ω²): the file holds A = −ω² H.
        ("m/s^2/N", lambda f: -((2 * math.pi * f) ** 2)),
        ("(m/s^2)/N", lambda f: -((2 * math.pi * f) ** 2)),
        # H = V / (jω).
        ("m/s/N", lambda f: 1j * 2 * math.pi * f),
        ("mm/N", lambda f: 1e3),
    ],
)
def test_accelerance_mobility_and_scaled_receptance_convert(
    tmp_path: Path, unit: str, factor: object
) -> None:
    receiver = mountlab.load(_write(tmp_path, _csv(unit, factor))).measured_receivers[0]
    # Tolerance: one multiplication and one division by the same factor, rounding only.
    np.testing.assert_allclose(receiver.pair("s.z", "a.x"), _values(_index("s.z"), 0), rtol=1e-14)


def test_frf_of_a_measured_receiver_is_method_one_by_fbs(tmp_path: Path) -> None:
    system = mountlab.load(_write(tmp_path, _csv()))
    result = mountlab.frf(system, [5.0, 7.5, 40.0])
    assert result.method == "direct"
    assert result.mount_force.shape == (3, 3, 3)  # 3 frequencies, 3 mounts (one to the ground)
    # frf's targets are the coupled FBS solution's, the paths' total (same computation, to rounding).
    total = mountlab.paths(system, [5.0, 7.5, 40.0]).total
    np.testing.assert_allclose(result.target_responses, total, rtol=1e-15, atol=0)
    assert result.target_names == ("sz",)
    with pytest.raises(MethodError, match="measured FRFs couples by frequency-based substructuring"):
        mountlab.frf(system, [5.0], "mechanical")
    with pytest.raises(MethodError, match="Method I only"):
        mountlab.modes(system)


BAD_CSV = [
    (
        lambda: _csv().replace("a.x/a.x.im [m/N]", "a.x/a.x.im [m/s^2/N]"),
        r"car\.csv:1: a\.x/a\.x: a\.x/a\.x\.re and \.im have different units",
    ),
    (
        lambda: _csv().replace("a.x/a.x.im", "a.x/a.x.xx"),
        r"car\.csv:1: a\.x/a\.x\.xx .*is not RESPONSE/REFERENCE",
    ),
    (lambda: _csv().replace("a.x/a.x.re", "q.x/a.x.re"), r"'q\.x' is no node dof; write NODE\.AXIS"),
    (lambda: _csv().replace(" [m/N]", ""), r"a\.x/a\.x has no unit; write it in the header"),
    (lambda: _csv(unit="N/m"), r"unit 'N/m' is no receptance"),
    (
        lambda: _csv().replace("\n10.0,", "\n3.0,"),
        r"car\.csv:3: frequency \[Hz\]: frequency 3 Hz: the measured frequencies must rise",
    ),
    (lambda: _csv().replace("frequency [Hz],", "f [rad],"), r"car\.csv:1: f \[rad\]: unit 'rad'"),
    (
        lambda: _csv().rsplit("\n", 2)[0] + "\n" + "40.0,nan" + ",0" * (2 * len(PAIRS) - 1) + "\n",
        r"car\.csv:5: .*'nan' is not finite",
    ),
    (lambda: _csv(unit="km/N", factor=lambda f: 1e10), r"\|H\| = .* m/N at 5 Hz is more than 1000 m/N"),
]


@pytest.mark.parametrize(("data", "message"), BAD_CSV, ids=range(len(BAD_CSV)))
def test_bad_csv_is_one_input_error_naming_file_line_and_field(
    tmp_path: Path, data: object, message: str
) -> None:
    with pytest.raises(InputError, match=message):
        mountlab.load(_write(tmp_path, data()))  # type: ignore[operator]


def test_missing_pairs_and_reciprocity_name_the_frf_file(tmp_path: Path) -> None:
    short = [p for p in PAIRS if p not in (("a.x", "b.y"), ("s.z", "b.x"))]
    system = mountlab.load(_write(tmp_path, _csv(pairs=short)))
    with pytest.raises(
        InputError, match=r"car\.csv: receiver 'car' lacks 2 FRF pair\(s\).*a\.x/b\.y, s\.z/b\.x"
    ):
        mountlab.paths(system, F_HZ)
    both = [*PAIRS, ("b.y", "a.x")]
    data = _csv(pairs=both)
    lines = data.splitlines()
    scaled = [lines[0]] + [
        ",".join([*row.split(",")[:-2], *(repr(1.3 * float(v)) for v in row.split(",")[-2:])])
        for row in lines[1:]
    ]
    with pytest.raises(InputError, match=r"not reciprocal within 2 %.*a\.x/b\.y 23\.1 %"):
        mountlab.paths(
            mountlab.load(_write(tmp_path, "\n".join(scaled) + "\n", extra="      reciprocity: 2 %")), F_HZ
        )


def _uff_records(sign: int = 1) -> list[dict[str, object]]:
    import pyuff

    ids = {"a": 101, "b": 102, "s": 301}
    records: list[dict[str, object]] = [
        pyuff.prepare_164(
            units_code=1,
            units_description="SI",
            temp_mode=1,
            length=1.0,
            force=1.0,
            temp=1.0,
            temp_offset=273.15,
        )
    ]
    for r, c in PAIRS:
        h = _values(_index(r), _index(c))
        accelerance = -((2 * np.pi * F_HZ) ** 2) * h
        records.append(
            pyuff.prepare_58(
                binary=1,
                id1=f"{r}/{c}",
                func_type=4,
                rsp_node=ids[r[0]],
                rsp_dir=sign * (1 + "xyz".index(r[-1])),
                ref_node=ids[c[0]],
                ref_dir=1 + "xyz".index(c[-1]),
                abscissa_spacing=0,
                abscissa_spec_data_type=18,
                ordinate_spec_data_type=12,
                orddenom_spec_data_type=13,
                data=(sign * accelerance).astype(complex),
                x=F_HZ,
            )
        )
    records.append(
        pyuff.prepare_58(
            binary=1,
            func_type=4,
            rsp_node=999,
            rsp_dir=1,
            ref_node=101,
            ref_dir=1,
            abscissa_spacing=0,
            abscissa_spec_data_type=18,
            ordinate_spec_data_type=12,
            orddenom_spec_data_type=13,
            data=np.ones(4, dtype=complex),
            x=F_HZ,
        )
    )
    return records


@pytest.mark.parametrize("sign", [1, -1])
def test_uff_accelerances_with_node_numbers_read_as_the_csv(tmp_path: Path, sign: int) -> None:
    import warnings

    pyuff = pytest.importorskip("pyuff")
    path = tmp_path / "car.uff"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResourceWarning)
        pyuff.UFF(str(path)).write_sets(_uff_records(sign), mode="overwrite")
    system_file = tmp_path / "sys.yaml"
    system_file.write_text(
        SYSTEM.replace("FILE", "car.uff").replace("EXTRA", "      uff_nodes: {a: 101, b: 102, s: 301}")
    )
    receiver = mountlab.load(system_file).measured_receivers[0]
    # A response direction −z is the data's −1 times +z, and the data were written times the same sign:
    # both signs read the same receptance. Node 999 is not named: skipped. Tolerance: binary doubles.
    np.testing.assert_allclose(receiver.pair("s.z", "b.y"), _values(_index("s.z"), 4), rtol=1e-13)
    np.testing.assert_allclose(receiver.pair("a.z", "a.x"), _values(0, 2), rtol=1e-13)
    system_file.write_text(SYSTEM.replace("FILE", "car.uff").replace("EXTRA", ""))
    with pytest.raises(InputError, match="a UFF file needs 'uff_nodes'"):
        mountlab.load(system_file)


def test_the_example_loads_and_its_paths_sum_to_the_total() -> None:
    system = mountlab.load(EXAMPLE)
    result = mountlab.paths(system, system.measured_receivers[0].f_hz)
    scale = np.maximum(np.abs(result.total), np.abs(result.contributions).max(axis=2))
    # Tolerance 1e-12 (the issue's), relative to the largest term at each frequency.
    assert np.max(np.abs(result.path_sum() - result.total) / scale) < 1e-12
