"""Reading a finished study's results folder (the ``--out`` folder of ``mountlab study``).

The folder holds ``manifest.json``, ``chunk-NNNNNN.parquet`` (see :mod:`mountlab.io.study_output`) and
``summary.json`` (the ``mountlab study --json`` document, written once every chunk is). A report reads it
with :func:`read_study_folder`; the variants come back as numpy columns, the summary as the document.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation
from mountlab.io.study_output import _CHUNK, MANIFEST, SUMMARY, read_chunk

__all__ = ["StudyFolder", "read_study_folder"]

FORMAT = "mountlab-study-1"


@dataclass(frozen=True, eq=False)
class StudyFolder:
    """A study's results as stored.

    Attributes
    ----------
    folder : Path
    manifest : dict
        ``manifest.json``: format, identity, n_variants, chunk, n_chunks.
    summary : dict
        ``summary.json``: the ``mountlab study --json`` document (``summary`` holds the statistics,
        requirements and sensitivities).
    columns : dict of str to ndarray
        One row per variant, in variant order: ``variant``, the parameters, the outputs,
        ``tracking_ambiguous``.
    """

    folder: Path
    manifest: dict[str, Any]
    summary: dict[str, Any]
    columns: dict[str, NDArray[Any]]

    @property
    def n_variants(self) -> int:
        return int(self.manifest["n_variants"])

    @property
    def unambiguous(self) -> NDArray[np.bool_]:
        """The rows the statistics use (mode tracking unambiguous)."""
        return ~np.asarray(self.columns["tracking_ambiguous"], dtype=bool)


def _json(path: Path, what: str, where: SourceLocation) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read the study's {what} {path}: {exc}", where) from None
    if not isinstance(data, dict):
        raise InputError(f"the study's {what} {path} is not a JSON object", where)
    return data


def read_study_folder(folder: str | Path) -> StudyFolder:
    """The results in ``folder`` (the ``--out`` of a finished ``mountlab study``).

    Raises
    ------
    InputError
        Not a folder, no manifest (not a study's folder), no summary (the study has not finished: run it
        again with ``--resume``), a chunk missing, damaged or of the wrong length, or pyarrow not installed.
    """
    path = Path(folder)
    where = SourceLocation(file=str(path), field="--study")
    if not path.is_dir():
        raise InputError(f"{path} is not a folder; give the --out folder of a finished mountlab study", where)
    if not (path / MANIFEST).is_file():
        raise InputError(
            f"{path} holds no {MANIFEST}, so it is not a study's results folder; give the --out folder of "
            "mountlab study",
            where,
        )
    manifest = _json(path / MANIFEST, "manifest", where)
    if manifest.get("format") != FORMAT:
        raise InputError(
            f"{path / MANIFEST} is not a {FORMAT} manifest (format {manifest.get('format')!r})", where
        )
    if not (path / SUMMARY).is_file():
        raise InputError(
            f"the study in {path} has not finished (no {SUMMARY}); run mountlab study again with --resume",
            where,
        )
    summary = _json(path / SUMMARY, "summary", where)
    try:
        import pyarrow as pa
    except ImportError:
        raise InputError(
            "reading study results needs pyarrow; install mountlab with the study extra: "
            "pip install 'mountlab[study]'",
            where,
        ) from None
    n_variants, n_chunks = int(manifest["n_variants"]), int(manifest["n_chunks"])
    files = {}
    for entry in path.iterdir():
        match = _CHUNK.match(entry.name)
        if match and entry.is_file():
            files[int(match.group(1))] = entry
    missing = [i for i in range(n_chunks) if i not in files]
    if missing:
        raise InputError(
            f"the study in {path} lacks chunk {missing[0]} of {n_chunks}; run mountlab study again with --resume",
            where,
        )
    table = pa.concat_tables([read_chunk(files[i]) for i in range(n_chunks)])
    if table.num_rows != n_variants:
        raise InputError(
            f"the study in {path} holds {table.num_rows} variants, its manifest says {n_variants}", where
        )
    columns = {name: table.column(name).to_numpy() for name in table.column_names}
    if "tracking_ambiguous" not in columns:
        raise InputError(
            f"the study in {path} has no tracking_ambiguous column; is it from this mountlab?", where
        )
    return StudyFolder(folder=path, manifest=manifest, summary=summary, columns=columns)
