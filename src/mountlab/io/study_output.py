"""Study results on disk: one Parquet file per chunk, written atomically, and a manifest.

Folder layout::

    manifest.json          identity of the study, variant and chunk counts, columns
    chunk-000000.parquet   variants 0 .. chunk-1
    ...
    summary.json           the summary, once every chunk is written

A chunk file is written to a temporary file beside it and renamed, so a file that exists is complete; a
study that stopped (a killed run) resumes with ``resume=True``, which keeps the chunks that exist. A
folder that holds another study's manifest, or chunk files without a manifest, is refused.
"""

from __future__ import annotations

import json
import os
import re
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from mountlab.errors import InputError, SourceLocation
from mountlab.io.results import write_atomic

__all__ = ["MANIFEST", "ParquetStore", "chunk_name", "read_chunk"]

MANIFEST = "manifest.json"
SUMMARY = "summary.json"
_CHUNK = re.compile(r"^chunk-(\d{6,})\.parquet$")
# The temporary file of a chunk being written by process PID (see :meth:`ParquetStore.write`).
_TEMP = re.compile(r"^\.chunk-\d{6,}\.parquet\.(\d+)\.tmp$")


def chunk_name(index: int) -> str:
    return f"chunk-{index:06d}.parquet"


def read_chunk(path: Path) -> Any:
    """The table of one chunk file (a ``pyarrow.Table``).

    Raises
    ------
    InputError
        The file is damaged (truncated, not Parquet): naming it and how to recompute it.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        return pq.read_table(path)
    except (pa.ArrowException, OSError) as exc:
        raise InputError(
            f"the study's chunk file is damaged or incomplete (not a readable Parquet file: "
            f"{type(exc).__name__}); delete it and rerun "
            f"`mountlab study STUDY_FILE --out {path.parent} --resume` to recompute it",
            SourceLocation(file=str(path)),
        ) from None


class ParquetStore:
    """A study's output folder (the ``ChunkSink`` of :func:`mountlab.design._study.study`).

    Parameters
    ----------
    folder : path
        Created if missing (its parent must exist); :meth:`discard` removes it again if the study fails
        before its first chunk.
    identity : str
        Digest of the study (``StudySpec.identity``).
    n_variants, chunk : int
    resume : bool
        Keep the chunks of a matching earlier run; without it a folder with a manifest is refused.

    Raises
    ------
    InputError
        The folder is a file, holds another study (or chunk files without a manifest), its parent does
        not exist, or it is not writable.
    """

    def __init__(
        self, folder: str | Path, identity: str, n_variants: int, chunk: int, *, resume: bool = False
    ) -> None:
        self.folder = Path(folder)
        where = SourceLocation(field="--out")
        if self.folder.exists() and not self.folder.is_dir():
            raise InputError(f"{self.folder} is not a folder; give a folder for the results", where)
        if not self.folder.exists() and not self.folder.parent.is_dir():  # as every other output
            raise InputError(
                f"{self.folder}: the folder {str(self.folder.parent)!r} does not exist; create it or write "
                "elsewhere",
                where,
            )
        self._created = not self.folder.exists()
        self._wrote_manifest = False
        self.n_variants, self.chunk = int(n_variants), int(chunk)
        self.n_chunks = -(-self.n_variants // self.chunk)
        self.manifest: dict[str, object] = {
            "format": "mountlab-study-1",
            "identity": identity,
            "n_variants": int(n_variants),
            "chunk": int(chunk),
            "n_chunks": -(-int(n_variants) // int(chunk)),
        }
        path = self.folder / MANIFEST
        chunks = self._chunk_files()
        if path.exists():
            try:
                old = json.loads(path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                old = None
            if not resume:
                raise InputError(
                    f"{self.folder} already holds a study ({MANIFEST}); pass --resume to continue it, or "
                    "give another folder",
                    where,
                )
            if not isinstance(old, dict) or any(old.get(k) != v for k, v in self.manifest.items()):
                raise InputError(self._mismatch(old), where)
            self._remove_stale_temporaries()
        elif chunks:
            raise InputError(
                f"{self.folder} holds chunk files but no {MANIFEST}; give an empty or new folder", where
            )
        try:
            self.folder.mkdir(exist_ok=True)
            if not path.exists():
                write_atomic(path, json.dumps(self.manifest, indent=1) + "\n")
                self._wrote_manifest = True
        except OSError as exc:
            raise InputError(f"cannot write in {self.folder}: {exc.strerror}", where) from None
        except InputError as exc:  # the manifest's temporary file: name the option, not the manifest
            self.discard()
            reason = exc.message.rsplit(": ", 1)[-1]
            raise InputError(f"cannot write in {self.folder}: {reason}", where) from None

    def _remove_stale_temporaries(self) -> None:
        """Temporary chunk files of a run that was killed while it wrote them (SIGKILL, power loss): the
        writing process no longer exists, so nothing will rename them. Those of a running process stay."""
        for entry in self.folder.iterdir():
            match = _TEMP.match(entry.name)
            if not match or not entry.is_file():
                continue
            try:
                os.kill(int(match.group(1)), 0)
            except ProcessLookupError:
                entry.unlink(missing_ok=True)
            except (OverflowError, OSError):
                continue  # another user's live process, or not a process id: leave it

    def _mismatch(self, old: object) -> str:
        """Why a folder's manifest is not this study's, and what would continue it."""
        head = f"{self.folder} holds a different study"
        if not isinstance(old, dict):
            return f"{head} (its {MANIFEST} is not readable); give another folder"
        if old.get("identity") == self.manifest["identity"] and old.get("chunk") != self.manifest["chunk"]:
            return (
                f"{self.folder} holds this study in chunks of {old.get('chunk')} variants, not "
                f"{self.manifest['chunk']}; pass --chunk {old.get('chunk')} to continue it, or give another folder"
            )
        return (
            f"{head} (its manifest does not match this study file, its system files, the sample count and "
            "the mountlab version); give another folder"
        )

    def discard(self) -> None:
        """Undo this store's traces if no chunk file exists (a study that failed before its first chunk):
        the manifest it wrote, and the folder if it made it, so that a corrected rerun is not refused."""
        if self._chunk_files():
            return
        if self._wrote_manifest:
            (self.folder / MANIFEST).unlink(missing_ok=True)
            self._wrote_manifest = False
        if self._created:
            try:
                self.folder.rmdir()  # only if empty: nothing else is removed
            except OSError:
                pass
            self._created = False

    def _chunk_files(self) -> dict[int, Path]:
        if not self.folder.is_dir():
            return {}
        out = {}
        for entry in self.folder.iterdir():
            match = _CHUNK.match(entry.name)
            if match and entry.is_file():
                out[int(match.group(1))] = entry
        return out

    def completed(self) -> set[int]:
        """Chunks whose file exists and holds the expected number of rows."""
        import pyarrow.parquet as pq

        done = set()
        n, chunk = self.n_variants, self.chunk
        for index, path in self._chunk_files().items():
            expected = min(chunk, n - index * chunk)
            try:
                rows = pq.ParquetFile(path).metadata.num_rows
            except Exception:  # an unreadable file is recomputed
                continue
            if rows == expected:
                done.add(index)
        return done

    def write(self, index: int, columns: dict[str, NDArray[Any]]) -> None:
        """Write chunk ``index`` to a temporary file and rename it into place."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.table({name: pa.array(np.asarray(col)) for name, col in columns.items()})
        # Dictionary encoding only where values repeat (flags, indices): on the float columns it was
        # tried and abandoned page by page, 60 % of the write's CPU (in the process that feeds the
        # workers), for files 20 % larger.
        repeating = [name for name, col in columns.items() if np.asarray(col).dtype.kind != "f"]
        final = self.folder / chunk_name(index)
        temp = final.with_name(f".{final.name}.{os.getpid()}.tmp")
        try:
            pq.write_table(table, temp, use_dictionary=repeating)
            os.replace(temp, final)
        finally:
            temp.unlink(missing_ok=True)

    def read(self) -> dict[str, NDArray[Any]]:
        """Every chunk, concatenated in chunk order, as numpy columns."""
        import pyarrow as pa

        files = self._chunk_files()
        tables = [read_chunk(files[i]) for i in sorted(files) if i < self.n_chunks]
        table = pa.concat_tables(tables)
        return {name: table.column(name).to_numpy() for name in table.column_names}

    def write_summary(self, summary: dict[str, Any]) -> None:
        write_atomic(self.folder / SUMMARY, json.dumps(summary, indent=1) + "\n")
