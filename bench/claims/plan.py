"""From claims and variants to ordinary runs: every claim's scenarios, each transformed by every variant, run with
the claim's controllers for every seed (runs that several claims share run once)."""

from __future__ import annotations

import copy
import re
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bench.claims.spec import LoadedClaims, Variant, file_scenario_name, scenario_paths
from bench.execution.jobs import RunJob, make_jobs
from bench.spec.contact import ContactSensors
from bench.spec.kinds import CONTACT, DEFAULT_KIND, PUSH
from bench.spec.push import Sensors
from bench.spec.scenario import LoadedScenario, ParamsFor, load_scenario_text
from bench.spec.sensors import DEFAULT, SENSOR_PROFILES
from bench.spec.skin_body import SKIN_PRESETS
from bench.util.yamlio import InputError, Loc, Positions, Problem, dump_yaml, load_yaml, position_of

SENSORS_OF_KIND = {PUSH: tuple(Sensors.model_fields), CONTACT: tuple(ContactSensors.model_fields)}  # each kind's


@dataclass
class ClaimScenario:
    """One scenario of the claims, as data (a file's, or inline), and the labels the claims run it with."""

    name: str
    path: Path
    data: dict[str, Any]
    positions: Positions  # of the file the data comes from
    prefix: Loc = ()  # where the data sits in that file (an inline scenario sits in its claims file)
    labels: list[str] = field(default_factory=list)


def _collect(claims: Sequence[LoadedClaims]) -> tuple[dict[str, ClaimScenario], dict[str, list[str]]]:
    """Every scenario the claims name (once each) and, per claim id, its scenarios' names."""
    scenarios: dict[str, ClaimScenario] = {}
    names_of: dict[str, list[str]] = {}
    problems: list[Problem] = []
    for loaded in claims:
        for i, claim in enumerate(loaded.spec.claims):
            names = []
            for j, item in enumerate(claim.scenarios):
                at: Loc = ("claims", i, "scenarios", j)
                if isinstance(item, str):
                    entries = [(p, *load_yaml(p), (), file_scenario_name(p)) for p in scenario_paths(item)]
                else:
                    name = str(item.get("name") or f"{claim.id}-{j}")
                    entries = [(loaded.path, dict(item), loaded.positions, at, name)]
                for path, data, positions, prefix, name in entries:
                    data = {**data, "name": name}
                    known = scenarios.get(name)
                    if known is not None and known.data != data:
                        message = f"scenario name {name!r} is another scenario in {known.path}"
                        line, col = position_of(at, loaded.positions)
                        problems.append(Problem(str(loaded.path), line, col, f"claims[{i}].scenarios[{j}]", message))
                        continue
                    entry = scenarios.setdefault(name, ClaimScenario(name, path, data, positions, prefix))
                    entry.labels += [c for c in claim.controllers if c not in entry.labels]
                    names.append(name)
            names_of[claim.id] = names
    if problems:
        raise InputError(problems)
    return scenarios, names_of


def apply_variant(data: dict[str, Any], variant: Variant) -> dict[str, Any]:
    """A scenario's data with the variant's sensors (those its kind has; a preset name or mapping replaces the
    scenario's, a mapping over the scenario's own profile's fields) and, for a contact scenario, the skin preset
    it names (by name, or as a mapping's `preset`) replaced by the variant's fields for it."""
    out = copy.deepcopy(data)
    kind = out.get("kind", DEFAULT_KIND)
    sensors = out.setdefault("sensors", {})
    for sensor, spec in variant.sensors.items():
        if sensor not in SENSORS_OF_KIND.get(kind, ()):
            continue
        if isinstance(spec, str):
            sensors[sensor] = spec
            continue
        current = sensors.get(sensor, DEFAULT)
        base = SENSOR_PROFILES[sensor].resolve(current).model_dump(mode="json")
        sensors[sensor] = {**base, **spec}
    if not sensors:
        out.pop("sensors")
    skin = out.get("skin", "soft")
    if kind == CONTACT and isinstance(skin, str) and skin in variant.skin_body:
        out["skin"] = {**SKIN_PRESETS[skin].model_dump(mode="json", exclude={"preset"}), **variant.skin_body[skin]}
    elif kind == CONTACT and isinstance(skin, dict) and skin.get("preset") in variant.skin_body:
        out["skin"] = {**skin, **variant.skin_body[skin["preset"]]}
    return out


def _loc_of(field_path: str) -> Loc:
    """`pushes[0].start` back to ('pushes', 0, 'start') (bench.util.yamlio.field_path's inverse)."""
    return tuple(int(i) if i else key for key, i in re.findall(r"([^.\[\]]+)|\[(\d+)\]", field_path))


@dataclass(frozen=True)
class Plan:
    jobs: list[RunJob]
    scenarios: dict[tuple[str, str], LoadedScenario]  # (variant id, scenario name) -> the variant's scenario
    names_of: dict[str, list[str]]  # claim id -> its scenarios' names


def plan(
    claims: Sequence[LoadedClaims],
    variants: Sequence[Variant],
    seeds: Sequence[int | None],
    params_for: ParamsFor,
) -> Plan:
    """Every claim's scenarios under every variant, each with the claims' labels for every seed."""
    scenarios, names_of = _collect(claims)
    jobs: list[RunJob] = []
    loaded: dict[tuple[str, str], LoadedScenario] = {}
    problems: list[Problem] = []
    for variant in variants:
        for entry in scenarios.values():
            text = dump_yaml(apply_variant(entry.data, variant))
            try:
                scenario = load_scenario_text(text, entry.path, params_for=params_for)
            except InputError as exc:  # located in the scenario's own file, not the text the variant made
                for problem in exc.problems:
                    line, col = position_of((*entry.prefix, *_loc_of(problem.field)), entry.positions)
                    message = f"{problem.message} (under variant {variant.id})"
                    problems.append(Problem(str(entry.path), line, col, problem.field, message))
                continue
            loaded[(variant.id, entry.name)] = scenario
            jobs += make_jobs(
                [scenario],
                entry.labels,
                seeds=seeds,
                options=variant.controllers,
                texts={entry.name: text},
                variant=variant.id,
                first_index=len(jobs),
            )
    if problems:
        raise InputError(problems)
    return Plan(jobs, loaded, names_of)
