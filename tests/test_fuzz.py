"""Fuzz test of the file layer: random mutations of the bundled examples.

Contract (issue 9, "Property tests and fuzzing"): whatever the bytes of a system file are, reading it with
:func:`mountlab.load` and running a cheap analysis (:func:`mountlab.modes`) ends in a result or in a
:class:`mountlab.errors.MountlabError`: never another exception, never a hang (each case has a time
budget) and never a NaN or infinity in the system or in the result.

Each case takes one of the bundled system files ``examples/*.yaml`` (the spec file is read with
:func:`mountlab.load_spec` against its system), applies one to three mutations drawn from a seeded
``random.Random`` (delete, duplicate or swap lines; numbers changed to extremes; units changed or
dropped; keys changed; truncation; non-UTF-8 bytes; YAML anchors, aliases and a small alias fan-out;
deep nesting), writes the bytes to a file beside a copy of the example's data file and loads it.

``MOUNTLAB_FUZZ_CASES`` sets the number of cases (2,000 by default; ``make fuzz`` runs 10^4).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import os
import random
import re
import shutil
import signal
import sys
import time
import traceback
import warnings
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import mountlab
from mountlab.assembly import methods_supported
from mountlab.errors import MountlabError

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
SEED = 20261216
CASES = int(os.environ.get("MOUNTLAB_FUZZ_CASES", "2000"))
# Wall-time budget of one case (load + modes). The examples load in ~30 ms and solve in ~5 ms; a fit at
# load time takes ~0.3 s. 5 s is two orders of magnitude above a normal case, so only a real hang (or
# an input whose cost is not bounded before work starts) exceeds it, even on a loaded 2-core machine.
TIME_BUDGET_S = 5.0
# A case that has not finished after this long is interrupted (SIGALRM) and recorded as a hang.
HARD_TIMEOUT_S = 10.0

SYSTEM_FILES = sorted(
    p for p in EXAMPLES.glob("*.yaml") if not p.name.endswith((".spec.yaml", "_study.yaml"))
)
SPEC_FILES = {p: EXAMPLES / p.name.replace(".spec.yaml", ".yaml") for p in EXAMPLES.glob("*.spec.yaml")}
DATA_FILES = sorted(EXAMPLES.glob("*.csv"))

EXTREME_NUMBERS = (
    "0",
    "-0",
    "-1",
    "1e300",
    "-1e300",
    "1e-300",
    "1e309",
    "nan",
    ".nan",
    "inf",
    "-inf",
    ".inf",
    "1" + "9" * 400,
    "0." + "0" * 300 + "1",
    "1e99999",
    "0x1F",
    "1_000",
)
UNITS = (
    "",
    "kg",
    "m",
    "mm",
    "N/mm",
    "N*s/m",
    "deg",
    "rad",
    "Hz",
    "s",
    "kg*m^2",
    "%",
    "furlong",
    "N/mm**-1",
    "9**9**5 N/m",  # ~0.7 s of pint; 9**9**9 hangs for minutes (reported, not fuzzed)
    "N/m/0",
    "m^1e300",
    "dimensionless",
    "degC",
    "N/mm N/mm",
)
KEYS = (
    "name",
    "body",
    "mass",
    "inertia",
    "cg",
    "excitation",
    "torque",
    "force",
    "point",
    "mounts",
    "position",
    "orientation",
    "axes",
    "u",
    "v",
    "w",
    "k",
    "c",
    "loss_factor",
    "table",
    "tf",
    "num",
    "den",
    "hydraulic",
    "k_r",
    "c_r",
    "m_M",
    "c_M",
    "k_M",
    "maxwell",
    "k0",
    "branches",
    "fit",
    "file",
    "model",
    "order",
    "band",
    "dofs",
    "units",
    "extrapolate",
    "xx",
    "xy",
    "f",
    "method",
    "<<",
    "",
    "ü",
    "1",
)
BAD_BYTES = (
    b"\xff",
    b"\xfe\xff",
    b"\xc3\x28",
    b"\x80",
    b"\xed\xa0\x80",
    b"\x00",
    b"\xef\xbb\xbf",
    b"\x1b[2J",
)
NUMBER = re.compile(r"(?<![\w.])[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?![\w.])")
QUANTITY = re.compile(r"(?<![\w.])([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?) ([A-Za-z%][\w*/^]*)")
KEY = re.compile(rb"^(\s*(?:- )?)([\w<]+):", re.MULTILINE)
INLINE_KEY = re.compile(rb"([{,] ?)(\w+):")


# --- mutations: bytes -> bytes ---------------------------------------------------------------------------


def _lines(data: bytes) -> list[bytes]:
    return data.split(b"\n")


def delete_line(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    del lines[rng.randrange(len(lines))]
    return b"\n".join(lines)


def duplicate_line(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    i = rng.randrange(len(lines))
    lines.insert(i, lines[i])
    return b"\n".join(lines)


def swap_lines(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
    lines[i], lines[j] = lines[j], lines[i]
    return b"\n".join(lines)


def _replace_match(data: bytes, pattern: re.Pattern[bytes], rng: random.Random, new: bytes) -> bytes:
    matches = list(pattern.finditer(data))
    if not matches:
        return data
    m = rng.choice(matches)
    return data[: m.start()] + new + data[m.end() :]


def extreme_number(data: bytes, rng: random.Random) -> bytes:
    pattern = re.compile(NUMBER.pattern.encode())
    return _replace_match(data, pattern, rng, rng.choice(EXTREME_NUMBERS).encode())


def change_unit(data: bytes, rng: random.Random) -> bytes:
    matches = list(re.finditer(QUANTITY.pattern.encode(), data))
    if not matches:
        return data
    m = rng.choice(matches)
    unit = rng.choice(UNITS).encode()
    new = m.group(1) + (b" " + unit if unit else b"")
    return data[: m.start()] + new + data[m.end() :]


def drop_unit(data: bytes, rng: random.Random) -> bytes:
    matches = list(re.finditer(QUANTITY.pattern.encode(), data))
    if not matches:
        return data
    m = rng.choice(matches)
    return data[: m.start()] + m.group(1) + data[m.end() :]


def change_key(data: bytes, rng: random.Random) -> bytes:
    matches = list(KEY.finditer(data)) + list(INLINE_KEY.finditer(data))
    if not matches:
        return data
    m = rng.choice(matches)
    key = rng.choice(KEYS).encode()
    if rng.random() < 0.3:
        key = m.group(2)[:-1] or b"x"  # a typo: last letter dropped
    return data[: m.start(2)] + key + data[m.end(2) :]


def truncate(data: bytes, rng: random.Random) -> bytes:
    return data[: rng.randrange(len(data) + 1)]


def insert_bad_bytes(data: bytes, rng: random.Random) -> bytes:
    i = rng.randrange(len(data) + 1)
    return data[:i] + rng.choice(BAD_BYTES) + data[i:]


def anchor_alias(data: bytes, rng: random.Random) -> bytes:
    """Put an anchor on one mapping value and an alias in place of another value (or a merge key)."""
    values = list(re.finditer(rb": (?=[\[{\w\"-])", data))
    if len(values) < 2:
        return data
    first, second = sorted(rng.sample(values, 2), key=lambda m: m.start())
    tail = data[second.end() :]
    end = re.search(rb"[\n,}]", tail)
    cut = len(tail) if end is None else end.start()
    if tail[:1] in (b"[", b"{"):  # a flow collection: replace up to the newline
        cut = tail.find(b"\n") if b"\n" in tail else len(tail)
    alias = b"*a" if rng.random() < 0.8 else b"*undefined"
    data = data[: second.end()] + alias + tail[cut:]
    return data[: first.end()] + b"&a " + data[first.end() :]


def alias_fanout(data: bytes, rng: random.Random) -> bytes:
    """A small 'billion laughs': levels of lists of aliases under a new key (10^levels leaves)."""
    levels = rng.randint(2, 5)
    lines = [b"lol0: &l0 [lol]"]
    for i in range(1, levels + 1):
        lines.append(b"lol%d: &l%d [" % (i, i) + b", ".join([b"*l%d" % (i - 1)] * 10) + b"]")
    where = rng.choice([0, len(data)])
    block = b"\n".join(lines) + b"\n"
    return block + data if where == 0 else data + b"\n" + block


def deep_nesting(data: bytes, rng: random.Random) -> bytes:
    depth = rng.choice([50, 150, 600])
    if rng.random() < 0.5:
        value = b"[" * depth + b"1" + b"]" * depth
    else:
        value = b"{a: " * depth + b"1" + b"}" * depth
    return _replace_match(data, re.compile(NUMBER.pattern.encode()), rng, value)


def change_indent(data: bytes, rng: random.Random) -> bytes:
    lines = _lines(data)
    i = rng.randrange(len(lines))
    lines[i] = (b" " * rng.randint(1, 3) + lines[i]) if rng.random() < 0.5 else lines[i].lstrip()
    return b"\n".join(lines)


MUTATIONS: tuple[Callable[[bytes, random.Random], bytes], ...] = (
    delete_line,
    duplicate_line,
    swap_lines,
    extreme_number,
    extreme_number,
    extreme_number,
    change_unit,
    drop_unit,
    change_key,
    truncate,
    insert_bad_bytes,
    anchor_alias,
    alias_fanout,
    deep_nesting,
    change_indent,
)


@dataclasses.dataclass(frozen=True)
class Case:
    index: int
    source: Path
    mutations: tuple[str, ...]
    data: bytes


def cases(n: int, seed: int = SEED) -> Iterator[Case]:
    rng = random.Random(seed)
    sources = [*SYSTEM_FILES, *SPEC_FILES]
    originals = {p: p.read_bytes() for p in sources}
    for index in range(n):
        source = rng.choice(sources)
        data = originals[source]
        names = []
        for _ in range(rng.choice((1, 1, 2, 3))):
            mutation = rng.choice(MUTATIONS)
            data = mutation(data, rng)
            names.append(mutation.__name__)
        yield Case(index, source, tuple(names), data)


# --- running a case -----------------------------------------------------------------------------------------


class Hang(Exception):
    """Raised by the alarm when a case exceeds HARD_TIMEOUT_S."""


@dataclasses.dataclass(frozen=True)
class Failure:
    case: Case
    kind: str  # "exception", "hang", "slow", "non-finite"
    detail: str

    @property
    def key(self) -> str:
        """Failing class: kind + exception type + message with numbers and quoted text blanked."""
        text = re.sub(r"'[^']*'|\"[^\"]*\"", "'…'", self.detail)
        text = re.sub(r"\d+(\.\d+)?(e[-+]?\d+)?", "N", text)
        return f"{self.kind}: {text[:120]}"


def non_finite_fields(obj: Any, prefix: str = "") -> list[str]:
    """Names of the numeric fields (arrays, floats) of a frozen result or model object that are not finite."""
    bad: list[str] = []
    if isinstance(obj, float | complex | np.floating | np.complexfloating):
        if not np.isfinite(obj):
            bad.append(prefix)
    elif isinstance(obj, np.ndarray):
        if obj.dtype.kind in "fc" and not np.all(np.isfinite(obj)):
            bad.append(prefix)
    elif isinstance(obj, tuple | list):
        for i, item in enumerate(obj):
            bad += non_finite_fields(item, f"{prefix}[{i}]")
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        for field in dataclasses.fields(obj):
            if field.name.startswith("_"):
                continue
            bad += non_finite_fields(getattr(obj, field.name), f"{prefix}.{field.name}")
        rational = getattr(obj, "transfer_function", None)
        if callable(rational) and obj.__class__.__name__ in ("Hydraulic", "Maxwell"):
            try:
                bad += non_finite_fields(rational(), f"{prefix}.transfer_function()")
            except MountlabError:
                pass
    return bad


# Frequencies of the cheap Method I check [Hz]: below, among and above the examples' modes.
FRF_HZ = np.array([1.0, 10.0, 100.0])


def analyse(system: mountlab.System, stage: list[str]) -> list[str]:
    """Run the default modes, Method II modes where every element has a K(s), and Method I at FRF_HZ;
    the non-finite fields of the first result that has any. ``stage[0]`` names the analysis running."""
    runs: list[tuple[str, Callable[[], Any]]] = [("modes", lambda: mountlab.modes(system))]
    if "tf" in methods_supported(system):
        runs.append(("modes tf", lambda: mountlab.modes(system, method="tf")))
    runs.append(("frf", lambda: mountlab.frf(system, FRF_HZ)))
    for name, run in runs:
        stage[0] = name
        try:
            bad = non_finite_fields(run(), name)
        except MountlabError:
            continue  # a clean refusal of this analysis; the others still run
        if bad:
            return bad
    return []


@functools.cache
def _spec_system(path: Path) -> mountlab.System:
    """The (unmutated) system a spec file belongs to, loaded once: systems are frozen."""
    return mountlab.load(path)


def _alarm(signum: int, frame: Any) -> None:
    raise Hang(f"no result after {HARD_TIMEOUT_S:.0f} s")


def run_case(case: Case, workdir: Path) -> Failure | None:
    """Load the mutated file (and analyse it); a Failure when the contract is broken, else None."""
    path = workdir / case.source.name
    path.write_bytes(case.data)
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, HARD_TIMEOUT_S)
    start = time.perf_counter()
    stage = ["load"]
    try:
        with warnings.catch_warnings():
            # Warnings (extrapolation, non-causal elements, numpy overflow) are not part of the contract;
            # what they lead to is: an exception, or a non-finite number, both caught below.
            warnings.simplefilter("ignore")
            if case.source in SPEC_FILES:
                system = _spec_system(SPEC_FILES[case.source])
                stage[0] = "load_spec"
                spec = mountlab.load_spec(path, system)
                bad = non_finite_fields(spec, "spec")
            else:
                system = mountlab.load(path)
                bad = non_finite_fields(system, "system")
                if not bad:
                    bad = analyse(system, stage)
        if bad:
            return Failure(case, "non-finite", f"{stage[0]}: {', '.join(bad[:3])}")
    except MountlabError:
        pass
    except Hang as exc:
        return Failure(case, "hang", f"{stage[0]}: {exc}")
    except (Exception, RecursionError) as exc:
        frame = traceback.extract_tb(exc.__traceback__)[-1]
        where = f"{Path(frame.filename).name}:{frame.name}"
        return Failure(case, "exception", f"{stage[0]}: {type(exc).__name__} in {where}: {exc}")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)
    elapsed = time.perf_counter() - start
    if elapsed > TIME_BUDGET_S:
        return Failure(case, "slow", f"{stage[0]}: {elapsed:.1f} s > budget {TIME_BUDGET_S} s")
    return None


def run_fuzz(n: int, workdir: Path, seed: int = SEED) -> list[Failure]:
    for data_file in DATA_FILES:
        shutil.copy(data_file, workdir / data_file.name)
    failures = []
    for case in cases(n, seed):
        failure = run_case(case, workdir)
        if failure is not None:
            failures.append(failure)
    return failures


def summary(failures: list[Failure]) -> str:
    by_key: dict[str, list[Failure]] = {}
    for failure in failures:
        by_key.setdefault(failure.key, []).append(failure)
    parts = []
    for key, group in sorted(by_key.items(), key=lambda kv: -len(kv[1])):
        first = min(group, key=lambda f: len(f.case.data))
        parts.append(
            f"{len(group)} x {key}\n    e.g. case {first.case.index} ({first.case.source.name}, "
            f"{'+'.join(first.case.mutations)}): {first.detail[:200]}"
        )
    return "\n".join(parts)


# --- the tests ----------------------------------------------------------------------------------------------


def test_the_mutations_change_the_files() -> None:
    """The fuzzer is not a no-op: most cases differ from their source, and every mutation kind is drawn."""
    drawn = list(cases(300))
    changed = sum(case.data != case.source.read_bytes() for case in drawn)
    assert changed >= 0.9 * len(drawn)
    kinds = {name for case in drawn for name in case.mutations}
    assert kinds == {m.__name__ for m in MUTATIONS}


def test_the_contract_check_sees_a_failure(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """run_case passes a clean example and reports another exception, a hang and a non-finite number,
    so the fuzz test can fail."""
    source = SYSTEM_FILES[0]
    case = Case(0, source, (), source.read_bytes())
    assert run_case(case, tmp_path) is None
    good = mountlab.load(source)

    def raises(path: Path) -> mountlab.System:
        raise KeyError("boom")

    monkeypatch.setattr(mountlab, "load", raises)
    failure = run_case(case, tmp_path)
    assert failure is not None and failure.kind == "exception" and "KeyError" in failure.detail

    def nan_mass(path: Path) -> mountlab.System:
        return dataclasses.replace(good, body=mountlab.Body(math.nan, np.eye(3)))

    monkeypatch.setattr(mountlab, "load", nan_mass)
    failure = run_case(case, tmp_path)
    assert failure is not None and failure.kind == "non-finite" and "system.body.mass" in failure.detail

    def hangs(path: Path) -> mountlab.System:
        time.sleep(60.0)
        return good

    monkeypatch.setattr(mountlab, "load", hangs)
    monkeypatch.setattr(sys.modules[__name__], "HARD_TIMEOUT_S", 0.2)
    failure = run_case(case, tmp_path)
    assert failure is not None and failure.kind == "hang"


# The classes this test found on 2026-12-16 (nesting deeper than ruamel's recursion, 400-digit numbers,
# 1e300 positions and damping, 1e-300 kg inertia-track masses, an infinite idle speed) are fixed; each has
# a fixture or a test of its own (tests/test_input_limits.py, tests/test_numerics_hardening.py).
def test_fuzz_file_layer(tmp_path: Path) -> None:
    """Every mutated example gives a result or a MountlabError, within the time budget, with no NaN."""
    start = time.perf_counter()
    failures = run_fuzz(CASES, tmp_path)
    elapsed = time.perf_counter() - start
    assert not failures, (
        f"{len(failures)} of {CASES} cases broke the contract ({elapsed:.1f} s):\n{summary(failures)}"
    )


if __name__ == "__main__":  # pragma: no cover - a report for humans: python tests/test_fuzz.py [N]
    import tempfile

    n = int(sys.argv[1]) if len(sys.argv) > 1 else CASES
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        found = run_fuzz(n, Path(tmp))
        print(f"{n} cases in {time.perf_counter() - t0:.1f} s, {len(found)} failures")
        print(summary(found))
