"""Defects found by the adversarial review of issue 9 (hardening), one test or fixture each.

The review_* fixtures are examples/park_singh_sec52_rubber.yaml with a comment line on top and one edit;
expected lines and fields were read off the fixtures by hand. Expected numbers (costs of a search) come
from the formulas in the spec file's documentation, worked out by hand here.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from typer.testing import CliRunner

from _bad_fixtures import error_line, fixture_tests
from mountlab.cli import app
from mountlab.errors import InputError
from mountlab.io._fastyaml import Unsupported, compose
from mountlab.io._yaml import _Builder, _compose_full
from mountlab.io.load_csv import MAX_LOAD_DURATION, read_load_history
from mountlab.io.spec_file import load_spec, loads_spec
from mountlab.model._rational import RationalStiffness

ROOT = Path(__file__).parent.parent
BASE = ROOT / "examples" / "park_singh_sec52_rubber.yaml"
SPEC_SYSTEM = ROOT / "examples" / "optimize_coupled_hydraulic.yaml"
SPEC = ROOT / "examples" / "optimize_coupled_hydraulic.spec.yaml"

# (fixture, file the error is reported against, line, field, regex the message must match)
REVIEW_BAD = [
    ("review_empty_mount_name.yaml", "review_empty_mount_name.yaml", 9, "mounts[0].name", r"name is empty"),
    (
        "review_empty_table_file.yaml",
        "review_empty_table_file.yaml",
        14,
        "mounts[0].w.table.file",
        r"file name is empty",
    ),
    ("review_tf_overflow.yaml", "review_tf_overflow.yaml", 14, "mounts[0].w.tf.den", r"overflows"),
    ("review_multi_document.yaml", "review_multi_document.yaml", 33, None, r"one document per file"),
    ("review_control_character.yaml", "review_control_character.yaml", 2, None, r"character #x0007"),
    ("review_mapping_tag.yaml", "review_mapping_tag.yaml", 6, "excitation", r"tag '!!python/object"),
    ("review_formfeed_comment.yaml", "review_formfeed_comment.yaml", 1, None, r"character #x000c"),
    # A U+2028 at the end of line 1: ruamel counts it as a line break, YAML 1.2 does not.
    ("review_line_separator.yaml", "review_line_separator.yaml", 4, "body.mass", r"must be positive"),
    ("review_empty_flow_entry.yaml", "review_empty_flow_entry.yaml", 10, None, r"found ','"),
]

test_review_table_is_complete, test_review_fixture = fixture_tests("review_", REVIEW_BAD)


def _invoke(*args: str) -> Any:
    return CliRunner().invoke(app, list(args))


def _refused(result: Any, pattern: str) -> str:
    assert result.exit_code == 2, (result.stdout, result.stderr)
    assert "Traceback" not in result.stdout + result.stderr
    line = error_line(result.stderr)
    assert pattern in line, line
    return line


# -- 1. load histories ------------------------------------------------------------------------------------


def _csv(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "load.csv"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize(
    ("text", "line", "field", "pattern"),
    [
        ("t [s],fx [N]\n0,0\n0.1,1e300\n", 3, "fx", "1e+300 N, beyond the bound of 1e+09 N"),
        # 1e306 kN overflows to inf when converted to N: refused before any arithmetic (no RuntimeWarning,
        # which filterwarnings = error would turn into a failure).
        ("t [s],fx [kN]\n0,0\n0.1,1e306\n", 3, "fx", "not a finite number"),
        ("t [s],tz [N*m]\n0,0\n0.1,-2e9\n", 3, "tz", "beyond the bound of 1e+09 N*m"),
        ("t [s],fx [N]\n0,0\nnan,1\n", 3, "t", "not a finite number"),
        ("t [s],fx [N]\n0,0\n2e6,1\n", 3, "t", "beyond the bound of 1e+06 s"),
        ("t [s],fx [N]\n-9e5,0\n9e5,1\n", 3, "t", "longer than the limit"),
        ("t [s],fx [N]\n0,0\n", 2, None, "at least two samples"),
    ],
)
def test_load_history_bounds(tmp_path: Path, text: str, line: int, field: str | None, pattern: str) -> None:
    path = _csv(tmp_path, text)
    with pytest.raises(InputError) as info:
        read_load_history(path)
    location = info.value.location
    assert (location.file, location.line, location.field) == (str(path), line, field)
    assert pattern in info.value.message


def test_load_history_at_the_bounds_is_accepted(tmp_path: Path) -> None:
    path = _csv(tmp_path, f"t [s],fx [N],tx [N*m]\n0,-1e9,1e9\n{MAX_LOAD_DURATION:g},1e9,-1e9\n")
    history = read_load_history(path)
    assert history.load[1, 0] == 1e9 and history.load[0, 3] == 1e9


def test_cli_transient_refuses_a_huge_load(tmp_path: Path) -> None:
    path = _csv(tmp_path, "t [s],fx [N]\n0,0\n0.1,1e300\n")
    _refused(_invoke("transient", str(BASE), "--input", str(path)), "load.csv:3: fx:")


# -- 2. the fast YAML reader against ruamel ----------------------------------------------------------------


def _shape(value: Any) -> Any:
    """Values and the lines of keys and items, for comparing the two readers."""
    if isinstance(value, dict):
        return [(k, value.lc.key(k)[0], _shape(v)) for k, v in value.items()]  # type: ignore[attr-defined]
    if isinstance(value, list):
        return [(value.lc.item(i)[0], _shape(v)) for i, v in enumerate(value)]  # type: ignore[attr-defined]
    return value


def _fast(text: str) -> Any:
    try:
        node = compose(text)
    except Unsupported:
        return Unsupported
    return None if node is None else _shape(_Builder(None, aliases=False).build(node, None, 0))


def _full(text: str) -> Any:
    try:
        node = _compose_full(text, None)
        return None if node is None else _shape(_Builder(None).build(node, None, 0))
    except InputError as exc:
        return exc


_BREAKS = "\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"
SNIPPETS = [
    # empty entries of flow collections
    "a: [1, , 2]\n",
    "a: [, 1]\n",
    "a: [,]\n",
    "a: {b: 1, , c: 2}\n",
    "a: [1, 2, ]\n",
    # characters str.splitlines and strip treat as line breaks or whitespace, YAML does not
    *(f"# c{ch}c\na: 1\nb: [1, 2]\n" for ch in _BREAKS),
    *(f"a: 1 # x{ch}\nb: 2\n" for ch in _BREAKS),
    *(f"a: b{ch}\n" for ch in _BREAKS),
    # tabs as separators
    "a: 1\t# c\n",
    "a: [1,\t2]\n",
    "a:\t1\n",
    "a: {b:\t1}\n",
    "a: 1\t\n",
    # no-break space and other Unicode spaces
    "a:\xa01\n",
    "a: 1\xa0\n",
    "a: [1,\xa02]\n",
    "a: 1\u3000\n",
    # control characters
    *(f"a: 1{ch}\n" for ch in "\x00\x07\x1b\x7f"),
    # ? and : inside flow collections
    "a: [? b]\n",
    "a: [b: 1]\n",
    "a: [b:1]\n",
    "a: {? b : 1}\n",
    "a: [http://x]\n",
    "a: {b: c:d}\n",
    # comments inside a flow collection over several lines
    "a: [1, # c\n  2]\n",
    "a: [1,\n# c\n  2]\n",
    "a: {b: 1, # c [\n  c: 2}\n",
    "a: [1 # c\n  , 2]\n",
    # tags on collections and scalars
    "a: !!python/object:os.system {}\n",
    "!!map {a: 1}\n",
    "a: !!seq [1]\n",
    "a: !!str 1\n",
    # line breaks YAML does know
    "a: 1\rb: [1,\r  2]\r",
    "a: 1\r\nb: {c: 2}\r\n",
    # plain cases the fast reader must keep reading itself
    "a: 1\nb: [1, 2]\nc: {d: e f, g: 2 N/mm}\n",
    'a: [1,\n  2,\n  3]\nb: {"c": 1,\n  "d": [2, 3]}\n',
]


@pytest.mark.parametrize("text", SNIPPETS, ids=[repr(s)[:40] for s in SNIPPETS])
def test_fast_reader_agrees_with_ruamel_or_falls_back(text: str) -> None:
    fast = _fast(text)
    full = _full(text)
    if fast is Unsupported:
        return  # parse_document composes it with ruamel
    assert not isinstance(full, InputError), f"fast reader accepted what ruamel refuses: {full}"
    assert fast == full


def test_fast_reader_still_reads_the_plain_subset() -> None:
    for text in SNIPPETS[-2:]:
        assert _fast(text) is not Unsupported
    assert _fast(BASE.read_text(encoding="utf-8")) is not Unsupported


def test_ruamel_errors_are_one_line_with_a_line_number(tmp_path: Path) -> None:
    path = tmp_path / "ctl.yaml"
    path.write_bytes(BASE.read_bytes().replace(b"mass: 100.5 kg", b"mass: 100.5\x07 kg"))
    result = _invoke("validate", str(path))
    line = _refused(result, "ctl.yaml:3: not valid YAML: unacceptable character #x0007")
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    assert "position" not in line


# -- 3. spec files ------------------------------------------------------------------------------------------


def _spec_text(**edits: str) -> str:
    text = SPEC.read_text(encoding="utf-8")
    for old, new in edits.items():
        assert old in text
        text = text.replace(old, new, 1)
    return text


@pytest.mark.parametrize(
    ("edits", "field", "pattern"),
    [
        ({"seed: 1": "seed: -1"}, "seed", "from 0 to 4294967295"),
        ({"seed: 1": "seed: 99999999999"}, "seed", "from 0 to 4294967295"),
        ({"maxiter: 40": "maxiter: 1e9"}, "maxiter", "from 1 to 10000"),
        (
            {"backend: minimize": "backend: differential_evolution\npopsize: 1000000"},
            "popsize",
            "from 1 to 200",
        ),
        # 3 variables, DE: max(5, 200 * 3) * (5000 + 1) + 5000 * (3 + 1) = 3,000,600 + 20,000 = 3,020,600.
        (
            {
                "backend: minimize": "backend: differential_evolution\npopsize: 200",
                "maxiter: 40": "maxiter: 5000",
            },
            "popsize",
            "3,020,600 modal analyses",
        ),
    ],
)
def test_spec_search_bounds(edits: dict[str, str], field: str, pattern: str) -> None:
    with pytest.raises(InputError) as info:
        loads_spec(_spec_text(**edits), file="s.yaml")
    assert info.value.location.field == field
    assert info.value.location.line is not None
    assert pattern in info.value.message


def test_spec_cost_is_in_every_bound_message() -> None:
    # SLSQP, 3 variables: 1e9 * (3 + 1) = 4e9 analyses.
    with pytest.raises(InputError, match="4,000,000,000 modal analyses"):
        loads_spec(_spec_text(**{"maxiter: 40": "maxiter: 1e9"}), file="s.yaml")


def test_cli_overrides_are_bounded_too() -> None:
    design = load_spec(SPEC)
    for change in ({"seed": -1}, {"seed": 2**32}, {"maxiter": 10_001}):
        with pytest.raises(InputError):
            dataclasses.replace(design, **change)
    _refused(_invoke("optimize", str(SPEC_SYSTEM), "--spec", str(SPEC), "--seed", "-1"), "seed")


# -- 4. rational stiffness ------------------------------------------------------------------------------------


def test_rational_overflow_is_an_error_before_dividing() -> None:
    with pytest.raises(ValueError, match="overflows"):
        RationalStiffness(np.array([1e308, 1e308]), np.array([1e-308]))
    with pytest.raises(ValueError, match="finite"):
        RationalStiffness(np.array([math.inf]), np.array([1.0]))


# -- 5. warnings in the CLI -----------------------------------------------------------------------------------


def _active_system(tmp_path: Path) -> Path:
    text = BASE.read_text(encoding="utf-8").replace(
        "w: {k: 280 N/mm, c: 30 N*s/m}", "w: {tf: {num: [-3, 280000], den: [1]}, allow_active: true}", 1
    )
    path = tmp_path / "active.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_cli_prints_each_warning_once_as_one_line(tmp_path: Path) -> None:
    result = _invoke("modes", str(_active_system(tmp_path)))
    assert result.exit_code == 0, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("warning: ") and "not passive" in lines[0] and "1.w" in lines[0]
    assert "ActiveElementWarning" not in result.stderr and ".py:" not in result.stderr


def test_cli_json_lists_the_warnings(tmp_path: Path) -> None:
    result = _invoke("modes", str(_active_system(tmp_path)), "--json")
    assert result.exit_code == 0, (result.stdout, result.stderr)
    found = json.loads(result.stdout)["warnings"]
    assert len(found) == 1 and "not passive" in found[0]
    passive = _invoke("modes", str(BASE), "--json")
    assert "warnings" not in json.loads(passive.stdout)


# -- 6. messages that named no file ---------------------------------------------------------------------------


def test_empty_file_name() -> None:
    _refused(_invoke("validate", ""), "the file name is empty")


# -- 7. SIGTERM -------------------------------------------------------------------------------------------------


def test_importing_the_cli_installs_no_signal_handler() -> None:
    code = (
        "import signal; before = signal.getsignal(signal.SIGTERM); import mountlab.cli; "
        "assert signal.getsignal(signal.SIGTERM) is before"
    )
    subprocess.run([sys.executable, "-c", code], check=True)


@pytest.mark.skipif(os.name != "posix", reason="SIGTERM to a child process")
def test_sigterm_removes_the_temporary_output(tmp_path: Path) -> None:
    target = tmp_path / "big.csv"
    command = [sys.executable, "-m", "mountlab.cli", "frf", str(BASE), "--fmin", "0.1", "--fmax", "1000"]
    command += ["--points", "200000", "--forces", "--csv", str(target)]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 60
    while not list(tmp_path.glob(".big.csv*.tmp")) and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    if process.poll() is not None:
        pytest.skip("the command ended before it could be stopped")
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 128 + signal.SIGTERM, stderr
    assert b"Traceback" not in stderr
    assert list(tmp_path.iterdir()) == []


# -- 8. bounds of CLI options and names --------------------------------------------------------------------------


def test_point_beyond_one_km_is_refused() -> None:
    _refused(_invoke("frf", str(BASE), "--point", "a=2 km,0 mm,0 mm"), "1000 m")


def test_harmonics_with_empty_entries_are_refused() -> None:
    result = _invoke(
        "transient", str(BASE), "--generator", "firing", "--harmonics", ",,", "--duration", "0.01"
    )
    _refused(result, "--harmonics")
