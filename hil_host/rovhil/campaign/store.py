"""The results table, written incrementally so that a crash loses nothing.

Parquet (default): RESULTS is a directory (a Parquet dataset that pyarrow, pandas, polars or
DuckDB read as one table) of ``part-NNNNNN.parquet`` files. Every finished run is first
appended to ``RESULTS/_journal.jsonl`` (one JSON line, flushed to the OS: it survives a crash
or kill of the process; parts are fsync'ed), and the journal is
turned into a new part every ``flush_rows`` rows or ``flush_s`` seconds and at the end; a part
is written to a temporary name and renamed, so it is either whole or absent. On opening, rows
left in the journal by a crash are recovered. Files starting with ``_`` are ignored by Parquet
readers, so the journal never shows up as data.

CSV (``--format csv`` or a RESULTS path ending in ``.csv``): one file, one row appended and
flushed (to the OS) per run; its columns are fixed when the file is created (a half-written
last line after a crash is dropped on reading).

A key can appear twice (``--retry-failed`` re-runs failed rows); readers keep the last row.
"""

from __future__ import annotations

import csv
import json
import os
import time
from pathlib import Path
from typing import Any, Iterable, Sequence

import pyarrow as pa
import pyarrow.parquet as pq

JOURNAL = "_journal.jsonl"
STRING_COLUMNS = {"key", "case_key", "scenario", "scenario_name", "controller", "gains",
                  "status", "error", "rov_sil_id"}
INT_COLUMNS = {"index", "sample", "seed", "exit_code"}


def rows_to_table(rows: Sequence[dict[str, Any]]) -> pa.Table:
    cols: dict[str, None] = {}
    for r in rows:
        for k in r:
            cols.setdefault(k, None)
    data = {}
    for c in cols:
        vals = [r.get(c) for r in rows]
        if c in STRING_COLUMNS:
            data[c] = pa.array([None if v is None else str(v) for v in vals], pa.string())
        elif c in INT_COLUMNS:
            data[c] = pa.array([None if v is None else int(v) for v in vals], pa.int64())
        elif all(v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))
                 for v in vals):
            data[c] = pa.array([None if v is None else float(v) for v in vals], pa.float64())
        else:
            data[c] = pa.array([None if v is None else str(v) for v in vals], pa.string())
    return pa.table(data)


def dedupe_last(rows: Iterable[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per key, the last one written (rows without a key are kept)."""
    by_key: dict[Any, dict[str, Any]] = {}
    n = 0
    for r in rows:
        k = r.get("key")
        if k is None:
            k = ("\x00", n)
            n += 1
        by_key.pop(k, None)
        by_key[k] = r
    return list(by_key.values())


class ParquetStore:
    def __init__(self, path: str | Path, flush_rows: int = 50, flush_s: float = 10.0) -> None:
        self.path = Path(path)
        self.path.mkdir(parents=True, exist_ok=True)
        self.flush_rows, self.flush_s = flush_rows, flush_s
        self._buffer: list[dict[str, Any]] = []
        self._last_flush = time.monotonic()
        self._rows = self._read_parts()
        recovered = self._read_journal()
        if recovered:
            self._buffer = recovered
            self.flush()
        self._journal = open(self.path / JOURNAL, "a", encoding="utf-8")

    def _parts(self) -> list[Path]:
        return sorted(self.path.glob("part-*.parquet"))

    def _read_parts(self) -> list[dict[str, Any]]:
        rows: list[dict[str, Any]] = []
        for p in self._parts():
            rows += pq.read_table(p).to_pylist()
        return rows

    def _read_journal(self) -> list[dict[str, Any]]:
        j = self.path / JOURNAL
        if not j.exists():
            return []
        rows = []
        for line in j.read_text(encoding="utf-8").splitlines():
            try:
                rows.append(json.loads(line))
            except ValueError:
                pass  # a line cut by a crash
        return rows

    def rows(self) -> list[dict[str, Any]]:
        return dedupe_last(self._rows + self._buffer)

    def append(self, row: dict[str, Any]) -> None:
        # flush() hands the line to the OS: it survives a crash or kill of this process. The
        # fsync (against a power cut) is done per part, not per row: it costs milliseconds.
        self._journal.write(json.dumps(row) + "\n")
        self._journal.flush()
        self._buffer.append(row)
        if (len(self._buffer) >= self.flush_rows
                or time.monotonic() - self._last_flush >= self.flush_s):
            self.flush()

    def flush(self) -> None:
        if self._buffer:
            parts = self._parts()
            n = int(parts[-1].stem.split("-")[1]) + 1 if parts else 0
            final = self.path / f"part-{n:06d}.parquet"
            tmp = self.path / f"_tmp-{n:06d}.parquet"
            pq.write_table(rows_to_table(self._buffer), tmp)
            with open(tmp, "rb") as f:
                os.fsync(f.fileno())
            os.replace(tmp, final)
            self._rows += self._buffer
            self._buffer = []
            # the journal's rows are now in a part: start it afresh
            if getattr(self, "_journal", None) is not None:
                self._journal.truncate(0)
                self._journal.seek(0)
                self._journal.flush()
            else:
                (self.path / JOURNAL).write_text("")
        self._last_flush = time.monotonic()

    def close(self) -> None:
        self.flush()
        self._journal.close()


class CsvStore:
    def __init__(self, path: str | Path, columns: Sequence[str] = ()) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._rows = read_csv_rows(self.path) if self.path.exists() else []
        if self.path.exists() and self.path.stat().st_size > 0:
            with open(self.path, newline="", encoding="utf-8") as f:
                self.columns = next(csv.reader(f))
            self._f = open(self.path, "a", newline="", encoding="utf-8")
            self._drop_partial_line()
        else:
            self.columns = list(dict.fromkeys(columns))
            self._f = open(self.path, "w", newline="", encoding="utf-8")
            csv.writer(self._f).writerow(self.columns)
            self._f.flush()
        self._w = csv.DictWriter(self._f, self.columns, extrasaction="ignore", restval="")

    def _drop_partial_line(self) -> None:
        data = self.path.read_bytes()
        if data and not data.endswith(b"\n"):
            cut = data.rfind(b"\n") + 1
            self._f.truncate(cut)
            self._f.seek(cut)

    def rows(self) -> list[dict[str, Any]]:
        return dedupe_last(self._rows)

    def append(self, row: dict[str, Any]) -> None:
        self._w.writerow({k: ("" if v is None else v) for k, v in row.items()})
        self._f.flush()
        self._rows.append(row)

    def flush(self) -> None:
        self._f.flush()

    def close(self) -> None:
        self._f.close()


def _convert(col: str, v: str) -> Any:
    if col in STRING_COLUMNS:
        return v
    if v == "":
        return None
    try:
        return int(v) if col in INT_COLUMNS else float(v)
    except ValueError:
        return v


def read_csv_rows(path: str | Path) -> list[dict[str, Any]]:
    rows = []
    with open(path, newline="", encoding="utf-8") as f:
        reader = csv.DictReader(f)
        for r in reader:
            if None in r or any(v is None for v in r.values()):
                continue  # a line cut by a crash
            rows.append({k: _convert(k, v) for k, v in r.items()})
    return rows


def is_csv(path: str | Path, fmt: str | None = None) -> bool:
    return fmt == "csv" if fmt else str(path).lower().endswith(".csv")


def open_store(path: str | Path, fmt: str | None = None, columns: Sequence[str] = (),
               flush_rows: int = 50, flush_s: float = 10.0) -> ParquetStore | CsvStore:
    if is_csv(path, fmt):
        return CsvStore(path, columns)
    return ParquetStore(path, flush_rows=flush_rows, flush_s=flush_s)


def read_rows(path: str | Path) -> list[dict[str, Any]]:
    """All rows of a results table (Parquet directory or file, or CSV), one per key."""
    p = Path(path)
    if is_csv(p):
        return dedupe_last(read_csv_rows(p))
    if p.is_file():
        return dedupe_last(pq.read_table(p).to_pylist())
    if not p.is_dir():
        raise FileNotFoundError(f"no results table at {p}")
    rows: list[dict[str, Any]] = []
    for part in sorted(p.glob("part-*.parquet")):
        rows += pq.read_table(part).to_pylist()
    j = p / JOURNAL
    if j.exists():
        for line in j.read_text(encoding="utf-8").splitlines():
            try:
                rows.append(json.loads(line))
            except ValueError:
                pass
    return dedupe_last(rows)


def read_table(path: str | Path) -> pa.Table:
    return rows_to_table(read_rows(path))
