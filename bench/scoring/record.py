"""A run's record (summary.json's form, schema 1): its identity, status and timing, and its kind's metrics."""

from __future__ import annotations

from typing import Any

from bench.episode.run import EpisodeResult
from bench.spec.scenario import LoadedScenario


def run_record(
    result: EpisodeResult,
    scenario: LoadedScenario,
    trace_file: str | None,
    *,
    label: str | None = None,
    overrides: dict[str, Any] | None = None,
    variant: str | None = None,
) -> dict[str, Any]:
    """One run's entry in summary.json: identity (`controller` is the label it ran under, `controller_name` the
    registered controller, `overrides` its merged parameter overrides, `variant` the claims variant it ran under
    or null), status, timing, its kind's metrics."""
    identity = {
        "scenario": result.scenario,
        "scenario_file": str(scenario.path),
        "kind": scenario.kind,
        "controller": label or result.controller,
        "controller_name": result.controller,
        "overrides": overrides,
        "variant": variant,
        "seed": result.seed,
        "status": result.status,
        "error": result.error,
        "wall_time_s": result.wall_time_s,
        "sim_time_s": result.sim_time_s,
        "real_time_factor": result.real_time_factor,
        "trace": trace_file,
        **result.controller_info,
    }
    return {**identity, **scenario.kind_spec.entry("scorer")(result, scenario)}
