"""The study summary against the definitions it claims (numpy's quantiles and moments, scipy's Spearman
correlation, computed here from the variants' table), and the study's footprint: the worker processes
are gone when it returns, and pandas is imported only when the table is asked for as a DataFrame."""

from __future__ import annotations

import multiprocessing
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from mountlab.design._study import study
from mountlab.io.study_file import loads_study

STUDY = """
system: park_singh_sec52_hydraulic.yaml
method: mechanical
sampler: {kind: random, samples: 600, seed: 11}
parameters:
  - {field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}
  - {field: "mounts[*].u", kind: scale, distribution: uniform, low: 0.85, high: 1.15, common: true}
  - {field: "mounts[2].position.z", kind: offset, distribution: uniform, low: -3 mm, high: 3 mm}
outputs: [modes, roll_purity]
"""


def test_statistics_and_rank_correlations_follow_their_definitions(examples_dir: Path) -> None:
    result = study(loads_study(STUDY, file="study.yaml", folder=examples_dir), chunk=128)
    table = result.variants
    used = ~table["tracking_ambiguous"].to_numpy()
    assert used.sum() > 500  # the comparison is over most variants
    by_name = {s.output: s for s in result.summary.statistics}
    assert set(by_name) == set(result.output_names)
    for name, s in by_name.items():
        x = table[name].to_numpy()[used]
        # The same arithmetic on the same numbers: equal to a few ulps (1e-12 relative covers the order
        # of a mean's summation; the quantiles are order statistics and their interpolation).
        scale = max(1.0, float(np.max(np.abs(x))))
        expected = (x.mean(), x.std(ddof=1), *np.quantile(x, [0.05, 0.5, 0.95]), x.min(), x.max())
        got = (s.mean, s.std, s.q05, s.q50, s.q95, s.minimum, s.maximum)
        assert np.allclose(got, expected, rtol=1e-12, atol=1e-12 * scale), name
    assert result.summary.sensitivity_method == "spearman"
    checked = 0
    for sens in result.summary.sensitivities:
        y = table[sens.output].to_numpy()[used]
        p = table[sens.parameter].to_numpy()[used]
        rho = stats.spearmanr(p, y).statistic
        # Pearson's correlation of average ranks both ways: round-off only.
        assert sens.first == pytest.approx(rho, abs=1e-12), (sens.output, sens.parameter)
        checked += 1
    assert checked >= 3 * 10  # three parameters against every tracked frequency, damping, KE, purity


def test_processes_study_leaves_no_worker_running(examples_dir: Path) -> None:
    spec = loads_study(STUDY, file="study.yaml", folder=examples_dir)
    before = set(multiprocessing.active_children())
    serial = study(spec, chunk=128).variants
    parallel = study(spec, executor="processes", workers=2, chunk=128)
    assert set(multiprocessing.active_children()) == before
    assert parallel.variants.equals(serial)


def test_dataframe_and_pandas_only_on_request(examples_dir: Path) -> None:
    code = f"""
import sys
from mountlab.design._study import study
from mountlab.io.study_file import loads_study
spec = loads_study({STUDY!r}, file="study.yaml", folder={str(examples_dir)!r})
result = study(spec, chunk=200)
print("pandas" in sys.modules)
print(result.columns["variant"].size, result.summary.n_variants)
table = result.variants
print("pandas" in sys.modules, table.shape[0], result.variants is table)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "600", "600", "True", "600", "True"]


def test_threaded_summary_equals_the_column_by_column_one(
    examples_dir: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import mountlab.design._statistics as statistics

    result = study(loads_study(STUDY, file="study.yaml", folder=examples_dir), chunk=128)
    args = (dict(result.columns), result.parameter_names, result.output_names, result.requirements)
    plain = statistics.summarize(*args, saltelli_base=None, seed=11)
    monkeypatch.setattr(statistics, "THREADED_SUMMARY_ROWS", 0)
    threaded = statistics.summarize(*args, saltelli_base=None, seed=11)
    # Every column is summarised alone either way: the same numbers, bit for bit, in the same order.
    assert threaded.to_dict() == plain.to_dict()
    assert len(plain.sensitivities) >= 30 and len(plain.statistics) == len(result.output_names)
