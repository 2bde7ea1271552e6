"""Results on disk (schema 1): summary.json and one trace CSV per run, each written atomically.

The summary is rewritten after every run, so results already computed survive a later failure.
Schema 1 may gain fields; it never renames or drops one.
"""

from __future__ import annotations

import datetime as dt
import json
import math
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
    """Writes traces and keeps summary.json current after every run."""

    def __init__(self, out_dir: Path):
        self.out_dir = out_dir
        self.runs: list[dict[str, Any]] = []
        self.created = dt.datetime.now(dt.timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")
        (out_dir / "traces").mkdir(parents=True, exist_ok=True)

    def add(self, result: EpisodeResult, scenario: LoadedScenario) -> dict[str, Any]:
        trace_file = None
        if result.trace is not None:
            trace_file = f"traces/{trace_filename(result.scenario, result.controller, result.seed)}"
            result.trace.to_csv(self.out_dir / trace_file)
        record = run_record(result, scenario, trace_file)
        self.runs.append(record)
        self.write_summary()
        return record

    def summary(self) -> dict[str, Any]:
        return {
            "schema": SCHEMA_VERSION,
            "touchbench_version": __version__,
            "pybullet_version": pybullet_version(),
            "created": self.created,
            "runs": self.runs,
        }

    def write_summary(self) -> None:
        text = json.dumps(_json_safe(self.summary()), indent=2, allow_nan=False) + "\n"
        write_text_atomic(self.out_dir / "summary.json", text)
