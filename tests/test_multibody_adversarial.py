"""Adversarial bad input for several bodies (issue 12): each case is a copy of an example with one fault.

Each must end in exit code 2, one ``error:`` line naming the file, the line and the field, and no
traceback. The expected lines are counted by hand in the examples (1-based): examples/
transverse_pendulum.yaml has ``- name: subframe`` at line 11, ``- name: lower_rod`` at line 36 and its
``ends:`` at line 38; a ``dofs:`` appended at the end of the file is at line 43.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from _bad_fixtures import error_line
from mountlab.cli import app

EXAMPLES = Path(__file__).parents[1] / "examples"
PENDULUM = (EXAMPLES / "transverse_pendulum.yaml").read_text(encoding="utf-8")


def _fails(tmp_path: Path, text: str, *command: str, where: str, pattern: str) -> str:
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    args = [a.replace("FILE", str(path)) for a in (command or ("validate", "FILE"))]
    result = CliRunner().invoke(app, args)
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    message = error_line(result.output)
    assert f"bad.yaml:{where}: " in message, message
    what = message.split(f"bad.yaml:{where}: ", 1)[1]
    assert re.search(pattern, what, flags=re.IGNORECASE), what
    return what


def _swap(text: str, old: str, new: str) -> str:
    assert old in text, old
    return text.replace(old, new)


# --- names with a dot: "A.B" is how a mount names a receiver's node, and a rod's bushings are ROD.1, ROD.2


def test_body_name_with_a_dot_is_refused(tmp_path: Path) -> None:
    text = _swap(PENDULUM, "subframe", "sub.frame")
    _fails(tmp_path, text, where="11: bodies[1].name", pattern=r"'\.'.*RECEIVER\.NODE")


def test_rod_name_with_a_dot_is_refused(tmp_path: Path) -> None:
    text = _swap(PENDULUM, "name: lower_rod", "name: lower.rod")
    _fails(tmp_path, text, where="36: torque_rods[0].name", pattern=r"'\.'")


# --- dofs: per body with a dof that does not exist: name the entry, list the dofs


def test_unknown_dof_of_a_body_names_the_entry(tmp_path: Path) -> None:
    text = PENDULUM + "dofs: {subframe: [x, q]}\n"
    what = _fails(tmp_path, text, where="43: dofs.subframe[1]", pattern=r"'x', 'y', 'z', 'rx', 'ry'.*'rz'")
    assert "list[" not in what and "dict[" not in what


def test_unknown_dof_of_a_single_body_names_the_entry(tmp_path: Path) -> None:
    text = PENDULUM + "dofs: [x, q]\n"
    _fails(tmp_path, text, where="43: dofs[1]", pattern=r"'x', 'y', 'z', 'rx', 'ry'.*'rz'")


# --- a torque rod so short that its inertia m L^2 / 12 is below the bound of every inertia (1e-12 kg m^2)


def test_rod_too_short_for_its_inertia_is_refused(tmp_path: Path) -> None:
    # 1.4 kg over 0.1 um: m L^2 / 12 = 1.4 * (1e-7)^2 / 12 = 1.17e-15 kg m^2 < 1e-12; before, `validate`
    # passed and `modes` failed on a singular matrix without naming the file.
    text = _swap(PENDULUM, "[-420 mm, 0 mm, -250 mm]", "[-150 mm, 0 mm, -219.9999 mm]")
    _fails(tmp_path, text, where="38: torque_rods[0].ends", pattern=r"1\.17e-15.*1e-12")
    _fails(tmp_path, text, "modes", "FILE", where="38: torque_rods[0].ends", pattern=r"inertia")


def test_rod_of_a_sensible_length_still_validates(tmp_path: Path) -> None:
    path = tmp_path / "ok.yaml"
    path.write_text(PENDULUM, encoding="utf-8")
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 0, result.output


def _deck(tmp_path: Path) -> str:
    source = tmp_path / "pendulum.yaml"
    source.write_text(PENDULUM, encoding="utf-8")
    deck = tmp_path / "pendulum.bdf"
    result = CliRunner().invoke(app, ["export", str(source), "-o", str(deck)])
    assert result.exit_code == 0, result.output
    return deck.read_text(encoding="utf-8")


@pytest.mark.parametrize(
    ("tag", "renamed", "card"),
    [
        ("$ mountlab: body subframe", "$ mountlab: body sub.frame", "CONM2 101"),
        ("$ mountlab: torque rod lower_rod", "$ mountlab: torque rod lower.rod", "CONM2 102"),
    ],
)
def test_deck_body_name_with_a_dot_is_refused(tmp_path: Path, tag: str, renamed: str, card: str) -> None:
    text = _deck(tmp_path)
    lines = text.splitlines()
    kind, number = card.split()
    line = next(i for i, s in enumerate(lines, 1) if s.startswith(f"{kind}*") and s.split()[1] == number)
    path = tmp_path / "bad.bdf"
    path.write_text(_swap(text, tag, renamed), encoding="utf-8")
    result = CliRunner().invoke(app, ["validate", str(path), "--units", "mm-t-s"])
    assert result.exit_code == 2, result.output
    message = error_line(result.output)
    assert f"bad.bdf:{line}: {card}: " in message, message
    assert "'.'" in message


# --- coupling of several bodies when a body keeps no rotation (dofs: {subframe: [z]}): it has no TRA.
# Before: every `coupling` of the file failed with "the torque [0.0, 1.0, 0.0] N m has no component in the
# kept rotations (none)", naming neither the file nor the body, although the powertrain's was defined.


def _coupling(tmp_path: Path, text: str, *options: str) -> tuple[int, str]:
    path = tmp_path / "bad.yaml"
    path.write_text(text, encoding="utf-8")
    result = CliRunner().invoke(app, ["coupling", str(path), *options])
    assert "Traceback" not in result.output
    return result.exit_code, result.output


def test_coupling_skips_a_body_without_rotations(tmp_path: Path) -> None:
    import json

    code, output = _coupling(tmp_path, PENDULUM + "dofs: {subframe: [z]}\n", "--json")
    assert code == 0, output
    bodies = json.loads(output)["bodies"]
    assert list(bodies) == ["powertrain"]
    # The blocked view depends only on the body and its own mounts (the others held fixed), so the
    # powertrain's blocked TRA is the one of the file without dofs: (exactly the same numbers).
    code, full = _coupling(tmp_path, PENDULUM, "--json")
    assert code == 0, full
    assert bodies["powertrain"]["tra"] == json.loads(full)["bodies"]["powertrain"]["tra"]


def test_coupling_body_without_rotations_is_refused_by_name(tmp_path: Path) -> None:
    code, output = _coupling(tmp_path, PENDULUM + "dofs: {subframe: [z]}\n", "--body", "subframe")
    assert code == 2, output
    message = error_line(output)
    assert "bad.yaml: --body: 'subframe' keeps no rotation (dofs: [z])" in message
    assert message.endswith("give one of the bodies: powertrain")


def test_coupling_with_no_body_keeping_a_rotation_is_refused(tmp_path: Path) -> None:
    text = PENDULUM + "dofs: {subframe: [z], powertrain: [x, y, z]}\n"
    code, output = _coupling(tmp_path, text)
    assert code == 2, output
    assert "bad.yaml: dofs: no body keeps a rotation" in error_line(output)


# --- dofs: of a torque rod: its rx (the spin about its own axis) is no coordinate. Before, keeping it
# ended in "the mounts leave the body free ...: motion 1.00 lower_rod.rx", as if a mount were missing.


def test_torque_rod_dofs_with_its_spin_are_refused(tmp_path: Path) -> None:
    text = PENDULUM + "dofs: {lower_rod: [x, rx]}\n"
    _fails(tmp_path, text, where="43: dofs.lower_rod[1]", pattern=r"torque rod.*spin.*x, y, z, ry, rz")


def test_torque_rod_dofs_without_its_spin_are_kept(tmp_path: Path) -> None:
    path = tmp_path / "ok.yaml"
    path.write_text(PENDULUM + "dofs: {lower_rod: [x, y, z, ry]}\n", encoding="utf-8")
    result = CliRunner().invoke(app, ["validate", str(path)])
    assert result.exit_code == 0, result.output
