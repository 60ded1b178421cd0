"""A new study summarises the chunks it computed from memory; the table equals the one its Parquet files
hold, column for column (dtype and values), so a resumed study (which reads them) summarises the same."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from mountlab.design._study import study
from mountlab.io.study_file import loads_study
from mountlab.io.study_output import ParquetStore

STUDY = """
system: park_singh_sec52_hydraulic.yaml
method: mechanical
sampler: {kind: random, samples: 300, seed: 5}
parameters:
  - {field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}
  - {field: "mounts[2].position.z", kind: offset, distribution: uniform, low: -3 mm, high: 3 mm}
outputs: [modes, roll_purity]
"""


def test_in_memory_table_equals_the_parquet_files(tmp_path: Path, examples_dir: Path) -> None:
    spec = loads_study(STUDY, file="study.yaml", folder=examples_dir)
    store = ParquetStore(tmp_path / "out", spec.identity, 300, 64)
    result = study(spec, executor="serial", chunk=64, sink=store)
    on_disk = store.read()
    assert list(result.variants.columns) == list(on_disk)
    for name, column in on_disk.items():
        got = result.variants[name].to_numpy()
        assert got.dtype == column.dtype, name
        assert np.array_equal(got, column, equal_nan=got.dtype.kind == "f"), name
