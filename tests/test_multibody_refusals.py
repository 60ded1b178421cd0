"""Analyses that handle one rigid body refuse several bodies (and receivers) with one line, exit 2."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from conftest import cli_refused_check
from mountlab.cli import app

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


@pytest.mark.parametrize(
    "args",
    [
        [
            "transient",
            "transverse_pendulum_cases.yaml",
            "--nonlinear",
            "--case",
            "drive_1st",
            "--generator",
            "step",
        ],
        [
            "frf",
            "transverse_pendulum_cases.yaml",
            "--level",
            "1",
            "--fmin",
            "1",
            "--fmax",
            "10",
            "--points",
            "3",
        ],
        ["decouple", "transverse_pendulum.yaml", "--vary", "engine.rate.w=100 N/mm,400 N/mm"],
    ],
    ids=lambda a: a[0] + ("-nonlinear" if "--nonlinear" in a else ""),
)
def test_single_body_analyses_refuse_several_bodies(args: list[str]) -> None:
    result = CliRunner().invoke(app, [args[0], str(EXAMPLES / args[1]), *args[2:]])
    cli_refused_check(result, "single body so far", "3 bodies")


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["export", "-o", "DECK"], "Nastran writer handles rigid bodies"),
        (["report", "-o", "REPORT"], "the report: only rigid bodies so far"),
        (["coupling"], "only rigid bodies so far"),
        (["modes"], "Method I only"),
    ],
    ids=lambda a: a[0] if isinstance(a, list) else "",
)
def test_measured_receivers_are_refused_where_fbs_does_not_apply(
    args: list[str], needle: str, tmp_path: Path
) -> None:
    args = [
        str(tmp_path / "x.bdf") if a == "DECK" else str(tmp_path / "x.html") if a == "REPORT" else a
        for a in args
    ]
    result = CliRunner().invoke(app, [args[0], str(EXAMPLES / "measured" / "vehicle_frf.yaml"), *args[1:]])
    cli_refused_check(result, needle, "vehicle" if args[0] != "modes" else "measured")
    assert not list(tmp_path.iterdir())
