"""Results on disk (schema 1): summary.json, one record file and one trace CSV per run, each written atomically.

Every finished run is its own record file (runs/), so results already computed survive a later failure or
an interrupt; summary.json is rebuilt from the records. Schema 1 may gain fields; it never renames or drops one.
"""

from __future__ import annotations

import contextlib
import csv
import datetime as dt
import functools
import hashlib
import inspect
import io
import json
import math
import os
import time
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from bench import __version__
from bench.atomic import write_text_atomic
from bench.contact_metrics import CONTACT_METRIC_KEYS, contact_metrics
from bench.metrics import (
    DEFAULT_THRESHOLDS,
    PUSH_METRIC_KEYS,
    PushWindow,
    Thresholds,
    false_motion_deg,
    push_metrics,
)
from bench.physics import pybullet_version
from bench.runner import EpisodeResult
from bench.scenario import LoadedScenario

SCHEMA_VERSION = 1
RECORDS_DIR = "runs"  # one JSON record per finished run, named like its trace


def trace_filename(scenario: str, controller: str, seed: int) -> str:
    return f"{scenario}__{controller}__seed{seed}.csv"


def run_record(
    result: EpisodeResult, scenario: LoadedScenario, trace_file: str | None, thresholds: Thresholds = DEFAULT_THRESHOLDS
) -> dict[str, Any]:
    """One run's entry in summary.json: identity, status, timing and every metric."""
    spec = scenario.spec
    trace = result.trace
    if scenario.kind == "contact":
        contact = _contact_entry(result, spec)
        return {**_identity(result, scenario, trace_file), "false_motion_deg": None, "pushes": [], "contact": contact}
    pushes = []
    for index, push in enumerate(spec.pushes):
        entry: dict[str, Any] = {
            "index": index,
            "start": push.start,
            "duration": push.duration,
            "peak": push.peak,
            "location": push.location,
            "direction_deg": push.direction_deg,
            "profile": push.profile,
            "contact_radius": push.contact_radius,
        }
        if trace is not None and len(trace) > 0:
            entry.update(push_metrics(trace, PushWindow(index, push.start, push.duration), thresholds))
        else:  # skipped, or failed before a sample: every metric key, null
            entry.update(dict.fromkeys(PUSH_METRIC_KEYS))
        pushes.append(entry)
    first_start = min((p.start for p in spec.pushes), default=None)
    return {
        **_identity(result, scenario, trace_file),
        "false_motion_deg": false_motion_deg(trace, first_start) if trace is not None else None,
        "pushes": pushes,
    }


def _identity(result: EpisodeResult, scenario: LoadedScenario, trace_file: str | None) -> dict[str, Any]:
    """The fields every run record has, of either kind."""
    return {
        "scenario": result.scenario,
        "scenario_file": str(scenario.path),
        "kind": scenario.kind,
        "controller": result.controller,
        "seed": result.seed,
        "status": result.status,
        "error": result.error,
        "wall_time_s": result.wall_time_s,
        "sim_time_s": result.sim_time_s,
        "real_time_factor": result.real_time_factor,
        "trace": trace_file,
        **result.controller_info,
    }


def _contact_entry(result: EpisodeResult, spec) -> dict[str, Any]:
    """A contact run's task and metrics (null when it was skipped or failed before a sample)."""
    entry: dict[str, Any] = {"skin": spec.skin if isinstance(spec.skin, str) else spec.skin.model_dump()}
    if result.trace is not None and len(result.trace) > 0:
        entry.update(contact_metrics(result.trace, spec.task, spec.duration))
    else:
        entry.update(dict.fromkeys(CONTACT_METRIC_KEYS))
    return entry


def _json_safe(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


class ResultsWriter:
    """The results directory: traces, one record file per finished run, and summary.json rebuilt from them.

    Each record is written (atomically, fsynced) after its trace, so a record on disk marks a finished run.
    summary.json lists the records in job order; it is rewritten at most every `summary_interval_s` (0:
    after every run) and by `write_summary()`, which callers make at the end or on an interrupt.
    """

    def __init__(self, out_dir: Path, *, summary_interval_s: float = 0.0):
        self.out_dir = out_dir
        self.summary_interval_s = summary_interval_s
        self._records: dict[int, dict[str, Any]] = {}
        self._last_summary = -math.inf
        self.created = dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")
        (out_dir / "traces").mkdir(parents=True, exist_ok=True)
        (out_dir / RECORDS_DIR).mkdir(exist_ok=True)

    @property
    def runs(self) -> list[dict[str, Any]]:
        """The records so far, in job order."""
        return [self._records[i] for i in sorted(self._records)]

    def add(self, result: EpisodeResult, scenario: LoadedScenario) -> dict[str, Any]:
        """Record one run computed here (its record gets its key; no command-line options assumed)."""
        trace_file = None
        if result.trace is not None:
            trace_file = f"traces/{trace_filename(result.scenario, result.controller, result.seed)}"
        record = run_record(result, scenario, trace_file)
        record["key"] = run_key(scenario, result.controller, result.seed)
        trace_text = result.trace.to_csv_text() if result.trace is not None else None
        return self.add_record(record, trace_text)

    def add_record(self, record: dict[str, Any], trace_text: str | None = None, *, index: int | None = None):
        """Write a finished run: its trace (if given), then its record file; summary.json when due."""
        if trace_text is not None:
            write_text_atomic(self.out_dir / record["trace"], trace_text)
        path = self.record_path(record["scenario"], record["controller"], record["seed"])
        write_text_atomic(path, json.dumps(_json_safe(record), indent=2, allow_nan=False) + "\n")
        _fsync_dir(path.parent)
        self.keep(record, index=index)
        return record

    def keep(self, record: dict[str, Any], *, index: int | None = None) -> None:
        """Take a record (already on disk) into the summary at its job index (default: after the others)."""
        self._records[len(self._records) if index is None else index] = record
        if time.monotonic() - self._last_summary >= self.summary_interval_s:
            self.write_summary()

    def record_path(self, scenario: str, controller: str, seed: int) -> Path:
        return self.out_dir / RECORDS_DIR / record_filename(scenario, controller, seed)

    def completed(self, scenario: str, controller: str, seed: int, key: str) -> dict[str, Any] | None:
        """The record of a run finished earlier in this directory with this key, if any (for --resume).

        Crashed runs do not count (the crash may have been the machine's), nor a record whose trace is gone.
        """
        try:
            record = json.loads(self.record_path(scenario, controller, seed).read_text(encoding="utf-8"))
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
        text = json.dumps(_json_safe(self.summary()), indent=2, allow_nan=False) + "\n"
        write_text_atomic(self.out_dir / "summary.json", text)
        self._last_summary = time.monotonic()


def record_filename(scenario: str, controller: str, seed: int) -> str:
    return f"{scenario}__{controller}__seed{seed}.json"


def _fsync_dir(path: Path) -> None:
    """Make a rename in this directory durable (where the platform allows opening a directory)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        with contextlib.suppress(OSError):
            os.fsync(fd)
    finally:
        os.close(fd)


# --- Run keys: what makes two runs the same run (--resume) -------------------------------------------


@functools.cache
def code_version() -> str:
    """touchbench's version plus a digest of its code and robot files (any edit changes it)."""
    from bench.robot import ROBOTS_DIR

    package = Path(__file__).resolve().parent
    digest = hashlib.sha256(f"{__version__} pybullet {pybullet_version()}".encode())
    files = [(p.relative_to(package).as_posix(), p) for p in package.rglob("*.py")]
    files += [(f"robots/{p.relative_to(ROBOTS_DIR).as_posix()}", p) for p in ROBOTS_DIR.rglob("*") if p.is_file()]
    for name, file in sorted(files):
        digest.update(name.encode() + b"\0" + file.read_bytes() + b"\0")
    return f"{__version__}+{digest.hexdigest()[:12]}"


def run_key(
    scenario: LoadedScenario, controller: str, seed: int, options: Mapping[str, Mapping[str, Any]] | None = None
) -> str:
    """A digest of everything a run's outcome depends on: the scenario (validated, with its robot), the seed,
    the controller's class and effective parameters (scenario overrides, then options), and the code version."""
    from bench import controllers

    cls = controllers.get(controller)
    overrides = {**scenario.spec.controllers.get(controller, {}), **(options or {}).get(controller, {})}
    try:
        params: Any = cls.Params.model_validate(overrides).model_dump(mode="json")
    except Exception:  # invalid overrides fail the run; the key still tells them apart
        params = overrides
    payload = {
        "scenario": scenario.spec.model_dump(mode="json"),
        "name": scenario.name,
        "seed": seed,
        "robot": _robot_fingerprint(scenario.robot),
        "controller": {"name": controller, "class": f"{cls.__module__}.{cls.__qualname__}", "params": params},
        "controller_source": _source_digest(cls),
        "code": code_version(),
    }
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _robot_fingerprint(robot) -> str:
    """The robot descriptor's fields and its URDF's bytes (a robot may live outside robots/)."""
    digest = hashlib.sha256(json.dumps(robot.model_dump(mode="json"), sort_keys=True).encode())
    with contextlib.suppress(OSError, TypeError):
        digest.update(robot.urdf_path.read_bytes())
    return digest.hexdigest()


def _source_digest(cls: type) -> str | None:
    """A plugin controller's source file (built-ins are covered by code_version)."""
    if cls.__module__.split(".")[0] == "bench":
        return None
    try:
        return hashlib.sha256(Path(inspect.getsourcefile(cls) or "").read_bytes()).hexdigest()
    except (OSError, TypeError):
        return None


# --- The table: a row per run and push (CSV and JSON Lines) -------------------------------------------

RUN_COLUMNS = ("scenario", "controller", "seed", "status", "error", "key", "false_motion_deg", "wall_time_s")
PUSH_COLUMNS = ("push", "start", "duration", "peak", "location", "direction_deg", "profile", "contact_radius")


def table_rows(
    records: list[dict[str, Any]], extra: Callable[[dict[str, Any]], dict[str, Any]] | None = None
) -> list[dict[str, Any]]:
    """A row per run and push (a run without pushes gets one row, push columns null; a contact run's
    metrics come as `contact.<metric>` columns); `extra(record)` adds columns after the run's (e.g. a
    sweep's grid values)."""
    rows = []
    for record in records:
        head = {name: record.get(name) for name in RUN_COLUMNS}
        head.update(extra(record) if extra else {})
        if record.get("kind") == "contact":  # a contact run's metrics, as contact.<metric> columns
            head.update({f"contact.{k}": (record.get("contact") or {}).get(k) for k in CONTACT_METRIC_KEYS})
        pushes = record.get("pushes") or [None]
        for push in pushes:
            row = dict(head)
            if push is None:
                row.update(dict.fromkeys(PUSH_COLUMNS))
                row.update(dict.fromkeys(PUSH_METRIC_KEYS))
            else:
                row.update({"push": push["index"], **{k: push.get(k) for k in PUSH_COLUMNS[1:]}})
                row.update({k: push.get(k) for k in PUSH_METRIC_KEYS})
            rows.append(_json_safe(row))
    return rows


def write_table(rows: list[dict[str, Any]], csv_path: Path, jsonl_path: Path) -> None:
    """The rows as CSV (nested values as JSON, null as empty) and as JSON Lines, both atomically."""
    columns = list(dict.fromkeys(name for row in rows for name in row))
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=columns, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _csv_cell(v) for k, v in row.items()})
    write_text_atomic(csv_path, buffer.getvalue())
    lines = "".join(json.dumps(row, allow_nan=False) + "\n" for row in rows)
    write_text_atomic(jsonl_path, lines)


def _csv_cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, (dict, list)):
        return json.dumps(value, sort_keys=True)
    return value
