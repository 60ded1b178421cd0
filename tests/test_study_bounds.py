"""Every sampled study value has a checked reach: positions within 1 km, angles within 180 deg, scales
up to 1000x (the file's own bounds), each refused with one line naming the file, line and field."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from conftest import cli_refused_check
from test_study_cli import invoke, write


@pytest.fixture
def folder(tmp_path: Path, examples_dir: Path) -> Path:
    shutil.copy(examples_dir / "park_singh_sec52_hydraulic.yaml", tmp_path)
    return tmp_path


@pytest.mark.parametrize(
    ("parameter", "needles"),
    [
        (
            '{field: "mounts[2].position.z", kind: offset, distribution: uniform, low: -3 mm, high: 2 km}',
            ("study.yaml:5", "parameters[0].high", "within 1 km"),
        ),
        (
            '{field: "mounts[2].position.z", kind: offset, distribution: normal, sigma: 200 m}',
            ("parameters[0].sigma", "mean ± 6 sigma", "within 1 km"),
        ),
        (
            '{field: "mounts[0].orientation.x", kind: offset, distribution: uniform, low: -1 deg, high: 200 deg}',
            ("parameters[0].high", "within 180 deg"),
        ),
        (
            '{field: "mounts[0].w", kind: scale, distribution: uniform, low: 0.9, high: 1e4}',
            ("parameters[0].high", "at or below 1000"),
        ),
    ],
)
def test_sampled_values_out_of_reach_are_refused(
    folder: Path, parameter: str, needles: tuple[str, ...]
) -> None:
    study = write(folder, parameters=f"\n  - {parameter}")
    out = folder / "out"
    cli_refused_check(invoke("study", study, "--out", out), *needles)
    assert not out.exists()


def test_offsets_within_reach_are_accepted(folder: Path) -> None:
    study = write(
        folder,
        parameters='\n  - {field: "mounts[2].position.z", kind: offset, distribution: uniform, low: -3 mm, high: 3 mm}',
        sampler="{kind: random, samples: 8, seed: 1}",
    )
    result = invoke("study", study, "--out", folder / "out", "--json")
    assert result.exit_code == 0, result.stderr
