"""The study summary's rank correlations against scipy's (an independent implementation)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import rankdata, spearmanr

from mountlab.design._statistics import _ranks, summarize


@pytest.mark.parametrize("decimals", [None, 1, 0])  # no ties, many ties, a few values only
def test_average_ranks_equal_scipy_rankdata(decimals: int | None) -> None:
    x = np.random.default_rng(3).standard_normal(20_001)
    if decimals is not None:
        x = np.round(x, decimals)
    # Ranks are integers or half-integers: exact equality holds.
    assert np.array_equal(_ranks(x), rankdata(x))


def test_ranks_of_edge_sizes() -> None:
    assert _ranks(np.array([])).size == 0
    assert np.array_equal(_ranks(np.array([5.0])), [1.0])
    assert np.array_equal(_ranks(np.array([2.0, 2.0, 2.0])), [2.0, 2.0, 2.0])


def test_summary_spearman_equals_scipy() -> None:
    rng = np.random.default_rng(11)
    n = 5000
    a, b = rng.uniform(size=n), np.round(rng.uniform(size=n), 1)  # b with ties
    c = np.full(n, 0.3)  # a constant parameter has no correlation: left out
    y = a + 0.3 * b**2 + 0.05 * rng.standard_normal(n)
    columns = {
        "a": a,
        "b": b,
        "c": c,
        "y": y,
        "tracking_ambiguous": np.zeros(n, dtype=bool),
    }
    summary = summarize(columns, ("a", "b", "c"), ("y",), (), saltelli_base=None)
    got = {s.parameter: s.first for s in summary.sensitivities}
    assert set(got) == {"a", "b"}
    for p in ("a", "b"):
        # Both are Pearson correlations of the same average ranks; they differ by rounding only.
        assert got[p] == pytest.approx(spearmanr(columns[p], y).statistic, abs=1e-12)
