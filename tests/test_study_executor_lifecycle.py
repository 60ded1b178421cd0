"""Executors end when their caller ends: a Ctrl-C in a serial study stops it at once, worker processes
exit when the process that started them is killed, and a scheduler address that distributed cannot
even try (tls:// without its setup) is an input error from Python too."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import psutil
import pytest

import mountlab.design._study as study_module
from mountlab.design._executors import check_executor
from mountlab.errors import InputError
from mountlab.io.study_file import loads_study

STUDY = """
system: park_singh_sec52_hydraulic.yaml
method: mechanical
sampler: {kind: random, samples: 2000, seed: 1}
parameters:
  - {field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08}
outputs: [modes]
"""


def test_ctrl_c_in_a_serial_study_stops_at_once(examples_dir: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[int] = []

    def interrupted(*args: object) -> None:
        calls.append(1)
        raise KeyboardInterrupt

    monkeypatch.setattr(study_module, "evaluate_chunk", interrupted)
    spec = loads_study(STUDY, file="study.yaml", folder=examples_dir)
    with pytest.raises(KeyboardInterrupt):
        study_module.study(spec, executor="serial", chunk=100)
    assert len(calls) == 1  # not the 8 chunks in flight that a stored interrupt let run


def _is_resource_tracker(child: psutil.Process) -> bool:
    """multiprocessing's resource tracker (a child too, which ends by itself); a child that is already
    gone or whose command line cannot be read yet counts as not a worker this time round."""
    try:
        return "resource_tracker" in " ".join(child.cmdline())
    except psutil.Error:
        return True


def test_workers_exit_when_their_parent_is_killed(examples_dir: Path, tmp_path: Path) -> None:
    script = tmp_path / "run.py"
    script.write_text(
        textwrap.dedent(
            f"""
            from mountlab.design._study import study
            from mountlab.io.study_file import loads_study
            if __name__ == "__main__":
                spec = loads_study({STUDY.replace("2000", "2000000")!r}, file="s.yaml", folder={str(examples_dir)!r})
                study(spec, executor="processes", workers=2, chunk=256)
            """
        )
    )
    parent = subprocess.Popen(
        [sys.executable, str(script)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL
    )
    try:
        process = psutil.Process(parent.pid)
        workers: list[psutil.Process] = []
        deadline = time.monotonic() + 60
        while len(workers) < 2 and time.monotonic() < deadline:
            # The pool's workers (the resource tracker is a child too, and ends by itself).
            workers = [c for c in process.children() if not _is_resource_tracker(c)]
            time.sleep(0.2)
        assert len(workers) == 2
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(10)
        # Each worker looks for its parent every 0.5 s; 20 s leaves room for a loaded machine.
        _gone, alive = psutil.wait_procs(workers, timeout=20)
        assert not alive, [p.pid for p in alive]
    finally:
        if parent.poll() is None:
            parent.kill()


def test_a_scheduler_address_distributed_cannot_try_is_an_input_error() -> None:
    pytest.importorskip("distributed")
    start = time.monotonic()
    with pytest.raises(InputError, match=r"cannot reach the Dask scheduler at tls://127\.0\.0\.1:9"):
        check_executor("dask", None, "tls://127.0.0.1:9", timeout_s=2.0)
    assert time.monotonic() - start < 10
