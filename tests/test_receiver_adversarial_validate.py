"""Adversarial pass over the receivers (issue 13): ``validate`` on a measured receiver whose FRFs every
analysis refuses (a pair that the mounts need measured neither way, or FRFs that break reciprocity) must
refuse it too, in one line naming the FRF file, exit code 2, no traceback. Before the fix it said "valid"."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from mountlab.cli import app

MEASURED = Path(__file__).resolve().parents[1] / "examples" / "measured"


def _copy(tmp_path: Path) -> tuple[Path, list[str]]:
    """The measured example copied into tmp_path; the lines of its FRF CSV."""
    for name in ("vehicle_frf.yaml", "vehicle_frf.csv"):
        shutil.copy(MEASURED / name, tmp_path / name)
    return tmp_path / "vehicle_frf.yaml", (tmp_path / "vehicle_frf.csv").read_text().splitlines()


def _write_columns(tmp_path: Path, lines: list[str], edit: object) -> None:
    """Rewrite the CSV (comment line, header, rows) with ``edit(header, rows)`` -> (header, rows)."""
    header = lines[1].split(",")
    rows = [line.split(",") for line in lines[2:]]
    header, rows = edit(header, rows)  # type: ignore[operator]
    text = "\n".join([lines[0], ",".join(header), *(",".join(r) for r in rows)]) + "\n"
    (tmp_path / "vehicle_frf.csv").write_text(text)


def _refused(system: Path, pattern: str) -> None:
    result = CliRunner().invoke(app, ["validate", str(system)])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    errors = [line for line in result.output.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1, result.output
    assert errors[0].startswith("error: vehicle_frf.csv: "), errors[0]
    assert pattern in errors[0], errors[0]


def test_the_example_itself_is_valid(tmp_path: Path) -> None:
    system, _ = _copy(tmp_path)
    result = CliRunner().invoke(app, ["validate", str(system)])
    assert result.exit_code == 0, result.output


@pytest.mark.parametrize(
    ("pair", "pattern"),
    [
        # front_left's x to front_right's x; the file has no fr.x/fl.x either.
        ("fl.x/fr.x", "lacks 1 FRF pair(s) (neither direction measured): fl.x/fr.x"),
        ("fl.x/fl.x", "lacks 1 FRF pair(s) (neither direction measured): fl.x/fl.x"),  # a driving point
    ],
)
def test_validate_refuses_a_pair_the_mounts_need_measured_neither_way(
    tmp_path: Path, pair: str, pattern: str
) -> None:
    system, lines = _copy(tmp_path)

    def drop(header: list[str], rows: list[list[str]]) -> tuple[list[str], list[list[str]]]:
        response, reference = pair.split("/")
        assert not any(h.startswith(f"{reference}/{response}.") for h in header if response != reference)
        keep = [k for k, h in enumerate(header) if not h.startswith(f"{pair}.")]
        assert len(keep) == len(header) - 2
        return [header[k] for k in keep], [[r[k] for k in keep] for r in rows]

    _write_columns(tmp_path, lines, drop)
    _refused(system, pattern)


def test_validate_refuses_frfs_that_break_reciprocity(tmp_path: Path) -> None:
    system, lines = _copy(tmp_path)

    def triple(header: list[str], rows: list[list[str]]) -> tuple[list[str], list[list[str]]]:
        # fl.z/fr.z and fr.z/fl.z are both measured (0.5 % noise); fl.z/fr.z times 3 breaks reciprocity by
        # ||3H - H|| / ||3H|| = 2/3 = 66.7 % (to the noise), far above the 5 % tolerance.
        for part in ("re", "im"):
            k = header.index(f"fl.z/fr.z.{part} [m/s^2/N]")
            for r in rows:
                r[k] = repr(3.0 * float(r[k]))
        assert any(h.startswith("fr.z/fl.z.") for h in header)
        return header, rows

    _write_columns(tmp_path, lines, triple)
    _refused(system, "not reciprocal within 5 %")
