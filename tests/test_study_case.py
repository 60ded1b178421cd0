"""A study at a load case: the variants are taken about the nominal design's operating point."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

import mountlab
from mountlab.design._study import study
from mountlab.io.study_file import loads_study

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TEXT = """
system: powertrain_load_cases.yaml
case: drive_1st
method: mechanical
sampler: {kind: grid, levels: 3}
parameters:
  - {field: "mounts[0].w", kind: scale, distribution: uniform, low: 0.8, high: 1.2}
outputs: [modes]
"""


def test_variants_are_the_operating_point_system_with_the_parameter_applied() -> None:
    spec = loads_study(TEXT, file="case.yaml", folder=EXAMPLES)
    table = study(spec).variants
    posed = mountlab.operating_point(
        mountlab.load(EXAMPLES / "powertrain_load_cases.yaml"), "drive_1st"
    ).system
    columns = [c for c in table.columns if c.endswith(".frequency_hz")]
    assert columns
    for i, scale in enumerate(np.linspace(0.8, 1.2, 3)):
        m0 = posed.mounts[0]
        mounts = (
            dataclasses.replace(m0, elements=(*m0.elements[:2], m0.elements[2].scaled(scale))),
            *posed.mounts[1:],
        )
        reference = mountlab.modes(dataclasses.replace(posed, mounts=mounts), "mechanical")
        for column in columns:
            f = table[column].iloc[i]
            # Each tracked frequency is one of the variant's own (1e-9 relative: the same eigenproblem
            # assembled in two orders, round-off about 1e-13).
            assert np.min(np.abs(reference.natural_frequencies_hz - f)) <= 1e-9 * f, (column, scale)


def test_the_case_matters_and_unknown_cases_are_named() -> None:
    at_case = study(loads_study(TEXT, file="case.yaml", folder=EXAMPLES)).variants
    unloaded = study(
        loads_study(TEXT.replace("case: drive_1st\n", ""), file="u.yaml", folder=EXAMPLES)
    ).variants
    # The roll restrictor's snubber closes in first gear: the roll mode moves from about 11.8 to 23.3 Hz
    # (README, "Load cases and operating points").
    assert abs(at_case["mode[rx].frequency_hz"].iloc[1] - unloaded["mode[rx].frequency_hz"].iloc[1]) > 5.0
    try:
        loads_study(TEXT.replace("drive_1st", "drive_9th"), file="bad.yaml", folder=EXAMPLES)
    except mountlab.InputError as exc:
        text = str(exc)
        assert "bad.yaml:3" in text and "drive_9th" in text and "drive_1st" in text, text
    else:
        raise AssertionError("an unknown load case was accepted")
