"""Shared preparation: what runs share through the cache (bench.util.paths.cache_dir()), built once and here
before dispatch, so that workers only read it: the EIT skin's precomputation for each robot a skin-sensing run
uses, and the default skin model (trained on first need: the `skin` controller only loads one)."""

from __future__ import annotations

import sys
from collections.abc import Callable, Mapping, Sequence
from typing import Any

from bench import controllers
from bench.execution.jobs import RunJob
from bench.sensors.eit_skin import skin_model_for
from bench.skin.store import DEFAULT_TRAINING, TrainingConfig, default_model_path
from bench.spec.scenario import LoadedScenario, effective_overrides
from bench.spec.sensors import DEFAULT_SKIN_PROFILE, SkinProfile
from bench.training.session import TrainingProgress, default_model
from bench.util.paths import cache_dir


def prepare_skin_model(
    profile: SkinProfile = DEFAULT_SKIN_PROFILE,
    config: TrainingConfig = DEFAULT_TRAINING,
    workers: int = 1,
    progress: TrainingProgress | None = None,
) -> str:
    """Train this training's model for a skin of this profile into the cache if it is not there yet (one per skin
    fingerprint and training; its session recorded on `workers` processes); what was prepared, for the log."""
    if not default_model_path(config, profile).exists():
        which = "the default skin" if profile == DEFAULT_SKIN_PROFILE else f"skin {profile.fingerprint()}"
        if config.torque_profile is not None:
            which += " measured by the run's torque sensor"
        print(
            f"touchbench: training a skin model for {which} once on {workers} process(es) (cached in {cache_dir()})",
            file=sys.stderr,
        )
    default_model(profile, config, workers, progress)
    return f"skin model {default_model_path(config, profile).name}"


def prepare_for(
    scenario: LoadedScenario,
    cls: type,
    options: Mapping[str, Mapping[str, Any]] | None = None,
    workers: int = 1,
    progress: TrainingProgress | None = None,
) -> list[str]:
    """What one controller class needs prepared for runs of this scenario (nothing if it does not support it)."""
    if cls.unsupported_reason(scenario.robot, scenario.kind) is not None:
        return []
    prepared = []
    skin = scenario.sensor_profiles.get("skin", DEFAULT_SKIN_PROFILE)
    if "eit_skin" in cls.observations_for(scenario.kind):
        skin_model_for(scenario.robot, skin)
        prepared.append(f"EIT skin precomputation for {scenario.robot.name}")
    try:
        params = cls.Params.model_validate(effective_overrides(scenario, cls.name, options))
    except Exception:  # the run fails on its own, with the reason
        return prepared
    training = getattr(cls, "skin_model_training", None)
    config = training(params, scenario.sensor_profiles) if training is not None else None
    if config is not None:
        prepared.append(prepare_skin_model(skin, config, workers, progress))
    return prepared


def prepare_shared(
    jobs: Sequence[RunJob],
    scenarios: Mapping[str, LoadedScenario] | Callable[[RunJob], LoadedScenario],
    workers: int = 1,
    progress: TrainingProgress | None = None,
) -> list[str]:
    """Prepare, once each, what the jobs' runs share (a skin model's training on `workers` processes, told to
    `progress`); returns what was prepared, for the log."""
    prepared: list[str] = []
    seen: set[tuple] = set()
    for job in jobs:
        scenario = scenarios(job) if callable(scenarios) else scenarios[job.scenario_name]
        options = job.run_options()
        skin = scenario.sensor_profiles.get("skin", DEFAULT_SKIN_PROFILE)
        torque = scenario.sensor_profiles.get("torque")
        key = (
            job.name,
            scenario.robot.name,
            skin.fingerprint(),
            repr(torque),
            repr(sorted(options.get(job.name, {}).items())),
        )
        if key in seen:
            continue
        seen.add(key)
        try:
            cls = controllers.get(job.name)
        except KeyError:
            continue
        prepared += prepare_for(scenario, cls, options, workers, progress)
    return list(dict.fromkeys(prepared))
