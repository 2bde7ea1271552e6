"""The results writer (schema 1): summary.json, one record file and one trace CSV per run, each written atomically.

Every finished run is its own record file (runs/), so results already computed survive a later failure or
an interrupt; summary.json is rebuilt from the records. Schema 1 may gain fields; it never renames or drops one.
"""

from __future__ import annotations

import datetime as dt
import json
import math
import time
from pathlib import Path
from typing import Any

from bench import __version__
from bench.results.keys import code_version
from bench.results.schema import RECORDS_DIR, SCHEMA_VERSION, SUMMARY_FILE, TRACES_DIR, record_filename
from bench.sim.physics import pybullet_version
from bench.util.atomic import fsync_dir, write_text_atomic
from bench.util.jsonsafe import json_safe


class ResultsWriter:
    """The results directory: traces, one record file per finished run, and summary.json rebuilt from them.

    Each record is written (atomically, fsynced) after its trace, so a record on disk marks a finished run.
    summary.json lists the records in job order; it is rewritten by `write_summary()`, which callers make at
    the end or on an interrupt, and while runs finish at most every `summary_interval_s` (0: after every run),
    the interval stretched to SUMMARY_COST_FACTOR times the last rewrite's cost: a rewrite grows with the
    records, so without the stretch a large sweep's parent would do little but rewrite the summary (at most
    1 / SUMMARY_COST_FACTOR of the time goes to it).
    """

    SUMMARY_COST_FACTOR = 20.0

    def __init__(self, out_dir: Path, *, summary_interval_s: float = 0.0):
        self.out_dir = out_dir
        self.summary_interval_s = summary_interval_s
        self._records: dict[int, dict[str, Any]] = {}
        self._next_summary = -math.inf
        self.created = dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")
        (out_dir / TRACES_DIR).mkdir(parents=True, exist_ok=True)
        (out_dir / RECORDS_DIR).mkdir(exist_ok=True)

    @property
    def runs(self) -> list[dict[str, Any]]:
        """The records so far, in job order."""
        return [self._records[i] for i in sorted(self._records)]

    def add_record(self, record: dict[str, Any], trace_text: str | None = None, *, index: int | None = None):
        """Write a finished run: its trace (if given), then its record file; summary.json when due."""
        if trace_text is not None:
            write_text_atomic(self.out_dir / record["trace"], trace_text)
        path = self.record_path(record["scenario"], record["controller"], record["seed"], record.get("variant"))
        write_text_atomic(path, json.dumps(json_safe(record), indent=2, allow_nan=False) + "\n")
        fsync_dir(path.parent)
        self.keep(record, index=index)
        return record

    def keep(self, record: dict[str, Any], *, index: int | None = None) -> None:
        """Take a record (already on disk) into the summary at its job index (default: after the others)."""
        self._records[len(self._records) if index is None else index] = record
        if self.summary_interval_s <= 0 or time.monotonic() >= self._next_summary:
            self.write_summary()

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

    def summary(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA_VERSION,
            "touchbench_version": __version__,
            "code_version": code_version(),
            "pybullet_version": pybullet_version(),
            "created": self.created,
            "runs": self.runs,
        }

    def write_summary(self) -> None:
        start = time.monotonic()
        text = json.dumps(json_safe(self.summary()), indent=2, allow_nan=False) + "\n"
        write_text_atomic(self.out_dir / SUMMARY_FILE, text)
        done = time.monotonic()
        self._next_summary = done + max(self.summary_interval_s, self.SUMMARY_COST_FACTOR * (done - start))
