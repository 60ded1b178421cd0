"""An adversarial review of the study feature: study files and options that were run without a word,
gave a traceback, or were refused without saying where or what would be right. Each case is one
``error:`` line naming the file, line and field (or the option), exit code 2, and nothing written."""

from __future__ import annotations

import json
import shutil
import socket
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

from conftest import cli_refused_check
from test_study_cli import invoke, write

pytest.importorskip("pyarrow")


@pytest.fixture
def folder(tmp_path: Path, examples_dir: Path) -> Path:
    shutil.copy(examples_dir / "park_singh_sec52_hydraulic.yaml", tmp_path)
    return tmp_path


def param(text: str) -> dict[str, str]:
    return {"parameters": f"\n  - {text}"}


# -- study files that used to run -------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("changes", "needles"),
    [
        # true/false read as 1/0 by pydantic: a one-variant study from `samples: true`.
        (
            {"sampler": "{kind: random, samples: true, seed: 3}"},
            ("study.yaml:3", "sampler.samples", "whole number"),
        ),
        ({"sampler": "{kind: random, samples: 64, seed: false}"}, ("sampler.seed", "whole number")),
        # `levels` was ignored by every sampler but grid.
        (
            param('{field: "mounts[0].w", kind: scale, distribution: normal, sigma: 0.08, levels: 5}'),
            ("study.yaml:5", "parameters[0].levels", "grid sampler only", "random sampler"),
        ),
        (
            {"sampler": "{kind: sobol, samples: 64, seed: 3, levels: 5}"},
            ("study.yaml:3", "sampler.levels", "grid sampler only"),
        ),
        (
            {"sampler": "{kind: corners, levels: 4}"},
            ("sampler.levels", "corners sampler takes the 2 ends"),
        ),
        # `samples` was ignored by grid and corners (64 written, 3 run).
        (
            {"sampler": "{kind: grid, samples: 64}"},
            ("study.yaml:3", "sampler.samples", "product of the levels"),
        ),
        ({"sampler": "{kind: corners, samples: 64}"}, ("sampler.samples", "2^n corners")),
        # A study without outputs evaluated every variant and reported nothing.
        ({"outputs": "[]"}, ("study.yaml:6", "outputs", "outputs is empty", "leave 'outputs' out")),
        # An FRF peak band had no upper bound (1e12 Hz ran).
        (
            {"outputs": "[modes, {frf_peak: {dof: rx, band: [5 Hz, 1e12 Hz]}}]"},
            ("study.yaml:6", "outputs[1].frf_peak.band[1]", "at or below 1e+06 Hz"),
        ),
        # Products of inertia: I = [[1.65, -5, 0], [-5, 2.43, 0], [0, 0, 2.54]] kg m^2 at xy = -5 has the
        # principal moments (1.65 + 2.43)/2 ± sqrt(((2.43 - 1.65)/2)^2 + 25) = 2.04 ± 5.015, one negative.
        (
            param(
                '{field: "body.inertia.xy", kind: offset, distribution: uniform, low: -5 kg*m^2, high: 5 kg*m^2}'
            ),
            ("study.yaml:5", "parameters[0]", "not positive definite", "body.inertia.xy = -5"),
        ),
        # Ixx scaled to 0.01 x 1.65 = 0.0165: 0.0165 + Iyy 2.43 = 2.4465 < Izz 2.54, no rigid body.
        (
            param('{field: "body.inertia.xx", kind: scale, distribution: uniform, low: 0.01, high: 1.0}'),
            ("parameters[0]", "triangle inequality", "body.inertia.xx = 0.01"),
        ),
        # Element offsets had no upper bound: 1e30 N/mm failed later as a singular matrix, named by no file.
        (
            param(
                '{field: "mounts[1].u.k", kind: offset, distribution: uniform, low: 0 N/mm, high: 1e30 N/mm}'
            ),
            ("study.yaml:5", "parameters[0].high", "mounts[1].u.k", "beyond the physical range's 1e+12 N/m"),
        ),
        (
            param('{field: "body.mass", kind: offset, distribution: uniform, low: 0 kg, high: 1e30 kg}'),
            ("parameters[0].high", "body.mass", "1e+09 kg"),
        ),
        (
            param('{field: "mounts[0].w.m_M", kind: scale, distribution: uniform, low: 1e-9, high: 1}'),
            ("parameters[0].low", "mounts[0].w.m_M", "below the physical range's 1e-06 kg"),
        ),
        # A named FRF peak took its unit from its name's first letter: `rear` (dof z) demanded an angle.
        (
            {
                "outputs": "[modes, {frf_peak: {dof: ry, band: [5 Hz, 60 Hz], name: pitch}}]",
                "requirements": '\n  - {output: "frf_peak[pitch].magnitude", below: 1 mm}',
            },
            ("requirements[0].below", "'1 mm' has dimension [length], but an angle is needed"),
        ),
        (
            {
                "outputs": "[modes, {frf_peak: {dof: z, band: [5 Hz, 60 Hz], name: rear}}]",
                "requirements": '\n  - {output: "frf_peak[front].magnitude", below: 1 mm}',
            },
            ("requirements[0].output", "no FRF peak named 'front'", "frf_peak[rear]"),
        ),
        # Messages that did not say what would be right.
        ({"case": "curb"}, ("study.yaml:7", "case", "remove 'case'")),
        (
            param(
                '{field: "mounts[0].orientation.*", kind: offset, distribution: uniform, low: 0 deg, high: 1 deg}'
            ),
            ("an orientation field ends in .x, y or z",),
        ),
    ],
)
def test_bad_study_files_are_refused(folder: Path, changes: dict[str, str], needles: tuple[str, ...]) -> None:
    study = write(folder, **changes)
    out = folder / "out"
    cli_refused_check(invoke("study", study, "--out", out), *needles)
    assert not out.exists()


def test_offset_cannot_make_a_zero_damping_negative(folder: Path) -> None:
    # mounts[1].u has c = 0: an offset of -5 N*s/m gives c = -5 N*s/m (an active element); the check ran
    # only when the nominal value was positive.
    system = folder / "park_singh_sec52_hydraulic.yaml"
    text = system.read_text()
    marker = "    u: {k: 112 N/mm, c: 12 N*s/m}\n    v: {k: 112 N/mm, c: 12 N*s/m}\n    w: {k: 280 N/mm"
    assert marker in text
    system.write_text(text.replace(marker, marker.replace("c: 12 N*s/m}", "c: 0 N*s/m}", 1), 1))
    study = write(
        folder,
        **param(
            '{field: "mounts[1].u.c", kind: offset, distribution: uniform, low: -5 N*s/m, high: 5 N*s/m}'
        ),
    )
    cli_refused_check(invoke("study", study, "--out", folder / "out"), "parameters[0].low", "zero or below")


def test_named_peak_in_metres_is_accepted(folder: Path) -> None:
    # dof z is a translation: its magnitude is in metres whatever the peak is called.
    study = write(
        folder,
        sampler="{kind: random, samples: 8, seed: 3}",
        outputs="[modes, {frf_peak: {dof: z, band: [5 Hz, 60 Hz], name: rear, points: 50}}]",
        requirements='\n  - {output: "frf_peak[rear].magnitude", below: 1 mm}',
    )
    result = invoke("study", study, "--out", folder / "out", "--json")
    assert result.exit_code == 0, result.stderr
    bounds = json.loads(result.stdout)["requirement_bounds"]
    assert bounds == [
        {
            "requirement": "frf_peak[rear].magnitude <= 0.001 m",
            "output": "frf_peak[rear].magnitude",
            "low": None,
            "high": 0.001,
        }
    ]


def test_samples_option_does_not_apply_to_a_grid(folder: Path) -> None:
    study = write(folder, sampler="{kind: grid, levels: 3}")
    cli_refused_check(
        invoke("study", study, "--out", folder / "out", "--samples", "64"), "--samples", "grid sampler"
    )
    assert not (folder / "out").exists()


# -- options --------------------------------------------------------------------------------------------
def test_empty_out_is_refused(folder: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # typer reads --out '' as '.': the study was written into the current folder.
    study = write(folder)
    work = folder / "cwd"
    work.mkdir()
    monkeypatch.chdir(work)
    cli_refused_check(invoke("study", study, "--out", ""), "--out", "folder name is empty")
    assert list(work.iterdir()) == []


@pytest.mark.parametrize(
    ("options", "needles"),
    [
        (("--workers", "3"), ("--workers", "serial executor")),
        (
            ("--executor", "dask", "--workers", "3", "--scheduler", "tcp://127.0.0.1:9"),
            ("--workers", "own workers"),
        ),
    ],
)
def test_workers_that_would_be_ignored(
    folder: Path, options: tuple[str, ...], needles: tuple[str, ...]
) -> None:
    study = write(folder)
    cli_refused_check(invoke("study", study, "--out", folder / "out", *options), *needles)


@pytest.mark.parametrize("address", ["tls://127.0.0.1:9", "ucx://127.0.0.1:9", "tcp://127.0.0.1:99999"])
def test_scheduler_address_is_checked(folder: Path, address: str) -> None:
    pytest.importorskip("distributed")
    study = write(folder)
    # tls:// and ucx:// raised a TypeError inside distributed (a traceback, exit 1).
    cli_refused_check(
        invoke("study", study, "--out", folder / "out", "--executor", "dask", "--scheduler", address),
        "--scheduler",
        "tcp://HOST:PORT",
    )
    assert not (folder / "out").exists()


@pytest.fixture
def silent_peer() -> Iterator[int]:
    """A loopback TCP port that accepts connections and never says anything (closed after the test, at
    the latest 120 s later)."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.settimeout(0.2)
    stop = threading.Event()
    held: list[socket.socket] = []

    def serve() -> None:
        end = time.monotonic() + 120.0
        while not stop.is_set() and time.monotonic() < end:
            try:
                conn, _ = server.accept()
            except OSError:
                continue
            held.append(conn)
        for conn in held:
            conn.close()
        server.close()

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    yield int(server.getsockname()[1])
    stop.set()
    thread.join(5.0)


def test_silent_scheduler_is_an_error_at_the_deadline(
    folder: Path, silent_peer: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    # A peer that accepts the connection but never answers held the command for as long as it kept the
    # socket open (40 s in the review, however long in general). With a 2 s deadline the command gives up
    # itself; the message is only made when the deadline passes.
    pytest.importorskip("distributed")
    import mountlab.cli.study as study_cli

    monkeypatch.setattr(study_cli, "SCHEDULER_DEADLINE_S", 2.0)
    study = write(folder)
    result = invoke(
        "study",
        study,
        "--out",
        folder / "out",
        "--executor",
        "dask",
        "--scheduler",
        f"tcp://127.0.0.1:{silent_peer}",
    )
    cli_refused_check(result, "--scheduler", "did not answer within 10 s")
    assert not (folder / "out").exists()


# -- the output folder ------------------------------------------------------------------------------------
def test_resume_with_another_chunk_names_the_chunk(folder: Path) -> None:
    study = write(folder)
    out = folder / "out"
    assert invoke("study", study, "--out", out, "--chunk", "16", "--json").exit_code == 0
    cli_refused_check(
        invoke("study", study, "--out", out, "--chunk", "32", "--resume"), "--out", "pass --chunk 16"
    )


def test_unwritable_folder_names_the_option(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # A read-only file system (root ignores permission bits, so the refusal is simulated where the
    # manifest's temporary file is made): the error named `output .../manifest.json`, not --out.
    from mountlab.errors import InputError
    from mountlab.io import study_output

    def refuse(path: object, text: str) -> None:
        raise InputError(f"output {path}: cannot write in the folder 'x': Read-only file system")

    monkeypatch.setattr(study_output, "write_atomic", refuse)
    out = tmp_path / "out"
    with pytest.raises(InputError) as caught:
        study_output.ParquetStore(out, "id", 10, 5)
    assert str(caught.value) == f"--out: cannot write in {out}: Read-only file system"
    assert not out.exists()  # the folder it made is removed again


@pytest.mark.parametrize(("stop", "code"), [(KeyboardInterrupt, 130), (SystemExit, 143)])
def test_interrupted_study_says_what_is_kept(
    folder: Path, monkeypatch: pytest.MonkeyPatch, stop: type[BaseException], code: int
) -> None:
    # Ctrl-C (and SIGTERM, which the entry point turns into SystemExit(143)) after the first chunk: the
    # command stopped without a word. Now one line says what is kept and how to go on; the exit code
    # stays the shell's convention.
    from mountlab.design import _study

    real = _study.study

    def interrupted(spec: object, **kwargs: object) -> object:
        sink = kwargs["sink"]

        class Stop:
            def completed(self) -> set[int]:
                return sink.completed()  # type: ignore[attr-defined]

            def write(self, index: int, columns: object) -> None:
                sink.write(index, columns)  # type: ignore[attr-defined]
                raise stop(code) if stop is SystemExit else stop()

            def read(self) -> object:
                return sink.read()  # type: ignore[attr-defined]

        return real(spec, **{**kwargs, "sink": Stop()})  # type: ignore[arg-type]

    monkeypatch.setattr(_study, "study", interrupted)
    study = write(folder)
    out = folder / "out"
    result = invoke("study", study, "--out", out, "--chunk", "16")
    assert result.exit_code == code
    assert result.stderr == f"interrupted: 1 of 4 chunks are kept in {out}: continue with --resume\n"
    assert "Traceback" not in result.stdout + result.stderr
    monkeypatch.setattr(_study, "study", real)
    resumed = invoke("study", study, "--out", out, "--chunk", "16", "--resume", "--json")
    assert resumed.exit_code == 0 and json.loads(resumed.stdout)["chunks_skipped"] == 1


def test_parameter_cap_counts_the_expanded_wildcards(tmp_path: Path) -> None:
    # The cap of 100 parameters was applied to the file's entries, not to the columns a wildcard makes:
    # one entry `mounts[*].position.*` on 34 mounts is 102 columns (a 10^7-variant study: 8 GB of samples).
    mounts = "\n".join(
        f'  - {{name: "m{i}", position: [{300 + i} mm, {(-1) ** i * 200} mm, -90 mm], '
        "u: {k: 100 N/mm, c: 10 N*s/m}, v: {k: 100 N/mm, c: 10 N*s/m}, w: {k: 200 N/mm, c: 20 N*s/m}}"
        for i in range(34)
    )
    (tmp_path / "many.yaml").write_text(
        "body:\n  mass: 100 kg\n  inertia: {xx: 2 kg*m^2, yy: 2 kg*m^2, zz: 2 kg*m^2, xy: 0, xz: 0, yz: 0}\n"
        f"mounts:\n{mounts}\n"
    )
    (tmp_path / "study.yaml").write_text(
        "system: many.yaml\nsampler: {kind: random, samples: 8}\nparameters:\n"
        '  - {field: "mounts[*].position.*", kind: offset, distribution: uniform, low: -1 mm, high: 1 mm}\n'
    )
    cli_refused_check(
        invoke("study", tmp_path / "study.yaml", "--out", tmp_path / "out"),
        "study.yaml:4",
        "parameters[0].field",
        "102 parameters",
        "common: true",
    )


def test_reference_frequency_needs_method_real(folder: Path) -> None:
    # It applies to real modes only; with method mechanical it was ignored without a word.
    study = write(folder, reference_frequency="10 Hz")
    cli_refused_check(
        invoke("study", study, "--out", folder / "out"), "reference_frequency", "method real only"
    )


def test_any_failure_to_connect_is_one_line(folder: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # Whatever distributed raises while it connects (here a TypeError, as for a transport it cannot set
    # up) is the scheduler's error line, not a traceback.
    pytest.importorskip("distributed")
    from mountlab.design import _executors

    def broken(scheduler: str, timeout_s: float) -> object:
        raise TypeError("a transport that cannot be set up")

    monkeypatch.setattr(_executors, "_connect", broken)
    study = write(folder)
    result = invoke(
        "study", study, "--out", folder / "out", "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9"
    )
    cli_refused_check(
        result, "--scheduler", "cannot reach the Dask scheduler at tcp://127.0.0.1:9", "(TypeError)"
    )


def test_resume_removes_temporaries_of_a_killed_run(folder: Path) -> None:
    # A run killed (SIGKILL) while it wrote a chunk leaves .chunk-NNNNNN.parquet.PID.tmp, which nothing
    # renames or removes; --resume now removes those whose process is gone, not those of a live one.
    import os
    import subprocess
    import sys

    study = write(folder)
    out = folder / "out"
    assert invoke("study", study, "--out", out, "--chunk", "16", "--json").exit_code == 0
    gone = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True
    )
    dead_pid = int(gone.stdout)  # exited: no process has this id now (unless the system reused it at once)
    stale = out / f".chunk-000001.parquet.{dead_pid}.tmp"
    live = out / f".chunk-000002.parquet.{os.getpid()}.tmp"
    stale.write_bytes(b"PAR1 half a chunk")
    live.write_bytes(b"PAR1 being written")
    assert invoke("study", study, "--out", out, "--chunk", "16", "--resume", "--json").exit_code == 0
    assert not stale.exists() and live.exists()
