"""Input-handling defects the last review left, each refused with one ``error:`` line naming the file,
the line and the field (exit 2, no traceback), or read right.

1. the mode CSV of a modal receiver: a repeated mode row and an all-zero shape;
2. a '_' inside a number (Python's float(), int(), pydantic and YAML 1.1 read '1_0' as 10): CSV cells of
   every reader, quantity strings, YAML numbers, number fields, CLI number lists;
3. static / impulse on a base-excited file: the refusal names the file and ``excitation.base``;
4. a top-level ``dofs: [list]`` in a file with several bodies (it restricted the first body alone);
5. a mount between two receiver nodes that do not coincide.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

import mountlab
from conftest import cli_refused_check
from mountlab.cli import app
from mountlab.errors import InputError

runner = CliRunner()

HEADER = "frequency [Hz],damping [1],a.x [kg^-0.5],a.y [kg^-0.5],a.z [kg^-0.5],b.x [kg^-0.5],b.y [kg^-0.5],b.z [kg^-0.5]"
ROW_30 = "30,0.02,0.1,0,0.2,0,0.1,0.3"
ROW_55 = "55,0.03,0,0.2,0.1,0.1,0,-0.2"
ROW_80 = "80,0.01,0.05,0.02,0.1,-0.1,0.2,0.1"

SYSTEM = """\
name: test receiver
bodies:
  - {{name: pt, mass: 100 kg, inertia: {{xx: 3 kg*m^2, yy: 4 kg*m^2, zz: 5 kg*m^2}}, cg: [10 mm, 0 mm, 0 mm]}}
  - name: car
    modal:
      file: modes.csv
      nodes: {{a: [210 mm, 100 mm, -100 mm], b: {b}}}
mounts:
  - {{name: m1, connects: {m1}, position: [210 mm, 100 mm, -100 mm], u: {{k: 200 N/mm}}, v: {{k: 200 N/mm}}, w: {{k: 300 N/mm}}}}
  - {{name: m2, connects: [pt, car.b], position: {b}, u: {{k: 200 N/mm}}, v: {{k: 200 N/mm}}, w: {{k: 300 N/mm}}}}
  - {{name: m3, position: [10 mm, 200 mm, 100 mm], u: {{k: 200 N/mm}}, v: {{k: 200 N/mm}}, w: {{k: 300 N/mm}}}}
  - {{name: m4, position: [10 mm, -200 mm, 100 mm], u: {{k: 200 N/mm}}, v: {{k: 200 N/mm}}, w: {{k: 300 N/mm}}}}
excitation: {{force: [0 N, 0 N, 1 N]}}
"""
B_APART = "[-190 mm, -100 mm, -100 mm]"


def _receiver(
    tmp_path: Path, rows: list[str], *, m1: str = "[pt, car.a]", b: str = B_APART, header: str = HEADER
) -> Path:
    (tmp_path / "modes.csv").write_text(header + "\n" + "\n".join(rows) + "\n")
    path = tmp_path / "sys.yaml"
    path.write_text(SYSTEM.format(m1=m1, b=b))
    return path


def _validate(path: Path, *extra: str) -> object:
    return runner.invoke(app, ["validate", str(path), *extra])


def _history(tmp_path: Path, examples_dir: Path, kind: str, text: str) -> object:
    """``transient`` with a load history (kind "load") or a base history ("base") of CSV ``text``."""
    example, option = (
        ("park_singh_sec52_hydraulic.yaml", "--input")
        if kind == "load"
        else ("engine_shake.yaml", "--base-input")
    )
    shutil.copy(examples_dir / example, tmp_path / "s.yaml")
    (tmp_path / f"{kind}.csv").write_text(text)
    return runner.invoke(app, ["transient", str(tmp_path / "s.yaml"), option, str(tmp_path / f"{kind}.csv")])


# --- 1. the mode CSV -------------------------------------------------------------------------------


def test_the_small_receiver_reads(tmp_path: Path) -> None:
    result = _validate(_receiver(tmp_path, [ROW_30, ROW_55, ROW_80]))
    assert result.exit_code == 0, result.output


def test_repeated_mode_row_is_refused(tmp_path: Path) -> None:
    # Line 1 is the header, so the rows are lines 2, 3, 4, 5: line 5 repeats line 2.
    result = _validate(_receiver(tmp_path, [ROW_30, ROW_55, ROW_80, ROW_30]))
    cli_refused_check(result, "modes.csv:5: frequency:", "repeats the mode of line 2", "remove one")


def test_repeated_mode_row_with_flipped_sign_is_refused(tmp_path: Path) -> None:
    # -phi is the same mode as phi (a shape's sign is arbitrary).
    flipped = "30,0.02,-0.1,0,-0.2,0,-0.1,-0.3"
    result = _validate(_receiver(tmp_path, [ROW_30, ROW_55, flipped]))
    cli_refused_check(result, "modes.csv:4: frequency:", "repeats the mode of line 2")


def test_double_mode_with_other_shape_is_accepted(tmp_path: Path) -> None:
    # Two modes at one frequency with different shapes (a symmetric structure's pair) are two modes.
    other = "30,0.02,0,0.1,0,0.2,0,0.1"
    system = mountlab.load(_receiver(tmp_path, [ROW_30, other, ROW_80]))
    assert system.receivers[0].natural_frequencies.size == 3


def test_all_zero_mode_shape_is_refused(tmp_path: Path) -> None:
    zero = "55,0.03,0,0,0,0,0,0"
    result = _validate(_receiver(tmp_path, [ROW_30, zero, ROW_80]))
    cli_refused_check(result, "modes.csv:3: a.x..b.z:", "zero shape at every node", "remove the row")


# --- 2. '_' inside a number ------------------------------------------------------------------------


def test_underscore_in_a_mode_csv_cell_is_refused(tmp_path: Path) -> None:
    # Before: '5_5' was read as 55 Hz.
    result = _validate(_receiver(tmp_path, [ROW_30, "5_5" + ROW_55[2:], ROW_80]))
    cli_refused_check(result, "modes.csv:3: frequency:", "'5_5' has a '_' inside the number", "'55'")


def test_underscore_in_a_load_history_is_refused(tmp_path: Path, examples_dir: Path) -> None:
    result = _history(tmp_path, examples_dir, "load", "t [s],tx [N*m]\n0,0\n0.01,1_0\n0.02,0\n")
    cli_refused_check(result, "load.csv:3: tx:", "'1_0' has a '_' inside the number", "'10'")


def test_underscore_in_a_base_history_is_refused(tmp_path: Path, examples_dir: Path) -> None:
    result = _history(tmp_path, examples_dir, "base", "t [s],az [m/s^2]\n0,0\n0.0_1,1\n0.02,0\n")
    cli_refused_check(result, "base.csv:3: t:", "'0.0_1' has a '_' inside the number", "'0.01'")


def test_underscore_in_a_measured_table_is_refused(tmp_path: Path, examples_dir: Path) -> None:
    shutil.copy(examples_dir / "park_singh_sec52_measured.yaml", tmp_path / "s.yaml")
    lines = (examples_dir / "measured_hydromount.csv").read_text().splitlines()
    f, k, c = lines[2].split(",")
    lines[2] = f"{f},{k[:2]}_{k[2:]},{c}"
    (tmp_path / "measured_hydromount.csv").write_text("\n".join(lines) + "\n")
    cli_refused_check(
        _validate(tmp_path / "s.yaml"), "measured_hydromount.csv:3: k:", "'_' inside the number"
    )


def test_underscore_in_a_measured_receiver_frf_is_refused(tmp_path: Path, examples_dir: Path) -> None:
    shutil.copy(examples_dir / "measured" / "vehicle_frf.yaml", tmp_path / "s.yaml")
    lines = (examples_dir / "measured" / "vehicle_frf.csv").read_text().splitlines()
    row = next(i for i, line in enumerate(lines) if line.startswith("3.0000000e+00"))
    lines[row] = "3.0_000000e+00" + lines[row][len("3.0000000e+00") :]
    (tmp_path / "vehicle_frf.csv").write_text("\n".join(lines) + "\n")
    result = _validate(tmp_path / "s.yaml")
    cli_refused_check(result, f"vehicle_frf.csv:{row + 1}: frequency [Hz]:", "'_' inside the number")


def _rubber(tmp_path: Path, examples_dir: Path, old: str, new: str, prefix: str = "") -> Path:
    text = (examples_dir / "park_singh_sec52_rubber.yaml").read_text()
    assert old in text
    path = tmp_path / "s.yaml"
    path.write_text(prefix + text.replace(old, new, 1))
    return path


@pytest.mark.parametrize(
    ("old", "new", "prefix", "where", "fix"),
    [
        # a quantity: pint and the fast path read '1_12 N/mm' as '1' then a unit '_12 N/mm' (a confusing
        # "second number" message); now the '_' is named
        ("k: 112 N/mm", "k: 1_12 N/mm", "", "s.yaml:11: mounts[0].u.k:", "'112 N/mm'"),
        # a bare YAML number in a units: SI file: YAML 1.1 read 1_00.5 as 100.5
        ("mass: 100.5 kg", "mass: 1_00.5", "units: SI\n", "s.yaml:4: body.mass:", "100.5"),
        # the same as a quoted string: Python's float() read '1_00.5' as 100.5
        ("mass: 100.5 kg", 'mass: "1_00.5"', "units: SI\n", "s.yaml:4: body.mass:", "'100.5'"),
    ],
)
def test_underscore_in_a_system_file_number_is_refused(
    tmp_path: Path, examples_dir: Path, old: str, new: str, prefix: str, where: str, fix: str
) -> None:
    result = _validate(_rubber(tmp_path, examples_dir, old, new, prefix))
    cli_refused_check(result, where, "has a '_' inside the number", fix)


def test_unquoted_name_with_underscore_digits_says_to_quote_it(tmp_path: Path, examples_dir: Path) -> None:
    # YAML 1.1 read the name 1_2 as the integer 12; now it is refused with the fix, and quoted it reads.
    result = _validate(_rubber(tmp_path, examples_dir, 'name: "1"', "name: 1_2"))
    cli_refused_check(result, "s.yaml:8: mounts[0].name:", "quote the text if it is a name")
    system = mountlab.load(_rubber(tmp_path, examples_dir, 'name: "1"', 'name: "1_2"'))
    assert system.mounts[0].name == "1_2"


def test_underscore_in_a_quoted_count_is_refused(examples_dir: Path) -> None:
    # A number field (an int) of a study file: pydantic read the string "1_0" as 10 levels.
    from mountlab.io.study_file import loads_study

    text = """
system: park_singh_sec52_hydraulic.yaml
sampler: {kind: grid, levels: "1_0"}
parameters:
  - {field: "mounts[0].w", kind: scale, distribution: uniform, low: 0.8, high: 1.2}
outputs: [modes]
"""
    with pytest.raises(
        InputError, match=r"study\.yaml:3: sampler\.levels: '1_0' has a '_' inside the number"
    ):
        loads_study(text, file="study.yaml", folder=examples_dir)


def test_underscore_in_cli_number_lists_is_refused(examples_dir: Path) -> None:
    system = str(examples_dir / "vehicle_receiver.yaml")
    result = runner.invoke(
        app, ["paths", system, "--fmin", "5", "--fmax", "50", "--points", "20", "--band", "1_0-40"]
    )
    cli_refused_check(result, "--band '1_0-40'", "LOW-HIGH")
    result = runner.invoke(
        app, ["paths", system, "--fmin", "5", "--fmax", "50", "--points", "20", "--scale", "1.w=1_0"]
    )
    cli_refused_check(result, "--scale '1.w=1_0'", "'1_0' has a '_' inside the number")
    result = runner.invoke(
        app, ["frf", str(examples_dir / "park_singh_sec52_rubber.yaml"), "--point", "p=1_0 mm,0,0"]
    )
    cli_refused_check(result, "--point p: x = '1_0 mm'", "'_' inside the number", "'10 mm'")


# --- 3. base excitation in static and impulse -----------------------------------------------------


@pytest.mark.parametrize("command", ["static", "impulse"])
def test_base_refusal_names_the_file_and_field(command: str, tmp_path: Path, examples_dir: Path) -> None:
    shutil.copy(examples_dir / "engine_shake.yaml", tmp_path / "shake.yaml")
    result = runner.invoke(app, [command, str(tmp_path / "shake.yaml")])
    cli_refused_check(result, "shake.yaml: excitation.base:", "takes loads (torque, force)", "use frf")


# --- 4. dofs: [list] with several bodies ----------------------------------------------------------


@pytest.mark.parametrize("example", ["transverse_pendulum.yaml", "transverse_pendulum_cases.yaml"])
def test_dofs_list_with_several_bodies_is_refused(example: str, tmp_path: Path, examples_dir: Path) -> None:
    text = (examples_dir / example).read_text()
    assert "\ndofs:" not in text
    (tmp_path / "s.yaml").write_text(text.rstrip("\n") + "\ndofs: [y, z, rx]\n")
    line = text.rstrip("\n").count("\n") + 2
    result = _validate(tmp_path / "s.yaml")
    cli_refused_check(
        result, f"s.yaml:{line}: dofs:", "give the kept dofs of each body", "'dofs: {powertrain: [y, z, rx]"
    )


def test_dofs_per_body_still_restricts_every_body_named(tmp_path: Path, examples_dir: Path) -> None:
    text = (examples_dir / "transverse_pendulum.yaml").read_text()
    (tmp_path / "s.yaml").write_text(
        text.rstrip("\n") + "\ndofs: {powertrain: [y, z, rx], subframe: [y, z, rx]}\n"
    )
    system = mountlab.load(tmp_path / "s.yaml")
    assert system.dofs == ("y", "z", "rx")
    assert system.bodies[1].dofs == ("y", "z", "rx")


@pytest.mark.parametrize(
    "example", ["park_singh_sec52_rubber.yaml", "engine_shake.yaml", "vehicle_receiver.yaml"]
)
def test_dofs_list_of_one_body_still_reads(example: str, tmp_path: Path, examples_dir: Path) -> None:
    # One rigid body (engine_shake is base-excited, vehicle_receiver adds a modal receiver, no body).
    for name in ("vehicle_modes.csv",):
        shutil.copy(examples_dir / name, tmp_path / name)
    text = (examples_dir / example).read_text()
    (tmp_path / "s.yaml").write_text(text.rstrip("\n") + "\ndofs: [y, z, rx]\n")
    assert mountlab.load(tmp_path / "s.yaml").dofs == ("y", "z", "rx")


# --- 5. a mount between two receiver nodes --------------------------------------------------------


def test_mount_between_two_apart_receiver_nodes_is_one_clear_line(tmp_path: Path) -> None:
    result = _validate(_receiver(tmp_path, [ROW_30, ROW_55, ROW_80], m1="[car.a, car.b]"))
    cli_refused_check(
        result,
        "sys.yaml:9: mounts[0].connects:",
        "connects two receiver nodes, car.a (210 mm, 100 mm, -100 mm) and car.b (-190 mm, -100 mm, -100 mm)",
        "'connects: [pt, car.b]'",
    )
    assert "from its receiver node" not in result.stderr  # the old message about the position


def test_mount_between_two_coincident_receiver_nodes_reads(tmp_path: Path) -> None:
    # Nodes a and b at one point: a mount there sits at both, which the model supports.
    path = _receiver(tmp_path, [ROW_30, ROW_55, ROW_80], m1="[car.a, car.b]", b="[210 mm, 100 mm, -100 mm]")
    system = mountlab.load(path)
    assert [s.kind for s in system.mount_sides(system.mounts[0])] == ["receiver", "receiver"]


# --- adversarial pass over the CSV readers --------------------------------------------------------
# Checked and already right (no change): an empty file, a header only, NaN/inf cells, a BOM, CRLF line
# ends, a duplicate column and non-increasing time or frequency in load and base histories, the measured
# table of a fit and the receiver FRF CSV (each one error line naming the file, line and column).


def test_trailing_comma_in_a_mode_csv_reads_as_without(tmp_path: Path) -> None:
    # Spreadsheets write a trailing comma; read_columns (tables, histories) accepted it, the mode file
    # refused the header's empty cell as "column '' names no node".
    plain = mountlab.load(_receiver(tmp_path, [ROW_30, ROW_55, ROW_80])).receivers[0]
    header_too = mountlab.load(
        _receiver(tmp_path, [r + "," for r in (ROW_30, ROW_55, ROW_80)], header=HEADER + ",")
    )
    rows_only = mountlab.load(_receiver(tmp_path, [r + ",," for r in (ROW_30, ROW_55, ROW_80)]))
    for system in (header_too, rows_only):
        receiver = system.receivers[0]
        assert (receiver.natural_frequencies == plain.natural_frequencies).all()
        assert (receiver.shapes == plain.shapes).all()


def test_trailing_comma_in_a_receiver_frf_csv_reads_as_without(tmp_path: Path, examples_dir: Path) -> None:
    shutil.copy(examples_dir / "measured" / "vehicle_frf.yaml", tmp_path / "s.yaml")
    lines = (examples_dir / "measured" / "vehicle_frf.csv").read_text().splitlines()
    (tmp_path / "vehicle_frf.csv").write_text(
        "\n".join(line if line.startswith("#") else line + "," for line in lines)
    )
    with_comma = mountlab.load(tmp_path / "s.yaml").measured_receivers[0]
    plain = mountlab.load(examples_dir / "measured" / "vehicle_frf.yaml").measured_receivers[0]
    assert (with_comma.f_hz == plain.f_hz).all()


def test_duplicate_mode_column_says_keep_one(tmp_path: Path) -> None:
    result = _validate(
        _receiver(tmp_path, [r + ",0" for r in (ROW_30, ROW_55)], header=HEADER + ",a.x [kg^-0.5]")
    )
    cli_refused_check(result, "modes.csv:1: a.x:", "appears twice (columns 3 and 9); keep one")


def test_nan_in_a_load_history_is_not_called_beyond_a_bound(tmp_path: Path, examples_dir: Path) -> None:
    result = _history(tmp_path, examples_dir, "load", "t [s],tx [N*m]\n0,0\n0.01,nan\n0.02,0\n")
    cli_refused_check(result, "load.csv:3: tx:", "tx is nan, not a finite number; write a finite number")
    assert "beyond the bound" not in result.stderr


def test_empty_cell_in_a_base_history_is_called_empty(tmp_path: Path, examples_dir: Path) -> None:
    result = _history(tmp_path, examples_dir, "base", "t [s],az [m/s^2]\n0,0\n0.01, \n0.02,0\n")
    cli_refused_check(result, "base.csv:3: az:", "the cell is empty; write a plain number")


def test_unit_that_is_no_unit_has_the_right_article(tmp_path: Path, examples_dir: Path) -> None:
    result = _history(tmp_path, examples_dir, "base", "t,az\ns,[m/s^2]\n0,0\n0.01,1\n")
    cli_refused_check(result, "base.csv:1: az:", "as an acceleration")


@pytest.mark.parametrize("args", [["--fmin", "1_0"], ["--fmin=1_0"], ["--points", "1_0"], ["--level", "2_0"]])
def test_underscore_in_a_number_option_is_a_usage_error(args: list[str], examples_dir: Path) -> None:
    # typer read '--fmin 1_0' as 10 Hz and '--points 1_0' as 10 points; now it is the usage error that any
    # malformed option value gets (exit 2, no traceback), naming the option.
    system = str(examples_dir / "park_singh_sec52_rubber.yaml")
    result = runner.invoke(app, ["frf", system, "--fmin", "1", "--fmax", "20", "--points", "3", *args])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    text = " ".join(result.output.replace("│", " ").split())
    assert f"Invalid value for '{args[0].split('=')[0]}'" in text, text
    assert "has a '_' inside the number" in text, text


GOOD_TOML = (Path(__file__).parent / "fixtures" / "bad" / "limit_toml_validation.toml").read_text()
GOOD_TOML = 'units = "SI"\n' + GOOD_TOML.split("\n", 1)[1].replace('"112 mm"', '"112 N/mm"')


def test_the_toml_file_reads(tmp_path: Path) -> None:
    (tmp_path / "s.toml").write_text(GOOD_TOML)
    assert mountlab.load(tmp_path / "s.toml").mounts[0].elements[0].k == pytest.approx(112e3, rel=1e-12)


@pytest.mark.parametrize(
    ("old", "new", "where"),
    [
        # TOML reads 1_12000 as 112000 (its digit grouping); refused as in YAML and CSV
        ('k = "112 N/mm"', "k = 1_12000", "s.toml:13: mounts[0].u.k:"),
        ('k = "112 N/mm"', "k = 1_12e3", "s.toml:13: mounts[0].u.k:"),
        # an array over several lines: the line of the value
        ('name = "1"', 'name = "1"\nposition_extra = [\n  1,\n  2_0]', "s.toml:13:"),
    ],
)
def test_underscore_in_a_toml_number_is_refused(tmp_path: Path, old: str, new: str, where: str) -> None:
    assert old in GOOD_TOML
    (tmp_path / "s.toml").write_text(GOOD_TOML.replace(old, new, 1))
    cli_refused_check(_validate(tmp_path / "s.toml"), where, "has a '_' inside the number")


def test_toml_keys_and_strings_with_underscore_digits_are_not_numbers(tmp_path: Path) -> None:
    # Bare keys, quoted strings, comments and multi-line strings may hold '1_0': no number is read there.
    text = GOOD_TOML.replace('name = "1"', 'name = "1_0" # 2_0', 1).replace(
        'name = "bad limit_toml_validation"', "name = '''\nx = 1_0\n'''", 1
    )
    (tmp_path / "s.toml").write_text(text)
    system = mountlab.load(tmp_path / "s.toml")
    assert system.mounts[0].name == "1_0"


def _uff58(path: Path) -> list[str]:
    """An ASCII UFF 58 of a dynamic stiffness at 1, 2, 5, 10, ... Hz (test_measured_io's dataset)."""
    pyuff = pytest.importorskip("pyuff")
    from test_measured_io import K, uff_set

    uff = pyuff.UFF(str(path))
    uff.write_sets(uff_set(pyuff, K, 13, 8, "mount_1"), mode="add")  # a '_' in a text record is text
    return path.read_text().splitlines()


def test_underscore_in_a_uff_number_is_refused(tmp_path: Path) -> None:
    from mountlab.io.measured import read_measured

    lines = _uff58(tmp_path / "good.uff")
    assert read_measured(tmp_path / "good.uff").f_hz[3] == pytest.approx(10.0, rel=1e-12)  # F[3] = 10 Hz
    row = next(i for i, line in enumerate(lines) if line.startswith("  1.00000e+01"))
    lines[row] = lines[row].replace("1.00000e+01", "1.0_000e+01", 1)  # pyuff's float() read 10 Hz
    (tmp_path / "bad.uff").write_text("\n".join(lines) + "\n")
    with pytest.raises(
        InputError, match=rf"bad\.uff:{row + 1}: dataset 58 data: .* has a '_' inside a number"
    ):
        read_measured(tmp_path / "bad.uff")
