"""Scenario files: strict models of scripted human pushes, loaded with every error at once.

Each error reads `FILE:LINE:COL: field.path: what is wrong (accepted: ...)`. See README, "Scenario format".
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import pydantic
from pydantic import Field

from bench import controllers
from bench.contact_task import ContactSensors, ContactTask
from bench.pushes import DIRECTIONS_DEG, PROFILES
from bench.robot import RobotDescriptor, load_robot
from bench.sensors.torque import TORQUE_PROFILES, TorqueSensorProfile, resolve_torque_profile
from bench.skin_body import SkinBody, SkinName, resolve_skin
from bench.strict import StrictModel
from bench.yamlio import (
    InputError,
    Loc,
    Positions,
    Problem,
    field_path,
    load_yaml,
    position_of,
    problems_from_validation,
)

SCENARIO_KIND = "push"
SCENARIO_KINDS = ("push", "contact")
NAME_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$"  # names become file names: no paths, no spaces
MAX_PEAK_N = 200.0
DEFAULT_RISE = DEFAULT_FALL = 0.2

DirectionName = Literal["up", "down", "left", "right", "up-left", "up-right", "down-left", "down-right"]
ProfileName = Literal["step", "ramp", "trapezoid", "half-sine"]
assert set(ProfileName.__args__) == set(PROFILES), "profile names and the profile registry must agree"


class Push(StrictModel):
    """One scripted human push, perpendicular to the link, in the link frame."""

    start: float = Field(ge=0, description="s from the scenario's start")
    duration: float = Field(gt=0, description="s")
    peak: float = Field(gt=0, le=MAX_PEAK_N, description="N, the profile's largest force")
    profile: ProfileName = Field("trapezoid", description="force profile over the push")
    rise: float | None = Field(None, ge=0, le=1, description="trapezoid: rise time / duration (0.2)")
    fall: float | None = Field(None, ge=0, le=1, description="trapezoid: fall time / duration (0.2)")
    location: float = Field(gt=0, description="m from the shoulder axis along the link")
    direction: DirectionName | float = Field(
        description="force direction: a name, or degrees clockwise from up seen from the shoulder"
    )
    contact_radius: float = Field(0.01, ge=0.002, le=0.06, description="m, contact patch radius")

    @property
    def direction_deg(self) -> float:
        if isinstance(self.direction, str):
            return DIRECTIONS_DEG[self.direction]
        return float(self.direction) % 360.0

    @property
    def rise_fraction(self) -> float:
        return DEFAULT_RISE if self.rise is None else self.rise

    @property
    def fall_fraction(self) -> float:
        return DEFAULT_FALL if self.fall is None else self.fall

    @property
    def end(self) -> float:
        return self.start + self.duration


class Sensors(StrictModel):
    torque: str | dict[str, Any] = Field(
        "jaco", description=f"profile name ({' | '.join(TORQUE_PROFILES)}) or overrides"
    )


class Scenario(StrictModel):
    """A push scenario: what the person does to the arm, and for how long."""

    kind: Literal["push"] = Field("push", description="push (default) | contact (see ContactScenario)")
    name: str | None = Field(None, pattern=NAME_PATTERN, description="default: the file's stem; letters, digits, . _ -")
    description: str = ""
    robot: str = Field("jaco2dof", description="a name in robots/ or a path to a robot descriptor")
    duration: float = Field(gt=0, description="s")
    seed: int = Field(0, ge=0, description="seeds every random generator of the run")
    sensors: Sensors = Field(default_factory=Sensors)
    controllers: dict[str, dict[str, Any]] = Field(default_factory=dict, description="per-controller overrides")
    pushes: list[Push]


class ContactScenario(StrictModel):
    """A contact-task scenario: which robot, which skin, what task, for how long."""

    kind: Literal["contact"]
    name: str | None = Field(None, pattern=NAME_PATTERN, description="default: the file's stem")
    description: str = ""
    robot: str = Field("wangli2link", description="a robot with a tool (F/T sensor and tactile pad)")
    duration: float = Field(gt=0, le=120, description="s")
    seed: int = Field(0, ge=0)
    skin: SkinName | SkinBody = Field("soft", description="soft | hard, or {mass_kg, damping_ns_m, stiffness_n_m}")
    task: ContactTask = Field(default_factory=ContactTask)
    sensors: ContactSensors = Field(default_factory=ContactSensors)
    controllers: dict[str, dict[str, Any]] = Field(default_factory=dict, description="per-controller overrides")


@dataclass(frozen=True)
class LoadedScenario:
    """A validated scenario with what it resolves to: its file, name, robot and sensor profiles."""

    spec: Scenario | ContactScenario
    path: Path
    name: str
    robot: RobotDescriptor
    torque_profile: Any = None  # push scenarios
    skin_body: SkinBody | None = None  # contact scenarios

    @property
    def kind(self) -> str:
        return self.spec.kind

    @property
    def sensor_profiles(self) -> dict[str, Any]:
        if self.kind == "contact":
            return {"ft": self.spec.sensors.ft}
        return {"torque": self.torque_profile}


def scenario_schema() -> dict[str, Any]:
    """JSON Schema of scenario files (either kind), for editors."""
    schema = pydantic.TypeAdapter(Scenario | ContactScenario).json_schema()
    schema["$schema"] = "https://json-schema.org/draft/2020-12/schema"
    schema["title"] = "touchbench scenario (push or contact)"
    return schema


def _problem(file: str, positions: Positions, loc: Loc, message: str) -> Problem:
    line, col = position_of(loc, positions)
    return Problem(file, line, col, field_path(loc), message)


def _push_problems(
    raw_pushes: Any, duration: Any, robot: RobotDescriptor | None, file: str, positions: Positions
) -> list[Problem]:
    """Cross-field checks of each push that is valid on its own (its field errors come from pydantic)."""
    problems = []
    for i, raw in enumerate(raw_pushes if isinstance(raw_pushes, list) else []):
        try:
            push = Push.model_validate(raw)
        except pydantic.ValidationError:
            continue
        if isinstance(duration, (int, float)) and push.end > duration + 1e-9:
            problems.append(
                _problem(
                    file,
                    positions,
                    ("pushes", i, "duration"),
                    f"push ends at {push.end:g} s, after the scenario's duration {duration:g} s",
                )
            )
        if push.profile != "trapezoid":
            for key in ("rise", "fall"):
                if getattr(push, key) is not None:
                    problems.append(
                        _problem(
                            file,
                            positions,
                            ("pushes", i, key),
                            f"only a trapezoid push has {key} (this one is {push.profile})",
                        )
                    )
        elif push.rise_fraction + push.fall_fraction > 1.0 + 1e-12:
            problems.append(
                _problem(
                    file,
                    positions,
                    ("pushes", i, "rise"),
                    f"rise + fall = {push.rise_fraction + push.fall_fraction:g}, must be at most 1",
                )
            )
        if robot is not None and push.location > robot.link_length_m + 1e-12:
            problems.append(
                _problem(
                    file,
                    positions,
                    ("pushes", i, "location"),
                    f"{push.location:g} m is beyond the link ({robot.link_length_m:g} m on {robot.name})",
                )
            )
    return problems


def _registry_problems(data: dict[str, Any], file: str, positions: Positions) -> list[Problem]:
    """Sensor profiles and controller overrides, checked against their registries."""
    problems = []
    sensors = data.get("sensors")
    push_kind = data.get("kind", "push") == "push"
    if push_kind and isinstance(sensors, dict) and isinstance(sensors.get("torque"), (str, dict)):
        try:
            resolve_torque_profile(sensors["torque"])
        except pydantic.ValidationError as exc:
            problems += problems_from_validation(exc, file, positions, TorqueSensorProfile, ("sensors", "torque"))
        except ValueError as exc:
            problems.append(_problem(file, positions, ("sensors", "torque"), str(exc)))
    overrides = data.get("controllers")
    for name, values in overrides.items() if isinstance(overrides, dict) else ():
        try:
            cls = controllers.get(name)
        except KeyError as exc:
            problems.append(_problem(file, positions, ("controllers", name, "<key>"), exc.args[0]))
            continue
        if isinstance(values, dict):
            try:
                cls.Params.model_validate(values)
            except pydantic.ValidationError as exc:
                problems += problems_from_validation(exc, file, positions, cls.Params, ("controllers", name))
    return problems


def load_scenario(path: Path) -> LoadedScenario:
    """Load and validate one scenario file; raise InputError with every problem found."""
    file = str(path)
    data, positions = load_yaml(path)
    if not isinstance(data, dict):
        kind = type(data).__name__
        raise InputError([Problem(file, 1, 1, "<document>", f"a scenario must be a mapping, not a {kind}")])
    kind = data.get("kind", "push")
    if kind not in SCENARIO_KINDS:
        line, col = position_of(("kind",), positions)
        raise InputError([Problem(file, line, col, "kind", f"unknown kind {kind!r} (accepted: push, contact)")])
    model = ContactScenario if kind == "contact" else Scenario
    problems: list[Problem] = []
    scenario = None
    try:
        scenario = model.model_validate(data)
    except pydantic.ValidationError as exc:
        problems += problems_from_validation(exc, file, positions, model)
    robot = None
    robot_spec = data.get("robot", "wangli2link" if kind == "contact" else "jaco2dof")
    if isinstance(robot_spec, str):
        try:
            robot = load_robot(robot_spec, relative_to=path)
        except ValueError as exc:
            problems.append(_problem(file, positions, ("robot",), str(exc)))
        except InputError as exc:
            problems += exc.problems
    if kind == "contact":
        if robot is not None and robot.tool is None:
            problems.append(_problem(file, positions, ("robot",), f"robot {robot.name} has no tool for contact tasks"))
        if scenario is not None:
            task = scenario.task
            end = task.path_start_s + task.path_duration_s
            if task.path_length_m > 0 and end > scenario.duration + 1e-9:
                where = ("task", "path_duration_s") if ("task", "path_duration_s") in positions else ("task",)
                message = f"the path ends at {end:g} s, after the scenario's duration {scenario.duration:g} s"
                problems.append(_problem(file, positions, where, message))
    else:
        problems += _push_problems(data.get("pushes"), data.get("duration"), robot, file, positions)
    problems += _registry_problems(data, file, positions)
    if scenario is not None and scenario.name is None and not re.match(NAME_PATTERN, path.stem):
        problems.append(Problem(file, 1, 1, "name", f"the file's stem {path.stem!r} is no valid name; give a `name:`"))
    if problems or scenario is None or robot is None:
        raise InputError(problems)
    if kind == "contact":
        return LoadedScenario(scenario, path, scenario.name or path.stem, robot, skin_body=resolve_skin(scenario.skin))
    return LoadedScenario(
        spec=scenario,
        path=path,
        name=scenario.name or path.stem,
        robot=robot,
        torque_profile=resolve_torque_profile(scenario.sensors.torque),
    )


def find_scenario_files(paths: list[Path]) -> tuple[list[Path], list[Problem]]:
    """Scenario files named by paths (files, or directories searched recursively for *.yaml / *.yml).

    Sweep files (*.sweep.yaml, *.sweep.yml: `touchbench sweep`) found in a directory are left out; one named
    directly is a problem.
    """
    from bench.sweep import is_sweep_file

    files: list[Path] = []
    problems = []
    for path in paths:
        try:
            path.stat()
        except OSError as exc:
            missing = "no such file or directory" if isinstance(exc, FileNotFoundError) else exc.strerror
            problems.append(Problem(str(path)[:200], 1, 1, "<path>", missing))
            continue
        if path.is_dir():
            found = sorted(
                p for p in path.rglob("*") if p.suffix in {".yaml", ".yml"} and p.is_file() and not is_sweep_file(p)
            )
            if not found:
                problems.append(Problem(str(path), 1, 1, "<path>", "holds no scenario file (*.yaml, *.yml)"))
            files += found
        elif is_sweep_file(path):
            problems.append(Problem(str(path), 1, 1, "<path>", "is a sweep file: run it with `touchbench sweep`"))
        else:
            files.append(path)
    unique = list(dict.fromkeys(files))
    return unique, problems


def load_scenarios(paths: list[Path]) -> list[LoadedScenario]:
    """Load every scenario under paths; if any is invalid, raise InputError with every file's errors."""
    files, problems = find_scenario_files(paths)
    loaded: list[LoadedScenario] = []
    for file in files:
        try:
            loaded.append(load_scenario(file))
        except InputError as exc:
            problems += exc.problems
    by_name: dict[str, list[LoadedScenario]] = {}
    for scenario in loaded:
        by_name.setdefault(scenario.name, []).append(scenario)
    for name, same in by_name.items():
        if len(same) > 1:
            others = ", ".join(str(s.path) for s in same)
            for scenario in same:
                _, positions = load_yaml(scenario.path)
                problems.append(
                    _problem(
                        str(scenario.path),
                        positions,
                        ("name",),
                        f"scenario name {name!r} is used by several files: {others}",
                    )
                )
    if problems:
        raise InputError(problems)
    return loaded


def schema_json() -> str:
    return json.dumps(scenario_schema(), indent=2)
