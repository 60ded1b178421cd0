"""Studies on every executor give the same Parquet contents; a lost Dask worker loses no variant."""

from __future__ import annotations

import logging
import os
import signal
from pathlib import Path

import pytest

from mountlab.design._executors import open_executor
from mountlab.design._study import study
from mountlab.errors import InputError
from mountlab.io.study_file import loads_study
from mountlab.io.study_output import ParquetStore

pq = pytest.importorskip("pyarrow.parquet")
distributed = pytest.importorskip("distributed")

STUDY = """
system: park_singh_sec52_hydraulic.yaml
method: mechanical
sampler: {{kind: random, samples: {samples}, seed: 11}}
parameters:
  - {{field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}}
  - {{field: "mounts[*].u", kind: scale, distribution: uniform, low: 0.85, high: 1.15, common: true}}
  - {{field: "mounts[2].position.z", kind: offset, distribution: uniform, low: -3 mm, high: 3 mm}}
outputs: [modes, roll_purity]
"""


def _spec(examples_dir: Path, samples: int):  # type: ignore[no-untyped-def]
    return loads_study(STUDY.format(samples=samples), file="s.yaml", folder=examples_dir)


def _run(spec, folder: Path, chunk: int, **kw):  # type: ignore[no-untyped-def]
    store = ParquetStore(folder, spec.identity, spec.sampler.samples, chunk)
    study(spec, chunk=chunk, sink=store, **kw)
    files = sorted(folder.glob("chunk-*.parquet"))
    return pq.ParquetFile(files[0]).read().schema, __import__("pyarrow").concat_tables(
        [pq.read_table(f) for f in files]
    )


@pytest.fixture(scope="module")
def cluster():  # type: ignore[no-untyped-def]
    cluster = distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0", silence_logs=logging.ERROR
    )
    yield cluster
    cluster.close()


def test_serial_processes_dask_give_identical_parquet(examples_dir: Path, tmp_path: Path, cluster) -> None:  # type: ignore[no-untyped-def]
    # 4,100 variants: chunk 1,000 gives five files, 4,096 two; every run must hold the same table, bit
    # for bit (the samples are drawn up front; each variant's stacked solve is independent of the others).
    spec = _spec(examples_dir, 4100)
    _, reference = _run(spec, tmp_path / "serial-1000", 1000)
    assert reference.num_rows == 4100
    runs = {
        "serial-4096": {"executor": "serial"},
        "processes-1000": {"executor": "processes", "workers": 2},
        "processes-4096": {"executor": "processes", "workers": 2},
        "dask-1000": {"executor": "dask", "scheduler": cluster.scheduler_address},
        "dask-4096": {"executor": "dask", "scheduler": cluster.scheduler_address},
    }
    for name, options in runs.items():
        chunk = int(name.split("-")[1])
        _, table = _run(spec, tmp_path / name, chunk, **options)
        assert table.equals(reference), name


def test_embedded_local_cluster(examples_dir: Path) -> None:
    spec = _spec(examples_dir, 300)
    serial = study(spec, chunk=100).variants
    embedded = study(spec, chunk=100, executor="dask", workers=1).variants
    assert embedded.equals(serial)


def test_killed_dask_worker_loses_no_variant(examples_dir: Path, tmp_path: Path) -> None:
    spec = _spec(examples_dir, 3000)
    serial = study(spec, chunk=100).variants
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.CRITICAL,
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        pids = list(client.run(os.getpid).values())
        killed: list[int] = []

        def progress(done: int, total: int) -> None:
            # After the first chunk, SIGKILL one worker process: its running chunk is lost, the nanny
            # starts a new worker, and Dask reruns the chunk.
            if done > 0 and not killed:
                os.kill(pids[0], signal.SIGKILL)
                killed.append(pids[0])

        store = ParquetStore(tmp_path / "out", spec.identity, 3000, 100)
        result = study(
            spec,
            chunk=100,
            executor="dask",
            scheduler=cluster.scheduler_address,
            sink=store,
            progress=progress,
        )
        assert killed
    assert sorted(result.variants["variant"]) == list(range(3000))
    assert result.variants.equals(serial)


def test_unreachable_scheduler_is_a_clear_error() -> None:
    # Port 9 (discard) on the loopback: nothing listens there; the bound is 10 s, the test uses 2 s.
    with pytest.raises(
        InputError, match=r"cannot reach the Dask scheduler at tcp://127\.0\.0\.1:9 within 2 s"
    ):
        with open_executor("dask", scheduler="tcp://127.0.0.1:9", timeout_s=2.0):
            pass
