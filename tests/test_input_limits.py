"""Limits on input (issue 9): physical ranges of values, and resource limits of the file layer.

The magnitude_* fixtures are good_minimal.yaml with one value far outside its physical range (a unit
slip); the limit_* fixtures attack the parser (aliases, nesting, digits, powers of powers). Expected
lines were read off the fixtures by hand.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

import mountlab
from _bad_fixtures import check_bad_fixture, error_line, fixture_tests
from mountlab.cli import app
from mountlab.errors import InputError
from mountlab.io._files import DATA_FILE_LIMIT, SYSTEM_FILE_LIMIT
from mountlab.io._locate import Locator
from mountlab.io._yaml import parse_document, plain
from mountlab.io.load_csv import read_load_history
from mountlab.io.measured import read_measured
from mountlab.model import limits

GOOD = Path(__file__).parent / "fixtures" / "good_minimal.yaml"

# (fixture, file the error is reported against, line, field, regex the message must match)
MAGNITUDE_BAD = [
    ("magnitude_position_far.yaml", "magnitude_position_far.yaml", 16, "mounts[1].position[0]", r"1000 m"),
    (
        "magnitude_position_tiny.yaml",
        "magnitude_position_tiny.yaml",
        10,
        "mounts[0].position[2]",
        r"less than 1e-09",
    ),
    ("magnitude_mass_tiny.yaml", "magnitude_mass_tiny.yaml", 4, "body.mass", r"less than 1e-06 kg"),
    ("magnitude_mass_huge.yaml", "magnitude_mass_huge.yaml", 4, "body.mass", r"more than 1e\+09 kg"),
    ("magnitude_inertia_huge.yaml", "magnitude_inertia_huge.yaml", 5, "body.inertia.zz", r"more than 1e\+15"),
    ("magnitude_inertia_tiny.yaml", "magnitude_inertia_tiny.yaml", 5, "body.inertia.xx", r"less than 1e-12"),
    ("magnitude_damping_huge.yaml", "magnitude_damping_huge.yaml", 26, "mounts[2].w.c", r"damping .*1e\+09"),
    (
        "magnitude_stiffness_huge.yaml",
        "magnitude_stiffness_huge.yaml",
        31,
        "mounts[3].v.k",
        r"stiffness .*1e\+12",
    ),
    ("magnitude_torque_huge.yaml", "magnitude_torque_huge.yaml", 7, "excitation.torque[0]", r"torque"),
    ("magnitude_cg_far.yaml", "magnitude_cg_far.yaml", 5, "body.cg[1]", r"5000 m"),
    (
        "magnitude_hydraulic_mass.yaml",
        "magnitude_hydraulic_mass.yaml",
        14,
        "mounts[0].w.hydraulic.m_M",
        r"mass",
    ),
    (
        "magnitude_tf_static_huge.yaml",
        "magnitude_tf_static_huge.yaml",
        20,
        "mounts[1].w.tf.num",
        r"static stiffness",
    ),
    ("magnitude_maxwell_k0.yaml", "magnitude_maxwell_k0.yaml", 26, "mounts[2].w.maxwell.k0", r"stiffness"),
    ("magnitude_table_csv_huge.yaml", "magnitude_huge.csv", 3, "c", r"1e\+20 N\*s/m"),
]

test_every_magnitude_fixture_is_in_the_table, test_bad_magnitude_fixture = fixture_tests(
    "magnitude_", MAGNITUDE_BAD
)


def test_limits_keep_the_state_matrix_representable() -> None:
    # Entries of the Method II/III state matrix are up to k/m and c/m; with the bounds they stay below 1e18,
    # so that their squares (1e36) are far from overflow (1.8e308).
    assert limits.MAX_STIFFNESS / limits.MIN_MASS <= 1e18
    assert limits.MAX_DAMPING / limits.MIN_MASS <= 1e18
    assert limits.MIN_INERTIA == pytest.approx(limits.MIN_MASS * 1e-3**2)
    assert limits.MAX_INERTIA == pytest.approx(limits.MAX_MASS * limits.MAX_POSITION**2)


def test_values_just_inside_the_ranges_load() -> None:
    text = GOOD.read_text(encoding="utf-8")
    system = mountlab.loads(text.replace("[318 mm, -198 mm", "[1e-9 m, -198 mm", 1))
    assert system.mounts[0].position[0] == pytest.approx(1e-9)
    with pytest.raises(InputError, match=r"mounts\[0\]\.position\[2\]: coordinate -1001 m"):
        mountlab.loads(text.replace("-94 mm]", "-1001 m]", 1))


# ---------------------------------------------------------------- resource limits of the file layer

LIMIT_BAD = [
    ("limit_billion_laughs.yaml", "limit_billion_laughs.yaml", 4, None, r"aliases expand to more than 10000"),
    ("limit_deep_nesting.yaml", "limit_deep_nesting.yaml", 3, None, r"deeper than 100 levels"),
    ("limit_very_deep_nesting.yaml", "limit_very_deep_nesting.yaml", None, None, r"deeper than 100 levels"),
    ("limit_recursive_alias.yaml", "limit_recursive_alias.yaml", 3, None, r"deeper than 100|alias"),
    ("limit_long_number.yaml", "limit_long_number.yaml", 4, "body.mass", r"more than 100 digits"),
    ("limit_long_bare_int.yaml", "limit_long_bare_int.yaml", 5, "body.inertia.xy", r"more than 100 digits"),
    ("limit_power_of_power.yaml", "limit_power_of_power.yaml", 12, "mounts[0].u.k", r"cannot read"),
    ("limit_unit_power_huge.yaml", "limit_unit_power_huge.yaml", 19, "mounts[1].v.k", r"power 999"),
    ("limit_unit_power_chain.yaml", "limit_unit_power_chain.yaml", 26, "mounts[2].w.k", r"power of a power"),
    ("limit_python_tag.yaml", "limit_python_tag.yaml", 4, "body.mass", r"tag .* not supported"),
    ("limit_merge_key.yaml", "limit_merge_key.yaml", 12, "mounts[0].u", r"merge keys"),
    ("limit_non_utf8.yaml", "limit_non_utf8.yaml", 7, None, r"not UTF-8 text \(column 15\)"),
    ("limit_toml_syntax.toml", "limit_toml_syntax.toml", 6, None, r"not valid TOML"),
    (
        "limit_toml_validation.toml",
        "limit_toml_validation.toml",
        30,
        "mounts[2].v.k",
        r"dimension \[length\]",
    ),
    ("limit_toml_unknown_key.toml", "limit_toml_unknown_key.toml", 4, "body.mas", r"did you mean 'mass'"),
    (
        "limit_table_outside.yaml",
        "limit_table_outside.yaml",
        14,
        "mounts[0].w.table.file",
        r"outside .*allow",
    ),
    ("limit_table_is_directory.yaml", "limit_dir.csv", None, None, r"is a directory"),
    ("limit_fit_no_units.yaml", "limit_fit_no_units.csv", 1, "k", r"no unit"),
    ("limit_long_key.yaml", "limit_long_key.yaml", 5, None, r"not valid YAML"),
    ("limit_long_cell.yaml", "limit_long_cell.csv", 3, "k", r"'(9x){10,20}.*\.\.\. is not a number"),
]

test_every_limit_fixture_is_in_the_table, test_bad_limit_fixture = fixture_tests("limit_", LIMIT_BAD)


def test_fit_errors_name_the_location_once() -> None:
    what = check_bad_fixture("limit_fit_no_units.yaml", "limit_fit_no_units.csv", 1, "k", r"no unit")
    assert what.count("mounts[0].w") == 1 and "limit_fit_no_units.csv" not in what


def _validate(path: Path) -> tuple[int, str]:
    result = CliRunner().invoke(app, ["validate", str(path)])
    return result.exit_code, result.output


def test_device_fifo_and_oversized_files_are_refused_before_reading(tmp_path: Path) -> None:
    code, output = _validate(Path("/dev/zero"))
    assert code == 2 and "not a regular file" in error_line(output)
    fifo = tmp_path / "pipe.yaml"
    os.mkfifo(fifo)
    code, output = _validate(fifo)  # would block forever if opened
    assert code == 2 and "not a regular file" in error_line(output)
    big = tmp_path / "big.yaml"
    with big.open("wb") as handle:
        handle.truncate(SYSTEM_FILE_LIMIT + 1)  # sparse: costs no disk
    code, output = _validate(big)
    assert code == 2 and "more than the limit of 20 MB" in error_line(output)
    data = tmp_path / "big.csv"
    with data.open("wb") as handle:
        handle.truncate(DATA_FILE_LIMIT + 1)
    with pytest.raises(InputError, match="200 MB"):
        read_measured(data)
    with pytest.raises(InputError, match="not a regular file"):
        read_load_history(Path("/dev/zero"))


def test_data_files_outside_the_folder_need_allow_outside(tmp_path: Path) -> None:
    (tmp_path / "data").mkdir()
    (tmp_path / "sys").mkdir()
    table = tmp_path / "data" / "t.csv"
    table.write_text("f [Hz],k [N/mm],c [N*s/m]\n1,280,30\n10,290,30\n100,300,30\n", encoding="utf-8")
    text = GOOD.read_text(encoding="utf-8").replace(
        "w: {k: 280 N/mm, c: 30 N*s/m}", "w: {table: {file: ../data/t.csv, extrapolate: hold}}", 1
    )
    path = tmp_path / "sys" / "s.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(InputError, match=r"s\.yaml:15: mounts\[0\]\.w\.table\.file: .*outside"):
        mountlab.load(path)
    system = mountlab.load(path, allow_outside=True)
    assert system.input_files == (str(path.resolve()), str(table.resolve()))
    inside = tmp_path / "sys" / "t.csv"
    inside.write_bytes(table.read_bytes())
    path.write_text(text.replace("../data/t.csv", "t.csv"), encoding="utf-8")
    assert mountlab.load(path).input_files == (str(path.resolve()), str(inside.resolve()))
    with pytest.raises(InputError, match="outside"):
        mountlab.loads(text, base_dir=tmp_path / "sys")
    assert mountlab.load(GOOD).input_files == (str(GOOD.resolve()),)


def test_yaml_values_and_lines_survive_the_safe_composer() -> None:
    text = "a: 1\nb: [1.5, x, true, null, 0x1F, .inf, '3']\nc: &A {d: 2}\ne: *A\n"
    document = parse_document(text, "yaml", "t.yaml")
    assert plain(document) == {
        "a": 1,
        "b": [1.5, "x", True, None, 31, float("inf"), "3"],
        "c": {"d": 2},
        "e": {"d": 2},
    }
    assert Locator(document, "t.yaml").locate(("b", 4)).line == 2
    assert Locator(document, "t.yaml").locate(("e", "d")).line == 3  # an alias: where the anchor stands
    with pytest.raises(InputError, match=r"t\.yaml:4: c\.d: duplicate key 'd'"):
        parse_document("a: 1\nc:\n  d: 1\n  d: 2\n", "yaml", "t.yaml")


# ---------------------------------------------------------------- YAML speed


def _many_mounts(n: int) -> str:
    """good_minimal.yaml with its first mount repeated n times under new names (about 200 bytes each)."""
    good = GOOD.read_text(encoding="utf-8")
    head, mounts = good.split("mounts:\n")
    block = mounts.split('  - name: "2"')[0]
    return head + "mounts:\n" + "".join(block.replace('name: "1"', f'name: "m{i}"') for i in range(n))


def test_a_1_mb_yaml_file_parses_quickly() -> None:
    import time

    text = _many_mounts(5100)
    assert len(text) > 1_000_000
    start = time.perf_counter()
    document = parse_document(text, "yaml", "big.yaml")
    elapsed = time.perf_counter() - start
    assert len(document["mounts"]) == 5100
    assert (
        Locator(document, "big.yaml").locate(("mounts", 5099, "w", "k")).line == 15 + 5099 * 6
    )  # 6-line blocks from line 10; w is the 6th line
    assert elapsed < 5, f"{elapsed:.2f} s for 1 MB (ruamel's round-trip parser took about 10 s)"


def test_a_1_mb_json_file_parses_quickly() -> None:
    import json
    import time

    system = plain(parse_document(_many_mounts(5100), "yaml", "big.yaml"))
    text = json.dumps(system, indent=2)
    assert len(text) > 1_000_000
    start = time.perf_counter()
    document = parse_document(text, "yaml", "big.json")
    elapsed = time.perf_counter() - start
    assert plain(document) == system
    line = next(i for i, row in enumerate(text.splitlines(), 1) if '"m5099"' in row)
    assert Locator(document, "big.json").locate(("mounts", 5099, "name")).line == line
    assert elapsed < 5, f"{elapsed:.2f} s for 1 MB of JSON"


def test_fast_composer_agrees_with_ruamel_on_every_bundled_file() -> None:
    from ruamel.yaml import YAML

    from mountlab.io._fastyaml import Unsupported, compose
    from mountlab.io._yaml import _Builder

    root = Path(__file__).parents[1]
    files = sorted(
        [
            *root.glob("examples/*.yaml"),
            *root.glob("tests/fixtures/*.yaml"),
            *root.glob("tests/fixtures/bad/*.yaml"),
            *root.glob("tests/fixtures/bad/*.json"),
        ]
    )
    compared = 0
    for path in files:
        try:
            text = path.read_text(encoding="utf-8")
            fast = compose(text)
        except (UnicodeDecodeError, Unsupported):
            continue  # read by ruamel itself
        full = YAML(typ="safe").compose(text)
        try:
            a = _Builder(str(path), aliases=False).build(fast, None, 0)
        except InputError as exc:
            with pytest.raises(InputError) as again:
                _Builder(str(path)).build(full, None, 0)
            assert str(again.value) == str(exc)
            continue
        b = _Builder(str(path)).build(full, None, 0)
        assert plain(a) == plain(b), path
        assert _lines(a) == _lines(b), path
        compared += 1
    assert compared >= 50


def _lines(node: object) -> list[object]:
    out: list[object] = []
    if isinstance(node, dict):
        out.append((node.lc.line, node.lc.col, dict(node.lc.keys), dict(node.lc.values)))  # type: ignore[attr-defined]
        for value in node.values():
            out.extend(_lines(value))
    elif isinstance(node, list):
        out.append((node.lc.line, node.lc.col, list(node.lc.items)))  # type: ignore[attr-defined]
        for value in node:
            out.extend(_lines(value))
    return out


def test_parsing_restores_the_garbage_collector_state() -> None:
    """The parse pauses the cyclic collector (speed) and leaves it as it found it, also on an error."""
    import gc

    assert gc.isenabled()
    parse_document("a: 1\n", "yaml", "t.yaml")
    assert gc.isenabled()
    with pytest.raises(InputError):
        parse_document("a: 1\na: 2\n", "yaml", "t.yaml")
    assert gc.isenabled()
    gc.disable()
    try:
        parse_document("a: 1\n", "yaml", "t.yaml")
        assert not gc.isenabled()
    finally:
        gc.enable()
