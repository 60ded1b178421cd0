"""Fuzz test of the deck reader: seeded random mutations of the example deck end in a System (whose modes
are finite or refused with a mountlab error) or in one mountlab error, never in another exception."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pytest

import mountlab
from mountlab.errors import MountlabError
from mountlab.io.nastran import read_bdf

DECK = Path(__file__).resolve().parents[1] / "examples" / "park_singh_sec52_rubber.bdf"
CASES = int(os.environ.get("MOUNTLAB_NASTRAN_FUZZ_CASES", "400"))
CHARACTERS = [*"0189.-+ ,*$Ex\t", "ENDT", "THRU", "123456", "1.+40", "-1."]


def _mutate(lines: list[str], rng: np.random.Generator) -> list[str]:
    lines = list(lines)
    for _ in range(int(rng.integers(1, 4))):
        kind = int(rng.integers(0, 5))
        i = int(rng.integers(0, len(lines)))
        if kind == 0 and len(lines) > 1:
            del lines[i]
        elif kind == 1:
            lines.insert(i, lines[int(rng.integers(0, len(lines)))])
        elif kind == 2 and lines[i]:
            j = int(rng.integers(0, len(lines[i])))
            new = CHARACTERS[int(rng.integers(0, len(CHARACTERS)))]
            lines[i] = lines[i][:j] + new + lines[i][j + 1 :]
        elif kind == 3:
            k = int(rng.integers(0, len(lines)))
            lines[i], lines[k] = lines[k], lines[i]
        else:
            lines = lines[: max(1, i)]
    return lines


@pytest.mark.parametrize("block", range(4))
def test_mutated_decks_end_in_a_result_or_a_mountlab_error(tmp_path: Path, block: int) -> None:
    original = DECK.read_text(encoding="utf-8").splitlines()
    rng = np.random.default_rng(1000 + block)
    failures: list[str] = []
    for case in range(CASES // 4):
        path = tmp_path / f"case{case}.bdf"
        text = "\n".join(_mutate(original, rng)) + "\n"
        path.write_text(text, encoding="utf-8")
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                system = read_bdf(path, units="mm-t-s")
                result = mountlab.modes(system, "real")
            assert np.all(np.isfinite(result.natural_frequencies_hz))
        except MountlabError as exc:
            assert str(exc).count("\n") == 0, str(exc)
        except Exception as exc:  # the point of the test: any other exception is a failure
            failures.append(f"{type(exc).__name__}: {exc}\n{text}")
    assert not failures, failures[0]
