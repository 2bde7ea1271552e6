"""The results writer (schema 1): one trace CSV and one record file per run, an index of the records, and
summary.json built from the index. Schema 1 may gain fields; it never renames or drops one.

What each file needs, and gets (bench.results.storage):
- a trace and a record: replaced atomically, the trace first, so a record on disk marks a finished run whose
  trace is whole; they are what `--resume` reads. A finished run survives the death of any process at once,
  and a power cut after the next sync (at most every SYNC_INTERVAL_S, and at the end);
- index.jsonl: the records in the order they came, appended a line each (a torn last line is ignored): so
  that the parent's cost per run stays constant, holding no record in memory and rewriting nothing;
- summary.json: built from the index at the end, on an interrupt and on demand (`write_summary`), atomically;
  a crash may lose it (the records stay, and `--resume` builds it again).
"""

from __future__ import annotations

import datetime as dt
import json
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from bench import __version__
from bench.results.keys import code_version
from bench.results.schema import (
    INDEX_FILE,
    RECORDS_DIR,
    SCHEMA_VERSION,
    SUMMARY_FILE,
    TRACES_DIR,
    record_filename,
)
from bench.results.storage import open_replacing, sync_filesystem, write_text_replacing
from bench.sim.physics import pybullet_version
from bench.util.jsonsafe import json_safe


class ResultsWriter:
    """The results directory: traces, one record file per finished run, the index, and summary.json.

    Per record the parent writes its files and one index line, and keeps only where that line is: its cost
    does not grow with the run count. summary.json lists the records in job order.
    """

    SYNC_INTERVAL_S = 1.0
    SYNC_COST_FACTOR = 20.0  # a sync waits at least this many times the last one's cost: at most 1/20 of the time

    def __init__(self, out_dir: Path):
        self.out_dir = out_dir
        self.created = dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")
        self._lines: dict[int, tuple[int, int, Path]] = {}  # job index -> its index line (offset, length), its file
        self._index_bytes: int | None = None  # the index's length; None: not started (a writer that only reads)
        self._next_sync = time.monotonic() + self.SYNC_INTERVAL_S
        (out_dir / TRACES_DIR).mkdir(parents=True, exist_ok=True)
        (out_dir / RECORDS_DIR).mkdir(exist_ok=True)

    def __len__(self) -> int:
        """How many records this writer took (finished and resumed)."""
        return len(self._lines)

    @property
    def runs(self) -> list[dict[str, Any]]:
        """The records so far, in job order (read back from the index)."""
        return [json.loads(line)["record"] for line, _ in self._index_lines()]

    def add_record(self, record: dict[str, Any], trace_text: str | None = None, *, index: int | None = None):
        """Write a finished run: its trace (if given), then its record file; then take it into the index."""
        if trace_text is not None:
            write_text_replacing(self.out_dir / record["trace"], trace_text)
        try:  # most records hold no nan or inf: json_safe's walk is needed only if one does
            safe, text = record, json.dumps(record, indent=2, allow_nan=False)
        except ValueError:
            safe = json_safe(record)
            text = json.dumps(safe, indent=2, allow_nan=False)
        path = self.record_path(record["scenario"], record["controller"], record["seed"], record.get("variant"))
        write_text_replacing(path, text + "\n")
        self._take(safe, index, path)
        if time.monotonic() >= self._next_sync:
            self.sync()
        return record

    def keep(self, record: dict[str, Any], *, index: int | None = None) -> None:
        """Take a record (already on disk) into the summary at its job index (default: after the others)."""
        record = json_safe(record)
        path = self.record_path(record["scenario"], record["controller"], record["seed"], record.get("variant"))
        self._take(record, index, path)

    def _take(self, safe: dict[str, Any], index: int | None, record_file: Path) -> None:
        """Append the record's line to the index; remember where it is, and the record's file."""
        index = len(self._lines) if index is None else index
        line = json.dumps({"index": index, "record": safe}, allow_nan=False).encode("utf-8") + b"\n"
        offset = self._index_bytes or 0
        with open(self.out_dir / INDEX_FILE, "wb" if self._index_bytes is None else "ab") as index_file:
            index_file.write(line)  # a whole line as it comes: a crash tears at most the last
        self._index_bytes = offset + len(line)
        self._lines[index] = (offset, len(line), record_file)

    def _index_lines(self) -> Iterator[tuple[bytes, Path]]:
        """The records' index lines, in job order, each with its record's file."""
        if not self._lines:
            return
        with open(self.out_dir / INDEX_FILE, "rb") as index:
            for job in sorted(self._lines):
                offset, length, record_file = self._lines[job]
                index.seek(offset)
                yield index.read(length), record_file

    def _record_texts(self) -> Iterator[str]:
        """Each record in job order as json.dumps(record, indent=2) writes it: its record file's text, which is
        that already (indenting is the costly part of a record's JSON), if the file still holds this record;
        else dumped again from the index."""
        for line, record_file in self._index_lines():
            record = json.loads(line)["record"]
            try:
                text = record_file.read_text(encoding="utf-8").removesuffix("\n")
                if json.loads(text) == record:
                    yield text
                    continue
            except (OSError, ValueError):
                pass
            yield json.dumps(record, indent=2, allow_nan=False)

    def record_path(self, scenario: str, controller: str, seed: int, variant: str | None = None) -> Path:
        return self.out_dir / RECORDS_DIR / record_filename(scenario, controller, seed, variant)

    def completed(
        self, scenario: str, controller: str, seed: int, key: str, variant: str | None = None
    ) -> dict[str, Any] | None:
        """The record of a run finished earlier in this directory with this key, if any (for --resume).

        Crashed runs do not count (the crash may have been the machine's), nor a record whose trace is gone.
        """
        try:
            record = json.loads(self.record_path(scenario, controller, seed, variant).read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(record, dict) or record.get("key") != key or record.get("status") in (None, "crashed"):
            return None
        trace = record.get("trace")
        if trace is not None and not (self.out_dir / trace).is_file():
            return None
        return record

    def header(self) -> dict[str, Any]:
        """summary.json's fields before its runs, in its order."""
        return {
            "schema": SCHEMA_VERSION,
            "touchbench_version": __version__,
            "code_version": code_version(),
            "pybullet_version": pybullet_version(),
            "created": self.created,
        }

    def summary(self) -> dict[str, Any]:
        return {**self.header(), "runs": self.runs}

    def write_summary(self) -> None:
        """Build summary.json from the index (the text of json.dumps(summary, indent=2), byte for byte, written
        a record at a time), then make the results durable."""
        with open_replacing(self.out_dir / SUMMARY_FILE) as out:
            write_summary_text(out, self.header(), self._record_texts())
        self.sync()

    def sync(self) -> None:
        """Make every file written so far durable (one filesystem flush, bench.results.storage); the next
        sync while runs finish is due SYNC_INTERVAL_S later, stretched to SYNC_COST_FACTOR times this one's
        cost."""
        start = time.monotonic()
        sync_filesystem(self.out_dir)
        done = time.monotonic()
        self._next_sync = done + max(self.SYNC_INTERVAL_S, self.SYNC_COST_FACTOR * (done - start))


def write_summary_text(out: IO[str], header: dict[str, Any], record_texts: Iterator[str]) -> None:
    """summary.json's text, as json.dumps({**header, "runs": runs}, indent=2, allow_nan=False) + "\\n" gives it,
    written one run at a time from each record's json.dumps(record, indent=2): indented by two levels (JSON
    text has no raw newline inside a string, so every line of it is one of the record's lines)."""
    opening = json.dumps({**header, "runs": []}, indent=2, allow_nan=False)
    out.write(opening.removesuffix("[]\n}"))
    first = True
    for record in record_texts:
        out.write(("[\n    " if first else ",\n    ") + record.replace("\n", "\n    "))
        first = False
    out.write("[]\n}\n" if first else "\n  ]\n}\n")
