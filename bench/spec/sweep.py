"""Sweep files: a base scenario and a grid over its fields, expanded into named scenarios (docs/formats.md).

A sweep file (`*.sweep.yaml` / `*.sweep.yml`, strictly validated like scenarios) names its base scenario
(`base: FILE`, or `scenario:` inline) and a grid: field paths such as `pushes[0].peak`, `pushes[*].location`,
`sensors.torque.noise_std_nm` or `seed`, each with a list of values or a `{start, stop, step}` range.
Every combination is a scenario named `SWEEP__label-value__...`, validated with the scenario models;
errors point at the sweep file's line and column. The table and figures of a finished sweep are made by
bench.analysis.sweep.
"""

from __future__ import annotations

import contextlib
import copy
import dataclasses
import itertools
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any

import pydantic
from pydantic import Field, model_validator

from bench.spec.files import SWEEP_SUFFIXES, is_sweep_file
from bench.spec.kinds import CONTACT
from bench.spec.labels import LabelError, choices, label_problems
from bench.spec.push import NAME_PATTERN
from bench.spec.robot import available_robots, resolve_robot
from bench.spec.scenario import LoadedScenario, ParamsFor, load_scenario, load_scenario_text
from bench.spec.sensors import DEFAULT, SENSOR_PROFILES
from bench.spec.skin_body import SKIN_PRESETS
from bench.util.atomic import write_text_atomic
from bench.util.strict import StrictModel
from bench.util.yamlio import (
    InputError,
    Positions,
    Problem,
    dump_yaml,
    field_path,
    load_yaml,
    position_of,
    problems_from_validation,
)

__all__ = ["SWEEP_SUFFIXES", "Sweep", "is_sweep_file", "load_sweep"]
LABEL_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9._]{0,39}$"
MAX_VALUES_PER_AXIS = 1000
MAX_RUNS = 5000  # expanded scenarios per sweep: a typo in a range should not queue a million runs
MAX_PROBLEMS = 30
_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[(?:\d+|\*)\])*)")
_GENERATED = {"name", "kind"}  # fields the sweep sets itself

Scalar = bool | int | float | str


class Axis(StrictModel):
    """One grid axis written as a mapping: `values`, or an inclusive `start`/`stop`/`step` range; a `label`
    for the expanded names (default: the path's last field)."""

    values: list[Scalar] | None = Field(None, min_length=1, max_length=MAX_VALUES_PER_AXIS)
    start: int | float | None = None
    stop: int | float | None = None
    step: int | float | None = Field(None, gt=0)
    label: str | None = Field(None, pattern=LABEL_PATTERN, description="used in the expanded scenarios' names")

    @model_validator(mode="after")
    def _one_form(self) -> Axis:
        ranged = [self.start, self.stop, self.step]
        if self.values is not None and any(v is not None for v in ranged):
            raise ValueError("give either values or start/stop/step, not both")
        if self.values is None and any(v is None for v in ranged):
            raise ValueError("give values, or all of start, stop and step")
        if self.values is None and self.stop < self.start:
            raise ValueError(f"stop {self.stop:g} is before start {self.start:g}")
        if self.values is None and (self.stop - self.start) / self.step + 1 > MAX_VALUES_PER_AXIS:
            raise ValueError(f"the range has more than {MAX_VALUES_PER_AXIS} values")
        return self

    def expanded(self) -> list[Scalar]:
        if self.values is not None:
            return list(self.values)
        n = math.floor((self.stop - self.start) / self.step + 1e-9) + 1
        if all(isinstance(v, int) for v in (self.start, self.stop, self.step)):
            return [self.start + k * self.step for k in range(n)]
        return [float(f"{self.start + k * self.step:.12g}") for k in range(n)]


class SweepSpec(StrictModel):
    """A sweep file: which base scenario, which grid, which controllers."""

    name: str | None = Field(None, pattern=NAME_PATTERN, description="prefix of the expanded names; default: file")
    description: str = ""
    base: str | None = Field(None, description="the base scenario file, relative to the sweep file")
    scenario: dict[str, Any] | None = Field(None, description="the base scenario inline (instead of base)")
    controllers: list[str] | None = Field(None, min_length=1, description="default: every default controller")
    grid: dict[str, Annotated[list[Scalar], Field(min_length=1)] | Axis] = Field(
        min_length=1, description="field path -> values (at least one each)"
    )

    @model_validator(mode="after")
    def _one_base(self) -> SweepSpec:
        if (self.base is None) == (self.scenario is None):
            raise ValueError("give exactly one of base (a scenario file) and scenario (inline)")
        return self


@dataclass(frozen=True)
class GridAxis:
    path: str  # as written, e.g. pushes[*].peak
    tokens: tuple[str | int, ...]  # ("pushes", "*", "peak")
    label: str
    values: tuple[Scalar, ...]

    @property
    def field(self) -> str:
        """The last field name (peak, location, noise_std_nm, seed, ...)."""
        return next(t for t in reversed(self.tokens) if isinstance(t, str) and t != "*")

    @property
    def column(self) -> str:
        return f"grid.{self.label}"


@dataclass(frozen=True)
class ExpandedRun:
    name: str
    values: dict[str, Scalar]  # axis path -> value
    text: str  # the expanded scenario as YAML
    scenario: LoadedScenario  # validated (its path is set when the sweep is written out)


@dataclass(frozen=True)
class Sweep:
    path: Path
    name: str
    description: str
    base: str  # the base scenario file, or "<inline>"
    axes: tuple[GridAxis, ...]
    controllers: tuple[str, ...] | None
    runs: tuple[ExpandedRun, ...]

    def write_scenarios(self, out_dir: Path) -> list[LoadedScenario]:
        """Write the expanded scenarios (out_dir/scenarios/NAME/) and sweep.json; return the scenarios with
        their files set, in expansion order."""
        folder = out_dir / "scenarios" / self.name
        loaded = []
        for run in self.runs:
            path = folder / f"{run.name}.yaml"
            write_text_atomic(path, run.text)
            loaded.append(dataclasses.replace(run.scenario, path=path))
        write_text_atomic(out_dir / "sweep.json", json.dumps(self.description_json(), indent=2) + "\n")
        return loaded

    def description_json(self) -> dict[str, Any]:
        return {
            "sweep": self.name,
            "file": str(self.path),
            "description": self.description,
            "base": self.base,
            "axes": [{"path": a.path, "label": a.label, "values": list(a.values)} for a in self.axes],
            "runs": [{"scenario": r.name, "values": r.values} for r in self.runs],
        }

    def texts(self) -> dict[str, str]:
        return {run.name: run.text for run in self.runs}


# --- Loading and expansion ----------------------------------------------------------------------------


def parse_path(path: str) -> tuple[str | int, ...] | None:
    """`pushes[0].peak` -> ("pushes", 0, "peak"); `[*]` stands for every item; None if malformed."""
    tokens: list[str | int] = []
    for segment in path.split("."):
        match = _SEGMENT.fullmatch(segment)
        if match is None:
            return None
        tokens.append(match.group(1))
        for index in re.findall(r"\[(\d+|\*)\]", match.group(2)):
            tokens.append("*" if index == "*" else int(index))
    return tuple(tokens)


def load_sweep(path: Path, *, params_for: ParamsFor | None = None) -> Sweep:
    """Load, expand and validate a sweep file; raise InputError with every problem (FILE:LINE:COL). With
    params_for (the controller registry's lookup), controller names and overrides are checked too."""
    file = str(path)
    data, positions = load_yaml(path)
    if not isinstance(data, dict):
        raise InputError([Problem(file, 1, 1, "<document>", "a sweep must be a mapping")])
    try:
        spec = SweepSpec.model_validate(data)
    except pydantic.ValidationError as exc:
        raise InputError(problems_from_validation(exc, file, positions, SweepSpec)) from None
    problems = _controller_problems(spec, params_for, file, positions) if params_for is not None else []
    axes, axis_problems = _axes(spec, file, positions)
    problems += axis_problems
    name = spec.name or path.name.removesuffix(".yml").removesuffix(".yaml").removesuffix(".sweep")
    if not re.match(NAME_PATTERN, name):
        problems.append(Problem(file, 1, 1, "name", f"the file's name {name!r} is no valid name; give a `name:`"))
    if spec.base is not None:
        base_file = path.parent / spec.base
        if not base_file.is_file():
            line, col = position_of(("base",), positions)
            raise InputError([*problems, Problem(file, line, col, "base", f"no such scenario file: {base_file}")])
        try:
            load_scenario(base_file, params_for=params_for)  # the base's own errors, in the base's own file
            base_data, _ = load_yaml(base_file)
        except InputError as exc:
            raise InputError(problems + exc.problems) from None
        base_label = str(base_file)
    else:
        base_file, base_data, base_label = path, spec.scenario, "<inline>"
    if problems:
        raise InputError(problems)
    base_data = _with_absolute_robot(copy.deepcopy(base_data), base_file)
    runs = _expand(name, axes, base_data, file, positions, inline=spec.base is None, params_for=params_for)
    return Sweep(path, name, spec.description, base_label, tuple(axes), _tuple(spec.controllers), tuple(runs))


def _tuple(values: list[str] | None) -> tuple[str, ...] | None:
    return None if values is None else tuple(dict.fromkeys(values))


def _controller_problems(spec: SweepSpec, params_for: ParamsFor, file: str, positions: Positions) -> list[Problem]:
    problems = []
    for i, label in enumerate(spec.controllers or []):
        line, col = position_of(("controllers", i), positions)
        problems += [Problem(file, line, col, f"controllers[{i}]", text) for text in label_problems(label, params_for)]
    if not problems:
        try:
            choices(list(spec.controllers or []))
        except LabelError as exc:  # two labels that map to one file name
            line, col = position_of(("controllers",), positions)
            problems.append(Problem(file, line, col, "controllers", str(exc)))
    return problems


def _axes(spec: SweepSpec, file: str, positions: Positions) -> tuple[list[GridAxis], list[Problem]]:
    axes, problems = [], []
    for key, raw in spec.grid.items():
        line, col = position_of(("grid", key, "<key>"), positions)
        tokens = parse_path(key)
        if tokens is None:
            message = "not a field path (accepted: names joined by '.', indices [N] or [*], e.g. pushes[0].peak)"
            problems.append(Problem(file, line, col, f"grid.{key}", message))
            continue
        if tokens[0] in _GENERATED:
            problems.append(Problem(file, line, col, f"grid.{key}", "the sweep sets this field itself"))
            continue
        axis = raw if isinstance(raw, Axis) else Axis(values=raw)
        values = axis.expanded()
        bad = [v for v in values if isinstance(v, float) and not math.isfinite(v)]
        if bad:
            problems.append(Problem(file, line, col, f"grid.{key}", f"values must be finite (got {bad[0]})"))
        axes.append(GridAxis(key, tokens, axis.label or "", tuple(values)))
    labels = [a.field for a in axes]
    for i, axis in enumerate(axes):
        if not axis.label:  # the last field's name, or the whole path if another axis ends in the same field
            default = axis.field if labels.count(axis.field) == 1 else re.sub(r"[^A-Za-z0-9._]", "", axis.path)
            axes[i] = dataclasses.replace(axis, label=default)
    seen: dict[str, str] = {}
    for axis in axes:
        if axis.label in seen:
            line, col = position_of(("grid", axis.path, "<key>"), positions)
            problems.append(Problem(file, line, col, f"grid.{axis.path}", f"label {axis.label!r} is used twice"))
        seen[axis.label] = axis.path
    total = math.prod(len(a.values) for a in axes)
    if total > MAX_RUNS:
        line, col = position_of(("grid",), positions)
        problems.append(Problem(file, line, col, "grid", f"{total} combinations, more than {MAX_RUNS}"))
    return axes, problems


def _with_absolute_robot(data: dict[str, Any], base_file: Path) -> dict[str, Any]:
    """A robot given as a path is made absolute, so the expanded scenario loads from anywhere."""
    robot = data.get("robot")
    if isinstance(robot, str) and robot not in available_robots():
        with contextlib.suppress(ValueError):  # else reported by the scenario's validation
            data["robot"] = str(resolve_robot(robot, relative_to=base_file))
    return data


def value_label(value: Scalar) -> str:
    """A value as it appears in a name: 10, 0.25, 1e-05, up-left, true."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return re.sub(r"[^A-Za-z0-9.-]", "-", str(value))


def run_name(prefix: str, axes: list[GridAxis], values: tuple[Scalar, ...]) -> str:
    return "__".join([prefix, *(f"{a.label}-{value_label(v)}" for a, v in zip(axes, values, strict=True))])


class _PathError(Exception):
    pass


def _preset_fields(data: dict[str, Any]) -> dict[tuple, Any]:
    """Fields whose value may be a preset's name: path -> (name or None: the default) -> the preset's fields. A
    sweep into such a field starts from the named (or default) preset's fields, so that the rest stay as they
    were: every sensor of `sensors:`, and a contact scenario's `skin:`."""
    fields: dict[tuple, Any] = {
        ("sensors", sensor): (lambda name, s=sensor: SENSOR_PROFILES[s].resolve(name or DEFAULT).model_dump())
        for sensor in SENSOR_PROFILES
    }
    if data.get("kind") == CONTACT:
        fields[("skin",)] = lambda name: SKIN_PRESETS[name or "soft"].model_dump()
    return fields


def _assign(
    data: Any, tokens: tuple[str | int, ...], value: Scalar, done: tuple = (), presets: dict | None = None
) -> None:
    """Set the field at tokens (creating missing mappings; a preset's name, or a missing preset field, becomes
    the preset's fields first)."""
    head, rest = tokens[0], tokens[1:]
    where = field_path(done) if done else "the scenario"
    if head == "*":
        if not isinstance(data, list) or not data:
            raise _PathError(f"{where} is not a non-empty list")
        for i, item in enumerate(data):
            _descend(data, i, item, rest, value, (*done, i), presets)
        return
    if isinstance(head, int):
        if not isinstance(data, list) or head >= len(data):
            size = f"has {len(data)} item(s)" if isinstance(data, list) else "is not a list"
            raise _PathError(f"{where} {size}: no item [{head}]")
        _descend(data, head, data[head], rest, value, (*done, head), presets)
        return
    if not isinstance(data, dict):
        raise _PathError(f"{where} is not a mapping: no field {head!r}")
    if not rest:
        data[head] = value
        return
    current = data.get(head)
    preset = (presets or {}).get((*done, head))
    if preset is not None and (current is None or isinstance(current, str)):
        with contextlib.suppress(KeyError, ValueError):  # an unknown preset name: the scenario's validation says so
            current = data[head] = preset(current)
    if current is None:
        current = data[head] = {}
    _descend(data, head, current, rest, value, (*done, head), presets)


def _descend(container: Any, key: Any, item: Any, rest: tuple, value: Scalar, done: tuple, presets) -> None:
    if rest:
        _assign(item, rest, value, done, presets)
    else:
        container[key] = value


def _expand(
    prefix: str,
    axes: list[GridAxis],
    base: dict[str, Any],
    file: str,
    positions: Positions,
    *,
    inline: bool,
    params_for: ParamsFor | None,
) -> list[ExpandedRun]:
    problems: list[Problem] = []
    runs: list[ExpandedRun] = []
    names: dict[str, tuple] = {}
    reported: set[tuple] = set()

    def report(problem: Problem) -> None:
        key = (problem.line, problem.col, problem.field, problem.message)
        if key not in reported:
            reported.add(key)
            problems.append(problem)

    for combo in itertools.product(*(a.values for a in axes)):
        name = run_name(prefix, axes, combo)
        if len(name) > 100:
            line, col = position_of(("grid",), positions)
            report(Problem(file, line, col, "grid", f"expanded names are too long ({name[:60]}...): give labels"))
            break
        if name in names:
            line, col = position_of(("grid",), positions)
            report(Problem(file, line, col, "grid", f"two combinations are both named {name!r}"))
            continue
        names[name] = combo
        values = dict(zip((a.path for a in axes), combo, strict=True))
        described = ", ".join(f"{a.path}={v}" for a, v in zip(axes, combo, strict=True))
        description = f"{base.get('description', '')} [sweep {prefix}: {described}]".strip()
        data = {"name": name, "description": description, **copy.deepcopy(base)}
        data["name"], data["description"] = name, description
        failed = False
        for axis, value in zip(axes, combo, strict=True):
            try:
                _assign(data, axis.tokens, value, presets=_preset_fields(data))
            except _PathError as exc:
                line, col = position_of(("grid", axis.path, "<key>"), positions)
                report(Problem(file, line, col, f"grid.{axis.path}", str(exc)))
                failed = True
        if failed:
            continue
        text = dump_yaml(data, f"expanded from {file}: {described}")
        try:
            loaded = load_scenario_text(text, Path(f"{name}.yaml"), params_for=params_for)
        except InputError as exc:
            for problem in exc.problems:
                report(_mapped(problem, axes, combo, name, file, positions, inline))
            continue
        runs.append(ExpandedRun(name, values, text, loaded))
        if len(problems) >= MAX_PROBLEMS:
            break
    if problems:
        if len(problems) >= MAX_PROBLEMS:
            problems.append(Problem(file, 1, 1, "grid", f"stopped after {MAX_PROBLEMS} problems"))
        raise InputError(problems)
    return runs


def _mapped(
    problem: Problem,
    axes: list[GridAxis],
    combo: tuple,
    name: str,
    file: str,
    positions: Positions,
    inline: bool,
) -> Problem:
    """An expanded scenario's problem, pointed at what caused it in the sweep file: the grid value of the
    field it names, else (inline base) the base's field, else the grid."""
    for axis, value in zip(axes, combo, strict=True):
        if _names_field(axis.tokens, problem.field):
            # By identity: 1 and true (or 1 and 1.0) compare equal, but are different values of the grid.
            index = next(i for i, v in enumerate(axis.values) if v is value or (type(v) is type(value) and v == value))
            candidates = [("grid", axis.path, index), ("grid", axis.path, "values", index), ("grid", axis.path)]
            line, col = positions.get(next((c for c in candidates if c in positions), ()), (1, 1))
            return Problem(
                file, line, col, f"grid.{axis.path}[{index}]", f"{problem.field} = {value!r}: {problem.message}"
            )
    if inline:
        loc = parse_path(problem.field) or ()
        line, col = position_of(("scenario", *loc), positions)
        return Problem(file, line, col, f"scenario.{problem.field}", problem.message)
    line, col = position_of(("grid",), positions)
    return Problem(file, line, col, "grid", f"in {name}: {problem.field}: {problem.message}")


def _names_field(tokens: tuple[str | int, ...], field: str) -> bool:
    """Whether a problem's field path lies at or under an axis path (`[*]` matches any index)."""
    found = parse_path(field.replace("<key>", "")) if field and field[0].isalpha() else None
    if found is None or len(found) < len(tokens):
        return False
    return all(t == "*" or t == f for t, f in zip(tokens, found, strict=False))
